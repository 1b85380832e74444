#pragma once
// What both kinds of agent share (AgentNode, agent_node.hpp): validation of what arrives, the
// sensing buffer, the inboxes of neighbour (or estimator) samples through the emulated network,
// the link statistics, the own input (eq:control) and the output of a tick. The observer that
// runs inside a tick is the subclass's: agent_decentralized.hpp (edge observers and the
// distributed observer) or agent_centralized.hpp (the central estimate of this agent); the
// continuous model's adapter is agent_continuous.hpp.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "bpe/core/controller.hpp"
#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "link_stats.hpp"
#include "sensing_buffer.hpp"
#include "std_vec.hpp"

namespace bpe {

class AgentNode::Impl {
 public:
  virtual ~Impl() = default;
  virtual int id() const = 0;
  virtual void on_sensing(const SensingMsg& m) = 0;
  virtual void on_estimate(const EstimateMsg& m) = 0;
  virtual void hold_input(const std::vector<double>& u) = 0;
  virtual bool ready(std::int64_t k) const = 0;
  virtual std::string waiting_for(std::int64_t k) const = 0;
  virtual const AgentOutput& step(std::int64_t k, bool realtime, double now) = 0;
  virtual StatusMsg status(std::int32_t state) const = 0;
  virtual std::uint64_t rejected() const = 0;
  virtual int state_size() const = 0;
  virtual void pack(Eigen::Ref<Vec> y) const = 0;
  virtual void unpack(const Eigen::Ref<const Vec>& y) = 0;
  virtual EstimateMsg snapshot(double t, const Eigen::Ref<const Vec>& y,
                               const EstimateMsg* central) const = 0;
  virtual void derivative(double t, const Eigen::Ref<const Vec>& y, const SensingMsg& sensing,
                          const std::vector<EstimateMsg>& snapshots, Eigen::Ref<Vec> dy) const = 0;
};

namespace detail {

template <int D, class V>
VecD<D> to_vec(const V& v, int d) {
  return Eigen::Map<const Vec>(v.data(), d);
}

template <int D>
class AgentCommon : public AgentNode::Impl {
 public:
  using VecDd = VecD<D>;
  using MatDd = MatD<D>;

  /// `scale`: scenario_scale(s), for the validator.
  AgentCommon(const Scenario& s, int id, std::uint32_t incarnation, std::int64_t start,
              double scale)
      : s_(s),
        id_(id),
        n_(s.n()),
        d_(s.d),
        h_(1.0 / s.rate_hz),
        inc_(incarnation),
        controlled_(s.motion == MotionKind::kControlled),
        emu_(s),
        val_(s, id, scale),
        world_link_(kWorldId),
        sensing_(s.d),
        u_prev_(VecDd::Zero(s.d)),
        fix_(VecDd::Zero(s.d)),
        start_(start) {
    BPE_DEMAND(id >= 0 && id < n_ && start >= 0);
    const Graph& g = s.graph;
    for (int k : g.incident_edges(id)) {
      Nbr nb;
      nb.edge = k;
      nb.sign = g.sign(k, id);
      nb.j = nb.sign > 0 ? g.edge(k).j : g.edge(k).i;
      nb.pe = s.edges[k].pe;
      nb.owner = nb.pe && nb.sign > 0;  // edge k = (i, j) is owned by its tail i
      nb.g_last = VecDd::Zero(d_);
      nbrs_.push_back(nb);
    }
    // The world sends one bearing per neighbour per tick, and the leader its fix.
    world_link_.count_windows(&emu_, -1, static_cast<int>(nbrs_.size()) + (id == s.leader ? 1 : 0));
    world_link_.first_tick(start_);
  }

  int id() const override { return id_; }

  void log_reject(const CheckResult& r, std::int32_t sender, const char* topic) const {
    if (r.verdict == Verdict::kReject && r.first_of_kind) {
      spdlog::warn("agent {}: rejected a {} sample from sender {}: {} (logged once per kind)",
                   id_ + 1, topic, sender, to_string(r.kind));
    }
  }

  void on_sensing(const SensingMsg& m) override {
    const CheckResult r = val_.check(m);
    log_reject(r, m.header.sender, "sensing");
    if (r.verdict != Verdict::kAccept) return;
    if (m.agent == id_) newest_sensing_ = std::max(newest_sensing_, m.tick);
    if (m.tick <= last_tick_) return;  // too late to be used
    if (m.tick < start_) return;       // sent to an earlier incarnation
    // Link statistics count samples: each bearing and the fix.
    for (std::size_t b = 0; b < m.bearings.size() + (m.has_fix ? 1 : 0); ++b) {
      world_link_.received();
    }
    sensing_.insert(m);
  }

  bool ready(std::int64_t k) const override {
    if (!sensing_.has(k)) return false;
    for (const auto& in : inboxes_) {
      if (!in.ready(k)) return false;
    }
    return true;
  }

  std::string waiting_for(std::int64_t k) const override {
    std::string out;
    auto add = [&](const std::string& what) { out += (out.empty() ? "" : ", ") + what; };
    if (!sensing_.has(k)) add("the sensing of tick " + std::to_string(k));
    for (const auto& in : inboxes_) {
      const std::int64_t s = in.missing(k);
      if (s < 0) continue;
      const std::int32_t from = in.counter().sender();
      add("the estimate stamped " + std::to_string(s) + " from " +
          (from == kEstimatorId ? std::string("the estimator")
                                : "agent " + std::to_string(from + 1)));
    }
    return out;
  }

  // Own input at tick k, held over [t_k, t_k+1). The acceleration of a trajectory enters as its
  // mean over the interval, (v(t_k+1) - v(t_k)) / h: the input with which the zero-order-hold
  // double integrator reproduces the trajectory's velocity at every sample (-> a(t_k) as h -> 0).
  //  - closed loop: eq:control with u*_i that mean of the desired acceleration; without it the
  //    held feedforward leaves a tracking error of order h |da*/dt| (0.3 m at 20 Hz on sec:sim);
  //  - prescribed motion: the vehicle "knows its own input" (the paper's assumption), this mean.
  //  The velocity at t_k is the one evaluated at t_{k-1} + h by the previous tick (when k follows
  //  it), so that the means telescope and each tick evaluates the trajectory's velocity once.
  VecDd input_at(std::int64_t k, double t, const VecDd& p_hat, const VecDd& v_hat) {
    const Trajectory& tr = s_.agents[id_].trajectory;
    VecDd v_t(d_), v_next(d_);
    if (k == v_next_tick_) {
      v_t = v_next_;
    } else {
      tr.evaluate(t, 1, v_t);
    }
    tr.evaluate(t + h_, 1, v_next);
    v_next_ = v_next;
    v_next_tick_ = k + 1;
    const VecDd a_mean = (v_next - v_t) / h_;
    if (controlled_) {
      VecDd p_t(d_);
      tr.evaluate(t, 0, p_t);
      return control<VecDd>(s_.controller, p_hat, v_hat, p_t, v_t, a_mean);
    }
    return a_mean;
  }

  VecDd input_continuous(double t, const VecDd& p_hat, const VecDd& v_hat) const {
    const Trajectory& tr = s_.agents[id_].trajectory;
    if (controlled_) {
      return control<VecDd>(s_.controller, p_hat, v_hat, tr.position(t), tr.velocity(t),
                            tr.acceleration(t));
    }
    return tr.acceleration(t);
  }

  void hold_input(const std::vector<double>& u) override {
    if (static_cast<int>(u.size()) == d_) held_input_ = to_vec<D>(u, d_);
  }

  const AgentOutput& step(std::int64_t k, bool realtime, double now) override {
    BPE_DEMAND(k > last_tick_);
    if (!realtime) BPE_DEMAND(ready(k));
    const double t = static_cast<double>(k) * h_;
    const double dt = last_tick_ < 0 ? 0.0 : static_cast<double>(k - last_tick_) * h_;
    for (Nbr& nb : nbrs_) {
      nb.g_fresh = false;
      nb.arrived.clear();
    }
    fix_fresh_ = false;
    consume_sensing(k);
    world_link_.ran(k);
    for (auto& in : inboxes_) {
      in.counter().ran(k);
      if (realtime) {
        in.take_arrived(now);
      } else {
        in.take_due(k);
      }
      in.record_age(t);
    }
    // Age of the newest bearing in hand (sensing link statistics).
    std::int64_t newest_bearing = -1;
    for (const Nbr& nb : nbrs_) newest_bearing = std::max(newest_bearing, nb.g_tick);
    if (newest_bearing >= 0) world_link_.age(t - static_cast<double>(newest_bearing) * h_);

    VecDd p_hat, v_hat;
    tick(k, t, dt, p_hat, v_hat);
    VecDd u = input_at(k, t, p_hat, v_hat);
    if (held_input_) u = *held_input_;  // replay: the recorded input (hold_input)
    held_input_.reset();
    u_prev_ = u;
    last_tick_ = k;
    after_tick(k, u);

    // Rebuilt in the storage of the previous tick's output (no allocation once warm).
    AgentOutput& out = out_;
    EstimateMsg& e = out.estimate;
    e.header = {id_, inc_, seq_est_++};
    e.agent = id_;
    e.tick = k;
    e.t = t;
    assign(e.p_hat, p_hat);
    assign(e.v_hat, v_hat);
    assign(e.u, u);
    fill_edges(e);
    fill_revised(e);
    fill_heard(e, realtime, now);
    out.command.header = {id_, inc_, seq_cmd_++};
    out.command.agent = id_;
    out.command.tick = k;
    out.command.u = e.u;
    return out;
  }

  StatusMsg status(std::int32_t state) const override {
    StatusMsg s;
    s.header = {id_, inc_, seq_status_++};
    s.role = id_ == s_.leader ? kRoleLeader : kRoleAgent;
    s.state = state;
    s.tick = last_tick_;
    s.rejected = val_.rejected();
    s.rejected_by_kind.assign(val_.by_kind().begin(), val_.by_kind().end());
    std::vector<LinkStats> links;
    for (const auto& in : inboxes_) {
      const auto& c = in.counter();
      s.received += c.num_received();
      s.delivered += c.num_delivered();
      s.dropped += c.num_dropped();
      links.push_back(c.stats(val_.rejected_from(c.sender())));
    }
    links.push_back(world_link_.stats(val_.rejected_from(kWorldId)));
    std::sort(links.begin(), links.end(),
              [](const LinkStats& a, const LinkStats& b) { return a.sender < b.sender; });
    s.links = std::move(links);
    return s;
  }

  std::uint64_t rejected() const override { return val_.rejected(); }

 protected:
  struct Nbr {
    int j = -1, edge = -1, sign = 0;
    bool pe = false, owner = false;
    int owned = -1;
    VecDd g_last;
    std::int64_t g_tick = -1;
    bool g_fresh = false;
    /// Every bearing handed over at this tick (measurement tick, direction), when the subclass
    /// asked for them (keep_arrived: owned edges under sensing latency, replay of late data).
    std::vector<std::pair<std::int64_t, VecDd>> arrived;
    bool keep_arrived = false;
  };

  /// The observer's share of tick k (t = t_k, dt since the last tick, 0 at the first): the
  /// estimate p^_i, v^_i at t_k.
  virtual void tick(std::int64_t k, double t, double dt, VecDd& p_hat, VecDd& v_hat) = 0;
  /// Tick k's input u_i(t_k) is known.
  virtual void after_tick(std::int64_t, const VecDd&) {}
  /// The owned edges' estimates into the tick's EstimateMsg.
  virtual void fill_edges(EstimateMsg& e) const { e.edges.clear(); }
  /// Revised estimates of earlier ticks into the tick's EstimateMsg (replay).
  virtual void fill_revised(EstimateMsg& e) const { e.revised.clear(); }

  /// Real time: what this tick had received of each incoming link (EstimateMsg::heard), and when
  /// it ran; nothing in lockstep (the replay of a lockstep recording needs neither).
  void fill_heard(EstimateMsg& e, bool realtime, double now) const {
    e.heard.clear();
    e.ran_at = 0.0;
    if (!realtime) return;
    for (const auto& in : inboxes_)
      e.heard.push_back({in.counter().sender(), in.newest_received()});
    e.heard.push_back({kWorldId, newest_sensing_});
    std::sort(e.heard.begin(), e.heard.end(),
              [](const Heard& a, const Heard& b) { return a.sender < b.sender; });
    e.ran_at = now;
  }

  /// The inboxes take nothing stamped before the incarnation's first tick.
  void start_inboxes() {
    for (auto& in : inboxes_) in.start_at(start_);
  }

  void consume_sensing(std::int64_t k) {
    sensing_.consume(k, [&](const typename SensingBuffer<D>::Sensed& m) {
      for (const auto& b : m.bearings) {
        world_link_.delivered(static_cast<double>(m.tick - b.tick) * h_);
        world_link_.delivered_stamp(b.tick);
        for (Nbr& nb : nbrs_) {
          if (nb.j != b.neighbor) continue;
          if (nb.keep_arrived) nb.arrived.emplace_back(b.tick, b.g);
          if (b.tick > nb.g_tick) {
            nb.g_last = b.g;
            nb.g_tick = b.tick;
            nb.g_fresh = true;
          }
        }
      }
      if (m.has_fix) {
        world_link_.delivered(static_cast<double>(m.tick - m.fix_tick) * h_);
        world_link_.delivered_stamp(m.fix_tick);
      }
      if (m.has_fix && m.fix_tick > fix_tick_) {
        fix_ = m.fix;
        fix_tick_ = m.fix_tick;
        fix_fresh_ = true;
      }
    });
  }

  const Scenario& s_;
  int id_, n_, d_;
  double h_;
  std::uint32_t inc_;
  bool controlled_;
  NetworkEmulator emu_;
  Validator val_;
  std::vector<Nbr> nbrs_;
  std::vector<Inbox> inboxes_;
  LinkCounter world_link_;
  SensingBuffer<D> sensing_;
  VecDd u_prev_;                     ///< u_i of the last tick (held since)
  std::optional<VecDd> held_input_;  ///< hold_input: the next step's input
  VecDd v_next_;  ///< the trajectory's velocity at t_k + h of the last tick (input_at)
  std::int64_t v_next_tick_ = -2;
  VecDd fix_;  ///< the leader's newest fix, measured at fix_tick_
  std::int64_t fix_tick_ = -1;
  bool fix_fresh_ = false;  ///< a newer fix arrived at this tick
  std::int64_t last_tick_ = -1;
  std::int64_t newest_sensing_ = -1;  ///< newest delivery tick of own sensing received (heard)
  std::uint64_t seq_est_ = 0, seq_cmd_ = 0;
  AgentOutput out_;  ///< step's result, rebuilt in place
  mutable std::uint64_t seq_status_ = 0;
  std::int64_t start_ = 0;  ///< first tick of this incarnation (samples before it are ignored)
};

}  // namespace detail
}  // namespace bpe

#include "bpe/runtime/agent_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <deque>
#include <map>
#include <optional>

#include "bpe/core/controller.hpp"
#include "bpe/core/distributed_observer.hpp"
#include "bpe/core/edge_observer.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "edge_history.hpp"
#include "link_stats.hpp"
#include "std_vec.hpp"

namespace bpe {

class AgentNode::Impl {
 public:
  virtual ~Impl() = default;
  virtual int id() const = 0;
  virtual void on_sensing(const SensingMsg& m) = 0;
  virtual void on_estimate(const EstimateMsg& m) = 0;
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

namespace {

using detail::assign;
using detail::to_std;

template <int D>
VecD<D> to_vec(const std::vector<double>& v, int d) {
  return Eigen::Map<const Vec>(v.data(), d);
}

template <int D>
class AgentImpl final : public AgentNode::Impl {
 public:
  using VecDd = VecD<D>;
  using MatDd = MatD<D>;
  using Edge_ = EdgeObserver<D>;

  AgentImpl(const Scenario& s, int id, std::uint32_t incarnation, std::int64_t start)
      : s_(s),
        id_(id),
        n_(s.n()),
        d_(s.d),
        h_(1.0 / s.rate_hz),
        inc_(incarnation),
        centralized_(s.observer == ObserverKind::kCentralized),
        controlled_(s.motion == MotionKind::kControlled),
        emu_(s),
        val_(s, id),
        world_link_(kWorldId),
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
      if (nb.owner) {
        nb.owned = static_cast<int>(edges_.size());
        edges_.emplace_back(d_, s.edge_gains, to_vec<D>(to_std(s.edges[k].pbar_hat0), d_),
                            to_vec<D>(to_std(s.edges[k].vbar_hat0), d_));
        histories_.emplace_back(detail::history_depth(emu_));  // 0 without sensing latency
      }
      nbrs_.push_back(nb);
    }
    if (id == s.leader) fix_lag_ = detail::history_depth(emu_);
    const AgentSpec& a = s.agents[id];
    if (centralized_) {
      const int leader = s.leader;
      inboxes_.emplace_back(
          kEstimatorId,
          [this, leader](std::int64_t stamp) {
            if (id_ == leader) {  // same process: next tick, never lost (nor sent while down)
              LinkDecision dec{false, 0.0, stamp + 1, static_cast<double>(stamp) * h_};
              if (emu_.down(leader, stamp)) {
                dec.dropped = true;
                dec.cause = DropCause::kSenderDown;
              }
              return dec;
            }
            return emu_.neighbor(leader, id_, stamp);
          },
          h_);
      inboxes_.back().counter().count_windows(&emu_, leader);
    } else {
      dist_.emplace(d_, s.kappa_o1, s.kappa_o2, a.p_hat0, a.v_hat0);
      for (const Nbr& nb : nbrs_) {
        const int j = nb.j;
        inboxes_.emplace_back(
            j, [this, j](std::int64_t stamp) { return emu_.neighbor(j, id_, stamp); }, h_);
        inboxes_.back().counter().count_windows(&emu_, j);
      }
    }
    for (auto& in : inboxes_) in.start_at(start_);
    // The world sends one bearing per neighbour per tick, and the leader its fix.
    world_link_.count_windows(&emu_, -1,
                              static_cast<int>(nbrs_.size()) + (id == s.leader ? 1 : 0));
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
    if (m.tick <= last_tick_) return;  // too late to be used
    if (m.tick < start_) return;       // sent to an earlier incarnation
    // Link statistics count samples: each bearing and the fix.
    for (std::size_t b = 0; b < m.bearings.size() + (m.has_fix ? 1 : 0); ++b) {
      world_link_.received();
    }
    // Keep what the tick needs, in fixed-size vectors (no copy of the message itself).
    auto it = std::find_if(sensing_.begin(), sensing_.end(),
                           [&](const Sensed& x) { return x.tick >= m.tick; });
    if (it == sensing_.end() || it->tick != m.tick) {
      Sensed fresh;
      if (!spare_sensed_.empty()) {
        fresh = std::move(spare_sensed_.back());
        spare_sensed_.pop_back();
      }
      it = sensing_.insert(it, std::move(fresh));
    }
    Sensed& x = *it;
    x.tick = m.tick;
    x.bearings.clear();
    for (const BearingSample& b : m.bearings) {
      x.bearings.push_back({b.neighbor, b.tick, to_vec<D>(b.g, d_)});
    }
    x.has_fix = m.has_fix;
    x.fix_tick = m.fix_tick;
    if (m.has_fix) x.fix = to_vec<D>(m.fix_p, d_);
  }

  void on_estimate(const EstimateMsg& m) override {
    const CheckResult r = val_.check(m);
    log_reject(r, m.header.sender, "estimate");
    if (r.verdict != Verdict::kAccept) return;
    if (centralized_) {
      inboxes_[0].receive(m);
      return;
    }
    for (std::size_t q = 0; q < nbrs_.size(); ++q) {
      if (nbrs_[q].j == m.agent) inboxes_[q].receive(m);
    }
  }

  bool has_sensing(std::int64_t k) const {
    return std::any_of(sensing_.begin(), sensing_.end(),
                       [&](const Sensed& x) { return x.tick == k; });
  }

  bool ready(std::int64_t k) const override {
    if (!has_sensing(k)) return false;
    for (const auto& in : inboxes_) {
      if (!in.ready(k)) return false;
    }
    return true;
  }

  std::string waiting_for(std::int64_t k) const override {
    std::string out;
    auto add = [&](const std::string& what) { out += (out.empty() ? "" : ", ") + what; };
    if (!has_sensing(k)) add("the sensing of tick " + std::to_string(k));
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

  // The neighbour's newest estimate predicted to time t with the double-integrator model.
  static void predict_msg(const EstimateMsg& m, double t, int d, VecDd& p, VecDd& v, VecDd& u) {
    const double dt = t - m.t;
    u = m.u.empty() ? VecDd(VecDd::Zero(d)) : to_vec<D>(m.u, d);
    p = to_vec<D>(m.p_hat, d) + dt * to_vec<D>(m.v_hat, d) + 0.5 * dt * dt * u;
    v = to_vec<D>(m.v_hat, d) + dt * u;
  }

  // Own input at tick k, held over [t_k, t_k+1). The acceleration of a trajectory enters as its
  // mean over the interval, (v(t_k+1) - v(t_k)) / h: the input with which the zero-order-hold
  // double integrator reproduces the trajectory's velocity at every sample (-> a(t_k) as h -> 0).
  //  - closed loop: eq:control with u*_i that mean of the desired acceleration; without it the
  //    held feedforward leaves a tracking error of order h |da*/dt| (0.3 m at 20 Hz on sec:sim);
  //  - prescribed motion: the vehicle "knows its own input" (the paper's assumption), this mean.
  VecDd input_at(double t, const VecDd& p_hat, const VecDd& v_hat) const {
    const Trajectory& tr = s_.agents[id_].trajectory;
    VecDd v_t(d_), v_next(d_);
    tr.evaluate(t, 1, v_t);
    tr.evaluate(t + h_, 1, v_next);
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

  void consume_sensing(std::int64_t k) {
    std::size_t used = 0;
    for (; used < sensing_.size() && sensing_[used].tick <= k; ++used) {
      const Sensed& m = sensing_[used];
      for (const SensedBearing& b : m.bearings) {
        world_link_.delivered(static_cast<double>(m.tick - b.tick) * h_);
        world_link_.delivered_stamp(b.tick);
        for (Nbr& nb : nbrs_) {
          if (nb.j != b.neighbor) continue;
          if (nb.owner && histories_[nb.owned].enabled()) nb.arrived.emplace_back(b.tick, b.g);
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
    }
    for (std::size_t q = 0; q < used; ++q) spare_sensed_.push_back(std::move(sensing_[q]));
    sensing_.erase(sensing_.begin(), sensing_.begin() + static_cast<std::ptrdiff_t>(used));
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
    if (centralized_) {
      central_tick(k, p_hat, v_hat);
    } else {
      decentralized_tick(k, t, dt, p_hat, v_hat);
    }
    const VecDd u = input_at(t, p_hat, v_hat);
    u_prev_ = u;
    last_tick_ = k;
    if (centralized_) {
      u_hist_.emplace_back(k, u);
      while (u_hist_.size() > 4096) u_hist_.pop_front();
    }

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
    std::size_t owned = 0;
    for (const Nbr& nb : nbrs_) {
      if (!nb.owner) continue;
      const Edge_& eo = edges_[nb.owned];
      if (e.edges.size() <= owned) e.edges.emplace_back();
      EdgeEstimate& x = e.edges[owned++];
      x.edge = nb.edge;
      assign(x.pbar, eo.pbar());
      assign(x.vbar, eo.vbar());
    }
    e.edges.resize(owned);
    out.command.header = {id_, inc_, seq_cmd_++};
    out.command.agent = id_;
    out.command.tick = k;
    out.command.u = e.u;
    return out;
  }

  // Centralized: the estimator's newest estimate of this agent, predicted to t_k with the inputs
  // this agent applied since (it knows them exactly).
  void central_tick(std::int64_t k, VecDd& p_hat, VecDd& v_hat) {
    detail::Inbox& in = inboxes_[0];
    std::int64_t from = 0;
    VecDd p = to_vec<D>(to_std(s_.agents[id_].p_hat0), d_);
    VecDd v = to_vec<D>(to_std(s_.agents[id_].v_hat0), d_);
    if (in.has()) {
      p = to_vec<D>(in.newest().p_hat, d_);
      v = to_vec<D>(in.newest().v_hat, d_);
      from = in.newest().tick;
    }
    for (const auto& [tick, u] : u_hist_) {
      if (tick < from || tick >= k) continue;
      p += h_ * v + 0.5 * h_ * h_ * u;
      v += h_ * u;
    }
    p_hat = p;
    v_hat = v;
  }

  void decentralized_tick(std::int64_t k, double t, double dt, VecDd& p_hat, VecDd& v_hat) {
    // Neighbours' newest estimates predicted to t_k.
    std::vector<VecDd>& pj = scratch_p_;
    std::vector<VecDd>& vj = scratch_v_;
    std::vector<VecDd>& uj = scratch_u_;
    pj.resize(nbrs_.size());
    vj.resize(nbrs_.size());
    uj.resize(nbrs_.size());
    for (std::size_t q = 0; q < nbrs_.size(); ++q) {
      if (inboxes_[q].has()) predict_msg(inboxes_[q].newest(), t, d_, pj[q], vj[q], uj[q]);
    }
    // Edge observers (eq:observer_ij, sampled): predict over [t_{k-1}, t_k] with ubar = u_i - u_j
    // held (u_j from the neighbour's newest message), then correct with a fresh bearing.
    for (std::size_t q = 0; q < nbrs_.size(); ++q) {
      Nbr& nb = nbrs_[q];
      if (!nb.owner) continue;
      Edge_& eo = edges_[nb.owned];
      const bool predicts = k > 0 && dt > 0.0;
      VecDd ubar = VecDd::Zero(d_);
      if (predicts) {
        ubar = u_prev_ - (inboxes_[q].has() ? uj[q] : VecDd(VecDd::Zero(d_)));
        eo.predict(dt, ubar);
      }
      detail::EdgeHistory<D>& hist = histories_[nb.owned];
      if (!hist.enabled()) {
        if (nb.g_fresh) eo.correct(nb.g_last, h_);  // lost bearing: predict only
        continue;
      }
      // Sensing latency: each bearing corrects the tick it was measured at (edge_history.hpp),
      // newest first.
      hist.record(k, predicts ? dt : 0.0, ubar, eo);
      std::sort(nb.arrived.begin(), nb.arrived.end(),
                [](const auto& a, const auto& b) { return a.first > b.first; });
      for (const auto& [tick, g] : nb.arrived) hist.correct(tick, g, h_, eo);
    }
    // eq:estimator_pi: innovation from the incident edges (sigma_k = I on PE edges, pi of this
    // agent's own latest measured bearing otherwise) and, at the leader, its fix.
    typename DistributedObserver<D>::Innovation inn(d_);
    for (std::size_t q = 0; q < nbrs_.size(); ++q) {
      const Nbr& nb = nbrs_[q];
      if (!inboxes_[q].has()) continue;  // nothing known of p^_j yet
      if (nb.pe) {
        VecDd pbar;
        if (nb.owner) {
          pbar = edges_[nb.owned].pbar();
        } else if (!owner_edge(inboxes_[q].newest(), nb.edge, t, pbar)) {
          continue;
        }
        inn.add_edge(MatDd::Identity(d_, d_), nb.sign * pbar, pj[q]);
      } else {
        if (nb.g_tick < 0) continue;
        inn.add_edge(projection(nb.g_last), VecDd::Zero(d_), pj[q]);
      }
    }
    if (id_ == s_.leader && fix_fresh_) inn.add_leader_fix(fix_now(k, dt));
    if (k > 0 && dt > 0.0) dist_->step(dt, inn, u_prev_);
    p_hat = dist_->p_hat();
    v_hat = dist_->v_hat();
    if (fix_lag_ > 0) {
      p_hist_.emplace_back(k, p_hat);
      while (p_hist_.size() > fix_lag_) p_hist_.pop_front();
    }
  }

  // The leader's fix as at t_k. A fix measured at an earlier tick s (sensing latency) is moved
  // by the estimate's own displacement since: fix + (p^(t_k) predicted - p^(t_s)), which removes
  // the vehicle's motion over the delay from the innovation (a fix of a vehicle at 9 m/s that is
  // 50 ms old is 0.45 m off). A fix older than the history is used as it is.
  VecDd fix_now(std::int64_t k, double dt) const {
    if (fix_tick_ >= k) return fix_;
    for (const auto& [tick, p_s] : p_hist_) {
      if (tick != fix_tick_) continue;
      const VecDd p_pred = dist_->p_hat() + dt * dist_->v_hat() + (0.5 * dt * dt) * u_prev_;
      return fix_ + (p_pred - p_s);
    }
    return fix_;
  }

  // The owner's relative estimate of edge k from its message, predicted to t with
  // ubar = u_owner - u_self (this agent's input held since).
  bool owner_edge(const EstimateMsg& m, int edge, double t, VecDd& pbar) const {
    for (const EdgeEstimate& ee : m.edges) {
      if (ee.edge != edge) continue;
      const double dt = t - m.t;
      const VecDd ubar = to_vec<D>(m.u, d_) - u_prev_;
      pbar = to_vec<D>(ee.pbar, d_) + dt * to_vec<D>(ee.vbar, d_) + 0.5 * dt * dt * ubar;
      return true;
    }
    return false;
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

  // ---- Continuous model. Layout: p^ (d), v^ (d), then per owned edge x_k (2d), M_k (2d x 2d).
  int edge_block() const { return 2 * d_ + 4 * d_ * d_; }
  int state_size() const override {
    return centralized_ ? 0 : 2 * d_ + static_cast<int>(edges_.size()) * edge_block();
  }

  void pack(Eigen::Ref<Vec> y) const override {
    if (centralized_) return;
    y.head(d_) = dist_->p_hat();
    y.segment(d_, d_) = dist_->v_hat();
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      const int o = 2 * d_ + static_cast<int>(e) * edge_block();
      y.segment(o, 2 * d_) = edges_[e].x();
      y.segment(o + 2 * d_, 4 * d_ * d_) = edges_[e].M().reshaped();
    }
  }

  void unpack(const Eigen::Ref<const Vec>& y) override {
    if (centralized_) return;
    dist_->set(y.head(d_), y.segment(d_, d_));
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      const int o = 2 * d_ + static_cast<int>(e) * edge_block();
      const typename Edge_::State x = y.segment(o, 2 * d_);
      const typename Edge_::Cov M = y.segment(o + 2 * d_, 4 * d_ * d_).reshaped(2 * d_, 2 * d_);
      edges_[e].set(x, M);
    }
  }

  EstimateMsg snapshot(double t, const Eigen::Ref<const Vec>& y,
                       const EstimateMsg* central) const override {
    EstimateMsg e;
    e.header = {id_, inc_, 0};
    e.agent = id_;
    e.t = t;
    VecDd p_hat, v_hat;
    if (centralized_) {
      BPE_DEMAND(central != nullptr);
      p_hat = to_vec<D>(central->p_hat, d_);
      v_hat = to_vec<D>(central->v_hat, d_);
    } else {
      p_hat = y.head(d_);
      v_hat = y.segment(d_, d_);
      for (const Nbr& nb : nbrs_) {
        if (!nb.owner) continue;
        const int o = 2 * d_ + nb.owned * edge_block();
        e.edges.push_back({nb.edge, to_std(y.segment(o, d_)), to_std(y.segment(o + d_, d_))});
      }
    }
    e.p_hat = to_std(p_hat);
    e.v_hat = to_std(v_hat);
    e.u = to_std(input_continuous(t, p_hat, v_hat));
    return e;
  }

  void derivative(double, const Eigen::Ref<const Vec>& y, const SensingMsg& sensing,
                  const std::vector<EstimateMsg>& snapshots, Eigen::Ref<Vec> dy) const override {
    if (centralized_) return;
    const VecDd p_hat = y.head(d_);
    const VecDd v_hat = y.segment(d_, d_);
    const VecDd u_i = to_vec<D>(snapshots[id_].u, d_);
    auto bearing_to = [&](int j, VecDd& g) {
      for (const BearingSample& b : sensing.bearings) {
        if (b.neighbor == j) {
          g = to_vec<D>(b.g, d_);
          return true;
        }
      }
      return false;
    };
    typename DistributedObserver<D>::Innovation inn(d_);
    for (const Nbr& nb : nbrs_) {
      const EstimateMsg& sj = snapshots[nb.j];
      const VecDd p_j = to_vec<D>(sj.p_hat, d_);
      VecDd g;
      const bool have_g = bearing_to(nb.j, g);
      if (nb.owner) {
        // eq:observer_ij, relativeM with ubar = u_i - u_j.
        const int o = 2 * d_ + nb.owned * edge_block();
        const typename Edge_::State x = y.segment(o, 2 * d_);
        const typename Edge_::Cov M = y.segment(o + 2 * d_, 4 * d_ * d_).reshaped(2 * d_, 2 * d_);
        typename Edge_::State dx;
        typename Edge_::Cov dM;
        BPE_DEMAND(have_g);
        edges_[nb.owned].derivative(x, M, g, u_i - to_vec<D>(sj.u, d_), dx, dM);
        dy.segment(o, 2 * d_) = dx;
        dy.segment(o + 2 * d_, 4 * d_ * d_) = dM.reshaped();
        inn.add_edge(MatDd::Identity(d_, d_), x.head(d_), p_j);
      } else if (nb.pe) {
        VecDd pbar = VecDd::Zero(d_);
        for (const EdgeEstimate& ee : sj.edges) {
          if (ee.edge == nb.edge) pbar = to_vec<D>(ee.pbar, d_);
        }
        inn.add_edge(MatDd::Identity(d_, d_), -pbar, p_j);
      } else {
        BPE_DEMAND(have_g);
        inn.add_edge(projection(g), VecDd::Zero(d_), p_j);
      }
    }
    if (id_ == s_.leader && sensing.has_fix) inn.add_leader_fix(to_vec<D>(sensing.fix_p, d_));
    VecDd dp, dv;
    dist_->derivative(p_hat, v_hat, inn, u_i, dp, dv);
    dy.head(d_) = dp;
    dy.segment(d_, d_) = dv;
  }

 private:
  struct Nbr {
    int j = -1, edge = -1, sign = 0;
    bool pe = false, owner = false;
    int owned = -1;
    VecDd g_last;
    std::int64_t g_tick = -1;
    bool g_fresh = false;
    /// Owned edges under sensing latency: every bearing handed over at this tick (measurement
    /// tick, direction), for EdgeHistory.
    std::vector<std::pair<std::int64_t, VecDd>> arrived;
  };

  const Scenario& s_;
  int id_, n_, d_;
  double h_;
  std::uint32_t inc_;
  bool centralized_, controlled_;
  NetworkEmulator emu_;
  Validator val_;
  std::vector<Nbr> nbrs_;
  std::vector<Edge_> edges_;
  std::vector<detail::EdgeHistory<D>> histories_;  ///< per owned edge (off without latency)
  std::vector<detail::Inbox> inboxes_;
  std::optional<DistributedObserver<D>> dist_;
  std::deque<std::pair<std::int64_t, VecDd>> u_hist_;
  detail::LinkCounter world_link_;
  // Sensing received and not yet used, ascending tick; storage recycled through spare_sensed_.
  struct SensedBearing {
    int neighbor;
    std::int64_t tick;
    VecDd g;
  };
  struct Sensed {
    std::int64_t tick = 0;
    std::vector<SensedBearing> bearings;
    bool has_fix = false;
    std::int64_t fix_tick = 0;
    VecDd fix;
  };
  std::vector<Sensed> sensing_, spare_sensed_;
  std::vector<VecDd> scratch_p_, scratch_v_, scratch_u_;  ///< neighbours predicted to t_k
  VecDd u_prev_;
  VecDd fix_;
  std::int64_t fix_tick_ = -1;
  bool fix_fresh_ = false;
  /// Leader under sensing latency: its estimates of the last ticks, to move a late fix to now.
  std::size_t fix_lag_ = 0;
  std::deque<std::pair<std::int64_t, VecDd>> p_hist_;
  std::int64_t last_tick_ = -1;
  std::uint64_t seq_est_ = 0, seq_cmd_ = 0;
  AgentOutput out_;  ///< step's result, rebuilt in place
  mutable std::uint64_t seq_status_ = 0;
  std::int64_t start_ = 0;  ///< first tick of this incarnation (samples before it are ignored)
};

}  // namespace

AgentNode::AgentNode(const Scenario& scenario, int id, std::uint32_t incarnation,
                     std::int64_t start_tick) {
  if (scenario.d == 2) {
    impl_ = std::make_unique<AgentImpl<2>>(scenario, id, incarnation, start_tick);
  } else if (scenario.d == 3) {
    impl_ = std::make_unique<AgentImpl<3>>(scenario, id, incarnation, start_tick);
  } else {
    impl_ = std::make_unique<AgentImpl<Eigen::Dynamic>>(scenario, id, incarnation, start_tick);
  }
}
AgentNode::~AgentNode() = default;
AgentNode::AgentNode(AgentNode&&) noexcept = default;
AgentNode& AgentNode::operator=(AgentNode&&) noexcept = default;

int AgentNode::id() const { return impl_->id(); }
void AgentNode::on_sensing(const SensingMsg& m) { impl_->on_sensing(m); }
void AgentNode::on_estimate(const EstimateMsg& m) { impl_->on_estimate(m); }
bool AgentNode::ready(std::int64_t k) const { return impl_->ready(k); }
std::string AgentNode::waiting_for(std::int64_t k) const { return impl_->waiting_for(k); }
const AgentOutput& AgentNode::step(std::int64_t k) { return impl_->step(k, false, 0.0); }
const AgentOutput& AgentNode::step_realtime(std::int64_t k, double now) {
  return impl_->step(k, true, now);
}
StatusMsg AgentNode::status(std::int32_t state) const { return impl_->status(state); }
std::uint64_t AgentNode::rejected() const { return impl_->rejected(); }
int AgentNode::state_size() const { return impl_->state_size(); }
void AgentNode::pack(Eigen::Ref<Vec> y_i) const { impl_->pack(y_i); }
void AgentNode::unpack(const Eigen::Ref<const Vec>& y_i) { impl_->unpack(y_i); }
EstimateMsg AgentNode::snapshot(double t, const Eigen::Ref<const Vec>& y_i,
                                const EstimateMsg* central) const {
  return impl_->snapshot(t, y_i, central);
}
void AgentNode::derivative(double t, const Eigen::Ref<const Vec>& y_i, const SensingMsg& sensing,
                           const std::vector<EstimateMsg>& snapshots, Eigen::Ref<Vec> dy_i) const {
  impl_->derivative(t, y_i, sensing, snapshots, dy_i);
}

}  // namespace bpe

#include "bpe/runtime/central_estimator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "bpe/core/centralized_observer.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "link_stats.hpp"
#include "replay_history.hpp"
#include "sensing_buffer.hpp"
#include "std_vec.hpp"

namespace bpe {

namespace {

using detail::to_payload;
using detail::to_std;

}  // namespace

class CentralEstimator::Impl {
 public:
  Impl(const Scenario& s, std::uint32_t incarnation, std::int64_t start)
      : s_(s),
        n_(s.n()),
        d_(s.d),
        m_(s.graph.num_edges()),
        h_(1.0 / s.rate_hz),
        inc_(incarnation),
        emu_(s),
        val_(s, kEstimatorId),
        obs_(s.graph, s.d, s.leader, s.centralized_gains, stacked_p0(s), stacked_v0(s)),
        sensing_(s.n(), detail::SensingBuffer<Eigen::Dynamic>(s.d)),
        world_link_(kWorldId),
        start_(start) {
    for (int i = 0; i < n_; ++i) {
      const int leader = s.leader;
      inboxes_.emplace_back(
          i,
          [this, i, leader](std::int64_t stamp) {
            if (i == leader) {  // the leader's agent runs in this process: next tick, never lost
              LinkDecision dec{false, 0.0, stamp + 1, static_cast<double>(stamp) * h_};
              if (emu_.down(leader, stamp)) {  // (nor sent while the process is down)
                dec.dropped = true;
                dec.cause = DropCause::kSenderDown;
              }
              return dec;
            }
            return emu_.neighbor(i, leader, stamp);
          },
          h_);
      inboxes_.back().counter().count_windows(&emu_, i);
      inboxes_.back().start_at(start);
    }
    // Sensing of every agent: one bearing per incident edge end, and the leader's fix.
    world_link_.count_windows(&emu_, -1, 2 * s.graph.num_edges() + 1);
    world_link_.first_tick(start);
    // Late bearings (sensing latency) and, under `delay_compensation: replay`, late agent
    // inputs (a lag of one tick is exact already: the input of tick k-1 arrives at tick k).
    const std::int64_t sensing_lag = emu_.max_sensing_lag();
    const std::int64_t input_lag = emu_.max_neighbor_lag();
    replay_inputs_ = s.delay_compensation == DelayCompensation::kReplay && input_lag > 1;
    hist_ = detail::ReplayHistory<Entry>(
        detail::replay_depth(replay_inputs_ ? std::max(sensing_lag, input_lag) : sensing_lag));
    u_stamp_.assign(static_cast<std::size_t>(n_), -1);
    newest_sensing_.assign(static_cast<std::size_t>(n_), -1);
  }

  static Vec stacked_p0(const Scenario& s) {
    Vec p(s.d * s.n());
    for (int i = 0; i < s.n(); ++i) p.segment(s.d * i, s.d) = s.agents[i].p_hat0;
    return p;
  }
  static Vec stacked_v0(const Scenario& s) {
    Vec v(s.d * s.n());
    for (int i = 0; i < s.n(); ++i) v.segment(s.d * i, s.d) = s.agents[i].v_hat0;
    return v;
  }

  void log_reject(const CheckResult& r, std::int32_t sender, const char* topic) const {
    if (r.verdict == Verdict::kReject && r.first_of_kind) {
      spdlog::warn("estimator: rejected a {} sample from sender {}: {} (logged once per kind)",
                   topic, sender, to_string(r.kind));
    }
  }

  void on_sensing(const SensingMsg& m) {
    const CheckResult r = val_.check(m);
    log_reject(r, m.header.sender, "sensing");
    if (r.verdict != Verdict::kAccept) return;
    newest_sensing_[m.agent] = std::max(newest_sensing_[m.agent], m.tick);
    if (m.tick <= last_tick_ || m.tick < start_) return;
    for (std::size_t b = 0; b < m.bearings.size() + (m.has_fix ? 1 : 0); ++b) {
      world_link_.received();
    }
    sensing_[m.agent].insert(m);
  }

  void on_estimate(const EstimateMsg& m) {
    const CheckResult r = val_.check(m);
    log_reject(r, m.header.sender, "estimate");
    if (r.verdict != Verdict::kAccept) return;
    inboxes_[m.agent].receive(m);
  }

  bool ready(std::int64_t k) const {
    for (int i = 0; i < n_; ++i) {
      if (!sensing_[i].has(k) || !inboxes_[i].ready(k)) return false;
    }
    return true;
  }

  std::vector<EstimateMsg> step(std::int64_t k, bool realtime, double now) {
    BPE_DEMAND(k > last_tick_);
    if (!realtime) BPE_DEMAND(ready(k));
    const double t = static_cast<double>(k) * h_;
    const double dt = last_tick_ < 0 ? 0.0 : static_cast<double>(k - last_tick_) * h_;
    Vec u = Vec::Zero(d_ * n_);
    world_link_.ran(k);
    for (int i = 0; i < n_; ++i) {
      auto& in = inboxes_[i];
      in.counter().ran(k);
      if (realtime) {
        in.take_arrived(now);
      } else {
        in.take_due(k);
      }
      in.record_age(t);
      if (!in.has()) continue;
      const EstimateMsg& m = in.newest();
      u.segment(d_ * i, d_) = Eigen::Map<const Vec>(m.u.data(), d_);
      if (replay_inputs_ && m.tick > u_stamp_[i]) {
        // replay: the input was held over the intervals that start at or after its stamp.
        for (std::size_t q = hist_.lower_bound(m.tick + 1); q < hist_.size(); ++q) {
          Entry& e = hist_.at(q);
          const std::int64_t s = hist_.tick(q);
          if (e.dt <= 0.0 || s - std::llround(e.dt / h_) < m.tick) continue;
          e.u.segment(d_ * i, d_) = u.segment(d_ * i, d_);
          hist_.mark(s);
        }
      }
      u_stamp_[i] = std::max(u_stamp_[i], m.tick);
    }
    // Bearings that arrive at this tick: per edge, the tail's measurement, else the head's. One
    // measured at an earlier tick that the history still holds (sensing latency) joins that
    // tick's measurements, which are then corrected again from there (the replay shared with the
    // edge observers, replay_history.hpp); an older one counts as current.
    Measurements now_m = empty_measurements();
    auto slot = [&](std::int64_t tick) -> Measurements& {
      if (tick < k) {
        if (const std::size_t q = hist_.find(tick); q < hist_.size()) {
          hist_.mark(tick);
          return hist_.at(q).m;
        }
      }
      return now_m;
    };
    for (int i = 0; i < n_; ++i) {
      sensing_[i].consume(k, [&](const detail::SensingBuffer<Eigen::Dynamic>::Sensed& msg) {
        for (const auto& b : msg.bearings) {
          world_link_.delivered(static_cast<double>(msg.tick - b.tick) * h_);
          world_link_.delivered_stamp(b.tick);
          const int e = s_.graph.find_edge(i, b.neighbor);
          const int rank = s_.graph.edge(e).i == i ? 2 : 1;
          Measurements& mm = slot(b.tick);
          if (rank >= mm.source[e]) {
            mm.source[e] = rank;
            mm.gbar.segment(d_ * e, d_) = b.g;
          }
        }
        if (msg.has_fix) {
          world_link_.delivered(static_cast<double>(msg.tick - msg.fix_tick) * h_);
          world_link_.delivered_stamp(msg.fix_tick);
          Measurements& mm = slot(msg.fix_tick);
          if (!mm.fix_ok || msg.fix_tick > mm.fix_tick) {
            mm.fix_ok = true;
            mm.fix_tick = msg.fix_tick;
            mm.p_leader = msg.fix;
          }
        }
      });
    }
    if (!hist_.enabled()) {
      // thm:centralize, sampled: exact propagation with u held, correction at t_k.
      if (k > 0 && dt > 0.0) obs_.predict(dt, u);
      correct(now_m);
    } else {
      // The same on every tick from the oldest one with late data (replay_history.hpp).
      Entry& e = hist_.push(k);
      e.dt = k > 0 ? dt : 0.0;
      e.u = u;
      e.m = std::move(now_m);
      hist_.mark(k);
      hist_.replay([&](std::int64_t s, Entry& x, bool first) {
        if (first && s < k) {
          obs_.set(x.x, x.M);
        } else {
          if (x.dt > 0.0) obs_.predict(x.dt, x.u);
          x.x = obs_.x();
          x.M = obs_.M();
        }
        correct(x.m);
      });
      // Trimmed only now: the oldest tick may have just received a late sample.
      hist_.trim();
    }
    last_tick_ = k;

    const Vec p_hat = obs_.p_hat();
    const Vec v_hat = obs_.v_hat();
    std::vector<EstimateMsg> out(n_);
    for (int i = 0; i < n_; ++i) {
      EstimateMsg& e = out[i];
      e.header = {kEstimatorId, inc_, seq_est_++};
      e.agent = i;
      e.tick = k;
      e.t = t;
      e.p_hat = to_payload(p_hat.segment(d_ * i, d_));
      e.v_hat = to_payload(v_hat.segment(d_ * i, d_));
      e.u = to_payload(u.segment(d_ * i, d_));
      if (realtime) {  // what this tick had received of agent i and of its sensing (heard)
        e.heard = {{i, inboxes_[i].newest_received()}, {kWorldId, newest_sensing_[i]}};
        e.ran_at = now;
      }
    }
    return out;
  }

  /// What corrects one tick: per edge the bearing used (source 0 none, 1 head, 2 tail), the fix.
  struct Measurements {
    Vec gbar;
    std::vector<int> source;
    Vec p_leader;
    bool fix_ok = false;
    std::int64_t fix_tick = -1;
  };
  /// A tick under late data: its interval and held inputs, the state after its prediction,
  /// and its measurements.
  struct Entry {
    double dt = 0.0;
    Vec u, x;
    Mat M;
    Measurements m;
  };

  Measurements empty_measurements() const {
    Measurements mm;
    mm.gbar = Vec::Zero(d_ * m_);
    mm.source.assign(static_cast<std::size_t>(m_), 0);
    mm.p_leader = Vec::Zero(d_);
    return mm;
  }

  /// Corrects the observer with one tick's measurements; an edge without a bearing keeps a unit
  /// vector there (left out of the correction).
  void correct(const Measurements& mm) {
    Vec gbar = mm.gbar;
    std::vector<bool> edge_ok(m_);
    for (int e = 0; e < m_; ++e) {
      edge_ok[e] = mm.source[e] > 0;
      if (edge_ok[e]) continue;
      if (last_g_.size() > 0) {
        gbar.segment(d_ * e, d_) = last_g_.segment(d_ * e, d_);
      } else {
        gbar.segment(d_ * e, d_) = Vec::Unit(d_, 0);
      }
    }
    last_g_ = gbar;
    obs_.correct(gbar, mm.p_leader, h_, edge_ok, mm.fix_ok);
  }

  StatusMsg status(std::int32_t state) const {
    StatusMsg s;
    s.header = {kEstimatorId, inc_, seq_status_++};
    s.role = kRoleEstimator;
    s.state = state;
    s.tick = last_tick_;
    s.rejected = val_.rejected();
    s.rejected_by_kind.assign(val_.by_kind().begin(), val_.by_kind().end());
    for (const auto& in : inboxes_) {
      const auto& c = in.counter();
      s.received += c.num_received();
      s.delivered += c.num_delivered();
      s.dropped += c.num_dropped();
      s.links.push_back(c.stats(val_.rejected_from(c.sender())));
    }
    s.links.push_back(world_link_.stats(val_.rejected_from(kWorldId)));
    return s;
  }

  std::uint64_t rejected() const { return val_.rejected(); }

  int dim() const { return 2 * d_ * n_; }
  int state_size() const { return dim() + dim() * dim(); }
  void pack(Eigen::Ref<Vec> y) const {
    y.head(dim()) = obs_.x();
    y.tail(dim() * dim()) = obs_.M().reshaped();
  }
  void unpack(const Eigen::Ref<const Vec>& y) {
    obs_.set(y.head(dim()), y.tail(dim() * dim()).reshaped(dim(), dim()));
  }

  std::vector<EstimateMsg> snapshot(double t, const Eigen::Ref<const Vec>& y) const {
    std::vector<EstimateMsg> out(n_);
    const int dn = d_ * n_;
    for (int i = 0; i < n_; ++i) {
      out[i].header = {kEstimatorId, inc_, 0};
      out[i].agent = i;
      out[i].t = t;
      out[i].p_hat = to_payload(y.segment(d_ * i, d_));
      out[i].v_hat = to_payload(y.segment(dn + d_ * i, d_));
    }
    return out;
  }

  void derivative(const Eigen::Ref<const Vec>& y, const std::vector<SensingMsg>& sensing,
                  const Vec& u, Eigen::Ref<Vec> dy) const {
    Vec gbar = Vec::Zero(d_ * m_);
    std::vector<int> source(m_, 0);
    Vec p_leader = Vec::Zero(d_);
    for (int i = 0; i < n_; ++i) {
      for (const BearingSample& b : sensing[i].bearings) {
        const int e = s_.graph.find_edge(i, b.neighbor);
        const int rank = s_.graph.edge(e).i == i ? 2 : 1;
        if (rank >= source[e]) {
          source[e] = rank;
          gbar.segment(d_ * e, d_) = Eigen::Map<const Vec>(b.g.data(), d_);
        }
      }
      if (sensing[i].has_fix) p_leader = Eigen::Map<const Vec>(sensing[i].fix_p.data(), d_);
    }
    const Vec x = y.head(dim());
    const Mat M = y.tail(dim() * dim()).reshaped(dim(), dim());
    Vec dx;
    Mat dM;
    obs_.derivative(x, M, gbar, p_leader, u, dx, dM);
    dy.head(dim()) = dx;
    dy.tail(dim() * dim()) = dM.reshaped();
  }

 private:
  const Scenario& s_;
  int n_, d_, m_;
  double h_;
  std::uint32_t inc_;
  NetworkEmulator emu_;
  Validator val_;
  CentralizedObserver obs_;
  std::vector<detail::SensingBuffer<Eigen::Dynamic>> sensing_;  ///< per agent
  std::vector<detail::Inbox> inboxes_;
  detail::LinkCounter world_link_;
  Vec last_g_;
  /// Under late data, the last ticks (see step); off without.
  detail::ReplayHistory<Entry> hist_;
  bool replay_inputs_ = false;                ///< late agent inputs replayed (delay_compensation)
  std::vector<std::int64_t> u_stamp_;         ///< per agent, the stamp of the newest input used
  std::vector<std::int64_t> newest_sensing_;  ///< per agent, newest sensing tick received
  std::int64_t last_tick_ = -1;
  std::int64_t start_ = 0;  ///< first tick of this incarnation
  std::uint64_t seq_est_ = 0;
  mutable std::uint64_t seq_status_ = 0;
};

CentralEstimator::CentralEstimator(const Scenario& scenario, std::uint32_t incarnation,
                                   std::int64_t start_tick)
    : impl_(std::make_unique<Impl>(scenario, incarnation, start_tick)) {}
CentralEstimator::~CentralEstimator() = default;
CentralEstimator::CentralEstimator(CentralEstimator&&) noexcept = default;
CentralEstimator& CentralEstimator::operator=(CentralEstimator&&) noexcept = default;

void CentralEstimator::on_sensing(const SensingMsg& m) { impl_->on_sensing(m); }
void CentralEstimator::on_estimate(const EstimateMsg& m) { impl_->on_estimate(m); }
bool CentralEstimator::ready(std::int64_t k) const { return impl_->ready(k); }
std::vector<EstimateMsg> CentralEstimator::step(std::int64_t k) {
  return impl_->step(k, false, 0.0);
}
std::vector<EstimateMsg> CentralEstimator::step_realtime(std::int64_t k, double now) {
  return impl_->step(k, true, now);
}
StatusMsg CentralEstimator::status(std::int32_t state) const { return impl_->status(state); }
std::uint64_t CentralEstimator::rejected() const { return impl_->rejected(); }
int CentralEstimator::state_size() const { return impl_->state_size(); }
void CentralEstimator::pack(Eigen::Ref<Vec> y_c) const { impl_->pack(y_c); }
void CentralEstimator::unpack(const Eigen::Ref<const Vec>& y_c) { impl_->unpack(y_c); }
std::vector<EstimateMsg> CentralEstimator::snapshot(double t,
                                                    const Eigen::Ref<const Vec>& y_c) const {
  return impl_->snapshot(t, y_c);
}
void CentralEstimator::derivative(double, const Eigen::Ref<const Vec>& y_c,
                                  const std::vector<SensingMsg>& sensing, const Vec& u,
                                  Eigen::Ref<Vec> dy_c) const {
  impl_->derivative(y_c, sensing, u, dy_c);
}

}  // namespace bpe

#pragma once
// Decentralized observer, sampled model: the agent runs the EdgeObservers (eq:observer_ij) of the
// PE edges it owns (edge k = (i, j) is owned by its tail i; the head j uses the owner's relative
// estimate from EstimateMsg.edges) and its share of the distributed observer (eq:dist_observer,
// eq:estimator_pi). Neighbour data is at least one tick old; how it enters depends on
// `observer.delay_compensation` (docs/math.md, "Late neighbour data"):
//  - replay (default): each tick's data is kept in a ReplayHistory (replay_history.hpp) with the
//    distributed observer's state as the tick found it. A neighbour estimate stamped s that
//    arrives later is applied at tick s and the ticks since are recomputed, so that every tick
//    is evaluated on the data as of that tick and only the newest ticks (whose data has not
//    arrived yet) are predicted. The neighbour's input revises the relative input of the owned
//    edges' predictions over the ticks it was held (edge_history.hpp), and late bearings re-run
//    the distributed observer from their measurement tick too (the leader's late fix keeps the
//    displacement treatment of fix_now). Under neighbour latency every estimate also carries the
//    sender's revised estimate of the tick one lag before (EstimateMsg::revised), which takes
//    the place of the first one in its receivers' stores, and every sample handed over in a tick
//    is stored (under jitter an older one may come after a newer one).
//  - predict: the newest estimate predicted to t_k with the double-integrator model;
//  - none: the newest estimate as it is.
// The continuous model's adapter of this class is in agent_continuous.hpp.

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <vector>

#include "agent_common.hpp"
#include "bpe/core/distributed_observer.hpp"
#include "bpe/core/edge_observer.hpp"
#include "bpe/core/geometry.hpp"
#include "edge_history.hpp"
#include "replay_history.hpp"

namespace bpe::detail {

template <int D>
class DecentralizedAgent final : public AgentCommon<D> {
  using Base = AgentCommon<D>;
  using typename Base::MatDd;
  using typename Base::Nbr;
  using typename Base::VecDd;
  using Edge_ = EdgeObserver<D>;

 public:
  DecentralizedAgent(const Scenario& s, int id, std::uint32_t incarnation, std::int64_t start,
                     double scale)
      : Base(s, id, incarnation, start, scale), mode_(s.delay_compensation) {
    const AgentSpec& a = s.agents[id];
    const int d = this->d_;
    const std::int64_t sensing_lag = this->emu_.max_sensing_lag();
    const std::int64_t nbr_lag = this->emu_.max_neighbor_lag();
    const bool replay = mode_ == DelayCompensation::kReplay;
    // Edge histories: late bearings (sensing latency) and, under replay, late neighbour inputs
    // (a lag of one tick is exact already: the input of tick k-1 arrives at tick k).
    std::size_t edge_depth = replay_depth(sensing_lag);
    if (replay && (sensing_lag > 0 || nbr_lag > 1)) {
      edge_depth = replay_depth(std::max(sensing_lag, nbr_lag));
    }
    for (Nbr& nb : this->nbrs_) {
      if (nb.owner) {
        nb.owned = static_cast<int>(edges_.size());
        edges_.emplace_back(d, s.edge_gains, to_vec<D>(to_std(s.edges[nb.edge].pbar_hat0), d),
                            to_vec<D>(to_std(s.edges[nb.edge].vbar_hat0), d));
        histories_.emplace_back(edge_depth);
      }
      nb.keep_arrived = (nb.owner && edge_depth > 0) || (replay && !nb.pe);
      const int j = nb.j;
      this->inboxes_.emplace_back(
          j, [this, j](std::int64_t stamp) { return this->emu_.neighbor(j, this->id_, stamp); },
          this->h_);
      this->inboxes_.back().counter().count_windows(&this->emu_, j);
      this->inboxes_.back().keep_arrived(replay && nbr_lag > 1);
    }
    this->start_inboxes();
    if (id == s.leader) fix_lag_ = history_depth(this->emu_);
    dist_.emplace(d, s.kappa_o1, s.kappa_o2, a.p_hat0, a.v_hat0);
    if (replay) {
      // Under neighbour latency every estimate also carries the sender's revised estimates of
      // the ticks lag, 2 lag, ... before it (fill_revised): a receiver keeps them back to
      // (revisions + 1) lags.
      rev_lag_ = nbr_lag;
      revisions_ = nbr_lag > 1 ? kRevisions : 0;
      const std::size_t depth = replay_depth(
          std::max(sensing_lag, nbr_lag * (1 + static_cast<std::int64_t>(revisions_))));
      dist_hist_ = ReplayHistory<DistEntry>(depth);
      store_.assign(this->nbrs_.size(), NbrStore(depth + 2));
    }
  }

  void on_estimate(const EstimateMsg& m) override {
    const CheckResult r = this->val_.check(m);
    this->log_reject(r, m.header.sender, "estimate");
    if (r.verdict != Verdict::kAccept) return;
    for (std::size_t q = 0; q < this->nbrs_.size(); ++q) {
      if (this->nbrs_[q].j == m.agent) this->inboxes_[q].receive(m);
    }
  }

  // ---- Continuous model (agent_continuous.hpp).
  int state_size() const override;
  void pack(Eigen::Ref<Vec> y) const override;
  void unpack(const Eigen::Ref<const Vec>& y) override;
  EstimateMsg snapshot(double t, const Eigen::Ref<const Vec>& y,
                       const EstimateMsg* central) const override;
  void derivative(double t, const Eigen::Ref<const Vec>& y, const SensingMsg& sensing,
                  const std::vector<EstimateMsg>& snapshots, Eigen::Ref<Vec> dy) const override;

 private:
  /// A neighbour's estimate as received (replay: kept by stamp).
  struct NbrSample {
    std::int64_t tick = -1;  ///< its stamp (-1: an empty slot)
    std::int64_t src = -1;   ///< the stamp of the message that carried it (revisions: later)
    double t = 0.0;
    VecDd p, v, u;
    bool has_edge = false;  ///< the owner's estimate of the edge to this agent (non-owned PE)
    VecDd pbar, vbar;
  };
  /// Replay: one neighbour's estimates of the last ticks, a slot per tick (tick mod size).
  struct NbrStore {
    explicit NbrStore(std::size_t n = 0) : slots(n) {}
    std::vector<NbrSample> slots;
    std::int64_t newest = -1;  ///< the newest stamp in hand
    bool keeps(std::int64_t s) const {
      return s >= 0 && s > newest - static_cast<std::int64_t>(slots.size());
    }
    NbrSample& slot(std::int64_t s) { return slots[static_cast<std::size_t>(s) % slots.size()]; }
    const NbrSample* get(std::int64_t s) const {
      if (!keeps(s)) return nullptr;
      const NbrSample& x = slots[static_cast<std::size_t>(s) % slots.size()];
      return x.tick == s ? &x : nullptr;
    }
  };
  /// What tick k of the distributed observer used, and the state it found (replay).
  struct DistEntry {
    double dt = 0.0;
    VecDd u;                  ///< own input held over the interval that ends at t_k
    VecDd p0, v0;             ///< the observer's state before the tick
    VecDd p1, v1;             ///< and after it
    VecDd u_out;              ///< own input of tick k (held over the next interval)
    std::vector<VecDd> pbar;  ///< per owned edge, after the tick's correction
    std::vector<VecDd> g;     ///< per neighbour: the newest bearing measured by t_k
    std::vector<std::int64_t> g_tick;
    bool has_fix = false;
    VecDd fix;
  };

  void tick(std::int64_t k, double t, double dt, VecDd& p_hat, VecDd& v_hat) override {
    if (mode_ == DelayCompensation::kReplay) {
      replay_tick(k, dt, p_hat, v_hat);
    } else {
      direct_tick(k, t, dt, p_hat, v_hat);
    }
  }

  void fill_edges(EstimateMsg& e) const override {
    std::size_t owned = 0;
    for (const Nbr& nb : this->nbrs_) {
      if (!nb.owner) continue;
      const Edge_& eo = edges_[nb.owned];
      if (e.edges.size() <= owned) e.edges.emplace_back();
      EdgeEstimate& x = e.edges[owned++];
      x.edge = nb.edge;
      assign(x.pbar, eo.pbar());
      assign(x.vbar, eo.vbar());
    }
    e.edges.resize(owned);
  }

  // A neighbour's estimate (p, v, u at time tm) predicted to time t with the double-integrator
  // model (none: as it is).
  void predict_to(double tm, const VecDd& p, const VecDd& v, const VecDd& u, double t,
                  VecDd& p_out) const {
    if (mode_ == DelayCompensation::kNone) {
      p_out = p;
      return;
    }
    const double dt = t - tm;
    p_out = p + dt * v + 0.5 * dt * dt * u;
  }

  // Edge observers (eq:observer_ij, sampled): predict over [t_{k-1}, t_k] with ubar = u_i - u_j
  // held, then correct with a fresh bearing. Under sensing latency each bearing corrects the
  // tick it was measured at (edge_history.hpp), newest first.
  void edge_tick(std::int64_t k, double dt, std::size_t q, const VecDd* uj) {
    Nbr& nb = this->nbrs_[q];
    Edge_& eo = edges_[nb.owned];
    const int d = this->d_;
    const bool predicts = k > 0 && dt > 0.0;
    VecDd ubar = VecDd::Zero(d);
    if (predicts) {
      ubar = this->u_prev_ - (uj != nullptr ? *uj : VecDd(VecDd::Zero(d)));
      eo.predict(dt, ubar);
    }
    EdgeHistory<D>& hist = histories_[nb.owned];
    if (!hist.enabled()) {
      if (nb.g_fresh) eo.correct(nb.g_last, this->h_);  // lost bearing: predict only
      return;
    }
    hist.record(k, predicts ? dt : 0.0, ubar, eo);
    std::sort(nb.arrived.begin(), nb.arrived.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [tick, g] : nb.arrived) hist.correct(tick, g, this->h_, eo);
  }

  // ---- predict / none: the neighbours' newest estimates moved to t_k (or not).
  void direct_tick(std::int64_t k, double t, double dt, VecDd& p_hat, VecDd& v_hat) {
    const auto& nbrs = this->nbrs_;
    const auto& inboxes = this->inboxes_;
    const int d = this->d_;
    std::vector<VecDd>& pj = scratch_p_;
    pj.resize(nbrs.size());
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      if (!inboxes[q].has()) continue;
      const EstimateMsg& m = inboxes[q].newest();
      predict_to(m.t, to_vec<D>(m.p_hat, d), to_vec<D>(m.v_hat, d), msg_u(m), t, pj[q]);
    }
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      if (!nbrs[q].owner) continue;
      const VecDd uj = inboxes[q].has() ? msg_u(inboxes[q].newest()) : VecDd(VecDd::Zero(d));
      edge_tick(k, dt, q, inboxes[q].has() ? &uj : nullptr);
    }
    // eq:estimator_pi: innovation from the incident edges (sigma_k = I on PE edges, pi of this
    // agent's own latest measured bearing otherwise) and, at the leader, its fix.
    typename DistributedObserver<D>::Innovation inn(d);
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      const Nbr& nb = nbrs[q];
      if (!inboxes[q].has()) continue;  // nothing known of p^_j yet
      if (nb.pe) {
        VecDd pbar;
        if (nb.owner) {
          pbar = edges_[nb.owned].pbar();
        } else {
          const EstimateMsg& m = inboxes[q].newest();
          const EdgeEstimate* ee = find_edge(m, nb.edge);
          if (ee == nullptr) continue;
          owner_edge(m.t, to_vec<D>(ee->pbar, d), to_vec<D>(ee->vbar, d), msg_u(m), this->u_prev_,
                     t, pbar);
        }
        inn.add_pe_edge(nb.sign * pbar, pj[q]);
      } else {
        if (nb.g_tick < 0) continue;
        inn.add_edge(projection(nb.g_last), VecDd::Zero(d), pj[q]);
      }
    }
    if (this->id_ == this->s_.leader && this->fix_fresh_) inn.add_leader_fix(fix_now(k, dt));
    if (k > 0 && dt > 0.0) dist_->step(dt, inn, this->u_prev_);
    p_hat = dist_->p_hat();
    v_hat = dist_->v_hat();
    keep_p(k, p_hat);
  }

  // ---- replay: late data applied at its tick, the ticks since recomputed.
  void replay_tick(std::int64_t k, double dt, VecDd& p_hat, VecDd& v_hat) {
    auto& nbrs = this->nbrs_;
    const int d = this->d_;
    const double h = this->h_;
    // New neighbour estimates: into the store, and the ticks they concern marked; with them the
    // sender's revised estimates of earlier ticks (fill_revised), which replace what the store
    // holds for those ticks (or fill a lost one).
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      const Inbox& in = this->inboxes_[q];
      if (in.num_arrived() > 0) {
        // Every sample handed over (jitter and reordering: older ones after newer ones too).
        for (std::size_t a = 0; a < in.num_arrived(); ++a) take_sample(q, in.arrived(a));
      } else if (in.has() && in.newest().tick > store_[q].newest) {
        take_sample(q, in.newest());
      }
    }
    // Owned edges: the revised ticks again, then tick k.
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      if (!nbrs[q].owner) continue;
      EdgeHistory<D>& hist = histories_[nbrs[q].owned];
      hist.replay(h, edges_[nbrs[q].owned]);
      const NbrSample* x = newest_until(q, k - 1, false);
      edge_tick(k, dt, q, x != nullptr ? &x->u : nullptr);
    }
    // Late bearings of the other edges: the ticks since their measurement use them.
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      const Nbr& nb = nbrs[q];
      if (nb.pe) continue;
      for (const auto& [b, g] : nb.arrived) {
        if (b >= k) continue;
        for (std::size_t i = dist_hist_.lower_bound(b); i < dist_hist_.size(); ++i) {
          DistEntry& e = dist_hist_.at(i);
          if (e.g_tick[q] >= b) continue;
          e.g[q] = g;
          e.g_tick[q] = b;
          dist_hist_.mark(dist_hist_.tick(i));
        }
      }
    }
    // The owned edges' estimates of the recomputed ticks.
    for (const Nbr& nb : nbrs) {
      if (!nb.owner) continue;
      EdgeHistory<D>& hist = histories_[nb.owned];
      const std::int64_t from = hist.take_replayed();
      if (from >= k) continue;
      for (std::size_t i = dist_hist_.lower_bound(from); i < dist_hist_.size(); ++i) {
        if (const VecDd* pb = hist.pbar_at(dist_hist_.tick(i))) {
          dist_hist_.at(i).pbar[nb.owned] = *pb;
          dist_hist_.mark(dist_hist_.tick(i));
        }
      }
    }
    // The leader's fix enters at the tick it arrives, moved by the estimate's own displacement
    // since its measurement (fix_now), as in predict: applying it at its measurement tick and
    // replaying from there was measured worse (docs/math.md, "Late neighbour data").
    const bool fix_now_k = this->id_ == this->s_.leader && this->fix_fresh_;
    // Tick k's entry.
    const VecDd fix_k = fix_now_k ? fix_now(k, dt) : VecDd(VecDd::Zero(d));
    DistEntry& e = dist_hist_.push(k);
    e.dt = k > 0 ? dt : 0.0;
    e.u = this->u_prev_;
    e.p0 = dist_->p_hat();
    e.v0 = dist_->v_hat();
    e.pbar.resize(edges_.size());
    for (std::size_t o = 0; o < edges_.size(); ++o) e.pbar[o] = edges_[o].pbar();
    e.g.resize(nbrs.size());
    e.g_tick.resize(nbrs.size());
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      e.g[q] = nbrs[q].g_last;
      e.g_tick[q] = nbrs[q].g_tick;
    }
    e.has_fix = fix_now_k;
    e.fix = fix_k;
    dist_hist_.mark(k);
    dist_hist_.replay([&](std::int64_t s, DistEntry& x, bool first) {
      if (first) {
        dist_->set(x.p0, x.v0);
      } else {
        x.p0 = dist_->p_hat();
        x.v0 = dist_->v_hat();
      }
      run_entry(s, x);
      x.p1 = dist_->p_hat();
      x.v1 = dist_->v_hat();
    });
    dist_hist_.trim();
    p_hat = dist_->p_hat();
    v_hat = dist_->v_hat();
    keep_p(k, p_hat);
  }

  // A neighbour's estimate into the store (the first estimate of its stamp; a revision of that
  // tick already in hand keeps its p^, v^), then the sender's revised estimates it carries.
  void take_sample(std::size_t q, const EstimateMsg& m) {
    const Nbr& nb = this->nbrs_[q];
    const int d = this->d_;
    NbrStore& st = store_[q];
    if (!st.keeps(m.tick)) return;
    st.newest = std::max(st.newest, m.tick);
    NbrSample& x = st.slot(m.tick);
    const EdgeEstimate* ee = nb.pe && !nb.owner ? find_edge(m, nb.edge) : nullptr;
    if (x.tick != m.tick) {
      x.tick = m.tick;
      x.src = m.tick;
      x.t = m.t;
      x.p = to_vec<D>(m.p_hat, d);
      x.v = to_vec<D>(m.v_hat, d);
      x.u = msg_u(m);
      x.has_edge = false;
      revise_input(q, m.tick, x.u);
    }
    if (ee != nullptr && !x.has_edge) {
      x.has_edge = true;
      x.pbar = to_vec<D>(ee->pbar, d);
      x.vbar = to_vec<D>(ee->vbar, d);
    }
    dist_hist_.mark(m.tick);
    const double h = this->h_;
    for (const PastEstimate& r : m.revised) {
      if (!st.keeps(r.tick)) continue;
      NbrSample& y = st.slot(r.tick);
      if (y.tick == r.tick && y.src >= m.tick) continue;  // as revised, or a later revision
      const bool lost = y.tick != r.tick;
      y.tick = r.tick;
      y.src = m.tick;
      y.t = static_cast<double>(r.tick) * h;
      y.p = to_vec<D>(r.p_hat, d);
      y.v = to_vec<D>(r.v_hat, d);
      if (lost) {
        y.u = to_vec<D>(r.u, d);
        y.has_edge = false;
        revise_input(q, r.tick, y.u);
      }
      dist_hist_.mark(r.tick);
    }
  }

  // Neighbour q's input stamped s was held over the intervals that start at or after s: the
  // owned edge's predictions over them (edge_history.hpp) use it.
  void revise_input(std::size_t q, std::int64_t stamp, const VecDd& u_j) {
    const Nbr& nb = this->nbrs_[q];
    if (!nb.owner || !histories_[nb.owned].enabled()) return;
    const double h = this->h_;
    for (std::size_t i = dist_hist_.lower_bound(stamp + 1); i < dist_hist_.size(); ++i) {
      const DistEntry& e = dist_hist_.at(i);
      const std::int64_t s = dist_hist_.tick(i);
      const std::int64_t prev = s - std::llround(e.dt / h);
      if (e.dt <= 0.0 || prev < stamp) continue;
      histories_[nb.owned].revise_ubar(s, e.u - u_j);
    }
  }

  // Replay under neighbour latency: the revised estimates of the ticks lag, 2 lag, ... before
  // tick e.tick, as this agent holds them now (each ran again on the data that came since).
  void fill_revised(EstimateMsg& e) const override {
    std::size_t n = 0;
    for (std::size_t m = 1; m <= revisions_; ++m) {
      const std::int64_t r = e.tick - static_cast<std::int64_t>(m) * rev_lag_;
      const std::size_t i = dist_hist_.find(r);
      if (i == dist_hist_.size()) break;
      const DistEntry& x = dist_hist_.at(i);
      if (e.revised.size() <= n) e.revised.emplace_back();
      PastEstimate& out = e.revised[n++];
      out.tick = r;
      assign(out.p_hat, x.p1);
      assign(out.v_hat, x.v1);
      assign(out.u, x.u_out);
    }
    e.revised.resize(n);
  }

  void after_tick(std::int64_t k, const VecDd& u) override {
    if (!dist_hist_.empty() && dist_hist_.newest_tick() == k) {
      dist_hist_.at(dist_hist_.size() - 1).u_out = u;
    }
  }

  // One tick of the distributed observer on the data as of tick s (eq:estimator_pi,
  // eq:dist_observer): each neighbour's newest estimate stamped <= s, predicted to t_s.
  void run_entry(std::int64_t s, const DistEntry& x) {
    const auto& nbrs = this->nbrs_;
    const int d = this->d_;
    const double t = static_cast<double>(s) * this->h_;
    typename DistributedObserver<D>::Innovation inn(d);
    VecDd pj(d), pbar(d);
    for (std::size_t q = 0; q < nbrs.size(); ++q) {
      const Nbr& nb = nbrs[q];
      const NbrSample* m = newest_until(q, s, false);
      if (m == nullptr) continue;  // nothing known of p^_j yet
      predict_to(m->t, m->p, m->v, m->u, t, pj);
      if (nb.pe) {
        if (nb.owner) {
          pbar = x.pbar[nb.owned];
        } else if (const NbrSample* me = m->has_edge ? m : newest_until(q, s, true)) {
          owner_edge(me->t, me->pbar, me->vbar, me->u, x.u, t, pbar);
        } else {
          continue;
        }
        inn.add_pe_edge(nb.sign * pbar, pj);
      } else {
        if (x.g_tick[q] < 0) continue;
        inn.add_edge(projection(x.g[q]), VecDd::Zero(d), pj);
      }
    }
    if (x.has_fix) inn.add_leader_fix(x.fix);
    if (x.dt > 0.0) dist_->step(x.dt, inn, x.u);
  }

  /// Neighbour q's newest estimate stamped <= s in the store (with the owner's edge estimate:
  /// `edge`), nullptr when none.
  const NbrSample* newest_until(std::size_t q, std::int64_t s, bool edge) const {
    const NbrStore& st = store_[q];
    const auto size = static_cast<std::int64_t>(st.slots.size());
    for (std::int64_t r = std::min(s, st.newest); r >= 0 && r > st.newest - size; --r) {
      const NbrSample* x = st.get(r);
      if (x != nullptr && (!edge || x->has_edge)) return x;
    }
    return nullptr;
  }

  VecDd msg_u(const EstimateMsg& m) const {
    return m.u.empty() ? VecDd(VecDd::Zero(this->d_)) : to_vec<D>(m.u, this->d_);
  }

  static const EdgeEstimate* find_edge(const EstimateMsg& m, int edge) {
    for (const EdgeEstimate& ee : m.edges) {
      if (ee.edge == edge) return &ee;
    }
    return nullptr;
  }

  // The owner's relative estimate of an edge (pbar, vbar at time tm, owner's input u_o),
  // predicted to t with ubar = u_o - u_self (this agent's input held since); none: as it is.
  void owner_edge(double tm, const VecDd& pbar, const VecDd& vbar, const VecDd& u_o,
                  const VecDd& u_self, double t, VecDd& out) const {
    if (mode_ == DelayCompensation::kNone) {
      out = pbar;
      return;
    }
    const double dt = t - tm;
    out = pbar + dt * vbar + 0.5 * dt * dt * (u_o - u_self);
  }

  // The leader's fix as at t_k. A fix measured at an earlier tick s (sensing latency) is moved
  // by the estimate's own displacement since: fix + (p^(t_k) predicted - p^(t_s)), which removes
  // the vehicle's motion over the delay from the innovation (a fix of a vehicle at 9 m/s that is
  // 50 ms old is 0.45 m off). A fix older than the history is used as it is.
  VecDd fix_now(std::int64_t k, double dt) const {
    if (this->fix_tick_ >= k) return this->fix_;
    for (const auto& [tick, p_s] : p_hist_) {
      if (tick != this->fix_tick_) continue;
      const VecDd p_pred = dist_->p_hat() + dt * dist_->v_hat() + (0.5 * dt * dt) * this->u_prev_;
      return this->fix_ + (p_pred - p_s);
    }
    return this->fix_;
  }

  void keep_p(std::int64_t k, const VecDd& p_hat) {
    if (fix_lag_ == 0) return;
    p_hist_.emplace_back(k, p_hat);
    while (p_hist_.size() > fix_lag_) p_hist_.pop_front();
  }

  DelayCompensation mode_;
  std::vector<Edge_> edges_;
  std::vector<EdgeHistory<D>> histories_;  ///< per owned edge (off without late data)
  std::optional<DistributedObserver<D>> dist_;
  static constexpr std::size_t kRevisions = 1;  ///< measured best (docs/math.md)
  ReplayHistory<DistEntry> dist_hist_;          ///< replay: the last ticks
  std::vector<NbrStore> store_;                 ///< replay: per neighbour, by stamp
  std::int64_t rev_lag_ = 1;                    ///< replay: the largest neighbour lag (ticks)
  std::size_t revisions_ = 0;                   ///< replay: revised estimates per message
  std::vector<VecDd> scratch_p_;                ///< neighbours predicted to t_k
  /// Leader under sensing latency: its estimates of the last ticks, to move a late fix to now.
  std::size_t fix_lag_ = 0;
  std::deque<std::pair<std::int64_t, VecDd>> p_hist_;
};

}  // namespace bpe::detail

#pragma once
// Centralized observer, agent side: the agent has no observer of its own; it controls from the
// central estimate of itself (EstimateMsg from kEstimatorId, central_estimator.hpp), predicted to
// its own time with the inputs it applied since (it knows them exactly). With
// `delay_compensation: none` the estimate is used as it arrives.

#include <deque>
#include <utility>

#include "agent_common.hpp"

namespace bpe::detail {

template <int D>
class CentralizedAgent final : public AgentCommon<D> {
  using Base = AgentCommon<D>;
  using typename Base::VecDd;

 public:
  CentralizedAgent(const Scenario& s, int id, std::uint32_t incarnation, std::int64_t start,
                   double scale)
      : Base(s, id, incarnation, start, scale) {
    const int leader = s.leader;
    this->inboxes_.emplace_back(
        kEstimatorId,
        [this, leader](std::int64_t stamp) {
          if (this->id_ == leader) {  // same process: next tick, never lost (nor sent while down)
            LinkDecision dec{false, 0.0, stamp + 1, static_cast<double>(stamp) * this->h_};
            if (this->emu_.down(leader, stamp)) {
              dec.dropped = true;
              dec.cause = DropCause::kSenderDown;
            }
            return dec;
          }
          return this->emu_.neighbor(leader, this->id_, stamp);
        },
        this->h_);
    this->inboxes_.back().counter().count_windows(&this->emu_, leader);
    this->start_inboxes();
  }

  void on_estimate(const EstimateMsg& m) override {
    const CheckResult r = this->val_.check(m);
    this->log_reject(r, m.header.sender, "estimate");
    if (r.verdict != Verdict::kAccept) return;
    this->inboxes_[0].receive(m);
  }

  // ---- Continuous model: no state of its own; the snapshot is the estimator's.
  int state_size() const override { return 0; }
  void pack(Eigen::Ref<Vec>) const override {}
  void unpack(const Eigen::Ref<const Vec>&) override {}
  EstimateMsg snapshot(double t, const Eigen::Ref<const Vec>&,
                       const EstimateMsg* central) const override {
    BPE_DEMAND(central != nullptr);
    EstimateMsg e;
    e.header = {this->id_, this->inc_, 0};
    e.agent = this->id_;
    e.t = t;
    const VecDd p_hat = to_vec<D>(central->p_hat, this->d_);
    const VecDd v_hat = to_vec<D>(central->v_hat, this->d_);
    e.p_hat = to_payload(p_hat);
    e.v_hat = to_payload(v_hat);
    e.u = to_payload(this->input_continuous(t, p_hat, v_hat));
    return e;
  }
  void derivative(double, const Eigen::Ref<const Vec>&, const SensingMsg&,
                  const std::vector<EstimateMsg>&, Eigen::Ref<Vec>) const override {}

 private:
  void tick(std::int64_t k, double, double, VecDd& p_hat, VecDd& v_hat) override {
    const Inbox& in = this->inboxes_[0];
    const int d = this->d_;
    const double h = this->h_;
    std::int64_t from = 0;
    VecDd p = to_vec<D>(to_std(this->s_.agents[this->id_].p_hat0), d);
    VecDd v = to_vec<D>(to_std(this->s_.agents[this->id_].v_hat0), d);
    if (in.has()) {
      p = to_vec<D>(in.newest().p_hat, d);
      v = to_vec<D>(in.newest().v_hat, d);
      from = in.newest().tick;
    }
    if (this->s_.delay_compensation != DelayCompensation::kNone) {
      for (const auto& [tick, u] : u_hist_) {
        if (tick < from || tick >= k) continue;
        p += h * v + 0.5 * h * h * u;
        v += h * u;
      }
    }
    p_hat = p;
    v_hat = v;
  }

  void after_tick(std::int64_t k, const VecDd& u) override {
    u_hist_.emplace_back(k, u);
    while (u_hist_.size() > 4096) u_hist_.pop_front();
  }

  std::deque<std::pair<std::int64_t, VecDd>> u_hist_;  ///< own inputs of the last ticks
};

}  // namespace bpe::detail

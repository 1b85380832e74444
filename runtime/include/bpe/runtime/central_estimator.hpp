#pragma once
// The centralized observer as a node (thm:centralize, eq:observer, riccati), hosted by the
// leader's process (bpe-leader) in centralized scenarios, and once in the in-process simulator.
//
// Tick k: predict the CentralizedObserver over [t_{k-1}, t_k] with each agent's input held (the u
// of its newest EstimateMsg), correct with the bearings that arrive at tick k and the leader's
// fix, publish one EstimateMsg per agent (header.sender = kEstimatorId, agent = the estimated
// agent). A bearing g_ij measured by i for edge k = (i, j) (or by j) gives pi_{gbar_k}: only the
// projection matters, so the sign is free. The tail's measurement is used when both arrive.

#include <cstdint>
#include <memory>
#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

class CentralEstimator {
 public:
  /// Keeps a pointer to `scenario`, which must outlive it. `start_tick`: as for AgentNode (the
  /// leader's process restarted after a crash starts the observer afresh at that tick).
  explicit CentralEstimator(const Scenario& scenario, std::uint32_t incarnation = 0,
                            std::int64_t start_tick = 0);
  ~CentralEstimator();
  CentralEstimator(CentralEstimator&&) noexcept;
  CentralEstimator& operator=(CentralEstimator&&) noexcept;

  /// SensingMsg of every agent (validated).
  void on_sensing(const SensingMsg& m);
  /// Agents' EstimateMsg (for their inputs u); through the emulated link agent -> leader.
  void on_estimate(const EstimateMsg& m);

  /// Lockstep: SensingMsg(i, k) of every agent in hand, and every agent's EstimateMsg due by k
  /// (not dropped) in hand.
  bool ready(std::int64_t k) const;
  /// Runs tick k (in order; BPE_DEMAND(ready(k))); returns EstimateMsg(i, k) for i = 0..n-1.
  std::vector<EstimateMsg> step(std::int64_t k);
  /// Real time: what has arrived by `now`, never waits.
  std::vector<EstimateMsg> step_realtime(std::int64_t k, double now);

  StatusMsg status(std::int32_t state) const;
  std::uint64_t rejected() const;

  // ---- Continuous model: state (x, M) of the CentralizedObserver, 2dn + (2dn)^2 entries.
  int state_size() const;
  void pack(Eigen::Ref<Vec> y_c) const;
  void unpack(const Eigen::Ref<const Vec>& y_c);
  /// Instantaneous estimate of every agent from y_c (u left empty: the agents fill in their own).
  std::vector<EstimateMsg> snapshot(double t, const Eigen::Ref<const Vec>& y_c) const;
  /// dy_c/dt: instantaneous bearings of every agent (sensing[i] from world sense_at) and the
  /// inputs u (dn) of every agent.
  void derivative(double t, const Eigen::Ref<const Vec>& y_c,
                  const std::vector<SensingMsg>& sensing, const Vec& u, Eigen::Ref<Vec> dy_c) const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bpe

#pragma once
// One vehicle's node: what runs in the bpe-agent / bpe-leader process, and once per agent in the
// in-process simulator.
//
// Decentralized observer: the agent runs its DistributedObserver (eq:dist_observer, one agent's
// share), the EdgeObservers (eq:observer_ij) of the PE edges it owns (edge k = (i, j) is owned by
// its tail i; the head j uses the owner's relative estimate from EstimateMsg.edges, predicted to
// its own time), and its controller (eq:control). Centralized observer: the agent has no observer
// of its own; it controls from the central estimate of itself (from kEstimatorId), predicted to
// its own time with its own input. Late neighbour data is replayed, predicted or used as it is
// (scenario `observer.delay_compensation`, docs/math.md "Late neighbour data").
//
// The dimension is dispatched at construction (d = 2 -> D = 2, d = 3 -> D = 3, else Dynamic)
// behind this non-template interface.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// What one tick of an agent publishes.
struct AgentOutput {
  EstimateMsg estimate;  ///< EstimateMsg(i, k): p^_i, v^_i at t_k, u_i(t_k), owned edges
  CommandMsg command;    ///< CommandMsg(i, k): u_i held over [t_k, t_k+1)
};

class AgentNode {
 public:
  /// @param id 0-based agent index; `incarnation` goes into every header this node sends.
  /// @param start_tick first tick this node runs: a vehicle restarted after a crash (fault
  /// schedule) starts from its initial estimate at that tick and ignores every sample stamped
  /// before it (sent to the process that died).
  /// `validation_scale`: scenario_scale(scenario) when the caller computed it once for many
  /// nodes (validation.hpp); computed here otherwise.
  /// The node keeps a pointer to `scenario`, which must outlive it.
  AgentNode(const Scenario& scenario, int id, std::uint32_t incarnation = 0,
            std::int64_t start_tick = 0, std::optional<double> validation_scale = std::nullopt);
  ~AgentNode();
  AgentNode(AgentNode&&) noexcept;
  AgentNode& operator=(AgentNode&&) noexcept;

  int id() const;

  // ---- Receiving (any time, any order). Each sample is validated (validation.hpp); a valid
  // neighbour sample then goes through the NetworkEmulator (dropped, or queued until its delivery
  // tick / arrival time). Samples not meant for this agent are ignored. Never throws.
  void on_sensing(const SensingMsg& m);
  void on_estimate(const EstimateMsg& m);
  /// Replay of a recording (record/replay.hpp): the input held over [t_k, t_k+1) by the next
  /// step is `u` (the recorded command, d entries), not what this node's controller computes;
  /// the observers predict with it and the outputs carry it. For the next step only.
  void hold_input(const std::vector<double>& u);

  // ---- Sampled model, lockstep. Tick k may run once the SensingMsg of tick k is in hand and
  // every neighbour EstimateMsg that the emulator delivers by tick k (and does not drop) is in
  // hand: every neighbour (centralized: the estimator) publishes every tick, so the node knows
  // what is due.
  bool ready(std::int64_t k) const;
  /// What tick k still waits for, in words ("" when ready(k)): for the logs of a stalled tick.
  std::string waiting_for(std::int64_t k) const;
  /// Runs tick k (k = 0, 1, 2, ... in order; BPE_DEMAND(ready(k))): consumes what is due,
  /// predicts the edge observers over [t_{k-1}, t_k] and corrects them with the bearings of
  /// tick k (a lost bearing: predict only), predicts each neighbour's newest estimate to t_k,
  /// steps the distributed observer, computes u_i(t_k). Tick 0 only corrects (no interval yet).
  /// The result lives in the node and is rebuilt by the next step.
  const AgentOutput& step(std::int64_t k);

  // ---- Sampled model, real time: the same tick, never waits. Uses the sensing received so far
  // and the neighbour samples whose emulated arrival time (stamp time + delay) is <= now
  // (scenario seconds). Ticks may be skipped (k larger than the last + 1): the observers then
  // predict over the whole gap.
  const AgentOutput& step_realtime(std::int64_t k, double now);

  /// Heartbeat with counters and per-link statistics (role kRoleAgent or kRoleLeader).
  StatusMsg status(std::int32_t state) const;
  /// Rejections so far by kind (RejectKind order).
  std::uint64_t rejected() const;

  // ---- Continuous model (in-process reference only). The node's state lives in a slice of the
  // global ODE state: decentralized (p^_i, v^_i, then per owned PE edge x_k, M_k); centralized:
  // empty. The same innovation and controller code runs as in the sampled model.
  int state_size() const;
  /// Writes the node's current state into y_i (state_size() entries).
  void pack(Eigen::Ref<Vec> y_i) const;
  /// Sets the node's current state from y_i.
  void unpack(const Eigen::Ref<const Vec>& y_i);
  /// The node's instantaneous estimate at time t with state y_i: p^_i, v^_i, u_i(t) and owned
  /// edges. Centralized: `central` is the estimator's snapshot of this agent (required).
  EstimateMsg snapshot(double t, const Eigen::Ref<const Vec>& y_i,
                       const EstimateMsg* central = nullptr) const;
  /// dy_i/dt at time t: `sensing` carries the instantaneous bearings (and the leader's fix) at t,
  /// `snapshots` the instantaneous snapshot of every agent (indexed by agent id; the node reads
  /// its own and its neighbours'). Centralized: dy_i is empty.
  void derivative(double t, const Eigen::Ref<const Vec>& y_i, const SensingMsg& sensing,
                  const std::vector<EstimateMsg>& snapshots, Eigen::Ref<Vec> dy_i) const;

  /// Interface of the dimension-specific implementation (agent_common.hpp).
  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bpe

#pragma once
// Replay of a recording in process (`./bpe replay`): the recorded world outputs (each agent's
// SensingMsg at its recorded delivery tick, with the losses and delays the run had, and the
// TruthMsg of every tick) drive freshly built observers (AgentNode, CentralEstimator), which
// exchange their estimates, and the runtime Recorder joins their estimates with the recorded
// truth. Lockstep: over an in-memory bus under the scenario's link model (what the run did,
// deterministically). Real time: each node runs the ticks its vehicle ran, at the run clock it
// ran them, fed the sensing and the neighbour samples it had received by then in the run
// (EstimateMsg::heard); without that timing in the recording, under the link model. The motion is
// the recorded one: each node predicts with the input its vehicle applied (the recorded CommandMsg
// of the tick, AgentNode::hold_input), and the replayed controllers' commands go nowhere
// (docs/recording.md, "Replay, and what it means for the closed loop").

#include <string>
#include <utility>
#include <vector>

#include "bpe/record/bag.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::record {

struct ReplayOptions {
  std::string observer;  ///< "" (the recorded one), "centralized" or "decentralized"
  /// Dotted scenario keys and YAML values (observer.edge.kappa=2), applied to the recorded
  /// scenario. What the recording fixes (agents, dimension, rate, duration, motion) may not change.
  std::vector<std::pair<std::string, std::string>> set;
  /// Real-time recordings: take the neighbour traffic and the sensing's arrival from the
  /// scenario's link model even when the recording has the run's timing (EstimateMsg::heard).
  bool link_model = false;
};

struct ReplayResult {
  Scenario scenario;                     ///< the recorded scenario with the options applied
  std::string mode;                      ///< the recording's: lockstep | realtime
  SimResult result;                      ///< rows and summary (fault windows included)
  std::uint64_t sensing = 0, truth = 0;  ///< recorded samples fed in
  std::uint64_t commands = 0;            ///< recorded inputs the observers predicted with
  std::int64_t missing_sensing = 0;      ///< (agent, tick) pairs without a recorded sample
  /// What fed the neighbour traffic: "lockstep" (the link model, exact in lockstep), "recorded"
  /// (real time: each node got the samples at the ticks they had reached it in the run) or
  /// "link model" (real time without the run's timing; `fallback` says why, "" if asked for).
  std::string timing;
  std::string fallback;
  /// "recorded": ticks the vehicles (or the estimator) ran in the run and the replay ran too
  /// (the others were skipped in the run: overruns, not yet joined), and samples a node had
  /// received in the run that the recording misses (the recorder lost them).
  std::uint64_t node_ticks = 0;
  std::uint64_t unrecorded = 0;
  /// "recorded": the latest first tick of a node (0: every node from the start; else a vehicle
  /// joined late, or the recording misses the run's first ticks) and that node ("agent 2").
  std::int64_t first_tick = 0;
  std::string first_late;
};

/// @throws BagError (unreadable recording), ScenarioError / std::invalid_argument (bad --set),
///         RunDiverged.
ReplayResult replay(const BagReader& bag, const ReplayOptions& options);

}  // namespace bpe::record

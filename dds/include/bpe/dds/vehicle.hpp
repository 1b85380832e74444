#pragma once
// The process loop of one vehicle (bpe-agent, bpe-leader): an AgentNode over a DdsBus, and in
// the leader's process of a centralized scenario also the CentralEstimator.

#include "bpe/dds/program.hpp"

namespace bpe::dds {

/// Runs the vehicle `o.id` (1-based; the leader process takes the scenario's leader when
/// o.id == 0) for the whole run. Lockstep: each tick runs when its node is ready; if a peer the
/// node waits for is lost (liveliness) or nothing comes for --dead-timeout, the tick runs with
/// what has arrived (predicting the missing neighbour). Real time: ticks on the wall clock at
/// t_k + h/2 (after the world's sensing of tick k), skipped ticks counted as overruns.
/// Returns the process exit code (0 done, 130 interrupted).
/// @throws ScenarioError, DdsError, std::invalid_argument.
int run_vehicle(const ProcessOptions& o, bool leader_process);

}  // namespace bpe::dds

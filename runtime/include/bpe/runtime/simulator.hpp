#pragma once
// The in-process simulator: every node of a run in one process.
//  - Sampled time model: the tick loop over an InMemoryBus with the world, the agents, the
//    central estimator (centralized scenarios) and the recorder, using exactly the lockstep logic
//    of the distributed runtime (every node's ready(k) must hold when it steps).
//  - Continuous time model: the whole system (truth, every agent's observer states, the central
//    observer) as one ODE integrated by Dormand-Prince 5(4) between output instants (every
//    1 / rate; the rate also caps the step). Bearings and neighbour snapshots are evaluated at
//    every stage from the current state, with no delay and no loss. Bearing noise is drawn once
//    per output interval and held over it (keyed by the interval index), so the right-hand side
//    is smooth inside each integration call.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "bpe/core/integrator.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// Stacked truth and estimates (dn each) at one output instant.
struct StateSample {
  double t = 0.0;
  Vec p, v, p_hat, v_hat;
};

struct SimOptions {
  bool keep_states = false;  ///< fill SimResult::states (for cross-checks)
  /// Sampled model: threads that step the agents within a tick (the results do not depend on
  /// it). 0: automatic, one per core for formations of kThreadedAgents vehicles and more, else 1.
  int threads = 0;
  static constexpr int kThreadedAgents = 64;
};

struct SimResult {
  std::vector<Row> rows;
  std::vector<StateSample> states;  ///< only with SimOptions::keep_states
  RunSummary summary;
  PathRecord trajectory;       ///< sampled positions (Recorder::trajectory)
  IntegratorStats integrator;  ///< continuous model only
  std::uint64_t ticks = 0;     ///< output rows / sampled ticks
  std::uint64_t messages = 0;  ///< samples published on the in-memory bus (sampled model)
};

/// A sampled run whose node can never run its tick: its samples are refused (non-finite or
/// beyond the scenario's magnitude limit), i.e. the run diverged. A result, not a malfunction.
class RunDiverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Progress callback: fraction of the run done, in [0, 1].
using SimProgress = std::function<void(double fraction)>;

/// Runs scenario.duration seconds in the scenario's time model (scenario.time_model), at its
/// rate, noise and seed. Deterministic: the same scenario gives bit-identical rows.
/// @throws std::runtime_error if the continuous integration fails (step size underflow), a
/// bearing becomes undefined (two agents at the same position); RunDiverged if a sampled run
/// diverged so far that its samples are refused (a node that can never run its tick).
SimResult simulate(const Scenario& scenario, const SimProgress& progress = {},
                   const SimOptions& options = {});

/// The two models, directly.
SimResult simulate_sampled(const Scenario& scenario, const SimProgress& progress = {},
                           const SimOptions& options = {});
SimResult simulate_continuous(const Scenario& scenario, const SimProgress& progress = {},
                              const SimOptions& options = {});

/// K: a run covers ticks 0..K, K = round(duration * rate); the simulator and every process of a
/// distributed run count ticks with this.
/// @throws std::invalid_argument if the duration is shorter than one sample interval.
std::int64_t num_intervals(const Scenario& s);

}  // namespace bpe

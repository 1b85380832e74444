#pragma once
// What a fault schedule did to a run: per fault window, the estimation error inside it and how
// long the run took to re-converge after it, against the fault-free run of the same scenario and
// seed (the reference); per process fault, how long the monitor took to declare the process lost
// and when it came back.

#include <cstdint>
#include <string>
#include <vector>

#include "bpe/runtime/recorder.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// FaultWindowMetrics and ProcessEvent are in recorder.hpp (RunSummary holds them).

/// Default factor of the re-convergence criterion: err_p stays below factor x the reference.
inline constexpr double kDefaultReconvergeFactor = 1.5;


/// Fills the metrics of every fault of s.faults from the run's rows, its reference rows (the same
/// scenario and seed without faults; nullptr: no re-convergence times) and the recorder's process
/// events.
std::vector<FaultWindowMetrics> fault_window_metrics(const Scenario& s, const std::vector<Row>& rows,
                                                     const std::vector<Row>* reference,
                                                     const std::vector<ProcessEvent>& events,
                                                     double factor = kDefaultReconvergeFactor);

/// The scenario without its fault schedule (the reference run).
Scenario without_faults(const Scenario& s);

}  // namespace bpe

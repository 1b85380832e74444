#pragma once
// Runs the runs of a suite and judges each one.
//  - sim: bpe::simulate in process, on a pool of `jobs` threads;
//  - lockstep / realtime: one bpe-launch per run (`jobs` at a time), whose outputs are read back.
// Every run is compared with its reference, the same scenario file and seed without the case's
// changes and without faults, always simulated in process and computed once per
// (scenario, seed). Each run's folder gets scenario.yaml (the text it ran), timeseries.csv and
// summary.json (bpe::report::write_report, no plots); distributed runs also network.json, logs/
// and launch.log.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bpe/runtime/recorder.hpp"
#include "bpe/suite/expect.hpp"
#include "bpe/suite/runs.hpp"
#include "bpe/suite/suite.hpp"

namespace bpe::suite {

struct RunRecord {
  Verdict verdict = Verdict::kSkipped;
  std::optional<Figures> figures;   ///< unset for skipped and failed-to-run runs
  std::vector<std::string> failed;  ///< violated expectations
  std::string error;                ///< why the run could not be judged (verdict error)
  std::vector<FaultWindowMetrics> windows;
  std::vector<double> t, err_p;  ///< the err_p series, for the plots
  double seconds = 0.0;          ///< wall time of the run
};

/// In-process modes: the folder (in the output folder) of the scripts that every case's
/// formation.html loads (one copy for the suite instead of 1.4 MB inlined in each page).
inline constexpr const char* kScriptsDir = "scripts";

struct RunnerOptions {
  Mode mode = Mode::kSim;
  int jobs = 1;
  std::string out_dir;   ///< runs go to out_dir/RunSpec::dir
  std::string launcher;  ///< bpe-launch (distributed modes)
  double reconverge_factor = 1.5;
  /// In process: each run's formation.html (about 40% of a suite's CPU time and output).
  bool pages = true;
};

/// Called once per run as it finishes (from any worker thread, one call at a time).
using RunDone = std::function<void(std::size_t run, const RunRecord& record)>;

/// Runs every run that is not skipped and judges it against its expectations (RunSpec::expect).
/// Results in the order of `runs`. A run that throws is recorded as an error, never rethrown.
std::vector<RunRecord> run_suite(const std::vector<BaseScenario>& bases,
                                 const std::vector<RunSpec>& runs, const RunnerOptions& options,
                                 const RunDone& done = {});

/// Reads a run's timeseries.csv back into rows (n agents).
/// @throws std::runtime_error naming the file and line if it cannot be read or is malformed.
std::vector<Row> read_timeseries(const std::string& path, int n, double rate_hz);

/// Runs fn(0..count-1) on `jobs` threads (at least 1); each index once.
void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& fn);

}  // namespace bpe::suite

#pragma once
// Outputs of a run, written into one directory:
//   timeseries.csv  header, then one row per sample: t, err_p, err_v, track_p, track_v (norms over
//                   all agents of the stacked p^ - p, v^ - v, p - p*, v - v*; tracking 0 in
//                   observer-only runs), then per agent err_p_<i>, err_v_<i>, track_p_<i>,
//                   track_v_<i> (agents numbered from 1) when n <= agent_columns_up_to
//                   (default 64). Numbers as the shortest text that reads back to the same
//                   double (std::to_chars): equal runs give bit-identical files.
//   agents.csv      only when n > agent_columns_up_to: one row per agent, its final err_p,
//                   err_v, track_p, track_v, its largest err_p and its RMS err_p over the last
//                   20% of the run.
//   summary.json    settings (seed, time model, rate, noise, the resolved scenario), per metric
//                   the initial / final values, time to 10% and 1% of the initial value, RMS over
//                   the last 20% of the run, network statistics when present (per link: counts,
//                   latency, age of information, per fault window sent / delivered), per fault
//                   window the error figures (RunSummary::faults), process events, warnings.
//   trajectories.png, trajectories.csv (when RunInfo::trajectory is given): the true (solid),
//                   estimated (dashed) and desired (dotted) paths of the first
//                   kMaxTrajectoryAgents vehicles, in the plane (2-D) or in a perspective view
//                   (3-D), from trajectories.csv (the sampled positions, PathRecord); gnuplot reads
//                   plots-paths.csv, the same positions one data set per path.
//   formation.html  (when RunInfo::trajectory is given): the formation page of
//                   bpe::dashboard with the run's data and scripts inlined (opens without a
//                   server), written even without plots; at most about
//                   dashboard::kPagePositions
//                   positions (large formations: fewer instants).
//   errors.png, tracking.png (closed loop), agents.png: error norms on a log axis like the
//                   paper's Figs. 2-4, made by gnuplot (pngcairo) from plots.gp, plots.csv
//                   and plots-agents.csv, copies of the plotted columns cut to at most 2 rows
//                   per pixel (per run of samples its smallest and largest value); the norms'
//                   plots and agents.png are drawn by two gnuplot processes side by side.
//                   agents.png has one panel per agent up to 12 agents, else the 12 with the
//                   largest final err_p.
// Every file is written to a temporary name and renamed into place.

#include <string>
#include <vector>

#include "bpe/core/integrator.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::report {

struct ReportOptions {
  bool plots = true;                 ///< run gnuplot (skipped with a warning if it fails)
  std::string gnuplot = "gnuplot";   ///< program to run
  std::string producer = "bpe-sim";  ///< recorded in summary.json
  /// timeseries.csv has the per-agent columns up to this many agents; above, agents.csv has
  /// per-agent figures instead (4 columns per agent and per sample would be 4000 columns at
  /// n = 1000).
  int agent_columns_up_to = 64;
};

/// Runs of samples that the plots' data is cut into (about one per pixel of the plots' width):
/// plots.csv for errors.png and tracking.png (1000 pixels wide), plots-agents.csv for the
/// panels of agents.png (500 pixels wide each).
inline constexpr std::size_t kPlotBuckets = 1000;
inline constexpr std::size_t kAgentPlotBuckets = 500;
/// Panels of agents.png at most.
inline constexpr int kMaxAgentPanels = 12;

/// Extra facts of the run recorded in summary.json.
struct RunInfo {
  IntegratorStats integrator;  ///< continuous model
  std::uint64_t messages = 0;  ///< samples on the bus (sampled model)
  /// The sampled positions (Recorder::trajectory, a PathRecord): trajectories.png and
  /// formation.html are written when given.
  const PathRecord* trajectory = nullptr;
  std::string mode;       ///< "in process", "lockstep", "realtime" (formation.html's settings)
  std::string page_head;  ///< JSON text of formation.html's network tables (distributed runs)
  /// formation.html's scripts: inlined when empty, else loaded from this relative URL (a suite's
  /// cases share one copy, dashboard::write_page_scripts).
  std::string page_scripts;
};

/// Vehicles drawn in trajectories.png at most (the first ones).
inline constexpr int kMaxTrajectoryAgents = 64;
struct ReportResult {
  std::vector<std::string> files;     ///< paths written
  std::vector<std::string> warnings;  ///< e.g. gnuplot missing
};

/// The CSV text of rows (n agents); `held_column` appends `held` (agents whose estimate the row
/// holds because their process was down: scenarios with crash or pause faults); without
/// `agent_columns` only the norms over all agents (and `held`).
std::string timeseries_csv(const std::vector<Row>& rows, int n, bool held_column = false,
                           bool agent_columns = true);
/// The agents.csv text: per agent its final errors, largest err_p and RMS err_p (last 20%).
std::string agents_csv(const std::vector<Row>& rows, int n);
/// The scenario has crash or pause faults (timeseries.csv gets the `held` column).
bool has_process_faults(const Scenario& s);
/// The summary.json text.
std::string summary_json(const Scenario& s, const RunSummary& summary, const RunInfo& info,
                         const ReportOptions& opt);

/// Writes every output into dir (created if missing).
/// @throws std::runtime_error naming the path if a file cannot be written.
ReportResult write_report(const std::string& dir, const Scenario& s, const std::vector<Row>& rows,
                          const RunSummary& summary, const RunInfo& info = {},
                          const ReportOptions& opt = {});

}  // namespace bpe::report

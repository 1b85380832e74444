#pragma once
// What a suite writes into its output folder:
//   report.json   every run: case, scenario, seed, mode, sweep key and value, verdict, figures,
//                 failed expectations, folder; totals per verdict
//   report.md     one row per case x scenario (x sweep value): verdict counts over the seeds and
//                 the median and worst of each figure; then every failure
//   report.html   the same table and every plot, inline SVG, in one self-contained file
//                 (both tables link each run's formation.html and, in the distributed modes, its
//                 recording run.db3; report.json names them per run: `page`, `recording`)
//   scripts/      in process: the scripts shared by every case's formation.html
//   plots/        plots.gp, its data files and the SVG files (one gnuplot run for the suite):
//                 per case x scenario err_p against time (median over seeds, min-max band, fault
//                 windows shaded); per sweep case x scenario final and RMS err_p against the value

#include <cstddef>
#include <string>
#include <vector>

#include "bpe/suite/runner.hpp"
#include "bpe/suite/runs.hpp"
#include "bpe/suite/suite.hpp"

namespace bpe::suite {

/// Everything a report is made of.
struct SuiteRun {
  const SuiteSpec* suite = nullptr;
  const std::vector<BaseScenario>* bases = nullptr;
  const std::vector<RunSpec>* runs = nullptr;
  const std::vector<RunRecord>* records = nullptr;
  Mode mode = Mode::kSim;
  std::string out_dir;   ///< the runs' folders are in it (links to their pages and recordings)
  std::string started;   ///< UTC, ISO 8601
  double seconds = 0.0;  ///< wall time of the runs
};

struct Totals {
  int pass = 0, fail = 0, error = 0, expected_fail = 0, unexpected_pass = 0, skipped = 0;
};
Totals totals_of(const std::vector<RunRecord>& records);

/// The suite's exit code: 2 if a run could not be judged, else 1 if one failed (fail or
/// unexpected-pass), else 0.
int exit_code(const Totals& t);

/// One SVG made by make_plots.
struct Plot {
  std::size_t case_index = 0, scenario_index = 0;
  std::string title;
  std::string svg;  ///< path of the SVG file
};

struct PlotResult {
  std::vector<Plot> plots;            ///< those gnuplot wrote
  std::vector<std::string> warnings;  ///< gnuplot missing or failing
};

/// Writes plots/ (data, plots.gp) and runs gnuplot once; no plots (a warning) without gnuplot.
PlotResult make_plots(const SuiteRun& run, const std::string& out_dir, const std::string& gnuplot);

std::string report_json(const SuiteRun& run);
std::string report_md(const SuiteRun& run);
std::string report_html(const SuiteRun& run, const std::vector<Plot>& plots);

/// An SVG file's text ready to sit inline in HTML: without the XML prolog, its ids prefixed
/// with `prefix` (several gnuplot SVGs in one page would otherwise share ids).
std::string inline_svg(const std::string& svg_text, const std::string& prefix);

}  // namespace bpe::suite

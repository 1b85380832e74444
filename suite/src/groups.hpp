#pragma once
// Internal to the reports: runs grouped by case x scenario (x sweep value) and the statistics over
// a group's seeds.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "bpe/suite/outputs.hpp"

namespace bpe::suite::detail {

/// The runs of one case on one scenario with one sweep value (-1: none), in seed order.
struct Group {
  std::size_t case_index = 0, scenario_index = 0;
  int sweep_index = -1;
  std::vector<std::size_t> runs;
};

/// Groups in the order of the runs (case, scenario, sweep value).
std::vector<Group> group_runs(const std::vector<RunSpec>& runs);

/// Median and worst (largest) of values; +inf stands for null (never).
struct Stat {
  double median = 0.0, worst = 0.0;
};
std::optional<Stat> stat_of(std::vector<double> values);

/// Per run of the group that has figures, one number picked from them (nullopt: not measured).
/// A per-window figure gives its largest window, +inf when a window is null.
enum class Figure { kFinal, kRms, kPeak, kTrack, kReconverge, kDetect, kDelivery };
std::optional<double> pick(const Figures& f, Figure which);
std::vector<double> collect(const SuiteRun& run, const Group& g, Figure which);

/// "0.0981" or "never" (infinity).
std::string fmt(double x);
/// "median (worst)", "-" if nothing measured.
std::string cell(const SuiteRun& run, const Group& g, Figure which);
/// "5 pass", "3 pass, 2 fail", ...
std::string verdict_counts(const SuiteRun& run, const Group& g);

/// Figures of the table, with their column titles.
struct Column {
  Figure figure;
  const char* title;
};
inline constexpr Column kColumns[] = {
    {Figure::kFinal, "final err_p"},         {Figure::kRms, "rms err_p (last 20%)"},
    {Figure::kPeak, "peak err_p"},           {Figure::kReconverge, "reconverge s"},
    {Figure::kDetect, "detect s"},           {Figure::kTrack, "final track_p"},
    {Figure::kDelivery, "delivery ratio"}};

/// Runs that make the suite fail or could not be judged, in run order.
std::vector<std::size_t> failures(const SuiteRun& run);
/// One line on why run k failed.
std::string failure_text(const SuiteRun& run, std::size_t k);

}  // namespace bpe::suite::detail

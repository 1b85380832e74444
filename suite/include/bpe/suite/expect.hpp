#pragma once
// The figures of one run and what a case's expectations make of them.
//   final_err_p    err_p of the last row
//   rms_err_p      RMS of err_p over the last 20% of the run (MetricSummary::rms_last20)
//   peak_err_p     largest err_p from the start of the first fault window on (the whole run
//                  without faults)
//   track_p_final  track_p of the last row
//   reconverge_s   per fault window that ends before the run does,
//                  FaultWindowMetrics::reconverge_s (-1: never re-converged)
//   detect_s       per process fault (crash, pause), FaultWindowMetrics::detect_s (-1: never)
//   delivery_ratio neighbour links' delivered / sent, against what the configured loss gives
//                  (see delivery() below)

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/scenario/scenario.hpp"
#include "bpe/suite/suite.hpp"

namespace bpe::suite {

/// Reception counts of one neighbour link (agent -> agent, 0-based), as its receiver reported.
struct LinkCount {
  int from = -1, to = -1;
  std::uint64_t received = 0;        ///< samples that arrived (before emulated loss)
  std::uint64_t delivered = 0;       ///< samples handed to the node
  std::vector<WindowCount> windows;  ///< per fault of the schedule (may be empty)
};

/// Measured and configured delivery ratio of the neighbour links.
struct Delivery {
  double measured = 0.0;
  double expected = 0.0;
};

/// The neighbour links' delivery against the configured loss, for a run whose faults are all
/// `loss` faults (nullopt otherwise, or when nothing was sent):
///  - with loss faults: over the links each fault applies to, the samples stamped in its window:
///    sum delivered / sum sent, against sum sent x (1 - base loss of the link) x (1 - p) / sum
///    sent;
///  - without faults: over every neighbour link, delivered / received, against
///    sum received x (1 - loss of the link) / sum received.
std::optional<Delivery> delivery(const Scenario& s, const std::vector<LinkCount>& links);

/// The fault's window closes before the end of the run (so that the run can re-converge after it).
bool ends_inside(const FaultSpec& f, const Scenario& s);

/// The neighbour links of an in-process run's status reports.
std::vector<LinkCount> neighbour_links(const RunSummary& summary, int n);

struct Figures {
  double final_err_p = 0.0;
  double rms_err_p = 0.0;
  double peak_err_p = 0.0;
  double track_p_final = 0.0;
  std::vector<double> reconverge_s;  ///< per fault window that ends inside the run; -1 = null
  std::vector<double> detect_s;      ///< per process fault; -1 = null
  std::optional<double> delivery_ratio;
  std::optional<double> delivery_expected;
};

/// The figures of a run from its rows, its RMS over the last 20%, its fault windows' metrics and
/// its neighbour links.
/// @throws std::invalid_argument if rows is empty.
Figures compute_figures(const Scenario& s, const std::vector<Row>& rows, double rms_last20,
                        const std::vector<FaultWindowMetrics>& windows,
                        const std::vector<LinkCount>& links);

/// Every expectation the figures violate, as "final_err_p 0.52 > 0.3"; empty: all hold.
std::vector<std::string> check(const Expectations& expect, const Figures& f);

enum class Verdict { kPass, kFail, kError, kExpectedFail, kUnexpectedPass, kSkipped };

/// "pass", "fail", "error", "expected-fail", "unexpected-pass", "skipped".
const char* to_string(Verdict v);

/// pass / fail, or with expect_fail: expected-fail (it violated something) / unexpected-pass.
Verdict verdict_of(bool expect_fail, const std::vector<std::string>& failed);

/// The verdicts that make the suite fail (exit 1): fail and unexpected-pass.
inline bool is_failure(Verdict v) { return v == Verdict::kFail || v == Verdict::kUnexpectedPass; }

}  // namespace bpe::suite

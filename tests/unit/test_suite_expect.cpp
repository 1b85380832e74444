// Figures of a run, expectations and verdicts, delivery against the configured loss, exit codes,
// and the helpers the reports use (timeseries read back, inline SVG).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "bpe/report/report.hpp"
#include "bpe/suite/expect.hpp"
#include "bpe/suite/outputs.hpp"
#include "bpe/suite/runner.hpp"

namespace {

using namespace bpe::suite;

bpe::Row row(double t, double err_p, double track_p = 0.0) {
  bpe::Row r;
  r.t = t;
  r.err_p = err_p;
  r.track_p = track_p;
  return r;
}

bpe::FaultSpec fault(bpe::FaultKind kind, double from, double until) {
  bpe::FaultSpec f;
  f.kind = kind;
  f.from = from;
  f.until = until;
  return f;
}

bpe::FaultWindowMetrics window(int fault, double reconverge, double detect = -1.0) {
  bpe::FaultWindowMetrics w;
  w.fault = fault;
  w.reconverge_s = reconverge;
  w.detect_s = detect;
  return w;
}

/// err_p: 5 at t = 0 decaying, a spike of 2 at t = 1 (before any fault), 0.7 at t = 4.
std::vector<bpe::Row> rows() {
  std::vector<bpe::Row> out;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    double e = 5.0 * std::exp(-t);
    if (k == 10) e = 2.0;
    if (k == 40) e = 0.7;
    out.push_back(row(t, e, 0.01 * (100 - k)));
  }
  return out;
}

TEST(SuiteFigures, FromRowsWindowsAndLinks) {
  bpe::Scenario s;
  s.faults = {fault(bpe::FaultKind::kPartition, 3.0, 5.0), fault(bpe::FaultKind::kCrash, 6.0, 8.0)};
  const auto f = compute_figures(s, rows(), 0.25, {window(0, 1.2), window(1, -1.0, 0.3)}, {});
  EXPECT_DOUBLE_EQ(f.final_err_p, 5.0 * std::exp(-10.0));
  EXPECT_DOUBLE_EQ(f.track_p_final, 0.0);
  EXPECT_DOUBLE_EQ(f.rms_err_p, 0.25);
  EXPECT_DOUBLE_EQ(f.peak_err_p, 0.7);  // from the first fault's start, not the spike at t = 1
  EXPECT_EQ(f.reconverge_s, (std::vector<double>{1.2, -1.0}));
  EXPECT_EQ(f.detect_s, (std::vector<double>{0.3}));  // the crash only
  EXPECT_FALSE(f.delivery_ratio);                      // a partition is not a loss
}

TEST(SuiteFigures, NoReconvergenceForWindowsThatLastToTheEnd) {
  bpe::Scenario s;
  s.duration = 10.0;
  s.faults = {fault(bpe::FaultKind::kLoss, 3.0, 5.0),
              fault(bpe::FaultKind::kCrash, 6.0, std::numeric_limits<double>::infinity()),
              fault(bpe::FaultKind::kClock, 0.0, 10.0)};
  const auto f = compute_figures(s, rows(), 0.0,
                                 {window(0, 0.5), window(1, -1.0, 0.2), window(2, -1.0)}, {});
  EXPECT_EQ(f.reconverge_s, (std::vector<double>{0.5}));
  EXPECT_EQ(f.detect_s, (std::vector<double>{0.2}));
  EXPECT_TRUE(ends_inside(s.faults[0], s));
  EXPECT_FALSE(ends_inside(s.faults[1], s));
  EXPECT_FALSE(ends_inside(s.faults[2], s));
}

TEST(SuiteFigures, PeakOverTheWholeRunWithoutFaults) {
  const bpe::Scenario s;
  const auto f = compute_figures(s, rows(), 0.0, {}, {});
  EXPECT_DOUBLE_EQ(f.peak_err_p, 5.0);
  EXPECT_TRUE(f.reconverge_s.empty());
  EXPECT_THROW(compute_figures(s, {}, 0.0, {}, {}), std::invalid_argument);
}

TEST(SuiteDelivery, WholeRunAgainstTheBaseLoss) {
  bpe::Scenario s;
  s.network.neighbor.loss = 0.2;
  s.network.links[{1, 0}].loss = 0.5;
  const std::vector<LinkCount> links = {{0, 1, 1000, 800, {}}, {1, 0, 1000, 500, {}}};
  const auto d = delivery(s, links);
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->measured, 1300.0 / 2000.0);
  EXPECT_DOUBLE_EQ(d->expected, (800.0 + 500.0) / 2000.0);
  EXPECT_FALSE(delivery(s, {}));  // nothing sent: not measured
}

TEST(SuiteDelivery, LossFaultWindows) {
  bpe::Scenario s;
  bpe::FaultSpec f = fault(bpe::FaultKind::kLoss, 1.0, 2.0);
  f.p = 0.3;
  s.faults = {f};
  // Totals over the run would say 0.95; the window says 0.7.
  const std::vector<LinkCount> links = {{0, 1, 1000, 950, {{100, 70}}},
                                        {1, 0, 1000, 940, {{100, 69}}}};
  const auto d = delivery(s, links);
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->measured, 139.0 / 200.0);
  EXPECT_DOUBLE_EQ(d->expected, 0.7);
  s.faults.push_back(fault(bpe::FaultKind::kDelay, 1.0, 2.0));
  EXPECT_FALSE(delivery(s, links));
}

TEST(SuiteDelivery, NeighbourLinksOnly) {
  bpe::RunSummary summary;
  bpe::NodeStats agent;
  agent.sender = 1;
  bpe::LinkStats world, neighbour;
  world.sender = bpe::kWorldId;
  world.received = 99;
  neighbour.sender = 0;
  neighbour.received = 10;
  neighbour.delivered = 9;
  agent.last.links = {neighbour, world};
  bpe::NodeStats monitor;
  monitor.sender = bpe::kMonitorId;
  monitor.last.links = {neighbour};
  summary.nodes = {agent, monitor};
  const auto links = neighbour_links(summary, 2);
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].from, 0);
  EXPECT_EQ(links[0].to, 1);
  EXPECT_EQ(links[0].received, 10u);
  EXPECT_EQ(links[0].delivered, 9u);
}

Figures figures() {
  Figures f;
  f.final_err_p = 0.52;
  f.rms_err_p = 0.2;
  f.peak_err_p = 3.0;
  f.track_p_final = 0.1;
  f.reconverge_s = {1.0, 2.5};
  f.detect_s = {0.3};
  f.delivery_ratio = 0.62;
  f.delivery_expected = 0.7;
  return f;
}

TEST(SuiteExpect, EveryBoundChecked) {
  Expectations x;
  x.final_err_p_max = 0.3;
  x.rms_err_p_max = 0.5;
  x.peak_err_p_max = 2.0;
  x.track_p_final_max = 0.2;
  x.reconverge_s_max = 2.0;
  x.detect_s_max = 0.2;
  x.delivery_ratio_tol = 0.05;
  const auto failed = check(x, figures());
  EXPECT_EQ(failed, (std::vector<std::string>{
                        "final_err_p 0.52 > 0.3", "peak_err_p 3 > 2", "reconverge_s[1] 2.5 > 2",
                        "detect_s[0] 0.3 > 0.2",
                        "delivery_ratio 0.62 vs 0.7 configured: off by 0.08 > 0.05"}));
}

TEST(SuiteExpect, BoundsThatHold) {
  Expectations x;
  x.final_err_p_max = 0.52;  // equal holds
  x.reconverge_s_max = 2.5;
  x.delivery_ratio_tol = 0.1;
  EXPECT_TRUE(check(x, figures()).empty());
  EXPECT_TRUE(check(Expectations{}, figures()).empty());
}

TEST(SuiteExpect, NullWindowsViolate) {
  Figures f = figures();
  f.reconverge_s = {-1.0};
  f.detect_s = {-1.0};
  f.delivery_ratio.reset();
  Expectations x;
  x.reconverge_s_max = 100.0;
  x.detect_s_max = 100.0;
  x.delivery_ratio_tol = 1.0;
  const auto failed = check(x, f);
  ASSERT_EQ(failed.size(), 3u);
  EXPECT_EQ(failed[0], "reconverge_s[0] null (never re-converged), max 100");
  EXPECT_EQ(failed[1], "detect_s[0] null (never detected), max 100");
  EXPECT_NE(failed[2].find("not measured"), std::string::npos);
  f.reconverge_s.clear();
  EXPECT_EQ(check(x, f)[0], "reconverge_s: no fault window was measured");
}

TEST(SuiteExpect, NaNFailsEveryBound) {
  Figures f = figures();
  f.final_err_p = std::numeric_limits<double>::quiet_NaN();
  Expectations x;
  x.final_err_p_max = 1e9;
  EXPECT_EQ(check(x, f).size(), 1u);
}

TEST(SuiteVerdict, ExpectFailInvertsAndUnexpectedPassFails) {
  EXPECT_EQ(verdict_of(false, {}), Verdict::kPass);
  EXPECT_EQ(verdict_of(false, {"x"}), Verdict::kFail);
  EXPECT_EQ(verdict_of(true, {"x"}), Verdict::kExpectedFail);
  EXPECT_EQ(verdict_of(true, {}), Verdict::kUnexpectedPass);
  EXPECT_TRUE(is_failure(Verdict::kUnexpectedPass));
  EXPECT_TRUE(is_failure(Verdict::kFail));
  EXPECT_FALSE(is_failure(Verdict::kExpectedFail));
  EXPECT_FALSE(is_failure(Verdict::kSkipped));
  EXPECT_STREQ(to_string(Verdict::kExpectedFail), "expected-fail");
  EXPECT_STREQ(to_string(Verdict::kUnexpectedPass), "unexpected-pass");
}

TEST(SuiteVerdict, ExitCodes) {
  std::vector<RunRecord> recs(4);
  recs[0].verdict = Verdict::kPass;
  recs[1].verdict = Verdict::kExpectedFail;
  recs[2].verdict = Verdict::kSkipped;
  recs[3].verdict = Verdict::kPass;
  EXPECT_EQ(exit_code(totals_of(recs)), 0);
  recs[3].verdict = Verdict::kUnexpectedPass;
  EXPECT_EQ(exit_code(totals_of(recs)), 1);
  recs[3].verdict = Verdict::kFail;
  EXPECT_EQ(exit_code(totals_of(recs)), 1);
  recs[0].verdict = Verdict::kError;
  EXPECT_EQ(exit_code(totals_of(recs)), 2);
  const Totals t = totals_of(recs);
  EXPECT_EQ(t.error, 1);
  EXPECT_EQ(t.fail, 1);
  EXPECT_EQ(t.expected_fail, 1);
  EXPECT_EQ(t.skipped, 1);
}

TEST(SuiteTimeseries, ReadsBackWhatTheReportWrites) {
  std::vector<bpe::Row> rs;
  for (int k = 0; k < 3; ++k) {
    bpe::Row r = row(0.01 * k, 1.0 / (k + 1), 0.5);
    r.tick = k;
    r.err_v = 0.1 * k;
    r.track_v = 0.2;
    r.err_p_i = {1.0, 2.0};
    r.err_v_i = {3.0, 4.0};
    r.track_p_i = {5.0, 6.0 + k};
    r.track_v_i = {7.0, 8.0};
    rs.push_back(r);
  }
  const auto path = std::filesystem::temp_directory_path() / "bpe_test_suite_ts.csv";
  std::ofstream(path) << bpe::report::timeseries_csv(rs, 2);
  const auto back = read_timeseries(path.string(), 2, 100.0);
  ASSERT_EQ(back.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(back[k].tick, k);
    EXPECT_EQ(back[k].t, rs[k].t);  // %.17g round-trips exactly
    EXPECT_EQ(back[k].err_p, rs[k].err_p);
    EXPECT_EQ(back[k].track_p_i, rs[k].track_p_i);
  }
  EXPECT_THROW(read_timeseries(path.string(), 3, 100.0), std::runtime_error);  // column count
  // Runs with process faults have a `held` column.
  rs[1].held = 1;
  std::ofstream(path) << bpe::report::timeseries_csv(rs, 2, true);
  const auto with_held = read_timeseries(path.string(), 2, 100.0);
  ASSERT_EQ(with_held.size(), 3u);
  EXPECT_EQ(with_held[1].held, 1);
  EXPECT_EQ(with_held[2].track_p_i, rs[2].track_p_i);
  std::filesystem::remove(path);
}

TEST(SuiteSvg, IdsPrefixedColoursKept) {
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<svg width=\"1\">\n<g id=\"gnuplot_canvas\">"
      "<path id='gpPt1' d='M0'/><use xlink:href='#gpPt1' fill='#ffffff'/>"
      "<g clip-path=\"url(#gpPt1)\"/></g></svg>";
  const std::string out = inline_svg(svg, "p3_");
  EXPECT_EQ(out.rfind("<svg", 0), 0u);
  EXPECT_NE(out.find("id=\"p3_gnuplot_canvas\""), std::string::npos);
  EXPECT_NE(out.find("id='p3_gpPt1'"), std::string::npos);
  EXPECT_NE(out.find("href='#p3_gpPt1'"), std::string::npos);
  EXPECT_NE(out.find("url(#p3_gpPt1)"), std::string::npos);
  EXPECT_NE(out.find("fill='#ffffff'"), std::string::npos);
}

}  // namespace

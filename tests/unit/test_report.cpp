// bpe::report: the CSV layout and exact numbers, the summary figures and summary.json, the
// files written (atomically, plots by gnuplot).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bpe/dashboard/page.hpp"
#include "bpe/report/report.hpp"
#include "bpe/runtime/simulator.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

namespace fs = std::filesystem;

std::vector<Row> decay_rows(int n, double rate, double duration) {
  std::vector<Row> rows;
  for (int k = 0; k <= static_cast<int>(duration * rate); ++k) {
    Row r;
    r.tick = k;
    r.t = k / rate;
    r.err_p = std::exp(-r.t);  // 10% at ln 10, 1% at ln 100
    r.err_v = 2.0;
    r.err_p_i.assign(n, r.err_p / std::sqrt(n));
    r.err_v_i.assign(n, 2.0 / std::sqrt(n));
    r.track_p_i.assign(n, 0.0);
    r.track_v_i.assign(n, 0.0);
    rows.push_back(r);
  }
  return rows;
}

TEST(Report, SummaryFiguresOfAnExponentialDecay) {
  const double rate = 1000.0;
  const auto rows = decay_rows(2, rate, 10.0);
  const MetricSummary m = summarize_metric(rows, "err_p", &Row::err_p);
  EXPECT_DOUBLE_EQ(m.initial, 1.0);
  EXPECT_NEAR(m.t_10pct, std::log(10.0), 1.0 / rate);
  EXPECT_NEAR(m.t_1pct, std::log(100.0), 1.0 / rate);
  // RMS of e^{-t} over [8, 10]: sqrt((e^{-16} - e^{-20}) / 4).
  EXPECT_NEAR(m.rms_last20, std::sqrt((std::exp(-16.0) - std::exp(-20.0)) / 4.0), 1e-6);
  const MetricSummary c = summarize_metric(rows, "err_v", &Row::err_v);
  EXPECT_DOUBLE_EQ(c.rms_last20, 2.0);
  EXPECT_EQ(c.t_10pct, -1.0);  // never reached
}

TEST(Report, CsvHasTheDocumentedColumnsAndRoundTripsNumbersExactly) {
  const int n = 3;
  auto rows = decay_rows(n, 10.0, 1.0);
  rows[3].err_p = 0.1 + 0.2;  // not representable in few digits
  const std::string csv = report::timeseries_csv(rows, n);
  std::istringstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "t,err_p,err_v,track_p,track_v,err_p_1,err_v_1,track_p_1,track_v_1,err_p_2,err_v_2,"
            "track_p_2,track_v_2,err_p_3,err_v_3,track_p_3,track_v_3");
  std::string line;
  std::size_t count = 0;
  while (std::getline(in, line)) {
    std::vector<double> values;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) values.push_back(std::strtod(cell.c_str(), nullptr));
    ASSERT_EQ(values.size(), 5u + 4u * n);
    EXPECT_EQ(values[0], rows[count].t);
    EXPECT_EQ(values[1], rows[count].err_p);  // bit for bit through std::to_chars
    EXPECT_EQ(values[5], rows[count].err_p_i[0]);
    ++count;
  }
  EXPECT_EQ(count, rows.size());
}

TEST(Report, WritesEveryFileWithTheRunSettings) {
  Scenario s = test::shipped_scenario("paper-closed-loop-lossy");
  s.duration = 2.0;
  s.seed = 42;
  const SimResult r = simulate(s);
  const fs::path dir = fs::path(::testing::TempDir()) / "bpe_test_report";
  fs::remove_all(dir);
  const report::ReportResult out = report::write_report(dir.string(), s, r.rows, r.summary);
  EXPECT_TRUE(fs::exists(dir / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
  std::ifstream f(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["settings"]["seed"], 42);
  EXPECT_EQ(j["settings"]["time_model"], "sampled");
  EXPECT_EQ(j["settings"]["rate_hz"], s.rate_hz);
  EXPECT_EQ(j["metrics"]["err_p"]["initial"], r.summary.metrics[0].initial);
  EXPECT_TRUE(j["metrics"]["track_p"].contains("t_10pct"));
  EXPECT_TRUE(j["metrics"]["track_p"].contains("rms_last20"));
  ASSERT_TRUE(j.contains("network"));
  EXPECT_EQ(j["network"].size(), static_cast<std::size_t>(s.n() + 1));  // agents + world
  // The resolved scenario is there and loads to the same run.
  const Scenario again =
      parse_scenario(j["resolved_scenario_yaml"].get<std::string>(), "summary.json");
  EXPECT_EQ(again.seed, 42u);
  EXPECT_EQ(again.n(), s.n());
  // Plots: gnuplot (pngcairo) is a declared dependency; each PNG starts with the PNG signature.
  if (out.warnings.empty()) {
    for (const char* png : {"errors.png", "tracking.png", "agents.png"}) {
      std::ifstream p(dir / png, std::ios::binary);
      char sig[4] = {};
      p.read(sig, 4);
      EXPECT_EQ(std::string(sig + 1, 3), "PNG") << png;
    }
  } else {
    ADD_FAILURE() << out.warnings.front();
  }
}

std::vector<std::vector<double>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> values;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) values.push_back(std::strtod(cell.c_str(), nullptr));
    out.push_back(values);
  }
  return out;
}

TEST(Report, PlotDataKeepsEveryRunsExtremesAtMostTwoRowsPerBucket) {
  // 10 001 rows of a noisy decay with a spike and a zero: plots.csv has 2 rows per bucket, the
  // global extremes of each column survive (the spike, the smallest positive value), zeros are
  // not taken as minima (the log axis), and times stay in order within [t0, t_end].
  const int n = 2;
  auto rows = decay_rows(n, 1000.0, 10.0);
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k].err_v = 1.0 + 0.5 * std::sin(0.37 * k);
  rows[4321].err_p = 50.0;  // a one-sample spike
  rows[777].err_p_i[1] = 0.0;
  Scenario s = test::shipped_scenario("paper-closed-loop");
  s.graph = Graph(n, {{0, 1}});
  s.agents.resize(n);
  s.edges.resize(1);
  const fs::path dir = fs::path(::testing::TempDir()) / "bpe_test_plot_data";
  fs::remove_all(dir);
  report::ReportOptions opt;
  opt.gnuplot = "true";  // the data, not the pictures
  report::write_report(dir.string(), s, rows, RunSummary{}, {}, opt);
  const auto plot = read_csv(dir / "plots.csv");
  ASSERT_EQ(plot.size(), 2 * report::kPlotBuckets);
  const auto agent_plot = read_csv(dir / "plots-agents.csv");
  ASSERT_EQ(agent_plot.size(), 2 * report::kAgentPlotBuckets);
  double max_err_p = 0.0, min_err_v = 1e9, max_err_v = 0.0, min_agent2 = 1e9;
  for (std::size_t q = 0; q < plot.size(); ++q) {
    ASSERT_EQ(plot[q].size(), 5u);
    if (q > 0) {
      EXPECT_LE(plot[q - 1][0], plot[q][0]);
    }
    max_err_p = std::max(max_err_p, plot[q][1]);
    min_err_v = std::min(min_err_v, plot[q][2]);
    max_err_v = std::max(max_err_v, plot[q][2]);
  }
  for (const auto& row : agent_plot) {
    ASSERT_EQ(row.size(), 1u + 4u * n);
    min_agent2 = std::min(min_agent2, row[5]);
  }
  EXPECT_EQ(plot.front()[0], 0.0);
  EXPECT_EQ(plot.back()[0], rows.back().t);
  EXPECT_EQ(max_err_p, 50.0);
  double lo = 1e9, hi = 0.0, lo2 = 1e9;
  for (const Row& r : rows) {
    lo = std::min(lo, r.err_v);
    hi = std::max(hi, r.err_v);
    if (r.err_p_i[1] > 0.0) lo2 = std::min(lo2, r.err_p_i[1]);
  }
  EXPECT_EQ(min_err_v, lo);
  EXPECT_EQ(max_err_v, hi);
  EXPECT_EQ(min_agent2, lo2);  // the zero at row 777 is not a minimum
  // The full series is in timeseries.csv.
  EXPECT_EQ(read_csv(dir / "timeseries.csv").size(), rows.size() + 1);
}

TEST(Report, LargeFormationsGetAgentsCsvInsteadOfPerAgentColumns) {
  // Above agent_columns_up_to agents, timeseries.csv keeps the norms over all agents only and
  // agents.csv has one row per agent; agents.png shows the kMaxAgentPanels worst agents.
  const int n = 20;
  auto rows = decay_rows(n, 10.0, 5.0);
  rows.back().err_p_i[13] = 7.0;  // the worst agent at the end
  Scenario s = test::shipped_scenario("paper-closed-loop");
  std::vector<Edge> edges;
  for (int i = 0; i + 1 < n; ++i) edges.push_back({i, i + 1});
  s.graph = Graph(n, edges);
  s.agents.resize(n);
  s.edges.resize(edges.size());
  const fs::path dir = fs::path(::testing::TempDir()) / "bpe_test_large_n";
  fs::remove_all(dir);
  report::ReportOptions opt;
  opt.gnuplot = "true";
  opt.agent_columns_up_to = 16;
  report::write_report(dir.string(), s, rows, RunSummary{}, {}, opt);
  const auto ts = read_csv(dir / "timeseries.csv");
  ASSERT_EQ(ts.size(), rows.size() + 1);
  EXPECT_EQ(ts[1].size(), 5u);
  const auto agents = read_csv(dir / "agents.csv");
  ASSERT_EQ(agents.size(), static_cast<std::size_t>(n) + 1);  // header + one row per agent
  EXPECT_EQ(agents[14][0], 14.0);                             // agent 14 (1-based)
  EXPECT_EQ(agents[14][1], 7.0);                              // its final err_p
  EXPECT_EQ(agents[1][5], rows.front().err_p_i[0]);           // largest err_p: the initial one
  std::ifstream gp(dir / "plots.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("set title 'agent 14'"), std::string::npos);
  EXPECT_NE(script.find("the 12 agents of 20 with the largest final error"), std::string::npos);
  // At or below the limit: per-agent columns, no agents.csv.
  fs::remove_all(dir);
  opt.agent_columns_up_to = n;
  report::write_report(dir.string(), s, rows, RunSummary{}, {}, opt);
  EXPECT_EQ(read_csv(dir / "timeseries.csv")[1].size(), 5u + 4u * n);
  EXPECT_FALSE(fs::exists(dir / "agents.csv"));
}

// formation.html with its scripts inlined (a run's page) or loaded from a shared folder (the
// pages of a suite's cases): the same data, and every script it names is written there.
TEST(FormationPage, ScriptsInlinedOrLoadedFromASharedFolder) {
  const nlohmann::json data = {{"x", 1}};
  const std::string inlined = dashboard::static_page(data);
  const std::string shared = dashboard::static_page(data, "../../scripts");
  EXPECT_EQ(inlined.find("<script src="), std::string::npos);
  EXPECT_NE(inlined.find("window.BPE_DATA = {\"x\":1}"), std::string::npos);
  EXPECT_NE(shared.find("window.BPE_DATA = {\"x\":1}"), std::string::npos);
  EXPECT_LT(shared.size() * 4, inlined.size());  // the libraries are not in it
  const fs::path dir = fs::temp_directory_path() / "bpe-test-page-scripts";
  fs::remove_all(dir);
  dashboard::write_page_scripts(dir.string());
  std::size_t named = 0;
  for (std::size_t at = shared.find("<script src=\"../../scripts/"); at != std::string::npos;
       at = shared.find("<script src=\"../../scripts/", at + 1)) {
    const std::size_t from = at + std::string("<script src=\"../../scripts/").size();
    const std::string file = shared.substr(from, shared.find('"', from) - from);
    EXPECT_GT(fs::file_size(dir / file), 0u) << file;
    ++named;
  }
  std::size_t scripts = 0;
  for (const dashboard::Asset& a : dashboard::assets()) scripts += a.path.ends_with(".js") ? 1 : 0;
  EXPECT_EQ(named, scripts);
  EXPECT_EQ(static_cast<std::size_t>(
                std::distance(fs::directory_iterator(dir), fs::directory_iterator())),
            scripts);
  fs::remove_all(dir);
}

// The page's numbers carry kPageDigits significant digits (the CSV files keep all of them).
TEST(FormationPage, NumbersRoundedToThePagesDigits) {
  const Scenario s = test::shipped_scenario("paper-closed-loop");
  dashboard::RunStore store(s, nlohmann::json::object());
  Row r = decay_rows(s.n(), 100.0, 0.0).front();
  r.t = 1.0 / 3.0;
  r.err_p = 123.456789012;
  r.err_v = std::nan("");
  store.add_row(r);
  const nlohmann::json j = store.full();
  EXPECT_EQ(j["series"]["t"][0].get<double>(), 0.333333);
  EXPECT_EQ(j["series"]["err_p"][0].get<double>(), 123.457);
  EXPECT_TRUE(j["series"]["err_v"][0].is_null());
  EXPECT_EQ(j["series"]["err_p"][0].dump(), "123.457");
}

}  // namespace
}  // namespace bpe

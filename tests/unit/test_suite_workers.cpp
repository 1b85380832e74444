// The worker processes of in-process runs: records cross the pipe exactly (NaN and infinity
// included), every run is done once, and a worker that aborts costs only its own run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>

#include "workers.hpp"

namespace {

using namespace bpe::suite;

RunRecord sample_record() {
  RunRecord r;
  r.verdict = Verdict::kExpectedFail;
  Figures f;
  f.final_err_p = std::numeric_limits<double>::infinity();
  f.rms_err_p = std::numeric_limits<double>::quiet_NaN();
  f.peak_err_p = 1e300;
  f.track_p_final = 0.125;
  f.reconverge_s = {-1.0, 2.5};
  f.detect_s = {0.19};
  f.delivery_expected = 0.7;
  r.figures = f;
  r.failed = {"final_err_p inf > 1", ""};
  r.error = "";
  bpe::FaultWindowMetrics m;
  m.fault = 1;
  m.kind = "partition";
  m.label = "partition [1,2|3,4] 8-10 s";
  m.until = 10.0;
  m.reconverge_s = -1.0;
  r.windows = {m};
  r.t = {0.0, 0.01, 0.02};
  r.err_p = {4.0, 3.5, 3.25};
  r.seconds = 0.5;
  return r;
}

TEST(SuiteWorkers, WireRoundTrip) {
  const RunRecord a = sample_record();
  const RunRecord b = detail::from_wire(detail::to_wire(a));
  EXPECT_EQ(b.verdict, a.verdict);
  ASSERT_TRUE(b.figures);
  EXPECT_TRUE(std::isinf(b.figures->final_err_p));
  EXPECT_TRUE(std::isnan(b.figures->rms_err_p));
  EXPECT_EQ(b.figures->peak_err_p, 1e300);
  EXPECT_EQ(b.figures->reconverge_s, a.figures->reconverge_s);
  EXPECT_EQ(b.figures->detect_s, a.figures->detect_s);
  EXPECT_FALSE(b.figures->delivery_ratio);
  EXPECT_EQ(b.figures->delivery_expected, 0.7);
  EXPECT_EQ(b.failed, a.failed);
  ASSERT_EQ(b.windows.size(), 1u);
  EXPECT_EQ(b.windows[0].fault, 1);
  EXPECT_EQ(b.windows[0].label, a.windows[0].label);
  EXPECT_EQ(b.windows[0].reconverge_s, -1.0);
  EXPECT_EQ(b.t, a.t);
  EXPECT_EQ(b.err_p, a.err_p);
  EXPECT_EQ(b.seconds, 0.5);
  EXPECT_THROW(detail::from_wire(detail::to_wire(a).substr(0, 40)), std::runtime_error);
}

TEST(SuiteWorkers, AnAbortCostsOneRun) {
  const auto dir = std::filesystem::temp_directory_path() / "bpe_test_suite_workers";
  std::filesystem::create_directories(dir);
  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < 12; ++k) todo.push_back(k);
  const auto job = [](std::size_t k) {
    if (k == 5) {
      std::fprintf(stderr, "run 5 breaks an invariant\n");
      std::abort();
    }
    if (k == 7) std::exit(3);
    RunRecord r;
    r.verdict = Verdict::kPass;
    r.seconds = static_cast<double>(k);
    r.t = {static_cast<double>(k)};
    return r;
  };
  const auto log = [&](std::size_t k) { return (dir / ("run" + std::to_string(k) + ".log")).string(); };
  std::map<std::size_t, RunRecord> got;
  detail::run_in_workers(todo, 3, job, log, [&](std::size_t k, RunRecord&& r) {
    EXPECT_EQ(got.count(k), 0u) << "run " << k << " reported twice";
    got[k] = std::move(r);
  });
  ASSERT_EQ(got.size(), 12u);
  for (std::size_t k = 0; k < 12; ++k) {
    if (k == 5 || k == 7) continue;
    EXPECT_EQ(got[k].verdict, Verdict::kPass) << k;
    EXPECT_EQ(got[k].seconds, static_cast<double>(k));
    EXPECT_FALSE(std::filesystem::exists(log(k))) << "an empty log is removed";
  }
  EXPECT_EQ(got[5].verdict, Verdict::kError);
  EXPECT_NE(got[5].error.find("SIGABRT"), std::string::npos) << got[5].error;
  EXPECT_NE(got[5].error.find("run 5 breaks an invariant"), std::string::npos) << got[5].error;
  EXPECT_EQ(got[7].verdict, Verdict::kError);
  EXPECT_NE(got[7].error.find("exited 3"), std::string::npos) << got[7].error;
  std::filesystem::remove_all(dir);
}

}  // namespace

// RunClock (dds/program.hpp) on a wall clock the test moves: the earliest-origin rule, and what a
// process with a `clock` fault sees (deploy/README.md, "Clock faults"): a constant offset from
// before the first clock sample is absorbed; a fast clock (positive drift) runs ahead; a slow one
// is pulled back by every clock sample; an offset that starts mid-run shows if positive and is
// absorbed if negative, and the window's end steps the local clock back.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bpe/dds/program.hpp"

namespace bpe::dds {
namespace {

double g_wall = 0.0;
double test_wall() { return g_wall; }

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kH = 0.01;        // one clock sample per tick
constexpr double kLatency = 1e-4;  // each sample arrives this long after it was sent

/// The world starts at wall 100; samples of t = k h arrive at 100 + k h + latency, up to t_end.
void run_world(RunClock& c, double t_from, double t_end) {
  for (long k = std::lround(t_from / kH); k <= std::lround(t_end / kH); ++k) {
    const double t = static_cast<double>(k) * kH;
    g_wall = 100.0 + t + kLatency;
    c.observe(t);
  }
}

/// Wall clock at true scenario time t (as the samples define it).
void at(double t) { g_wall = 100.0 + t + kLatency; }

TEST(RunClock, WithoutFaultsFollowsTheEarliestOrigin) {
  RunClock c({}, &test_wall);
  EXPECT_FALSE(c.started());
  g_wall = 100.5;  // a late first sample
  c.observe(0.0);
  at(1.0);
  EXPECT_NEAR(c.now(), 1.0 + kLatency - 0.5, 1e-9);  // behind by how late it came
  run_world(c, 1.0, 2.0);  // prompt ones correct it
  EXPECT_NEAR(c.now(), 2.0, 1e-9);
  g_wall += 0.3;
  c.observe(1.0);  // a late one never sets it back
  EXPECT_NEAR(c.now(), 2.3, 1e-9);
  EXPECT_NEAR(c.true_now(), c.now(), 1e-12);
}

TEST(RunClock, ConstantOffsetFromTheStartIsAbsorbed) {
  for (double offset : {0.5, -0.5}) {
    RunClock c({{0.0, kInf, offset, 0.0}}, &test_wall);
    run_world(c, 0.0, 3.0);
    EXPECT_NEAR(c.now(), 3.0, 1e-9) << offset;
    EXPECT_EQ(c.active_faults(), 1);
  }
}

TEST(RunClock, FastClockRunsAheadSlowClockIsPulledBack) {
  // +1000 ppm from t = 0: ahead by 1e-3 x the time since the first sample.
  RunClock fast({{0.0, kInf, 0.0, 1000.0}}, &test_wall);
  run_world(fast, 0.0, 5.0);
  EXPECT_NEAR(fast.now() - fast.true_now(), 5e-3, 1e-6);
  // -1000 ppm: every sample gives an earlier origin, which the clock keeps: behind by at most
  // the drift over one sample interval.
  RunClock slow({{0.0, kInf, 0.0, -1000.0}}, &test_wall);
  run_world(slow, 0.0, 5.0);
  EXPECT_LE(std::abs(slow.now() - slow.true_now()), 1e-3 * kH + 1e-9);
}

TEST(RunClock, PositiveOffsetMidRunShowsAndIsTakenBackAtTheWindowsEnd) {
  RunClock c({{2.0, 4.0, 0.25, 0.0}}, &test_wall);
  run_world(c, 0.0, 1.99);
  EXPECT_NEAR(c.now(), 1.99, 1e-9);
  EXPECT_EQ(c.active_faults(), 0);
  run_world(c, 2.0, 3.0);  // samples in the window give later origins: kept the earlier one
  EXPECT_EQ(c.active_faults(), 1);
  EXPECT_NEAR(c.now() - c.true_now(), 0.25, 1e-9);
  run_world(c, 3.01, 4.5);  // after the window: back to the true time (a step back of 0.25 s)
  EXPECT_EQ(c.active_faults(), 0);
  EXPECT_NEAR(c.now(), c.true_now(), 1e-9);
}

TEST(RunClock, NegativeOffsetMidRunIsAbsorbedThenLeavesTheClockAhead) {
  RunClock c({{2.0, 4.0, -0.25, 0.0}}, &test_wall);
  run_world(c, 0.0, 2.0);  // the first sample in the window lowers the origin by 0.25 s
  EXPECT_NEAR(c.now(), c.true_now(), 1e-9);
  run_world(c, 2.01, 3.99);
  EXPECT_NEAR(c.now(), c.true_now(), 1e-9);
  // The window ends: the local clock steps forward 0.25 s and the kept origin keeps it there for
  // the rest of the run.
  run_world(c, 4.0, 6.0);
  EXPECT_NEAR(c.now() - c.true_now(), 0.25, 1e-9);
}

}  // namespace
}  // namespace bpe::dds

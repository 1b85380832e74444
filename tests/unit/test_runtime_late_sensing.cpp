// Late bearings (emulated sensing latency): an edge observer that gets each bearing late, through
// its EdgeHistory, holds exactly what it would hold had every bearing that has arrived come on
// time (lem:estimator_ij, sampled: the correction belongs to the measurement instant); and on the
// paper's three runs, 30-50 ms of sensing latency costs little (the central estimator replays
// its ticks too; the decentralized leader moves a late fix by its own estimated displacement),
// where using late samples as current was 50-350x worse on the decentralized runs.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bpe/core/edge_observer.hpp"
#include "bpe/runtime/simulator.hpp"
#include "compare.hpp"
#include "edge_history.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

constexpr double kH = 0.01;
constexpr int kTicks = 120;

using Observer = EdgeObserver<3>;

// A bearing that turns about the z axis and nods in z: persistently exciting.
Eigen::Vector3d bearing_at(std::int64_t k) {
  const double t = static_cast<double>(k) * kH;
  return Eigen::Vector3d(std::cos(2.0 * t), std::sin(2.0 * t), 0.3 * std::sin(5.0 * t))
      .normalized();
}

Eigen::Vector3d ubar_at(std::int64_t k) {
  return Eigen::Vector3d(0.1 * std::sin(0.5 * static_cast<double>(k) * kH), 0.0, -0.05);
}

Observer make_observer() {
  RiccatiGains gains;
  gains.kappa = 10.0;
  gains.m0 = 100.0;
  gains.q = 10.0;
  gains.s = 0.01;
  return Observer(3, gains, Eigen::Vector3d(1.0, -2.0, 0.5), Eigen::Vector3d::Zero());
}

// The on-time observer after tick k, every bearing measured at a tick in `used` applied.
Observer on_time(std::int64_t k, const std::map<std::int64_t, bool>& used) {
  Observer eo = make_observer();
  for (std::int64_t j = 0; j <= k; ++j) {
    if (j > 0) eo.predict(kH, ubar_at(j));
    const auto it = used.find(j);
    if (it != used.end() && it->second) eo.correct(bearing_at(j), kH);
  }
  return eo;
}

// Delivery lag (ticks) of the bearing measured at tick s: 0 to 4, not monotone, so bearings
// also arrive out of order.
std::int64_t lag_of(std::int64_t s) { return (s * 7) % 5; }

TEST(EdgeHistory, LateBearingsLeaveTheStateOfOnTimeCorrections) {
  Observer eo = make_observer();
  detail::EdgeHistory<3> hist(8);
  std::map<std::int64_t, std::vector<std::int64_t>> due;  // delivery tick -> measurement ticks
  for (std::int64_t s = 0; s < kTicks; ++s) due[s + lag_of(s)].push_back(s);
  std::map<std::int64_t, bool> arrived;
  for (std::int64_t k = 0; k < kTicks; ++k) {
    if (k > 0) eo.predict(kH, ubar_at(k));
    hist.record(k, k > 0 ? kH : 0.0, ubar_at(k), eo);
    std::vector<std::int64_t> now = due[k];
    std::sort(now.rbegin(), now.rend());  // newest first
    for (std::int64_t s : now) {
      hist.correct(s, bearing_at(s), kH, eo);
      arrived[s] = true;
    }
    const Observer ref = on_time(k, arrived);
    ASSERT_TRUE(test::CompareMatrices(eo.x(), ref.x(), 1e-9)) << "tick " << k;
    ASSERT_TRUE(test::CompareMatrices(eo.M(), ref.M(), 1e-9)) << "tick " << k;
  }
}

TEST(EdgeHistory, OffCorrectsAtOnceAndTooOldBearingsCorrectTheCurrentState) {
  Observer a = make_observer(), b = make_observer();
  detail::EdgeHistory<3> off;  // depth 0
  EXPECT_FALSE(off.enabled());
  off.correct(0, bearing_at(0), kH, a);
  b.correct(bearing_at(0), kH);
  EXPECT_TRUE(test::CompareMatrices(a.x(), b.x(), 0.0));

  detail::EdgeHistory<3> short_hist(2);
  Observer c = make_observer(), d = make_observer();
  for (std::int64_t k = 0; k < 5; ++k) {
    if (k > 0) {
      c.predict(kH, ubar_at(k));
      d.predict(kH, ubar_at(k));
    }
    short_hist.record(k, k > 0 ? kH : 0.0, ubar_at(k), c);
  }
  EXPECT_EQ(short_hist.size(), 2u);
  short_hist.correct(0, bearing_at(0), kH, c);  // tick 0 is gone: applied now
  d.correct(bearing_at(0), kH);
  EXPECT_TRUE(test::CompareMatrices(c.x(), d.x(), 0.0));
}

TEST(EdgeHistory, ASecondBearingForATickIsIgnored) {
  Observer a = make_observer(), b = make_observer();
  detail::EdgeHistory<3> hist(4);
  hist.record(0, 0.0, ubar_at(0), a);
  hist.correct(0, bearing_at(0), kH, a);
  hist.correct(0, bearing_at(7), kH, a);
  b.correct(bearing_at(0), kH);
  EXPECT_TRUE(test::CompareMatrices(a.x(), b.x(), 0.0));
  EXPECT_TRUE(test::CompareMatrices(a.M(), b.M(), 0.0));
}

// RMS err_p over the last 2 s of 10 s at 100 Hz, noise off, with the given sensing latency.
double rms_with_sensing_latency(const std::string& name, double latency, double jitter) {
  Scenario s = test::shipped_scenario(name);
  s.time_model = TimeModel::kSampled;
  s.rate_hz = 100.0;
  s.noise_on = false;
  s.duration = 10.0;
  s.network.sensing.latency = latency;
  s.network.sensing.jitter = jitter;
  return test::rms_from(simulate(s).rows, &Row::err_p, 8.0);
}

class LateSensing : public ::testing::TestWithParam<std::string> {};

TEST_P(LateSensing, ThirtyToFiftyMillisecondsOfSensingLatencyCostAtMostTwofold) {
  const double on_time = rms_with_sensing_latency(GetParam(), 0.0, 0.0);
  const double late = rms_with_sensing_latency(GetParam(), 0.03, 0.02);
  std::printf("%s: rms err_p on time %.5g, 30-50 ms late %.5g, ratio %.3f\n", GetParam().c_str(),
              on_time, late, late / on_time);
  EXPECT_LE(late, 2.0 * on_time) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(SecSim, LateSensing,
                         ::testing::Values("paper-centralized", "paper-decentralized",
                                           "paper-closed-loop"),
                         [](const auto& info) { return test::test_name(info.param); });

}  // namespace
}  // namespace bpe

// Same inputs -> bit-identical timeseries.csv, in both time models, with noise, latency, jitter
// and loss; and the seed really drives every random decision.

#include <gtest/gtest.h>

#include "bpe/report/report.hpp"
#include "bpe/runtime/simulator.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

std::string csv_of(const Scenario& s) { return report::timeseries_csv(simulate(s).rows, s.n()); }

TEST(SimDeterminism, SampledLossyNoisyRunIsBitIdenticalAndSeedDriven) {
  Scenario s = test::shipped_scenario("paper-closed-loop-lossy");
  s.duration = 5.0;
  const std::string a = csv_of(s);
  const std::string b = csv_of(s);
  EXPECT_EQ(a, b);
  s.seed += 1;
  EXPECT_NE(a, csv_of(s));
}

TEST(SimDeterminism, ContinuousNoisyRunIsBitIdentical) {
  Scenario s = test::shipped_scenario("paper-decentralized");
  s.time_model = TimeModel::kContinuous;
  s.duration = 3.0;
  const std::string a = csv_of(s);
  EXPECT_EQ(a, csv_of(s));
  s.seed += 1;
  EXPECT_NE(a, csv_of(s));
}

TEST(SimDeterminism, CentralizedSampledRunIsBitIdentical) {
  Scenario s = test::shipped_scenario("paper-centralized");
  s.duration = 3.0;
  s.network.neighbor = {0.02, 0.01, 0.1};
  EXPECT_EQ(csv_of(s), csv_of(s));
}

}  // namespace
}  // namespace bpe

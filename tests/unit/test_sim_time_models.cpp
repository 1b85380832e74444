// The sampled model against the continuous reference on the three runs of sec:sim, noise off:
// RMS of err_p over the last 2 s of a 10 s run. The sampled model (continuous-discrete observers,
// one-sample-late neighbour data, zero-order-hold inputs) may not be much worse than the
// reference: within 1.25x at 50 Hz and 2x at 20 Hz. Being better is allowed (its corrections
// are a contraction for every h and converge faster on some modes); the ratios are printed.
//
// The closed loop at 20 Hz is held to the 1.5x of the late-neighbour-data target: it measured
// 2.22 before neighbour estimates were replayed at their stamp tick (one sample = 50 ms of
// neighbour delay) and 0.82 with replay. At 1 kHz the check is two-sided: every paper scenario's
// sampled RMS within 3% of the continuous one, so that the sampled observers are the paper's
// observers and not only better ones (measured 0.982 .. 0.997). These are regression guards; the
// figures against the targets come from bpe-bench-fidelity (docs/math.md).

#include <gtest/gtest.h>

#include <cstdio>

#include "bpe/runtime/simulator.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

constexpr double kWindowStart = 8.0;  // last 2 s of 10 s

double rms_err_p(Scenario s, TimeModel model, double rate) {
  s.time_model = model;
  s.rate_hz = rate;
  s.noise_on = false;
  s.duration = 10.0;
  return test::rms_from(simulate(s).rows, &Row::err_p, kWindowStart);
}

struct Target {
  double rate_hz;
  double max_ratio;
};
constexpr double kClosedLoop20Hz = 1.5;  // the late-neighbour-data target (issue: 2x)

class SampledVsContinuous : public ::testing::TestWithParam<std::string> {};

TEST_P(SampledVsContinuous, SampledErrorWithinTargetOfContinuous) {
  const Scenario s = test::shipped_scenario(GetParam());
  for (const Target target : {Target{50.0, 1.25}, Target{20.0, 2.0}}) {
    const double sampled = rms_err_p(s, TimeModel::kSampled, target.rate_hz);
    const double continuous = rms_err_p(s, TimeModel::kContinuous, target.rate_hz);
    const double ratio = sampled / continuous;
    const bool closed_20 = GetParam() == "paper-closed-loop" && target.rate_hz == 20.0;
    const double bound = closed_20 ? kClosedLoop20Hz : target.max_ratio;
    std::printf("%s at %g Hz: rms err_p sampled %.5g, continuous %.5g, ratio %.3f (target <= %g)\n",
                GetParam().c_str(), target.rate_hz, sampled, continuous, ratio, bound);
    EXPECT_LE(ratio, bound) << GetParam() << " at " << target.rate_hz << " Hz (regression guard)";
  }
}

TEST_P(SampledVsContinuous, At1kHzWithinThreePercentBothWaysRegressionGuard) {
  const Scenario s = test::shipped_scenario(GetParam());
  const double sampled = rms_err_p(s, TimeModel::kSampled, 1000.0);
  const double continuous = rms_err_p(s, TimeModel::kContinuous, 1000.0);
  const double ratio = sampled / continuous;
  std::printf("%s at 1 kHz: rms err_p sampled %.5g, continuous %.5g, ratio %.4f (0.97 .. 1.03)\n",
              GetParam().c_str(), sampled, continuous, ratio);
  EXPECT_GE(ratio, 0.97) << GetParam() << ": regression guard (sampled better than the paper's)";
  EXPECT_LE(ratio, 1.03) << GetParam() << ": regression guard";
}

INSTANTIATE_TEST_SUITE_P(SecSim, SampledVsContinuous,
                         ::testing::Values("paper-centralized", "paper-decentralized",
                                           "paper-closed-loop"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return test::test_name(info.param);
                         });

}  // namespace
}  // namespace bpe

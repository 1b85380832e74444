// The three runs of sec:sim converge in both time models, with and without bearing noise:
// thm:centralize (Fig. 2), TH-dec with lem:estimator_ij (Fig. 3), and the observer-based
// tracking controller eq:control (Fig. 4).

#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "bpe/runtime/simulator.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

// "Well below": the RMS over the last 20% of a 10 s run is under a tenth of the initial error.
constexpr double kConvergedFraction = 0.1;

// |p^(0) - p(0)| and |v^(0) - v(0)| from the scenario itself (not from the simulator's rows).
std::pair<double, double> initial_errors(const Scenario& s) {
  double ep = 0.0, ev = 0.0;
  for (int i = 0; i < s.n(); ++i) {
    const AgentSpec& a = s.agents[i];
    const Vec p0 = s.motion == MotionKind::kPrescribed ? a.trajectory.position(0.0) : a.p0;
    const Vec v0 = s.motion == MotionKind::kPrescribed ? a.trajectory.velocity(0.0) : a.v0;
    ep += (a.p_hat0 - p0).squaredNorm();
    ev += (a.v_hat0 - v0).squaredNorm();
  }
  return {std::sqrt(ep), std::sqrt(ev)};
}

using Param = std::tuple<std::string, TimeModel, bool>;

class PaperRunConverges : public ::testing::TestWithParam<Param> {};

TEST_P(PaperRunConverges, FinalErrorsWellBelowInitial) {
  const auto& [name, model, noise] = GetParam();
  Scenario s = test::shipped_scenario(name);
  s.time_model = model;
  s.noise_on = noise;
  const auto [ep0, ev0] = initial_errors(s);
  ASSERT_GT(ep0, 1.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.rows.size(), r.ticks);
  const MetricSummary& err_p = r.summary.metrics[0];
  const MetricSummary& err_v = r.summary.metrics[1];
  EXPECT_LT(err_p.rms_last20, kConvergedFraction * ep0) << "initial " << ep0;
  EXPECT_LT(err_v.rms_last20, kConvergedFraction * ev0) << "initial " << ev0;
  if (s.motion == MotionKind::kControlled) {
    const MetricSummary& track_p = r.summary.metrics[2];
    const MetricSummary& track_v = r.summary.metrics[3];
    EXPECT_LT(track_p.rms_last20, kConvergedFraction * track_p.initial);
    EXPECT_LT(track_v.rms_last20, kConvergedFraction * track_v.initial);
  } else {
    EXPECT_EQ(r.summary.metrics[2].max, 0.0);  // observer-only: no tracking error column
  }
  std::printf("%s %s noise %s: err_p %.3g -> rms %.3g, err_v %.3g -> rms %.3g\n", name.c_str(),
              model == TimeModel::kSampled ? "sampled" : "continuous", noise ? "on" : "off", ep0,
              err_p.rms_last20, ev0, err_v.rms_last20);
}

INSTANTIATE_TEST_SUITE_P(
    SecSim, PaperRunConverges,
    ::testing::Combine(::testing::Values("paper-centralized", "paper-decentralized",
                                         "paper-closed-loop"),
                       ::testing::Values(TimeModel::kSampled, TimeModel::kContinuous),
                       ::testing::Bool()),
    [](const ::testing::TestParamInfo<Param>& info) {
      return test::test_name(std::get<0>(info.param)) +
             (std::get<1>(info.param) == TimeModel::kSampled ? "_sampled" : "_continuous") +
             (std::get<2>(info.param) ? "_noise" : "_exact");
    });

}  // namespace
}  // namespace bpe

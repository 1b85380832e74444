// Dormand-Prince 5(4): order, error control, stiff start, landing on t1, determinism, underflow.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "bpe/core/integrator.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::CompareMatrices;
using test::kCrossCheckTolerance;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Order 5: halving the step divides the global error by 2^5; allow half an order either way.
constexpr double kOrderSlack = 0.5;

// Tolerances so loose that every step is accepted: started at max_step, the integrator then
// steps at exactly max_step, a fixed-step 5th-order Runge-Kutta method.
IntegratorOptions fixed_step(double h) {
  IntegratorOptions opt;
  opt.rel_tol = 1e6;
  opt.abs_tol = 1e6;
  opt.max_step = h;
  opt.min_step = 1e-3 * h;
  return opt;
}

double decay_error(double h) {
  const OdeFunction f = [](double, const Vec& y, Vec& dy) { dy = -y; };
  Vec y = Vec::Ones(1);
  double step = h;
  IntegratorStats stats;
  integrate_dopri5(f, 0.0, 1.0, y, step, fixed_step(h), &stats);
  EXPECT_EQ(stats.steps, std::lround(1.0 / h));
  return std::abs(y(0) - std::exp(-1.0));
}

double oscillator_error(int steps_per_period) {
  // y'' = -y as (x, v): one period brings (1, 0) back to itself.
  const OdeFunction f = [](double, const Vec& y, Vec& dy) {
    dy.resize(2);
    dy << y(1), -y(0);
  };
  Vec y(2);
  y << 1.0, 0.0;
  double step = kTwoPi / steps_per_period;
  IntegratorStats stats;
  integrate_dopri5(f, 0.0, kTwoPi, y, step, fixed_step(step), &stats);
  EXPECT_EQ(stats.steps, steps_per_period);
  return (y - Vec::Unit(2, 0)).norm();
}

TEST(Dopri5, FifthOrderOnExponentialDecay) {
  // y' = -y: global error O(h^5).
  for (double h : {0.2, 0.1}) {
    const double order = std::log2(decay_error(h) / decay_error(h / 2));
    EXPECT_NEAR(order, 5.0, kOrderSlack) << "h = " << h;
  }
}

TEST(Dopri5, FifthOrderOnHarmonicOscillator) {
  for (int n : {16, 32}) {
    const double order = std::log2(oscillator_error(n) / oscillator_error(2 * n));
    EXPECT_NEAR(order, 5.0, kOrderSlack) << n << " steps per period";
  }
}

TEST(Dopri5, ErrorControlMeetsTolerance) {
  // Adaptive: the global error over several periods stays of the order of the tolerance.
  const OdeFunction f = [](double, const Vec& y, Vec& dy) {
    dy.resize(2);
    dy << y(1), -y(0);
  };
  for (double tol : {1e-6, 1e-9}) {
    IntegratorOptions opt;
    opt.rel_tol = tol;
    opt.abs_tol = tol;
    opt.max_step = 1.0;
    Vec y(2);
    y << 1.0, 0.0;
    double h = 0.0;
    integrate_dopri5(f, 0.0, 3 * kTwoPi, y, h, opt);
    EXPECT_LT((y - Vec::Unit(2, 0)).norm(), 100 * tol) << tol;
  }
}

TEST(Dopri5, StiffRelaxationIsStableAndLandsOnT1) {
  // y' = -lambda (y - cos t), lambda = 1e4: the edge observers' stiffness at start. Error control
  // keeps the explicit method inside its stability region; no evaluation is past t1, the last is
  // at t1 exactly.
  const double lambda = 1e4;
  double t_max = -1.0;
  const OdeFunction f = [&](double t, const Vec& y, Vec& dy) {
    t_max = std::max(t_max, t);
    dy = -lambda * (y.array() - std::cos(t)).matrix();
  };
  IntegratorOptions opt;
  opt.rel_tol = 1e-8;
  opt.abs_tol = 1e-10;
  opt.max_step = 0.1;
  Vec y = Vec::Zero(1);
  double h = 0.0;
  IntegratorStats stats;
  const double t1 = 1.0;
  integrate_dopri5(f, 0.0, t1, y, h, opt, &stats);
  EXPECT_EQ(t_max, t1);
  // Exact: y = (l^2 cos t + l sin t) / (l^2 + 1) - l^2 / (l^2 + 1) e^{-l t}.
  const double l2 = lambda * lambda;
  const double exact = (l2 * std::cos(t1) + lambda * std::sin(t1)) / (l2 + 1.0);
  ASSERT_TRUE(std::isfinite(y(0)));
  EXPECT_NEAR(y(0), exact, 1e-6);
  // Stable steps (h lambda ~ 3) and few rejections: the PI controller does not chatter.
  EXPECT_LT(stats.rejected, stats.steps / 4);
  EXPECT_GT(h, 0.0);
}

TEST(Dopri5, CarriedStepKeepsOutputIntervalsCheap) {
  // Integrating in output intervals with h carried from one call to the next takes about as many
  // steps as one call over the whole span (at most one extra per landing).
  const OdeFunction f = [](double t, const Vec& y, Vec& dy) {
    dy.resize(2);
    dy << y(1), -y(0) + std::sin(3.0 * t);
  };
  IntegratorOptions opt;
  opt.rel_tol = 1e-9;
  opt.abs_tol = 1e-12;
  opt.max_step = 1.0;
  const int intervals = 50;
  const double T = 5.0;

  Vec y_one = Vec::Unit(2, 0);
  double h_one = 0.0;
  IntegratorStats one;
  integrate_dopri5(f, 0.0, T, y_one, h_one, opt, &one);

  Vec y_many = Vec::Unit(2, 0);
  double h_many = 0.0;
  IntegratorStats many;
  for (int k = 0; k < intervals; ++k) {
    integrate_dopri5(f, T * k / intervals, T * (k + 1) / intervals, y_many, h_many, opt, &many);
  }
  EXPECT_TRUE(CompareMatrices(y_many, y_one, kCrossCheckTolerance));
  EXPECT_LE(many.steps, one.steps + intervals);
}

TEST(Dopri5, IsDeterministic) {
  const OdeFunction f = [](double t, const Vec& y, Vec& dy) {
    dy = -50.0 * (y.array() - std::sin(t)).matrix() + 0.1 * y.reverse();
  };
  IntegratorOptions opt;
  auto run = [&] {
    Vec y = Vec::LinSpaced(5, -1.0, 1.0);
    double h = 0.0;
    for (int k = 0; k < 10; ++k) integrate_dopri5(f, 0.1 * k, 0.1 * (k + 1), y, h, opt);
    return y;
  };
  const Vec a = run(), b = run();
  for (Eigen::Index i = 0; i < a.size(); ++i) EXPECT_EQ(a(i), b(i));  // bit for bit
}

TEST(Dopri5, ThrowsWhenTheStepUnderflows) {
  // y' = y^2, y(0) = 1 blows up at t = 1: the step size collapses before t1 = 2.
  const OdeFunction f = [](double, const Vec& y, Vec& dy) { dy = y.array().square().matrix(); };
  Vec y = Vec::Ones(1);
  double h = 0.0;
  EXPECT_THROW(integrate_dopri5(f, 0.0, 2.0, y, h, IntegratorOptions{}), std::runtime_error);
}

}  // namespace
}  // namespace bpe

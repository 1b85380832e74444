// Closed-form trajectories: exact derivatives, the term kinds, validation of file-given terms.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "bpe/core/trajectory.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::CompareMatrices;
using test::kCrossCheckTolerance;
using test::kTightTolerance;

// Central differences: truncation kFdStep^2 |f'''| / 6 <= ~1e-7 for these terms (omega <= 2 pi),
// rounding ~1e-16 |f| / kFdStep ~ 1e-10.
constexpr double kFdStep = 1e-5;

template <int D>
struct Dim {
  static constexpr int d = D;
};
using Dims = ::testing::Types<Dim<2>, Dim<3>>;

Vec ramp(int d, double scale) {
  Vec v(d);
  for (int c = 0; c < d; ++c) v(c) = scale * (c + 1.0) * (c % 2 == 0 ? 1.0 : -0.5);
  return v;
}

// One term of every kind, summed: the way a scenario writes p1 of sec:sim and more.
std::vector<TrajectoryTerm> every_kind(int d) {
  TrajectoryTerm constant;
  constant.kind = TrajectoryTerm::Kind::kConstant;
  constant.value = ramp(d, 1.5);

  TrajectoryTerm sinusoid;
  sinusoid.kind = TrajectoryTerm::Kind::kSinusoid;
  sinusoid.amplitude = ramp(d, 0.7);
  sinusoid.omega = 2.0 * std::numbers::pi;
  sinusoid.phase = 0.3;

  TrajectoryTerm circle;
  circle.kind = TrajectoryTerm::Kind::kCircle;
  circle.center = ramp(d, -0.2);
  circle.radius = 1.3;
  circle.omega = 0.8;
  circle.phase = -1.1;
  circle.axis1 = Vec::Zero(d);
  circle.axis2 = Vec::Zero(d);
  circle.axis1(0) = std::cos(0.4);
  circle.axis1(1) = std::sin(0.4);
  circle.axis2(0) = -std::sin(0.4);
  circle.axis2(1) = std::cos(0.4);

  TrajectoryTerm poly;
  poly.kind = TrajectoryTerm::Kind::kPolynomial;
  poly.coeffs = {ramp(d, 0.1), ramp(d, -0.4), ramp(d, 0.25), ramp(d, 0.05)};
  return {constant, sinusoid, circle, poly};
}

template <class T>
class TrajectoryTest : public ::testing::Test {};
TYPED_TEST_SUITE(TrajectoryTest, Dims);

TYPED_TEST(TrajectoryTest, DerivativesMatchCentralDifferences) {
  // velocity = d/dt position and acceleration = d/dt velocity, term by term and summed.
  constexpr int d = TypeParam::d;
  const auto terms = every_kind(d);
  std::vector<Trajectory> cases;
  for (const TrajectoryTerm& term : terms) cases.emplace_back(d, std::vector<TrajectoryTerm>{term});
  cases.emplace_back(d, terms);
  for (const Trajectory& traj : cases) {
    for (double t : {0.0, 0.37, 1.9, 4.2}) {
      const Vec fd_v = (traj.position(t + kFdStep) - traj.position(t - kFdStep)) / (2 * kFdStep);
      const Vec fd_a = (traj.velocity(t + kFdStep) - traj.velocity(t - kFdStep)) / (2 * kFdStep);
      EXPECT_TRUE(CompareMatrices(traj.velocity(t), fd_v, kCrossCheckTolerance)) << t;
      EXPECT_TRUE(CompareMatrices(traj.acceleration(t), fd_a, kCrossCheckTolerance)) << t;
    }
  }
}

TYPED_TEST(TrajectoryTest, EvaluateIntoStorageEqualsTheDerivativesAndChecksItsArguments) {
  constexpr int d = TypeParam::d;
  const Trajectory all(d, every_kind(d));
  const double t = 1.7;
  Vec out(d);
  all.evaluate(t, 0, out);
  EXPECT_EQ(out, all.position(t));
  all.evaluate(t, 1, out);
  EXPECT_EQ(out, all.velocity(t));
  all.evaluate(t, 2, out);
  EXPECT_EQ(out, all.acceleration(t));
  Vec wrong(d + 1);
  EXPECT_THROW(all.evaluate(t, 0, wrong), std::invalid_argument);
  EXPECT_THROW(all.evaluate(t, 3, out), std::invalid_argument);
}

TYPED_TEST(TrajectoryTest, SumIsTheSumOfItsTerms) {
  constexpr int d = TypeParam::d;
  const auto terms = every_kind(d);
  const Trajectory all(d, terms);
  const double t = 2.3;
  Vec p = Vec::Zero(d), v = Vec::Zero(d), a = Vec::Zero(d);
  for (const TrajectoryTerm& term : terms) {
    const Trajectory one(d, {term});
    p += one.position(t);
    v += one.velocity(t);
    a += one.acceleration(t);
  }
  EXPECT_TRUE(CompareMatrices(all.position(t), p, kTightTolerance));
  EXPECT_TRUE(CompareMatrices(all.velocity(t), v, kTightTolerance));
  EXPECT_TRUE(CompareMatrices(all.acceleration(t), a, kTightTolerance));
}

TYPED_TEST(TrajectoryTest, CircleKeepsItsRadiusAndSpeed) {
  // |p - c| = R, |v| = R |omega|, a = -omega^2 (p - c): uniform circular motion.
  constexpr int d = TypeParam::d;
  const TrajectoryTerm circle = every_kind(d)[2];
  const Trajectory traj(d, {circle});
  for (double t : {0.0, 1.0, 2.5, 7.0}) {
    const Vec rel = traj.position(t) - circle.center;
    EXPECT_NEAR(rel.norm(), circle.radius, kTightTolerance);
    EXPECT_NEAR(traj.velocity(t).norm(), circle.radius * circle.omega, kTightTolerance);
    EXPECT_TRUE(
        CompareMatrices(traj.acceleration(t), -circle.omega * circle.omega * rel, kTightTolerance));
  }
}

TYPED_TEST(TrajectoryTest, ConstantHasNoMotionAndEmptyIsZero) {
  constexpr int d = TypeParam::d;
  const Vec c = ramp(d, 2.0);
  const Trajectory traj = Trajectory::constant(c);
  EXPECT_EQ(traj.dim(), d);
  EXPECT_TRUE(CompareMatrices(traj.position(3.0), c, kTightTolerance));
  EXPECT_TRUE(CompareMatrices(traj.velocity(3.0), Vec::Zero(d), kTightTolerance));
  EXPECT_TRUE(CompareMatrices(traj.acceleration(3.0), Vec::Zero(d), kTightTolerance));
  EXPECT_TRUE(CompareMatrices(Trajectory(d).position(1.0), Vec::Zero(d), kTightTolerance));
}

TYPED_TEST(TrajectoryTest, PolynomialDerivativesAtZeroAreItsCoefficients) {
  // p(0) = c0, p'(0) = c1, p''(0) = 2 c2.
  constexpr int d = TypeParam::d;
  const TrajectoryTerm poly = every_kind(d)[3];
  const Trajectory traj(d, {poly});
  EXPECT_TRUE(CompareMatrices(traj.position(0.0), poly.coeffs[0], kTightTolerance));
  EXPECT_TRUE(CompareMatrices(traj.velocity(0.0), poly.coeffs[1], kTightTolerance));
  EXPECT_TRUE(CompareMatrices(traj.acceleration(0.0), 2.0 * poly.coeffs[2], kTightTolerance));
}

TYPED_TEST(TrajectoryTest, RejectsTermsOfTheWrongShape) {
  constexpr int d = TypeParam::d;
  auto terms = every_kind(d);
  auto bad_size = terms;
  bad_size[1].amplitude = Vec::Ones(d + 1);
  EXPECT_THROW(Trajectory(d, bad_size), std::invalid_argument);
  auto bad_axes = terms;
  bad_axes[2].axis2 = bad_axes[2].axis1;  // not orthogonal
  EXPECT_THROW(Trajectory(d, bad_axes), std::invalid_argument);
  auto bad_poly = terms;
  bad_poly[3].coeffs.push_back(Vec::Ones(1));
  EXPECT_THROW(Trajectory(d, bad_poly), std::invalid_argument);
}

}  // namespace
}  // namespace bpe

// Counter-based random numbers and the bearing noise model of sec:sim.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "bpe/core/noise.hpp"
#include "bpe/core/random.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

constexpr std::uint64_t kSeed = 0x5eed;
constexpr int kNumTrials = 100000;
// Statistical checks accept 5 standard errors: with fixed seeds the draws are fixed, and a
// correct generator lands within 5 standard errors except with probability ~6e-7.
constexpr double kSigmas = 5.0;

constexpr auto kNoiseStream = static_cast<std::uint64_t>(RandomStream::kBearingNoise);

TEST(CounterRandom, IsAPureFunctionOfTheKey) {
  // Same key, same bits, whatever was drawn before (the order of calls does not matter).
  std::vector<std::uint64_t> forward(100), backward(100);
  for (int i = 0; i < 100; ++i) forward[i] = hash_u64(kSeed, 3, 17, i);
  for (int i = 99; i >= 0; --i) backward[i] = hash_u64(kSeed, 3, 17, i);
  EXPECT_EQ(forward, backward);
  EXPECT_EQ(uniform01(kSeed, 1, 2, 3), uniform01(kSeed, 1, 2, 3));
  EXPECT_EQ(standard_normal(kSeed, 1, 2, 3), standard_normal(kSeed, 1, 2, 3));
}

TEST(CounterRandom, EveryKeyWordChangesTheDraw) {
  // Neighbouring keys in any one word give distinct values (no collisions among 4 x 1000 keys).
  std::set<std::uint64_t> seen;
  for (std::uint64_t v = 0; v < 1000; ++v) {
    seen.insert(hash_u64(v, 0, 0, 0));
    seen.insert(hash_u64(kSeed, v + 1, 0, 0));
    seen.insert(hash_u64(kSeed, 0, v + 1, 0));
    seen.insert(hash_u64(kSeed, 0, 0, v + 1));
  }
  EXPECT_EQ(seen.size(), 4000U);
}

TEST(CounterRandom, UniformIsInUnitIntervalWithUniformMoments) {
  double sum = 0.0, sum2 = 0.0, lo = 1.0, hi = 0.0;
  std::vector<int> bins(10, 0);
  for (int i = 0; i < kNumTrials; ++i) {
    const double u = uniform01(kSeed, 2, 0, i);
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    ++bins[static_cast<int>(u * 10)];
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  const double N = kNumTrials;
  const double mean = sum / N, var = sum2 / N - mean * mean;
  EXPECT_NEAR(mean, 0.5, kSigmas * std::sqrt(1.0 / 12.0 / N));
  EXPECT_NEAR(var, 1.0 / 12.0, kSigmas * std::sqrt(1.0 / 180.0 / N));  // (mu_4 - sigma^4) / N
  const double p = 0.1;
  for (int b = 0; b < 10; ++b) {
    EXPECT_NEAR(bins[b], N * p, kSigmas * std::sqrt(N * p * (1 - p))) << "bin " << b;
  }
}

TEST(CounterRandom, StandardNormalHasUnitGaussianMoments) {
  double s1 = 0.0, s2 = 0.0, s4 = 0.0;
  int within_one = 0;
  for (int i = 0; i < kNumTrials; ++i) {
    const double z = standard_normal(kSeed, 3, 5, i);
    s1 += z;
    s2 += z * z;
    s4 += z * z * z * z;
    within_one += std::abs(z) < 1.0 ? 1 : 0;
  }
  const double N = kNumTrials;
  EXPECT_NEAR(s1 / N, 0.0, kSigmas / std::sqrt(N));
  EXPECT_NEAR(s2 / N, 1.0, kSigmas * std::sqrt(2.0 / N));
  EXPECT_NEAR(s4 / N, 3.0, kSigmas * std::sqrt(96.0 / N));  // Var(z^4) = 105 - 9
  const double p = std::erf(1.0 / std::sqrt(2.0));          // P(|z| < 1)
  EXPECT_NEAR(within_one / N, p, kSigmas * std::sqrt(p * (1 - p) / N));
}

TEST(CounterRandom, NormalPairIsTwoIndependentStandardNormals) {
  double s1 = 0.0, s2 = 0.0, cross = 0.0, cross_sq = 0.0;
  for (int i = 0; i < kNumTrials; ++i) {
    const NormalPair z = standard_normal_pair(kSeed, 3, 6, i);
    EXPECT_EQ(z.first, standard_normal(kSeed, 3, 6, i));
    s1 += z.second;
    s2 += z.second * z.second;
    cross += z.first * z.second;
    cross_sq += z.first * z.first * z.second * z.second;  // E = 1 only if independent
  }
  const double N = kNumTrials;
  EXPECT_NEAR(s1 / N, 0.0, kSigmas / std::sqrt(N));
  EXPECT_NEAR(s2 / N, 1.0, kSigmas * std::sqrt(2.0 / N));
  EXPECT_NEAR(cross / N, 0.0, kSigmas / std::sqrt(N));
  EXPECT_NEAR(cross_sq / N, 1.0, kSigmas * std::sqrt(8.0 / N));  // Var(z1^2 z2^2) = 9 - 1
}

TEST(CounterRandom, StreamsAndNeighbouringIndicesAreUncorrelated) {
  double cross_stream = 0.0, lag_one = 0.0;
  for (int i = 0; i < kNumTrials; ++i) {
    const double a = standard_normal(kSeed, 1, 9, i);
    cross_stream += a * standard_normal(kSeed, 2, 9, i);
    lag_one += a * standard_normal(kSeed, 1, 9, i + 1);
  }
  const double N = kNumTrials;
  EXPECT_NEAR(cross_stream / N, 0.0, kSigmas / std::sqrt(N));
  EXPECT_NEAR(lag_one / N, 0.0, kSigmas / std::sqrt(N));
}

template <int D>
struct Dim {
  static constexpr int d = D;
};
using Dims = ::testing::Types<Dim<2>, Dim<3>>;

template <class T>
class BearingNoiseTest : public ::testing::Test {
 protected:
  static Vec bearing(int d) {
    Vec g(d);
    for (int c = 0; c < d; ++c) g(c) = 1.0 + 0.5 * c;
    return g.normalized();
  }
};
TYPED_TEST_SUITE(BearingNoiseTest, Dims);

TYPED_TEST(BearingNoiseTest, ZeroSigmaReturnsTheBearingExactly) {
  constexpr int d = TypeParam::d;
  const Vec g = this->bearing(d);
  const Vec g_m = noisy_bearing(g, 0.0, kSeed, 12, 34);
  for (int c = 0; c < d; ++c) EXPECT_EQ(g_m(c), g(c));
}

TYPED_TEST(BearingNoiseTest, IsUnitAndKeyedByTickAndKey) {
  constexpr int d = TypeParam::d;
  const Vec g = this->bearing(d);
  const Vec a = noisy_bearing(g, 0.02, kSeed, 5, 7);
  EXPECT_NEAR(a.norm(), 1.0, test::kTightTolerance);
  EXPECT_TRUE(test::CompareMatrices(noisy_bearing(g, 0.02, kSeed, 5, 7), a, 0.0));
  EXPECT_FALSE(test::CompareMatrices(noisy_bearing(g, 0.02, kSeed, 6, 7), a, 0.0));
  EXPECT_FALSE(test::CompareMatrices(noisy_bearing(g, 0.02, kSeed, 5, 8), a, 0.0));
  EXPECT_FALSE(test::CompareMatrices(noisy_bearing(g, 0.02, kSeed + 1, 5, 7), a, 0.0));
}

TYPED_TEST(BearingNoiseTest, AngularDeviationMatchesSigma) {
  // sec:sim model: the perturbation sigma (w x g) (or sigma pi_g w) is Gaussian in the d-1
  // directions normal to g, so for small sigma angle^2 ~ sigma^2 chi^2_{d-1}:
  // E[angle^2] = (d-1) sigma^2 (2 sigma^2 in 3-D), and the tangent error has zero mean.
  constexpr int d = TypeParam::d;
  const double sigma = 0.02;
  const int trials = kNumTrials / 5;
  const Vec g = this->bearing(d);
  double sum_angle2 = 0.0;
  Vec tangent_sum = Vec::Zero(d);
  for (int t = 0; t < trials; ++t) {
    const Vec g_m = noisy_bearing(g, sigma, kSeed, t, 3);
    const double cos_angle = std::clamp(g_m.dot(g), -1.0, 1.0);
    const double angle = std::atan2((g_m - cos_angle * g).norm(), cos_angle);
    sum_angle2 += angle * angle;
    tangent_sum += g_m - cos_angle * g;
  }
  const double expected = (d - 1) * sigma * sigma;
  // chi^2_{d-1} has relative standard deviation sqrt(2 / (d-1)).
  const double rel_se = std::sqrt(2.0 / (d - 1) / trials);
  EXPECT_NEAR(sum_angle2 / trials / expected, 1.0, kSigmas * rel_se);
  const double se = sigma / std::sqrt(static_cast<double>(trials));
  for (int c = 0; c < d; ++c) EXPECT_NEAR(tangent_sum(c) / trials, 0.0, kSigmas * se);
}

TYPED_TEST(BearingNoiseTest, InPlaceDrawEqualsTheReturnedOne) {
  const Vec g = TestFixture::bearing(TypeParam::d);
  Vec in_place = g;
  noisy_bearing(in_place, 0.03, kSeed, 17, 5, in_place);  // as the world draws
  EXPECT_TRUE(test::CompareMatrices(in_place, noisy_bearing(g, 0.03, kSeed, 17, 5), 0.0));
}

TEST(BearingNoise, ThreeDimensionalCaseIsTheCrossProductFormOfSecSim) {
  // g_m = (I_3 + (sigma w)x) g / |.|, with (w_0, w_1) the normal pair drawn at index key * 3 and
  // w_2 the first of the pair at key * 3 + 2 of the bearing-noise stream at counter = tick: the
  // keying every process uses to draw the same noise.
  const Eigen::Vector3d g = Eigen::Vector3d(0.3, -1.0, 0.4).normalized();
  const double sigma = 0.05;
  const std::uint64_t tick = 99, key = 21;
  Eigen::Vector3d w;
  const NormalPair w01 = standard_normal_pair(kSeed, kNoiseStream, tick, key * 3);
  w << w01.first, w01.second, standard_normal(kSeed, kNoiseStream, tick, key * 3 + 2);
  Eigen::Matrix3d w_cross;
  w_cross << 0, -w(2), w(1), w(2), 0, -w(0), -w(1), w(0), 0;
  const Eigen::Vector3d expected =
      ((Eigen::Matrix3d::Identity() + sigma * w_cross) * g).normalized();
  EXPECT_TRUE(test::CompareMatrices(noisy_bearing(g, sigma, kSeed, tick, key), expected,
                                    test::kTightTolerance));
}

}  // namespace
}  // namespace bpe

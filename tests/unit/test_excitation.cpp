// Persistence of excitation of a bearing (def:pe) and of a formation (DefBPE, eq:pe_LB).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "bpe/core/excitation.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/core/random.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::kCrossCheckTolerance;
using test::kLooseTolerance;

constexpr double kPi = std::numbers::pi;
constexpr std::uint64_t kSeed = 777;

template <int D>
struct Dim {
  static constexpr int d = D;
};
using Dims = ::testing::Types<Dim<2>, Dim<3>>;

double min_eigenvalue(const Mat& A) {
  return Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

// y(t) rotating at omega in the plane of the first two axes of R^d.
std::vector<Vec> rotating_bearing(int d, double omega, double dt, int num_samples) {
  std::vector<Vec> y(num_samples, Vec::Zero(d));
  for (int s = 0; s < num_samples; ++s) {
    y[s](0) = std::cos(omega * s * dt);
    y[s](1) = std::sin(omega * s * dt);
  }
  return y;
}

// Brute force of def:pe, independent of the library's running sums: every window's trapezoidal
// mean of pi_y, formed from scratch.
double brute_force_pe_level(const std::vector<Vec>& y, int w) {
  double level = 1.0;
  for (std::size_t s = 0; s + w < y.size(); ++s) {
    const int d = static_cast<int>(y[0].size());
    Mat mean = Mat::Zero(d, d);
    for (int l = 0; l <= w; ++l) {
      const double weight = (l == 0 || l == w) ? 0.5 : 1.0;
      const Vec g = y[s + l].normalized();
      mean += weight * projection(g);
    }
    level = std::min(level, min_eigenvalue(mean / w));
  }
  return std::max(level, 0.0);
}

// sec:sim: p1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0], p2 = [0, r, 0], p3 = 0, p4 = [r, 0, 0].
Vec paper_positions(double t, bool moving) {
  const double r = 2.0 * std::sqrt(2.0);
  const double s = moving ? std::sin(2.0 * kPi * t) : 0.0;
  Vec p(12);
  p << r + 0.5 * r * s, r + 0.5 * r * s, 0, 0, r, 0, 0, 0, 0, r, 0, 0;
  return p;
}
Graph paper_graph() { return Graph(4, {{0, 1}, {1, 2}, {2, 3}, {0, 3}}); }

std::vector<Vec> paper_record(bool moving, double dt, int num_samples) {
  std::vector<Vec> p(num_samples);
  for (int s = 0; s < num_samples; ++s) p[s] = paper_positions(s * dt, moving);
  return p;
}

template <class T>
class PeLevelTest : public ::testing::Test {};
TYPED_TEST_SUITE(PeLevelTest, Dims);

TYPED_TEST(PeLevelTest, RotatingBearingIsPeAndConstantIsNot) {
  // def:pe: a bearing turning in a plane has windowed mean of pi_y >= mu I with mu > 0; a constant
  // one has pi_y singular (kernel y) in every window.
  constexpr int d = TypeParam::d;
  const double dt = 0.01;
  const auto rotating = rotating_bearing(d, 2.0, dt, 1001);
  EXPECT_GT(pe_level(rotating, dt, 2.0), kDefaultPeThreshold);
  const std::vector<Vec> constant(1001, Vec::Unit(d, d - 1));
  EXPECT_NEAR(pe_level(constant, dt, 2.0), 0.0, kLooseTolerance);
}

TYPED_TEST(PeLevelTest, FullTurnWindowGivesOneHalf) {
  // Over a whole turn the mean of y y^T is diag(1/2, 1/2, 0..): lambda_min of the mean of pi_y
  // is 1/2 (the trapezoidal rule is exact on a period for a trigonometric polynomial).
  constexpr int d = TypeParam::d;
  const double omega = 2.0 * kPi;  // period 1 s
  const double dt = 0.01;
  EXPECT_NEAR(pe_level(rotating_bearing(d, omega, dt, 501), dt, 1.0), 0.5, kLooseTolerance);
}

TYPED_TEST(PeLevelTest, MatchesBruteForceOverEveryWindow) {
  // The running window sums (recomputed each turn of the ring) agree with a from-scratch sum.
  constexpr int d = TypeParam::d;
  const int N = 700, w = 37;
  const double dt = 0.02;
  std::vector<Vec> y(N, Vec::Zero(d));
  for (int s = 0; s < N; ++s) {
    // A bearing that wanders and stops for a while (its PE level is set by the quiet stretch).
    const double t = s * dt;
    const double a = t < 6.0 ? 0.3 * std::sin(1.7 * t) + 0.05 * standard_normal(kSeed, 1, s, 0)
                             : 0.3 * std::sin(1.7 * 6.0);
    y[s](0) = std::cos(a);
    y[s](1) = std::sin(a);
    if (d == 3) y[s](2) = 0.2 * std::cos(0.9 * t);
  }
  const double level = pe_level(y, dt, w * dt);
  EXPECT_NEAR(level, brute_force_pe_level(y, w), kCrossCheckTolerance);
  // With the window inside the quiet stretch (t > 6 s in 2-D) the minimum is ~0.
  if (d == 2) {
    EXPECT_NEAR(level, 0.0, kLooseTolerance);
  }
}

TYPED_TEST(PeLevelTest, RecordShorterThanWindowThrows) {
  constexpr int d = TypeParam::d;
  const auto y = rotating_bearing(d, 1.0, 0.1, 10);
  EXPECT_THROW(pe_level(y, 0.1, 5.0), std::invalid_argument);
  EXPECT_THROW(pe_level(y, 0.0, 0.5), std::invalid_argument);
  EXPECT_NO_THROW(pe_level(y, 0.1, 0.9));  // exactly 10 samples, 9 intervals
}

TEST(BpeLevel, PaperFormationIsBpe) {
  // DefBPE on the sec:sim formation (p1 moving, the others fixed): eq:pe_LB holds with mu > 0
  // although the frozen formation is not IBR.
  const Graph g = paper_graph();
  const double dt = 0.01;
  const auto p = paper_record(true, dt, 1001);  // 10 s at 100 Hz
  const double mu = bpe_level(g, p, 3, dt, 1.0);
  EXPECT_GT(mu, kDefaultPeThreshold);
  EXPECT_LE(mu, 1.0);
}

TEST(BpeLevel, StaticNonRigidFormationIsNotBpe) {
  // The same formation frozen at t = 0: L_B constant with rank < dn - d - 1, so no mu > 0.
  const Graph g = paper_graph();
  const double dt = 0.01;
  EXPECT_NEAR(bpe_level(g, paper_record(false, dt, 301), 3, dt, 1.0), 0.0, kLooseTolerance);
}

TEST(BpeLevel, DisconnectedGraphIsNotBpe) {
  const Graph g(4, {{0, 1}, {2, 3}});
  const double dt = 0.01;
  EXPECT_EQ(bpe_level(g, paper_record(true, dt, 201), 3, dt, 1.0), 0.0);
}

template <class T>
class BpeLevelTyped : public ::testing::Test {};
TYPED_TEST_SUITE(BpeLevelTyped, Dims);

TYPED_TEST(BpeLevelTyped, IsTheLargestMuOfEqPeLb) {
  // eq:pe_LB: mu is the largest value with mean L_B >= mu L in every window. Check both sides
  // on dense matrices: mean L_B - mu L is PSD in every window, and mean L_B - (mu + delta) L is
  // not in the worst window.
  constexpr int d = TypeParam::d;
  const int n = 4;
  const Graph g(n, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}});
  const double dt = 0.05;
  const int N = 120, w = 30;
  std::vector<Vec> p(N, Vec::Zero(d * n));
  for (int s = 0; s < N; ++s) {
    const double t = s * dt;
    for (int c = 0; c < d * n; ++c) p[s](c) = standard_normal(kSeed, 2, 0, c);
    p[s](0) += 0.8 * std::cos(1.3 * t);  // agent 1 moves, the rest stays
    p[s](1) += 0.8 * std::sin(0.7 * t);
  }
  const double mu = bpe_level(g, p, d, dt, w * dt);
  ASSERT_GT(mu, 0.0);

  const Mat L = g.laplacian(d);
  // On range(L) only: null(L) (translations) is in null of both sides.
  const Mat translations = Mat::Identity(d, d).replicate(n, 1) / std::sqrt(double(n));
  const Mat P_null = translations * translations.transpose();
  const double delta = 1e-6;
  double worst = 1e300;
  for (int s = 0; s + w < N; ++s) {
    Mat mean = Mat::Zero(d * n, d * n);
    for (int l = 0; l <= w; ++l) {
      mean += ((l == 0 || l == w) ? 0.5 : 1.0) * bearing_laplacian(g, p[s + l], d);
    }
    mean /= w;
    EXPECT_GE(min_eigenvalue(mean - mu * L), -kLooseTolerance) << "window " << s;
    worst = std::min(worst, min_eigenvalue(mean - (mu + delta) * L + P_null));
  }
  EXPECT_LT(worst, 0.0);
}

TEST(PeEdges, PaperFormationHasEdges12And14Pe) {
  // sec:sim: "the bearings g14 and g12 are PE and g34 and g23 are constant".
  const Graph g = paper_graph();
  const double dt = 0.01;
  const auto pe = pe_edges(g, paper_record(true, dt, 1001), 3, dt, 1.0, kDefaultPeThreshold);
  EXPECT_EQ(pe, (std::vector<bool>{true, false, false, true}));
}

// A random connected graph on n agents: a spanning path in a random order, then extra random
// edges (seeded, so the same every run).
Graph random_graph(int n, int extra, std::uint64_t stream) {
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::uint64_t c = 0;
  for (int i = n - 1; i > 0; --i) {
    const int j = static_cast<int>(uniform01(kSeed, stream, c++, 0) * (i + 1)) % (i + 1);
    std::swap(order[i], order[j]);
  }
  std::vector<Edge> edges;
  auto has = [&](int a, int b) {
    for (const Edge& e : edges) {
      if ((e.i == a && e.j == b) || (e.i == b && e.j == a)) return true;
    }
    return false;
  };
  for (int i = 0; i + 1 < n; ++i) edges.push_back({order[i], order[i + 1]});
  for (int q = 0; q < extra; ++q) {
    const int a = static_cast<int>(uniform01(kSeed, stream, c++, 0) * n) % n;
    const int b = static_cast<int>(uniform01(kSeed, stream, c++, 0) * n) % n;
    if (a != b && !has(a, b)) edges.push_back({a, b});
  }
  return Graph(n, edges);
}

// Random base positions; `moving` of the agents turn on circles of their own rate and phase.
std::vector<Vec> random_motion(int n, int d, int moving, double dt, int N, std::uint64_t stream) {
  std::vector<Vec> p(N, Vec::Zero(d * n));
  Vec base(d * n);
  for (int c = 0; c < d * n; ++c) base(c) = 3.0 * standard_normal(kSeed, stream + 5000, 0, c);
  for (int s = 0; s < N; ++s) {
    const double t = s * dt;
    p[s] = base;
    for (int i = 0; i < moving; ++i) {
      const double w = 1.0 + 0.37 * i, ph = 0.9 * i;
      p[s](d * i) += 0.7 * std::cos(w * t + ph);
      p[s](d * i + 1) += 0.7 * std::sin(w * t + ph);
      if (d == 3) p[s](d * i + 2) += 0.4 * std::sin(0.5 * w * t);
    }
  }
  return p;
}

TYPED_TEST(BpeLevelTyped, SparseSolverAgreesWithTheDenseOracle) {
  // The sparse solver (grounded pencil, Cholesky, Lanczos) against the dense one on random
  // connected graphs and motions: BPE ones (every agent moves), barely BPE ones (a few move) and
  // non-BPE ones (nobody moves: mu = 0 up to rounding).
  constexpr int d = TypeParam::d;
  const double dt = 0.05;
  const int N = 80, w = 30;
  int cases = 0;
  for (int n : {3, 5, 9, 17, 26}) {
    for (int moving : {n, n / 2, 0}) {
      const std::uint64_t stream = 100 + 7 * n + moving;
      const Graph g = random_graph(n, n / 2 + 1, stream);
      const std::vector<Vec> p = random_motion(n, d, moving, dt, N, stream);
      const double dense = bpe_level_dense(g, p, d, dt, w * dt);
      const double sparse = bpe_level_sparse(g, p, d, dt, w * dt);
      EXPECT_NEAR(sparse, dense, 1e-8) << "n = " << n << ", moving = " << moving;
      if (moving == 0) {
        EXPECT_NEAR(dense, 0.0, kLooseTolerance);
      }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 15);
}

TEST(BpeLevel, SparseSolverAgreesOnTheRing10Scenario) {
  // A BPE-but-not-IBR ring (10 agents turning in opposite phases) with one rigid pair: the
  // sparse and dense solvers give the same bpe_level; the dispatching bpe_level is one of them.
  const int n = 10, d = 3;
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) edges.push_back({i, (i + 1) % n});
  const Graph g(n, edges);
  const double dt = 0.05;
  const int N = 200;
  std::vector<Vec> p(N, Vec::Zero(d * n));
  for (int s = 0; s < N; ++s) {
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n, ph = (i == 4 ? 3 : i) % 2 ? kPi : 0.0;
      const double t = s * dt;
      p[s](d * i) = 4 * std::cos(a) + std::cos(3 * t + ph) * std::cos(a);
      p[s](d * i + 1) = 4 * std::sin(a) + std::cos(3 * t + ph) * std::sin(a);
      p[s](d * i + 2) = (i % 2 ? 1.0 : -1.0) + std::sin(3 * t + ph);
    }
  }
  const double dense = bpe_level_dense(g, p, d, dt, 2.1);
  const double sparse = bpe_level_sparse(g, p, d, dt, 2.1);
  EXPECT_GT(dense, 1e-3);
  EXPECT_NEAR(sparse, dense, 1e-8);
  EXPECT_EQ(bpe_level(g, p, d, dt, 2.1), dense);  // dn - d = 27: the dense path
}

TEST(BpeLevel, SparseSolverGivesZeroForADisconnectedGraph) {
  const Graph g(4, {{0, 1}, {2, 3}});
  EXPECT_EQ(bpe_level_sparse(g, random_motion(4, 3, 4, 0.05, 40, 9), 3, 0.05, 1.0), 0.0);
}

}  // namespace
}  // namespace bpe

// Bearing geometry: projections, bearings, the bearing Laplacian (eq:LB), IBR, Lemma 3
// (lem:necessary) and the pseudo bearing Laplacian (lem:LB_bar).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "bpe/core/geometry.hpp"
#include "bpe/core/random.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::CompareMatrices;
using test::kLooseTolerance;
using test::kTightTolerance;

constexpr std::uint64_t kSeed = 20240611;
constexpr int kNumTrials = 5;

template <int D>
struct Dim {
  static constexpr int d = D;
};
using Dims = ::testing::Types<Dim<2>, Dim<3>>;

// Positions with i.i.d. N(0, 1) coordinates, keyed by trial: generic with probability one.
Vec random_configuration(int n, int d, std::uint64_t trial) {
  Vec p(d * n);
  for (int c = 0; c < d * n; ++c) p(c) = standard_normal(kSeed, 100, trial, c);
  return p;
}

Graph complete_graph(int n) {
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) edges.push_back({i, j});
  }
  return Graph(n, edges);
}

// The 4-cycle of sec:sim, 0-based: edges (1,2), (2,3), (3,4), (1,4).
Graph paper_graph() { return Graph(4, {{0, 1}, {1, 2}, {2, 3}, {0, 3}}); }

// sec:sim positions: p1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0], p2 = [0, r, 0], p3 = 0,
// p4 = [r, 0, 0], r = 2 sqrt(2), f = 1 / (2 pi).
Vec paper_positions(double t) {
  const double r = 2.0 * std::sqrt(2.0);
  const double s = std::sin(2.0 * std::numbers::pi * t);
  Vec p(12);
  p << r + 0.5 * r * s, r + 0.5 * r * s, 0, 0, r, 0, 0, 0, 0, r, 0, 0;
  return p;
}

double min_eigenvalue(const Mat& A) {
  return Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

template <class T>
class BearingLaplacianTest : public ::testing::Test {};
TYPED_TEST_SUITE(BearingLaplacianTest, Dims);

TYPED_TEST(BearingLaplacianTest, NullSpaceContainsTranslationAndScale) {
  // Text after eq:p_k: span{1 (x) I_d, p} lies in null(L_B(p)).
  constexpr int d = TypeParam::d;
  const int n = 5;
  const Graph g = complete_graph(n);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Vec p = random_configuration(n, d, trial);
    const Mat L_B = bearing_laplacian(g, p, d);
    EXPECT_TRUE(CompareMatrices(L_B * p, Vec::Zero(d * n), kLooseTolerance));
    const Mat translations = Mat::Identity(d, d).replicate(n, 1);
    EXPECT_TRUE(CompareMatrices(L_B * translations, Mat::Zero(d * n, d), kLooseTolerance));
  }
}

TYPED_TEST(BearingLaplacianTest, IsSymmetricPositiveSemidefiniteAndBelowLaplacian) {
  // eq:LB: L_B = Hbar^T Pi Hbar with 0 <= pi_g <= I, hence 0 <= L_B <= L.
  constexpr int d = TypeParam::d;
  const int n = 5;
  const Graph g = complete_graph(n);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Mat L_B = bearing_laplacian(g, random_configuration(n, d, trial), d);
    EXPECT_TRUE(CompareMatrices(L_B, L_B.transpose(), kTightTolerance));
    EXPECT_GE(min_eigenvalue(L_B), -kLooseTolerance);
    EXPECT_GE(min_eigenvalue(g.laplacian(d) - L_B), -kLooseTolerance);
  }
}

TYPED_TEST(BearingLaplacianTest, BlockAssemblyMatchesDenseDefinition) {
  // eq:LB assembled block-wise equals Hbar^T diag(pi_{gbar_k}) Hbar formed densely.
  constexpr int d = TypeParam::d;
  const Graph g = paper_graph();
  const Vec p = random_configuration(4, d, 7);
  const Vec gbar = edge_bearings(g, p, d);
  Mat Pi = Mat::Zero(d * g.num_edges(), d * g.num_edges());
  for (int k = 0; k < g.num_edges(); ++k) {
    Pi.block(d * k, d * k, d, d) = projection(gbar.segment(d * k, d));
  }
  const Mat Hbar = g.incidence_bar(d);
  const Mat dense = Hbar.transpose() * Pi * Hbar;
  EXPECT_TRUE(CompareMatrices(bearing_laplacian(g, p, d), dense, kLooseTolerance));
  EXPECT_TRUE(CompareMatrices(bearing_laplacian_from_bearings(g, gbar, d), dense, kLooseTolerance));
}

TYPED_TEST(BearingLaplacianTest, BearingsAreUnitAndFollowTheEdgeOrientation) {
  // eq:p_k with the H convention: pbar_k = p_i - p_j, gbar_k = pbar_k / |pbar_k|.
  constexpr int d = TypeParam::d;
  const Graph g = paper_graph();
  const Vec p = random_configuration(4, d, 3);
  const Vec pbar = edge_vectors(g, p, d);
  EXPECT_TRUE(CompareMatrices(pbar, g.incidence_bar(d) * p, kTightTolerance));
  const Vec gbar = edge_bearings(g, p, d);
  for (int k = 0; k < g.num_edges(); ++k) {
    EXPECT_NEAR(gbar.segment(d * k, d).norm(), 1.0, kTightTolerance);
    EXPECT_GT(gbar.segment(d * k, d).dot(pbar.segment(d * k, d)), 0.0);
  }
  // Bearings are invariant to translation and positive scaling of the whole formation.
  const Vec moved = 3.5 * p + Vec::Constant(d * 4, 1.25);
  EXPECT_TRUE(CompareMatrices(edge_bearings(g, moved, d), gbar, kLooseTolerance));
}

TYPED_TEST(BearingLaplacianTest, BearingOfCoincidentAgentsThrows) {
  constexpr int d = TypeParam::d;
  const Graph g = paper_graph();
  Vec p = random_configuration(4, d, 1);
  p.segment(d * 2, d) = p.segment(d * 1, d);  // agents 2 and 3 coincide
  EXPECT_THROW(edge_bearings(g, p, d), std::domain_error);
}

TYPED_TEST(BearingLaplacianTest, CompleteGraphOnGenericPointsIsIbr) {
  // IBR (text after eq:p_k): rank L_B = dn - d - 1. A generic triangle (2-D) or tetrahedron
  // (3-D) with all edges is infinitesimally bearing rigid.
  constexpr int d = TypeParam::d;
  const int n = d + 1;
  const Graph g = complete_graph(n);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Vec p = random_configuration(n, d, trial);
    EXPECT_EQ(numerical_rank(bearing_laplacian(g, p, d)), d * n - d - 1);
    EXPECT_TRUE(is_infinitesimally_bearing_rigid(g, p, d));
  }
}

TYPED_TEST(BearingLaplacianTest, CollinearFormationIsNotIbr) {
  // Collinear agents: every bearing is the same line, any motion along it keeps the bearings.
  constexpr int d = TypeParam::d;
  const int n = d + 1;
  Vec p(d * n);
  Vec dir = Vec::Zero(d);
  dir(0) = 1.0;
  dir(1) = 2.0;
  for (int a = 0; a < n; ++a) p.segment(d * a, d) = (a * a + 1.0) * dir;
  EXPECT_FALSE(is_infinitesimally_bearing_rigid(complete_graph(n), p, d));
}

TEST(BearingLaplacian, PaperSquareWithConstantBearingsIsNotIbrIn3d) {
  // sec:sim graph (4-cycle) frozen at t = 0 (a square): not IBR, so the formation is localizable
  // only through PE bearings (DefBPE).
  const Graph g = paper_graph();
  const Vec p = paper_positions(0.0);
  const int d = 3;
  EXPECT_LT(numerical_rank(bearing_laplacian(g, p, d)), d * 4 - d - 1);
  EXPECT_FALSE(is_infinitesimally_bearing_rigid(g, p, d));
}

TEST(NumericalRank, CountsSingularValuesAboveRelativeTolerance) {
  const int n = 8;
  for (int r = 0; r <= n; ++r) {
    Mat U(n, r), V(r, n);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < r; ++b) {
        U(a, b) = standard_normal(kSeed, 101, r, a * n + b);
        V(b, a) = standard_normal(kSeed, 102, r, a * n + b);
      }
    }
    const Mat A = 1e6 * U * V;  // the tolerance is relative: scale does not matter
    EXPECT_EQ(numerical_rank(A), r);
  }
  EXPECT_EQ(numerical_rank(Mat::Zero(3, 3)), 0);
}

TEST(LeaderSelector, SelectsTheLeaderBlock) {
  // eq:n-systems: C1 = diag(0, .., I_d, .., 0).
  const Mat C1 = leader_selector(4, 3, 2);
  EXPECT_TRUE(CompareMatrices(C1 * C1, C1, kTightTolerance));
  EXPECT_EQ(C1.trace(), 3.0);
  EXPECT_TRUE(CompareMatrices(C1.block(6, 6, 3, 3), Mat::Identity(3, 3), kTightTolerance));
}

TEST(Lemma3, BoundValues) {
  // lem:necessary: m_PE >= d(n-1) - (d-1)m. A tree (m = n-1) needs every edge PE.
  for (int d : {2, 3}) {
    for (int n : {2, 4, 7}) EXPECT_EQ(lemma3_min_pe_edges(n, n - 1, d), n - 1);
  }
  EXPECT_EQ(lemma3_min_pe_edges(4, 4, 3), 1);  // the sec:sim graph, which has 2 PE bearings
  EXPECT_EQ(lemma3_min_pe_edges(4, 4, 2), 2);
  EXPECT_EQ(lemma3_min_pe_edges(4, 6, 2), 0);  // clamped: the bound is vacuous
}

// The rank of Lbar_B with the PE edges in mask (bit k) and generic constant bearings elsewhere.
int pseudo_rank(const Graph& g, const Vec& gbar, int d, unsigned mask) {
  std::vector<bool> pe(g.num_edges());
  for (int k = 0; k < g.num_edges(); ++k) pe[k] = ((mask >> k) & 1U) != 0;
  return numerical_rank(pseudo_bearing_laplacian(g, gbar, d, pe));
}

TEST(Lemma3, FewerPeEdgesThanTheBoundLeavePseudoLaplacianRankDeficient) {
  // Brute force behind lem:necessary: a BPE formation needs mean L_B >= mu L, hence
  // Lbar_B >= mean L_B (lem:LB_bar) of rank d(n-1). Over every subset of PE edges, fewer than the
  // bound leave Lbar_B rank-deficient (so Lbar_B + C1 singular), and all edges PE give rank d(n-1).
  const std::vector<Graph> graphs = {
      Graph(4, {{0, 1}, {1, 2}, {2, 3}}),                  // path (tree)
      Graph(4, {{0, 1}, {0, 2}, {0, 3}}),                  // star (tree)
      paper_graph(),                                       // 4-cycle
      Graph(4, {{0, 1}, {1, 2}, {2, 3}, {0, 3}, {0, 2}}),  // cycle with a chord
      Graph(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}}),  // 5-cycle
  };
  for (int d : {2, 3}) {
    for (std::size_t gi = 0; gi < graphs.size(); ++gi) {
      const Graph& g = graphs[gi];
      const int n = g.num_agents(), m = g.num_edges();
      const int bound = lemma3_min_pe_edges(n, m, d);
      const Vec gbar = edge_bearings(g, random_configuration(n, d, 10 + gi), d);
      for (unsigned mask = 0; mask < (1U << m); ++mask) {
        const int m_pe = __builtin_popcount(mask);
        const int rank = pseudo_rank(g, gbar, d, mask);
        EXPECT_LE(rank, d * m_pe + (d - 1) * (m - m_pe));  // why the bound holds
        if (m_pe < bound) {
          EXPECT_LT(rank, d * (n - 1)) << "graph " << gi << " d " << d << " mask " << mask;
        }
      }
      EXPECT_EQ(pseudo_rank(g, gbar, d, (1U << m) - 1), d * (n - 1));
    }
  }
}

TEST(Lemma3, TreeWithOneConstantBearingCannotBeLocalized) {
  // lem:necessary on a tree: every edge must be PE. Dropping any one makes Lbar_B + C1 singular.
  const int d = 3, n = 4;
  const Graph g(n, {{0, 1}, {1, 2}, {1, 3}});
  const Vec gbar = edge_bearings(g, random_configuration(n, d, 42), d);
  const Mat C1 = leader_selector(n, d, 0);
  for (int k = 0; k < g.num_edges(); ++k) {
    std::vector<bool> pe(g.num_edges(), true);
    pe[k] = false;
    EXPECT_LT(numerical_rank(pseudo_bearing_laplacian(g, gbar, d, pe) + C1), d * n) << k;
  }
  const std::vector<bool> all(g.num_edges(), true);
  EXPECT_EQ(numerical_rank(pseudo_bearing_laplacian(g, gbar, d, all) + C1), d * n);
}

TEST(PseudoBearingLaplacian, PaperGraphWithEdges12And14PeIsInvertibleWithLeader) {
  // lem:LB_bar on the sec:sim formation: (1,2) and (1,4) PE, (2,3) and (3,4) constant.
  // Lbar_B + C1 is invertible, Lbar_B >= L_B(p(t)) at every t, and without PE edges it is not.
  const Graph g = paper_graph();
  const int d = 3, n = 4;
  const std::vector<bool> pe = {true, false, false, true};
  const Vec gbar0 = edge_bearings(g, paper_positions(0.0), d);
  const Mat Lbar_B = pseudo_bearing_laplacian(g, gbar0, d, pe);
  const Mat C1 = leader_selector(n, d, 0);
  EXPECT_EQ(numerical_rank(Lbar_B + C1), d * n);
  EXPECT_TRUE(CompareMatrices(Lbar_B, Lbar_B.transpose(), kTightTolerance));
  for (double t = 0.0; t < 1.0; t += 0.05) {
    const Mat L_B = bearing_laplacian(g, paper_positions(t), d);
    EXPECT_GE(min_eigenvalue(Lbar_B - L_B), -kLooseTolerance) << t;
  }
  const std::vector<bool> none(g.num_edges(), false);
  EXPECT_LT(numerical_rank(pseudo_bearing_laplacian(g, gbar0, d, none) + C1), d * n);
  // All edges PE: Lbar_B is the graph Laplacian.
  const std::vector<bool> all(g.num_edges(), true);
  EXPECT_TRUE(
      CompareMatrices(pseudo_bearing_laplacian(g, gbar0, d, all), g.laplacian(d), kTightTolerance));
}

TEST(Projection, IsSymmetricIdempotentWithKernelY) {
  // Preliminaries: pi_y = I - y y^T is the orthogonal projection onto y's complement.
  const Eigen::Vector3d y = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  const Eigen::Matrix3d P = projection(y);
  EXPECT_TRUE(CompareMatrices(P * P, P, kTightTolerance));
  EXPECT_TRUE(CompareMatrices(P, P.transpose(), kTightTolerance));
  EXPECT_TRUE(CompareMatrices(P * y, Eigen::Vector3d::Zero(), kTightTolerance));
  EXPECT_NEAR(P.trace(), 2.0, kTightTolerance);
}

}  // namespace
}  // namespace bpe

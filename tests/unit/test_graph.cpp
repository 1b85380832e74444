// Graph: incidence matrix, Laplacian (eq:Laplacian), adjacency queries, validation.

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "bpe/core/graph.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::CompareMatrices;
using test::kTightTolerance;

// The 4-cycle of sec:sim, 0-based: edges (1,2), (2,3), (3,4), (1,4).
Graph paper_graph() { return Graph(4, {{0, 1}, {1, 2}, {2, 3}, {0, 3}}); }

TEST(Graph, IncidenceRowsHavePlusOneAtTailMinusOneAtHead) {
  const Graph g = paper_graph();
  const Mat H = g.incidence();
  ASSERT_EQ(H.rows(), g.num_edges());
  ASSERT_EQ(H.cols(), g.num_agents());
  for (int k = 0; k < g.num_edges(); ++k) {
    EXPECT_EQ(H(k, g.edge(k).i), 1.0);
    EXPECT_EQ(H(k, g.edge(k).j), -1.0);
    EXPECT_EQ(H.row(k).cwiseAbs().sum(), 2.0);
  }
  // Each row sums to zero: H 1 = 0, translations have no edge vector.
  EXPECT_TRUE(CompareMatrices(H * Vec::Ones(4), Vec::Zero(4), kTightTolerance));
}

TEST(Graph, IncidenceBarIsKroneckerWithIdentity) {
  // eq:Laplacian: Hbar = H (x) I_d, block (k, a) = H(k, a) I_d.
  const Graph g = paper_graph();
  for (int d : {1, 2, 3}) {
    const Mat H = g.incidence();
    const Mat Hbar = g.incidence_bar(d);
    ASSERT_EQ(Hbar.rows(), d * g.num_edges());
    ASSERT_EQ(Hbar.cols(), d * g.num_agents());
    for (int k = 0; k < g.num_edges(); ++k) {
      for (int a = 0; a < g.num_agents(); ++a) {
        EXPECT_TRUE(CompareMatrices(Hbar.block(d * k, d * a, d, d), H(k, a) * Mat::Identity(d, d),
                                    kTightTolerance));
      }
    }
  }
}

TEST(Graph, LaplacianIsHbarTransposeHbarWithTranslationNullSpace) {
  // eq:Laplacian: L = Hbar^T Hbar; null(L) = span(1 (x) I_d) for a connected graph.
  const Graph g = paper_graph();
  const int d = 3;
  const Mat Hbar = g.incidence_bar(d);
  const Mat L = g.laplacian(d);
  EXPECT_TRUE(CompareMatrices(L, Hbar.transpose() * Hbar, kTightTolerance));
  const Mat ones = Mat::Identity(d, d).replicate(g.num_agents(), 1);  // 1 (x) I_d
  EXPECT_TRUE(CompareMatrices(L * ones, Mat::Zero(d * g.num_agents(), d), kTightTolerance));
  const Eigen::SelfAdjointEigenSolver<Mat> es(L);
  EXPECT_NEAR(es.eigenvalues()(d - 1), 0.0, kTightTolerance);
  EXPECT_GT(es.eigenvalues()(d), 0.1);  // rank dn - d
}

TEST(Graph, ConnectedDetectsComponents) {
  EXPECT_TRUE(paper_graph().connected());
  EXPECT_TRUE(Graph(3, {{2, 1}, {1, 0}}).connected());
  EXPECT_FALSE(Graph(4, {{0, 1}, {2, 3}}).connected());
  EXPECT_FALSE(Graph(3, {}).connected());
}

TEST(Graph, NeighborsAndIncidentEdgesAreSortedAndSymmetric) {
  const Graph g(5, {{3, 0}, {0, 1}, {4, 0}, {1, 2}});
  EXPECT_EQ(g.neighbors(0), (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(g.incident_edges(0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(g.neighbors(2), (std::vector<int>{1}));
  for (int a = 0; a < g.num_agents(); ++a) {
    for (int b : g.neighbors(a)) {
      const auto nb = g.neighbors(b);
      EXPECT_NE(std::find(nb.begin(), nb.end(), a), nb.end()) << a << " " << b;
    }
  }
}

TEST(Graph, SignAndFindEdgeFollowTheOrientation) {
  const Graph g = paper_graph();
  const Mat H = g.incidence();
  for (int k = 0; k < g.num_edges(); ++k) {
    for (int a = 0; a < g.num_agents(); ++a) EXPECT_EQ(g.sign(k, a), H(k, a));
    EXPECT_EQ(g.find_edge(g.edge(k).i, g.edge(k).j), k);
    EXPECT_EQ(g.find_edge(g.edge(k).j, g.edge(k).i), k);
  }
  EXPECT_EQ(g.find_edge(0, 2), -1);
}

TEST(Graph, ConstructorRejectsInvalidEdgeLists) {
  EXPECT_THROW(Graph(1, {}), std::invalid_argument);
  EXPECT_THROW(Graph(3, {{0, 3}}), std::invalid_argument);
  EXPECT_THROW(Graph(3, {{-1, 1}}), std::invalid_argument);
  EXPECT_THROW(Graph(3, {{1, 1}}), std::invalid_argument);
  EXPECT_THROW(Graph(3, {{0, 1}, {0, 1}}), std::invalid_argument);
  EXPECT_THROW(Graph(3, {{0, 1}, {1, 0}}), std::invalid_argument);  // undirected repeat
  EXPECT_NO_THROW(Graph(3, {{0, 1}, {1, 2}, {2, 0}}));
}

}  // namespace
}  // namespace bpe

#pragma once
// Undirected interaction graph with an orientation fixed by the edge list (eq:Laplacian).
// Agents are indexed from 0 in code; files and outputs number them from 1 as the paper does.

#include <vector>

#include "bpe/core/types.hpp"

namespace bpe {

/// Edge k = (i, j): row k of H has +1 at i and -1 at j, so pbar_k = (Hbar p)_k = p_i - p_j.
struct Edge {
  int i = 0;
  int j = 0;
};

class Graph {
 public:
  /// @throws std::invalid_argument for n < 2, an index out of range, a self loop or a repeated
  /// edge.
  Graph(int n, std::vector<Edge> edges);

  int num_agents() const { return n_; }
  int num_edges() const { return static_cast<int>(edges_.size()); }
  const std::vector<Edge>& edges() const { return edges_; }
  const Edge& edge(int k) const { return edges_[k]; }

  Mat incidence() const;           ///< H, m x n
  Mat incidence_bar(int d) const;  ///< Hbar = H (x) I_d, dm x dn
  Mat laplacian(int d) const;      ///< L = Hbar^T Hbar, dn x dn (eq:Laplacian)
  bool connected() const;
  std::vector<int> neighbors(int a) const;       ///< agents adjacent to a, ascending
  std::vector<int> incident_edges(int a) const;  ///< indices k of edges touching a, ascending
  /// +1 if a is the tail i of edge k, -1 if it is the head j, 0 if k does not touch a.
  int sign(int k, int a) const;
  /// Index of the edge joining a and b (either orientation), or -1.
  int find_edge(int a, int b) const;

 private:
  int n_;
  std::vector<Edge> edges_;
  std::vector<std::vector<int>> incident_;  ///< per agent, its edges' indices ascending
};

}  // namespace bpe

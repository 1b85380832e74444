#include "bpe/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bpe {

namespace {

// Adds sigma to the 2x2 block pattern of edge e: Hbar_k^T sigma Hbar_k, Hbar_k = [.. I .. -I ..].
void add_edge_block(Mat& L, const Edge& e, const Eigen::Ref<const Mat>& sigma, int d) {
  L.block(d * e.i, d * e.i, d, d) += sigma;
  L.block(d * e.j, d * e.j, d, d) += sigma;
  L.block(d * e.i, d * e.j, d, d) -= sigma;
  L.block(d * e.j, d * e.i, d, d) -= sigma;
}

}  // namespace

Vec edge_vectors(const Graph& g, const Eigen::Ref<const Vec>& p, int d) {
  BPE_DEMAND(d >= 1 && p.size() == d * g.num_agents());
  Vec pbar(d * g.num_edges());
  for (int k = 0; k < g.num_edges(); ++k) {
    const Edge& e = g.edge(k);
    pbar.segment(d * k, d) = p.segment(d * e.i, d) - p.segment(d * e.j, d);
  }
  return pbar;
}

Vec edge_bearings(const Graph& g, const Eigen::Ref<const Vec>& p, int d) {
  Vec gbar = edge_vectors(g, p, d);
  for (int k = 0; k < g.num_edges(); ++k) {
    const double norm = gbar.segment(d * k, d).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) {
      const Edge& e = g.edge(k);
      throw std::domain_error("bearing of edge " + std::to_string(k + 1) + " (" +
                              std::to_string(e.i + 1) + ", " + std::to_string(e.j + 1) +
                              ") is undefined: the agents coincide or a position is not finite");
    }
    gbar.segment(d * k, d) /= norm;
  }
  return gbar;
}

Mat bearing_laplacian(const Graph& g, const Eigen::Ref<const Vec>& p, int d) {
  return bearing_laplacian_from_bearings(g, edge_bearings(g, p, d), d);
}

Mat bearing_laplacian_from_bearings(const Graph& g, const Eigen::Ref<const Vec>& gbar, int d) {
  BPE_DEMAND(d >= 1 && gbar.size() == d * g.num_edges());
  // eq:LB, L_B = Hbar^T diag(pi_{gbar_k}) Hbar, block by block (no Kronecker products).
  Mat L_B = Mat::Zero(d * g.num_agents(), d * g.num_agents());
  for (int k = 0; k < g.num_edges(); ++k) {
    add_edge_block(L_B, g.edge(k), projection(gbar.segment(d * k, d)), d);
  }
  return L_B;
}

Mat pseudo_bearing_laplacian(const Graph& g, const Eigen::Ref<const Vec>& gbar, int d,
                             const std::vector<bool>& pe_edge) {
  BPE_DEMAND(d >= 1 && gbar.size() == d * g.num_edges());
  BPE_DEMAND(static_cast<int>(pe_edge.size()) == g.num_edges());
  // lem:LB_bar, sigma_k = I_d on PE edges, pi_{gbar_k} on the others.
  Mat Lbar_B = Mat::Zero(d * g.num_agents(), d * g.num_agents());
  const Mat I = Mat::Identity(d, d);
  for (int k = 0; k < g.num_edges(); ++k) {
    if (pe_edge[k]) {
      add_edge_block(Lbar_B, g.edge(k), I, d);
    } else {
      add_edge_block(Lbar_B, g.edge(k), projection(gbar.segment(d * k, d)), d);
    }
  }
  return Lbar_B;
}

Mat leader_selector(int n, int d, int leader) {
  BPE_DEMAND(d >= 1 && leader >= 0 && leader < n);
  Mat C1 = Mat::Zero(d * n, d * n);
  C1.block(d * leader, d * leader, d, d).setIdentity();
  return C1;
}

int numerical_rank(const Eigen::Ref<const Mat>& A, double rel_tol) {
  BPE_DEMAND(rel_tol >= 0.0);
  if (A.size() == 0) return 0;
  const Eigen::BDCSVD<Mat> svd(A);  // singular values only
  const Vec& s = svd.singularValues();
  const double s_max = s.size() > 0 ? s(0) : 0.0;
  if (!(s_max > 0.0)) return 0;
  return static_cast<int>((s.array() > rel_tol * s_max).count());
}

bool is_infinitesimally_bearing_rigid(const Graph& g, const Eigen::Ref<const Vec>& p, int d) {
  // text after eq:p_k: span{1 (x) I_d, p} is always in null(L_B), IBR when it is all of it.
  return numerical_rank(bearing_laplacian(g, p, d)) == d * g.num_agents() - d - 1;
}

int lemma3_min_pe_edges(int n, int m, int d) {
  BPE_DEMAND(n >= 2 && m >= 0 && d >= 1);
  // lem:necessary. For m < n-1 the graph is disconnected and no formation is BPE; the formula then
  // exceeds m, which says the same.
  return std::max(0, d * (n - 1) - (d - 1) * m);
}

}  // namespace bpe

#pragma once
// Bearing geometry: projections, bearings, bearing Laplacian (eq:LB), IBR test, Lemma 3.

#include <vector>

#include "bpe/core/graph.hpp"
#include "bpe/core/types.hpp"

namespace bpe {

/// pi_y = I - y y^T for a unit vector y (Preliminaries).
template <class Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::RowsAtCompileTime> projection(
    const Eigen::MatrixBase<Derived>& y) {
  using M = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::RowsAtCompileTime>;
  return M::Identity(y.rows(), y.rows()) - y * y.transpose();
}

/// Edge vectors pbar_k = p_i - p_j, stacked (dm), from stacked positions p (dn).
Vec edge_vectors(const Graph& g, const Eigen::Ref<const Vec>& p, int d);
/// Unit bearings gbar_k = pbar_k / |pbar_k|, stacked (dm). @throws std::domain_error on |pbar_k| =
/// 0.
Vec edge_bearings(const Graph& g, const Eigen::Ref<const Vec>& p, int d);

/// L_B = Hbar^T diag(pi_{gbar_k}) Hbar (eq:LB), from stacked positions.
Mat bearing_laplacian(const Graph& g, const Eigen::Ref<const Vec>& p, int d);
/// The same from stacked unit bearings (dm), e.g. measured ones.
Mat bearing_laplacian_from_bearings(const Graph& g, const Eigen::Ref<const Vec>& gbar, int d);
/// Lbar_B = Hbar^T Sigmabar Hbar, sigma_k = I on PE edges, pi_{gbar_k} otherwise (lem:LB_bar).
Mat pseudo_bearing_laplacian(const Graph& g, const Eigen::Ref<const Vec>& gbar, int d,
                             const std::vector<bool>& pe_edge);
/// C1 = diag(0,..,I_d at the leader,..,0) (eq:n-systems, agent 1 in the paper).
Mat leader_selector(int n, int d, int leader);

/// Numerical rank with a relative tolerance on the singular values.
int numerical_rank(const Eigen::Ref<const Mat>& A, double rel_tol = 1e-9);
/// IBR test: rank L_B(p) == dn - d - 1 (text after eq:p_k).
bool is_infinitesimally_bearing_rigid(const Graph& g, const Eigen::Ref<const Vec>& p, int d);
/// Lemma 3 (lem:necessary): lower bound d(n-1) - (d-1)m on the number of PE bearings of a BPE
/// formation, for n-1 <= m < mbar; clamped at 0. mbar is not given by the paper; we apply the
/// bound for every m >= n-1 (it is vacuous once it drops to 0).
int lemma3_min_pe_edges(int n, int m, int d);

}  // namespace bpe

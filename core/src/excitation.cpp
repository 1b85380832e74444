#include "bpe/core/excitation.hpp"

#include <Spectra/SymEigsSolver.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bpe/core/geometry.hpp"

namespace bpe {

namespace {

// Samples per window: the window is rounded to a whole number of sample intervals, w dt.
int window_samples(std::size_t num_samples, double dt, double window) {
  if (!(dt > 0.0) || !(window > 0.0)) {
    throw std::invalid_argument("excitation: need dt > 0 and window > 0, got dt = " +
                                std::to_string(dt) + ", window = " + std::to_string(window));
  }
  const double ratio = std::round(window / dt);
  if (ratio < 1.0 || ratio + 1.0 > static_cast<double>(num_samples)) {
    throw std::invalid_argument("excitation: the record (" + std::to_string(num_samples) +
                                " samples at dt = " + std::to_string(dt) +
                                " s) is shorter than one window of " + std::to_string(window) +
                                " s; lengthen the record or shorten the window");
  }
  return static_cast<int>(ratio);
}

// Calls visit(s, G) for every window [s dt, (s + w) dt] inside the record, in order, where G
// (m d^2) stacks vec of the trapezoidal windowed mean of g_k g_k^T for every edge k; the windowed
// mean of pi_{g_k} is I - that block. The bearings of each sample are computed once; a ring of the
// last w + 1 outer products carries a running window sum, so each window costs O(m d^2) whatever
// its length, and memory is O(m d^2 w), not O(record). The running sum is recomputed from the
// ring once per w + 1 windows so that rounding does not drift over long records.
template <class Visit>
void for_each_window(const Graph& g, const std::vector<Vec>& p_samples, int d, int w,
                     Visit&& visit) {
  const int m = g.num_edges();
  const Eigen::Index block = static_cast<Eigen::Index>(d) * d;
  const Eigen::Index ring = w + 1;
  Mat F(m * block, ring);
  Vec total = Vec::Zero(F.rows());
  Vec mean(F.rows());
  const auto N = static_cast<Eigen::Index>(p_samples.size());
  for (Eigen::Index l = 0; l < N; ++l) {
    BPE_DEMAND(p_samples[l].size() == d * g.num_agents());
    const Vec gbar = edge_bearings(g, p_samples[l], d);
    const Eigen::Index slot = l % ring;
    if (l >= ring) total -= F.col(slot);  // sample l - w - 1 leaves the window
    for (int k = 0; k < m; ++k) {
      const auto g_k = gbar.segment(d * k, d);
      Eigen::Map<Mat>(F.col(slot).data() + k * block, d, d) = g_k * g_k.transpose();
    }
    if (slot == ring - 1) {
      total = F.rowwise().sum();  // exact once per turn of the ring
    } else {
      total += F.col(slot);
    }
    if (l >= w) {
      const Eigen::Index s = l - w;
      mean = (total - 0.5 * (F.col(s % ring) + F.col(slot))) / static_cast<double>(w);
      visit(s, static_cast<const Vec&>(mean));
    }
  }
}

// Windowed mean of pi_{g_k} from the stacked windowed means of g g^T.
Mat projection_mean(const Vec& mean_outer, int k, int d) {
  const Eigen::Map<const Mat> G_k(mean_outer.data() + static_cast<Eigen::Index>(k) * d * d, d, d);
  return Mat::Identity(d, d) - G_k;
}

double min_eigenvalue(const Mat& A) {
  const Eigen::SelfAdjointEigenSolver<Mat> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

// def:pe per edge: min over windows of lambda_min of the windowed mean of pi_{g_k}.
std::vector<double> edge_pe_levels(const Graph& g, const std::vector<Vec>& p_samples, int d,
                                   int w) {
  std::vector<double> level(g.num_edges(), 1.0);  // lambda_max of a projection
  for_each_window(g, p_samples, d, w, [&](Eigen::Index, const Vec& mean_outer) {
    for (int k = 0; k < g.num_edges(); ++k) {
      level[k] = std::min(level[k], min_eigenvalue(projection_mean(mean_outer, k, d)));
    }
  });
  for (double& mu : level) mu = std::max(mu, 0.0);  // PSD: clip rounding below 0
  return level;
}

}  // namespace

double pe_level(const std::vector<Vec>& samples, double dt, double window) {
  const int w = window_samples(samples.size(), dt, window);
  const int d = static_cast<int>(samples.front().size());
  BPE_DEMAND(d >= 1);
  // A one-edge graph whose edge vector is the sample itself: g_k = y / |y|.
  const Graph single(2, {{0, 1}});
  std::vector<Vec> p(samples.size(), Vec::Zero(2 * d));
  for (std::size_t s = 0; s < samples.size(); ++s) {
    BPE_DEMAND(samples[s].size() == d);
    p[s].head(d) = samples[s];
  }
  return edge_pe_levels(single, p, d, w)[0];
}

double bpe_level_dense(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                       double window) {
  BPE_DEMAND(d >= 1);
  const int w = window_samples(p_samples.size(), dt, window);
  if (!g.connected()) return 0.0;  // rank L < dn - d: no mu > 0 is possible on range(L)
  const int n = g.num_agents();
  const int m = g.num_edges();
  const int r = d * n - d;  // rank of L for a connected graph

  // eq:pe_LB restricted to range(L) (null(L) = translations, also in null(L_B)). With V_w an
  // L-orthonormal basis of range(L) (V_w^T L V_w = I) the largest mu with
  // V_w^T Lbar V_w >= mu V_w^T L V_w is lambda_min(V_w^T Lbar V_w): the generalized eigenvalue
  // of (V^T Lbar V, V^T L V) for an orthonormal V, as a standard symmetric problem.
  const Eigen::SelfAdjointEigenSolver<Mat> eig_L(g.laplacian(d));
  const Mat V_w = eig_L.eigenvectors().rightCols(r) *
                  eig_L.eigenvalues().tail(r).cwiseSqrt().cwiseInverse().asDiagonal();
  // W = Hbar V_w: edge k in rows d k .. d k + d - 1 (rows of agent i minus rows of agent j).
  Mat W(d * m, r);
  for (int k = 0; k < m; ++k) {
    const Edge& e = g.edge(k);
    W.middleRows(d * k, d) = V_w.middleRows(d * e.i, d) - V_w.middleRows(d * e.j, d);
  }

  Mat Z(d * m, r), A(r, r);
  double mu = 1.0;  // L_B <= L, so mu <= 1
  for_each_window(g, p_samples, d, w, [&](Eigen::Index, const Vec& mean_outer) {
    // Z = diag(windowed mean of pi_{g_k}) W, then A = W^T Z = V_w^T (windowed mean L_B) V_w.
    for (int k = 0; k < m; ++k) {
      Z.middleRows(d * k, d).noalias() = projection_mean(mean_outer, k, d) * W.middleRows(d * k, d);
    }
    A.noalias() = W.transpose() * Z;
    mu = std::min(mu, min_eigenvalue(A));
  });
  return std::max(mu, 0.0);
}

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// The pencil (windowed mean L_B, L) on the quotient by translations, grounded at agent 0: a
// vector of the quotient is represented by the positions of agents 1..n-1 with agent 0's set to
// 0 (x^T A x / x^T L x does not change when a translation is added, as both vanish on it). The
// grounded L is B = L0 (x) I_d, L0 the scalar Laplacian without agent 0, positive definite for a
// connected graph; with L0 = F F^T (sparse Cholesky, once), the pencil's eigenvalues mu are those
// of C = F^{-1} A F^{-T}. This class applies the shift-invert operator (C + sigma I)^{-1} =
// F^T (A + sigma B)^{-1} F, whose largest eigenvalue is 1 / (mu_min + sigma): Lanczos finds it in
// a few iterations where it would crawl towards the clustered small eigenvalues of C itself.
// A + sigma B is positive definite (A >= 0); its sparse Cholesky factor is recomputed per window
// on a pattern analysed once. Vectors are (n-1) x d, column-major (one column per coordinate).
class ShiftInvertPencil {
 public:
  using Scalar = double;

  ShiftInvertPencil(const Graph& g, int d, double sigma)
      : g_(g), d_(d), rows_(g.num_agents() - 1), sigma_(sigma) {
    std::vector<Eigen::Triplet<double>> t;
    for (const Edge& e : g.edges()) {
      for (const auto& [a, b] : {std::pair{e.i, e.j}, std::pair{e.j, e.i}}) {
        if (a == 0) continue;
        t.emplace_back(a - 1, a - 1, 1.0);
        if (b != 0) t.emplace_back(a - 1, b - 1, -1.0);
      }
    }
    SpMat L0(rows_, rows_);
    L0.setFromTriplets(t.begin(), t.end());
    llt_B_.compute(L0);
    BPE_DEMAND(llt_B_.info() == Eigen::Success);  // connected: L0 is positive definite
    F_ = llt_B_.matrixL();
    // The pattern of A + sigma B: a full d x d block for every pair of agents joined by an edge
    // and for every agent, on the grounded unknowns (index a - 1 + c (n - 1)).
    std::vector<Eigen::Triplet<double>> k;
    auto block = [&](int a, int b) {
      for (int r = 0; r < d_; ++r) {
        for (int c = 0; c < d_; ++c) k.emplace_back(index(a, r), index(b, c), 0.0);
      }
    };
    for (const Edge& e : g.edges()) {
      for (const auto& [a, b] : {std::pair{e.i, e.j}, std::pair{e.j, e.i}}) {
        if (a == 0) continue;
        block(a, a);
        if (b != 0) block(a, b);
      }
    }
    K_.resize(rows(), rows());
    K_.setFromTriplets(k.begin(), k.end());
    K_.makeCompressed();
    llt_K_.analyzePattern(K_);
  }

  Eigen::Index rows() const { return rows_ * d_; }
  Eigen::Index cols() const { return rows_ * d_; }

  // A + sigma B for this window, factorized: per edge k, M = mean pi_{g_k} + sigma I goes to the
  // blocks (i, i), (j, j) with +, (i, j), (j, i) with -.
  void set_window(const Vec& mean_outer) {
    std::fill(K_.valuePtr(), K_.valuePtr() + K_.nonZeros(), 0.0);
    const Eigen::Index block = static_cast<Eigen::Index>(d_) * d_;
    Mat M(d_, d_);
    for (int k = 0; k < g_.num_edges(); ++k) {
      const Edge& e = g_.edge(k);
      M = Mat::Identity(d_, d_) * (1.0 + sigma_) -
          Eigen::Map<const Mat>(mean_outer.data() + k * block, d_, d_);
      add(e.i, e.i, M, 1.0);
      add(e.j, e.j, M, 1.0);
      add(e.i, e.j, M, -1.0);
      add(e.j, e.i, M, -1.0);
    }
    llt_K_.factorize(K_);
    if (llt_K_.info() != Eigen::Success) {
      throw std::runtime_error(
          "bpe_level: the shifted windowed Laplacian is not positive definite");
    }
  }

  // out = F^T (A + sigma B)^{-1} F in, with F = P^{-1} L_chol (Eigen: L0 = P^{-1} L L^T P).
  void perform_op(const double* in, double* out) const {
    const Eigen::Map<const Mat> Y(in, rows_, d_);
    w_ = llt_B_.permutationPinv() * Mat(F_ * Y);
    z_ = llt_K_.solve(Eigen::Map<const Vec>(w_.data(), rows()));
    const Eigen::Map<const Mat> Z(z_.data(), rows_, d_);
    Eigen::Map<Mat>(out, rows_, d_) = F_.transpose() * Mat(llt_B_.permutationP() * Z);
  }

  double sigma() const { return sigma_; }

 private:
  Eigen::Index index(int agent, int c) const { return agent - 1 + c * rows_; }
  void add(int a, int b, const Mat& M, double sign) {
    if (a == 0 || b == 0) return;
    for (int r = 0; r < d_; ++r) {
      for (int c = 0; c < d_; ++c) K_.coeffRef(index(a, r), index(b, c)) += sign * M(r, c);
    }
  }

  const Graph& g_;
  int d_;
  Eigen::Index rows_;
  double sigma_;
  Eigen::SimplicialLLT<SpMat> llt_B_;
  SpMat F_, K_;
  Eigen::SimplicialLLT<SpMat> llt_K_;
  mutable Mat w_;
  mutable Vec z_;
};

}  // namespace

double bpe_level_sparse(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                        double window) {
  BPE_DEMAND(d >= 1);
  const int w = window_samples(p_samples.size(), dt, window);
  if (!g.connected()) return 0.0;
  if (d * (g.num_agents() - 1) < 4) return bpe_level_dense(g, p_samples, d, dt, window);
  // sigma: mu lies in [0, 1]; 0.01 keeps A + sigma B well conditioned and 1 / (mu + sigma)
  // well separated for the small mu that matter.
  ShiftInvertPencil op(g, d, 0.01);
  const Eigen::Index r = op.rows();
  // Krylov subspace: 12 vectors (fewer for a small problem); each window starts from the
  // previous window's eigenvector.
  const Eigen::Index ncv = std::min<Eigen::Index>(r, 12);
  Vec start;
  double mu = 1.0;
  for_each_window(g, p_samples, d, w, [&](Eigen::Index, const Vec& mean_outer) {
    op.set_window(mean_outer);
    Spectra::SymEigsSolver<ShiftInvertPencil> eigs(op, 1, ncv);
    if (start.size() == r) {
      eigs.init(start.data());
    } else {
      eigs.init();
    }
    eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-11);
    if (eigs.info() != Spectra::CompInfo::Successful) {
      throw std::runtime_error("bpe_level: the sparse eigen-solver did not converge");
    }
    mu = std::min(mu, 1.0 / eigs.eigenvalues()(0) - op.sigma());
    start = eigs.eigenvectors().col(0);
  });
  return std::max(mu, 0.0);
}

double bpe_level(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                 double window) {
  // Up to this size of the problem (dn - d) the dense solver is as fast and needs no iteration.
  constexpr int kDenseUpTo = 48;
  if (d * (g.num_agents() - 1) <= kDenseUpTo) return bpe_level_dense(g, p_samples, d, dt, window);
  return bpe_level_sparse(g, p_samples, d, dt, window);
}

std::vector<bool> pe_edges(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                           double window, double threshold) {
  BPE_DEMAND(d >= 1);
  const int w = window_samples(p_samples.size(), dt, window);
  const std::vector<double> level = edge_pe_levels(g, p_samples, d, w);
  std::vector<bool> pe(g.num_edges());
  for (int k = 0; k < g.num_edges(); ++k) pe[k] = level[k] >= threshold;
  return pe;
}

}  // namespace bpe

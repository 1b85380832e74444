#include "bpe/core/excitation.hpp"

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

double bpe_level(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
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

#pragma once
// Persistence of excitation: of a bearing signal (def:pe) and of a formation (DefBPE, eq:pe_LB).
// Signals are given as uniformly sampled sequences; windowed means use the trapezoidal rule over
// w = round(window / dt) sample intervals. Every window [s dt, (s + w) dt] inside the record is
// examined (stride one sample); each costs O(m d^2) for the sums (a running sum over a ring of the
// last w + 1 samples, memory O(m d^2 w)), plus one (dn - d) symmetric eigenproblem in bpe_level
// (dense, or sparse and iterative for large formations).

#include <vector>

#include "bpe/core/graph.hpp"
#include "bpe/core/types.hpp"

namespace bpe {

/// PE level of a direction y(t) (def:pe): min over windows [t, t+T] inside the record of
/// lambda_min( (1/T) int pi_y ). Windows start at every sample. samples[k] = y(k dt), nonzero
/// (normalized here). @throws std::invalid_argument if the record is shorter than one window or
/// dt, window are not positive.
double pe_level(const std::vector<Vec>& samples, double dt, double window);

/// BPE level of a formation (eq:pe_LB): min over windows of the largest mu with
/// (1/T) int L_B(p) >= mu L, computed on range(L) as a generalized eigenvalue. p_samples[k] is the
/// stacked configuration at k dt. Returns 0 for a disconnected graph. Lies in [0, 1] (L_B <= L).
/// @throws std::invalid_argument as pe_level; std::domain_error if two neighbours coincide.
/// Dense for small problems (dn - d <= 48), sparse above.
double bpe_level(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                 double window);
/// bpe_level with a dense symmetric eigen-solver of the (dn - d) x (dn - d) windowed Laplacian on
/// an L-orthonormal basis of range(L): O((dn)^3) per window. The oracle of the sparse solver.
double bpe_level_dense(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                       double window);
/// bpe_level with a sparse solver: the pencil grounded at agent 0, a sparse Cholesky factor of
/// the grounded Laplacian (once) and of the shifted windowed Laplacian (per window, on a pattern
/// analysed once), and restarted Lanczos (Spectra) on the shift-inverted operator, each window
/// started from the previous window's eigenvector. @throws std::runtime_error if the solver does
/// not converge.
double bpe_level_sparse(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                        double window);

/// Per edge: pe_level of its bearing over the record >= threshold.
std::vector<bool> pe_edges(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                           double window, double threshold);

/// Default threshold on pe_level for calling a bearing PE.
inline constexpr double kDefaultPeThreshold = 1e-3;

}  // namespace bpe

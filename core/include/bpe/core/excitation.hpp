#pragma once
// Persistence of excitation: of a bearing signal (def:pe) and of a formation (DefBPE, eq:pe_LB).
// Signals are given as uniformly sampled sequences; windowed means use the trapezoidal rule.

#include <vector>

#include "bpe/core/graph.hpp"
#include "bpe/core/types.hpp"

namespace bpe {

/// PE level of a direction y(t) (def:pe): min over windows [t, t+T] inside the record of
/// lambda_min( (1/T) int pi_y ). Windows start at every sample. samples[k] = y(k dt).
/// @throws std::invalid_argument if the record is shorter than one window.
double pe_level(const std::vector<Vec>& samples, double dt, double window);

/// BPE level of a formation (eq:pe_LB): min over windows of the largest mu with
/// (1/T) int L_B(p) >= mu L, computed on range(L) as a generalized eigenvalue. p_samples[k] is the
/// stacked configuration at k dt. Returns 0 for a disconnected graph.
double bpe_level(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt, double window);

/// Per edge: pe_level of its bearing over the record >= threshold.
std::vector<bool> pe_edges(const Graph& g, const std::vector<Vec>& p_samples, int d, double dt,
                           double window, double threshold);

/// Default threshold on pe_level for calling a bearing PE.
inline constexpr double kDefaultPeThreshold = 1e-3;

}  // namespace bpe

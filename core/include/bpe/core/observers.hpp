#pragma once
// Gains shared by the Riccati observers (thm:centralize, lem:estimator_ij), as scalar multiples of
// the identity, the way the paper's Section VI gives them.

namespace bpe {

struct RiccatiGains {
  double kappa = 10.0;  ///< kappa (>= 1/2)
  double m0 = 100.0;    ///< M(0) = m0 I
  double q = 10.0;      ///< Q = q I
  double s = 0.01;      ///< S = s I
};

/// The two time models behind the one agent interface.
///  - kContinuous: the paper's ODEs, measurements evaluated at every integrator stage (reference).
///  - kSampled: bearings, fixes and neighbour data arrive at sample instants; continuous-discrete
///    observers (exact propagation between samples, correction at the samples).
enum class TimeModel { kContinuous, kSampled };

}  // namespace bpe

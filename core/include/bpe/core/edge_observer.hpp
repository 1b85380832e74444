#pragma once
// Edge (relative) Riccati observer of lem:estimator_ij, one per PE edge k = (i, j):
//   state x_k = (pbar_k, vbar_k), pbar_k = p_i - p_j, dynamics `relative` with B_k = [0; I_d],
//   output C_k = pi_{gbar_k} [I 0] with implicit measurement 0,
//   eq:observer_ij: x' = A x + B ubar - K C x, K = kappa M C^T Q,
//   relativeM:      M' = A M + M A^T - M C^T Q C M + S   (the paper writes A_i^T for A_k^T).
//
// Sampled model (docs/math.md, "Edge observer"): the continuous-discrete Riccati observer.
// predict() propagates the double integrator and M exactly over the sample interval, correct()
// applies the measurement C x = 0 with the weight R^{-1} = Q h (and kappa Q h for the state).
// With kappa >= 1/2 the pair is non-expansive in the norm x^T M^{-1} x for every h.
// No heap allocation for fixed D.

#include "bpe/core/geometry.hpp"
#include "bpe/core/observers.hpp"
#include "bpe/core/types.hpp"

namespace bpe {

template <int D>
class EdgeObserver {
 public:
  static constexpr int N = twice(D);
  using VecDd = VecD<D>;
  using MatDd = MatD<D>;
  using State = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  /// d is the dimension (must equal D unless D is Dynamic). M(0) = m0 I.
  EdgeObserver(int d, const RiccatiGains& gains, const VecDd& pbar0, const VecDd& vbar0);

  int dim() const;
  const RiccatiGains& gains() const;

  /// Continuous model: (x', M') at (x, M) for the unit bearing g and relative input ubar.
  void derivative(const State& x, const Cov& M, const VecDd& g, const VecDd& ubar, State& dx,
                  Cov& dM) const;

  /// Sampled model, step 1: exact propagation over h of the double integrator with ubar held
  /// (x <- F x + G ubar) and of the Riccati matrix (M <- F M F^T + S_d, S_d the exact
  /// discretization of S over h).
  void predict(double h, const VecDd& ubar);
  /// Sampled model, step 2: correction at a sample instant with bearing g, the measurement weighted
  /// by Q h in the Riccati update and by kappa Q h in the state update (information form), so that
  /// it reduces to the continuous correction as h -> 0 and is a contraction for every h.
  void correct(const VecDd& g, double h);

  const State& x() const;
  const Cov& M() const;
  void set(const State& x, const Cov& M);
  VecDd pbar() const;
  VecDd vbar() const;

 private:
  int d_;
  RiccatiGains gains_;
  State x_;
  Cov M_;
};

extern template class EdgeObserver<2>;
extern template class EdgeObserver<3>;
extern template class EdgeObserver<Eigen::Dynamic>;

}  // namespace bpe

#pragma once
// One agent's share of the distributed Luenberger-type observer (TH-dec, eq:dist_observer,
// eq:estimator_pi). The leader term is the matrix form's Lambda C1 (p - p^) (kappa_o1 on p^,
// kappa_o2 on v^), not the gain 1 of eq:estimator_p1.
//
// For agent a the correction is  sum_k sigma_k (s_ak pbar^_k - (p^_a - p^_j))  [+ (p_1 - p^_1)]
// over incident edges k (s_ak = +1 if a is the tail of k, -1 if the head; sigma_k = I on PE
// edges, pi_{gbar_k} otherwise, pbar^_k = 0 on non-PE edges). It is affine in p^_a:  b - D p^_a.
//
// Sampled model (docs/math.md, "Distributed observer"): exact double-integrator prediction with u
// held, the correction implicit over the interval. Its error transition is (I - h A_cl)^{-1} with
// A_cl = [-kappa_o1 D, I; -kappa_o2 D, 0], A-stable: spectral radius < 1 for every h > 0 and
// every D > 0. No heap allocation for fixed D.

#include "bpe/core/types.hpp"

namespace bpe {

template <int D>
class DistributedObserver {
 public:
  using VecDd = VecD<D>;
  using MatDd = MatD<D>;

  /// Innovation b - D p^_a accumulated from the incident edges and the leader's fix.
  struct Innovation {
    MatDd Dm;  ///< sum of sigma_k (+ I at the leader)
    VecDd b;   ///< sum of sigma_k (s_ak pbar^_k + p^_j) (+ p_1 at the leader)
    explicit Innovation(int d);
    void add_edge(const MatDd& sigma_k, const VecDd& signed_pbar_hat, const VecDd& p_hat_j);
    /// add_edge with sigma_k = I (a PE edge).
    void add_pe_edge(const VecDd& signed_pbar_hat, const VecDd& p_hat_j);
    void add_leader_fix(const VecDd& p_1);
    VecDd evaluate(const VecDd& p_hat_a) const { return b - Dm * p_hat_a; }
  };

  DistributedObserver(int d, double kappa_o1, double kappa_o2, const VecDd& p_hat0,
                      const VecDd& v_hat0);

  int dim() const { return d_; }
  double kappa_o1() const { return kappa_o1_; }
  double kappa_o2() const { return kappa_o2_; }

  /// Continuous model: (p^', v^') = (v^ + kappa_o1 e, u + kappa_o2 e), e = b - D p^.
  void derivative(const VecDd& p_hat, const VecDd& v_hat, const Innovation& inn, const VecDd& u,
                  VecDd& dp, VecDd& dv) const;
  /// Sampled model: one sample interval h with u held and the innovation from data predicted to
  /// the end of the interval; stable for every h with the paper's gains.
  ///   p+ = (I + h (kappa_o1 + h kappa_o2) D)^{-1} (p + h v + h^2/2 u + h (kappa_o1 + h kappa_o2)
  ///   b) v+ = v + h u + h kappa_o2 (b - D p+)
  void step(double h, const Innovation& inn, const VecDd& u);

  const VecDd& p_hat() const;
  const VecDd& v_hat() const;
  void set(const VecDd& p_hat, const VecDd& v_hat);

 private:
  int d_;
  double kappa_o1_, kappa_o2_;
  VecDd p_hat_, v_hat_;
};

extern template class DistributedObserver<2>;
extern template class DistributedObserver<3>;
extern template class DistributedObserver<Eigen::Dynamic>;

}  // namespace bpe

#include "bpe/core/distributed_observer.hpp"

namespace bpe {

template <int D>
DistributedObserver<D>::Innovation::Innovation(int d) : Dm(MatDd::Zero(d, d)), b(VecDd::Zero(d)) {
  BPE_DEMAND(d >= 1 && (D == Eigen::Dynamic || d == D));
}

template <int D>
void DistributedObserver<D>::Innovation::add_edge(const MatDd& sigma_k,
                                                  const VecDd& signed_pbar_hat,
                                                  const VecDd& p_hat_j) {
  BPE_DEMAND(sigma_k.rows() == Dm.rows() && sigma_k.cols() == Dm.cols());
  BPE_DEMAND(signed_pbar_hat.size() == b.size() && p_hat_j.size() == b.size());
  // eq:estimator_pi: sigma_k (s_ak pbar^_k - (p^_a - p^_j)) = sigma_k (s_ak pbar^_k + p^_j) -
  // sigma_k p^_a.
  Dm += sigma_k;
  b.noalias() += sigma_k * (signed_pbar_hat + p_hat_j);
}

template <int D>
void DistributedObserver<D>::Innovation::add_pe_edge(const VecDd& signed_pbar_hat,
                                                     const VecDd& p_hat_j) {
  BPE_DEMAND(signed_pbar_hat.size() == b.size() && p_hat_j.size() == b.size());
  Dm.diagonal().array() += 1.0;
  b += signed_pbar_hat + p_hat_j;
}

template <int D>
void DistributedObserver<D>::Innovation::add_leader_fix(const VecDd& p_1) {
  BPE_DEMAND(p_1.size() == b.size());
  // eq:dist_observer: the leader term C1 (p - p^) enters with the same gains Lambda as the edges.
  Dm.diagonal().array() += 1.0;
  b += p_1;
}

template <int D>
DistributedObserver<D>::DistributedObserver(int d, double kappa_o1, double kappa_o2,
                                            const VecDd& p_hat0, const VecDd& v_hat0)
    : d_(d), kappa_o1_(kappa_o1), kappa_o2_(kappa_o2), p_hat_(p_hat0), v_hat_(v_hat0) {
  BPE_DEMAND(d >= 1 && (D == Eigen::Dynamic || d == D));
  BPE_DEMAND(p_hat0.size() == d && v_hat0.size() == d);
  BPE_DEMAND(kappa_o1 > 0.0 && kappa_o2 > 0.0);
}

template <int D>
void DistributedObserver<D>::derivative(const VecDd& p_hat, const VecDd& v_hat,
                                        const Innovation& inn, const VecDd& u, VecDd& dp,
                                        VecDd& dv) const {
  BPE_DEMAND(p_hat.size() == d_ && v_hat.size() == d_ && u.size() == d_ && inn.b.size() == d_);
  // eq:dist_observer, agent a's rows: Lambda (b - D p^_a).
  const VecDd e = inn.evaluate(p_hat);
  dp = v_hat + kappa_o1_ * e;
  dv = u + kappa_o2_ * e;
}

template <int D>
void DistributedObserver<D>::step(double h, const Innovation& inn, const VecDd& u) {
  BPE_DEMAND(h > 0.0 && u.size() == d_ && inn.b.size() == d_);
  // Backward Euler of the correction with the double-integrator part exact (docs/math.md):
  // (I - h A_cl) x+ = x + [-h^2/2 u; h u] + h Lambda b, solved by eliminating v+.
  const double k_eff = kappa_o1_ + h * kappa_o2_;
  MatDd Ap = (h * k_eff) * inn.Dm;
  Ap.diagonal().array() += 1.0;
  const VecDd rhs = p_hat_ + h * v_hat_ + (0.5 * h * h) * u + (h * k_eff) * inn.b;
  // I + h k_eff D is symmetric positive definite (D is a sum of projections, PSD).
  p_hat_ = Eigen::LLT<MatDd>(Ap).solve(rhs);
  v_hat_ += h * u + (h * kappa_o2_) * inn.evaluate(p_hat_);
}

template <int D>
const typename DistributedObserver<D>::VecDd& DistributedObserver<D>::p_hat() const {
  return p_hat_;
}

template <int D>
const typename DistributedObserver<D>::VecDd& DistributedObserver<D>::v_hat() const {
  return v_hat_;
}

template <int D>
void DistributedObserver<D>::set(const VecDd& p_hat, const VecDd& v_hat) {
  BPE_DEMAND(p_hat.size() == d_ && v_hat.size() == d_);
  p_hat_ = p_hat;
  v_hat_ = v_hat;
}

template class DistributedObserver<2>;
template class DistributedObserver<3>;
template class DistributedObserver<Eigen::Dynamic>;

}  // namespace bpe

#include "bpe/core/edge_observer.hpp"

namespace bpe {

namespace {

/// S^{-1} B for a symmetric positive definite S (the innovation covariance, never singular: it
/// holds the measurement noise r I). Fixed sizes up to 4 use Eigen's closed-form inverse, much
/// cheaper than a Cholesky solve with a matrix right-hand side; other sizes a Cholesky solve.
template <class S, class B>
auto spd_solve(const S& s, const B& b) {
  using Mat = typename S::PlainObject;
  using Rhs = typename B::PlainObject;
  if constexpr (Mat::RowsAtCompileTime != Eigen::Dynamic && Mat::RowsAtCompileTime <= 4) {
    const Mat inv = Mat(s).inverse();
    return Rhs(inv * b);
  } else {
    return Rhs(Eigen::LLT<Mat>(s).solve(b));
  }
}

}  // namespace

template <int D>
EdgeObserver<D>::EdgeObserver(int d, const RiccatiGains& gains, const VecDd& pbar0,
                              const VecDd& vbar0)
    : d_(d), gains_(gains) {
  BPE_DEMAND(d >= 1 && (D == Eigen::Dynamic || d == D));
  BPE_DEMAND(pbar0.size() == d && vbar0.size() == d);
  BPE_DEMAND(gains.kappa > 0.0 && gains.m0 > 0.0 && gains.q > 0.0 && gains.s >= 0.0);
  x_.resize(2 * d);
  x_ << pbar0, vbar0;
  M_ = gains.m0 * Cov::Identity(2 * d, 2 * d);
}

template <int D>
int EdgeObserver<D>::dim() const {
  return d_;
}

template <int D>
const RiccatiGains& EdgeObserver<D>::gains() const {
  return gains_;
}

template <int D>
void EdgeObserver<D>::derivative(const State& x, const Cov& M, const VecDd& g, const VecDd& ubar,
                                 State& dx, Cov& dM) const {
  const int d = d_;
  BPE_DEMAND(x.size() == 2 * d && M.rows() == 2 * d && M.cols() == 2 * d);
  BPE_DEMAND(g.size() == d && ubar.size() == d);
  const double q = gains_.q;
  const MatDd P = projection(g);
  // M C^T = M [pi_g; 0] = M(:, 1:d) pi_g; C^T Q C = q diag(pi_g, 0) since pi_g^2 = pi_g.
  const Eigen::Matrix<double, N, D> W = M.template block<N, D>(0, 0, 2 * d, d) * P;
  const VecDd Cx = P * x.head(d);
  // eq:observer_ij: x' = A x + B ubar - kappa M C^T Q C x.
  dx.noalias() = -(gains_.kappa * q) * (W * Cx);
  dx.head(d) += x.tail(d);
  dx.tail(d) += ubar;
  // relativeM: M' = A M + M A^T - M C^T Q C M + S.
  dM.noalias() = -q * (W * W.transpose());
  dM.diagonal().array() += gains_.s;
  dM.template block<D, D>(0, 0, d, d) +=
      M.template block<D, D>(d, 0, d, d) + M.template block<D, D>(0, d, d, d);
  dM.template block<D, D>(0, d, d, d) += M.template block<D, D>(d, d, d, d);
  dM.template block<D, D>(d, 0, d, d) += M.template block<D, D>(d, d, d, d);
}

template <int D>
void EdgeObserver<D>::predict(double h, const VecDd& ubar) {
  const int d = d_;
  BPE_DEMAND(h >= 0.0 && ubar.size() == d);
  // x <- F x + G ubar, F = [I hI; 0 I], G = [h^2/2 I; h I]: exact for the double integrator.
  x_.head(d) += h * x_.tail(d) + (0.5 * h * h) * ubar;
  x_.tail(d) += h * ubar;
  // M <- F M F^T blockwise (M22 is unchanged).
  auto M11 = M_.template block<D, D>(0, 0, d, d);
  auto M12 = M_.template block<D, D>(0, d, d, d);
  auto M21 = M_.template block<D, D>(d, 0, d, d);
  const auto M22 = M_.template block<D, D>(d, d, d, d);
  M11 += h * (M12 + M21) + (h * h) * M22;
  M12 += h * M22;
  M21 += h * M22;
  // + S_d = int_0^h e^{A t} S e^{A^T t} dt = s [(h + h^3/3) I, h^2/2 I; h^2/2 I, h I].
  const double s = gains_.s;
  for (int r = 0; r < d; ++r) {
    M_(r, r) += s * (h + h * h * h / 3.0);
    M_(r, d + r) += s * 0.5 * h * h;
    M_(d + r, r) += s * 0.5 * h * h;
    M_(d + r, d + r) += s * h;
  }
}

template <int D>
void EdgeObserver<D>::correct(const VecDd& g, double h) {
  const int d = d_;
  BPE_DEMAND(h > 0.0 && g.size() == d);
  const MatDd P = projection(g);
  // C = pi_g [I 0]; CM = C M (d x 2d), Sc = C M C^T.
  const Eigen::Matrix<double, D, N> CM = P * M_.template block<D, N>(0, 0, d, 2 * d);
  const MatDd Sc = CM.template block<D, D>(0, 0, d, d) * P;
  const MatDd I_d = MatDd::Identity(d, d);
  // State: x <- x - M C^T (C M C^T + R_x)^{-1} C x with R_x = (kappa q h)^{-1} I (measurement 0).
  const double r_x = 1.0 / (gains_.kappa * gains_.q * h);
  const VecDd Cx = P * x_.head(d);
  x_.noalias() -= CM.transpose() * spd_solve(Sc + r_x * I_d, Cx);
  // Riccati: Joseph form with R = (q h)^{-1} I, K = M C^T S^{-1}: symmetric and positive
  // definite by construction; equals M^{-1} <- M^{-1} + C^T Q h C.
  const double r = 1.0 / (gains_.q * h);
  const Eigen::Matrix<double, N, D> K = spd_solve(Sc + r * I_d, CM).transpose();
  // (I - K C) M (I - K C)^T + r K K^T expanded with C = [pi_g 0]: A = M - K C M, then
  // A - (A C^T) K^T + r K K^T (a third of the products of the 2d x 2d form).
  const Cov A = M_ - K * CM;
  const Eigen::Matrix<double, N, D> AC = A.template block<N, D>(0, 0, 2 * d, d) * P;
  M_.noalias() = A - AC * K.transpose();
  M_.noalias() += r * (K * K.transpose());
  M_ = 0.5 * (M_ + M_.transpose()).eval();
}

template <int D>
const typename EdgeObserver<D>::State& EdgeObserver<D>::x() const {
  return x_;
}

template <int D>
const typename EdgeObserver<D>::Cov& EdgeObserver<D>::M() const {
  return M_;
}

template <int D>
void EdgeObserver<D>::set(const State& x, const Cov& M) {
  BPE_DEMAND(x.size() == 2 * d_ && M.rows() == 2 * d_ && M.cols() == 2 * d_);
  x_ = x;
  M_ = M;
}

template <int D>
typename EdgeObserver<D>::VecDd EdgeObserver<D>::pbar() const {
  return x_.head(d_);
}

template <int D>
typename EdgeObserver<D>::VecDd EdgeObserver<D>::vbar() const {
  return x_.tail(d_);
}

template class EdgeObserver<2>;
template class EdgeObserver<3>;
template class EdgeObserver<Eigen::Dynamic>;

}  // namespace bpe

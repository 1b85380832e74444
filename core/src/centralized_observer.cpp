#include "bpe/core/centralized_observer.hpp"

#include "bpe/core/geometry.hpp"

namespace bpe {

CentralizedObserver::CentralizedObserver(const Graph& graph, int d, int leader,
                                         const RiccatiGains& gains, const Vec& p_hat0,
                                         const Vec& v_hat0)
    : graph_(graph), d_(d), leader_(leader), gains_(gains) {
  const int dn = d * graph.num_agents();
  BPE_DEMAND(d >= 1 && leader >= 0 && leader < graph.num_agents());
  BPE_DEMAND(p_hat0.size() == dn && v_hat0.size() == dn);
  BPE_DEMAND(gains.kappa > 0.0 && gains.m0 > 0.0 && gains.q > 0.0 && gains.s >= 0.0);
  x_.resize(2 * dn);
  x_ << p_hat0, v_hat0;
  M_ = gains.m0 * Mat::Identity(2 * dn, 2 * dn);
}

int CentralizedObserver::dim() const { return d_; }

int CentralizedObserver::num_agents() const { return graph_.num_agents(); }

Mat CentralizedObserver::output_matrix(const Vec& gbar, const std::vector<bool>& edge_ok,
                                       bool fix_ok) const {
  const int d = d_;
  const int m = graph_.num_edges();
  BPE_DEMAND(gbar.size() == d * m);
  BPE_DEMAND(edge_ok.empty() || static_cast<int>(edge_ok.size()) == m);
  // eq:LB restricted to the available edges: sum_k Hbar_k^T pi_{gbar_k} Hbar_k.
  Mat Cp = Mat::Zero(d * num_agents(), d * num_agents());
  for (int k = 0; k < m; ++k) {
    if (!edge_ok.empty() && !edge_ok[k]) continue;
    const Edge& e = graph_.edge(k);
    const Mat P = projection(gbar.segment(d * k, d));
    Cp.block(d * e.i, d * e.i, d, d) += P;
    Cp.block(d * e.j, d * e.j, d, d) += P;
    Cp.block(d * e.i, d * e.j, d, d) -= P;
    Cp.block(d * e.j, d * e.i, d, d) -= P;
  }
  // eq:n-systems: C1 = diag(.., I_d at the leader, ..).
  if (fix_ok) Cp.block(d * leader_, d * leader_, d, d).diagonal().array() += 1.0;
  return Cp;
}

void CentralizedObserver::derivative(const Vec& x, const Mat& M, const Vec& gbar,
                                     const Vec& p_leader, const Vec& u, Vec& dx, Mat& dM) const {
  const int d = d_;
  const int dn = d * num_agents();
  BPE_DEMAND(x.size() == 2 * dn && M.rows() == 2 * dn && M.cols() == 2 * dn);
  BPE_DEMAND(p_leader.size() == d && u.size() == dn);
  const double q = gains_.q;
  const Mat Cp = output_matrix(gbar, {}, true);
  // y - C x = C1 p - (L_B + C1) p^.
  Vec innovation = -Cp * x.head(dn);
  innovation.segment(d * leader_, d) += p_leader;
  const Mat W = M.leftCols(dn) * Cp;  // M C^T (Cp is symmetric)
  // eq:observer: x' = A x + B u + kappa M C^T Q (y - C x).
  dx.noalias() = (gains_.kappa * q) * (W * innovation);
  dx.head(dn) += x.tail(dn);
  dx.tail(dn) += u;
  // riccati: M' = A M + M A^T - M C^T Q C M + S.
  dM.noalias() = -q * (W * W.transpose());
  dM.diagonal().array() += gains_.s;
  dM.topLeftCorner(dn, dn) += M.bottomLeftCorner(dn, dn) + M.topRightCorner(dn, dn);
  dM.topRightCorner(dn, dn) += M.bottomRightCorner(dn, dn);
  dM.bottomLeftCorner(dn, dn) += M.bottomRightCorner(dn, dn);
}

void CentralizedObserver::predict(double h, const Vec& u) {
  const int dn = d_ * num_agents();
  BPE_DEMAND(h >= 0.0 && u.size() == dn);
  // Exact double-integrator transition F = [I hI; 0 I], G = [h^2/2 I; h I].
  x_.head(dn) += h * x_.tail(dn) + (0.5 * h * h) * u;
  x_.tail(dn) += h * u;
  // M <- F M F^T + S_d (see EdgeObserver::predict).
  M_.topLeftCorner(dn, dn) += h * (M_.topRightCorner(dn, dn) + M_.bottomLeftCorner(dn, dn)) +
                              (h * h) * M_.bottomRightCorner(dn, dn);
  M_.topRightCorner(dn, dn) += h * M_.bottomRightCorner(dn, dn);
  M_.bottomLeftCorner(dn, dn) += h * M_.bottomRightCorner(dn, dn);
  const double s = gains_.s;
  for (int r = 0; r < dn; ++r) {
    M_(r, r) += s * (h + h * h * h / 3.0);
    M_(r, dn + r) += s * 0.5 * h * h;
    M_(dn + r, r) += s * 0.5 * h * h;
    M_(dn + r, dn + r) += s * h;
  }
}

void CentralizedObserver::correct(const Vec& gbar, const Vec& p_leader, double h,
                                  const std::vector<bool>& edge_ok, bool fix_ok) {
  const int d = d_;
  const int dn = d * num_agents();
  BPE_DEMAND(h > 0.0 && p_leader.size() == d);
  BPE_DEMAND(static_cast<int>(edge_ok.size()) == graph_.num_edges());
  const Mat Cp = output_matrix(gbar, edge_ok, fix_ok);
  const Mat CM = Cp * M_.topRows(dn);   // C M
  const Mat Sc = CM.leftCols(dn) * Cp;  // C M C^T
  const Mat I_dn = Mat::Identity(dn, dn);
  Vec innovation = -Cp * x_.head(dn);  // y - C x
  if (fix_ok) innovation.segment(d * leader_, d) += p_leader;
  // State with R_x = (kappa q h)^{-1} I; rows of lost samples are zero in C and in y - C x.
  const double r_x = 1.0 / (gains_.kappa * gains_.q * h);
  x_.noalias() += CM.transpose() * Eigen::LLT<Mat>(Sc + r_x * I_dn).solve(innovation);
  // Riccati in Joseph form with R = (q h)^{-1} I (see EdgeObserver::correct).
  const double r = 1.0 / (gains_.q * h);
  const Mat K = Eigen::LLT<Mat>(Sc + r * I_dn).solve(CM).transpose();
  Mat IKC = Mat::Identity(2 * dn, 2 * dn);
  IKC.leftCols(dn).noalias() -= K * Cp;
  const Mat MIKC = M_ * IKC.transpose();
  M_.noalias() = IKC * MIKC;
  M_.noalias() += r * (K * K.transpose());
  M_ = 0.5 * (M_ + M_.transpose()).eval();
}

const Vec& CentralizedObserver::x() const { return x_; }

const Mat& CentralizedObserver::M() const { return M_; }

void CentralizedObserver::set(const Vec& x, const Mat& M) {
  const int dn = d_ * num_agents();
  BPE_DEMAND(x.size() == 2 * dn && M.rows() == 2 * dn && M.cols() == 2 * dn);
  x_ = x;
  M_ = M;
}

Vec CentralizedObserver::p_hat() const { return x_.head(d_ * num_agents()); }

Vec CentralizedObserver::v_hat() const { return x_.tail(d_ * num_agents()); }

}  // namespace bpe

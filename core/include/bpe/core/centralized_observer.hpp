#pragma once
// Centralized Riccati observer of thm:centralize over the stacked state x = (p, v) in R^{2dn}:
//   eq:observer: x' = A x + B u + K (y - C x), K = kappa M C^T Q, C = [L_B(p) + C1, 0],
//   y = C x = C1 p (because L_B(p) p = 0), i.e. the leader's fix in the leader's block, 0
//   elsewhere; riccati:     M' = A M + M A^T - M C^T Q C M + S.
// L_B is built from the bearings the observer is given (measured, possibly noisy).
//
// Sampled model: the same continuous-discrete pair as EdgeObserver (docs/math.md): exact
// propagation of the double integrators and of M between samples, correction with the weight
// R^{-1} = Q h (kappa Q h for the state) at the samples.

#include <vector>

#include "bpe/core/graph.hpp"
#include "bpe/core/observers.hpp"
#include "bpe/core/types.hpp"

namespace bpe {

class CentralizedObserver {
 public:
  /// M(0) = m0 I (the paper's Fig. 2 uses m0 = 1). p_hat0, v_hat0 are stacked (dn).
  CentralizedObserver(const Graph& graph, int d, int leader, const RiccatiGains& gains,
                      const Vec& p_hat0, const Vec& v_hat0);

  int dim() const;
  int num_agents() const;
  int leader() const { return leader_; }
  const Graph& graph() const { return graph_; }
  const RiccatiGains& gains() const { return gains_; }

  /// Continuous model: (x', M') at (x, M); gbar stacked unit bearings (dm), p_leader (d), u (dn).
  void derivative(const Vec& x, const Mat& M, const Vec& gbar, const Vec& p_leader, const Vec& u,
                  Vec& dx, Mat& dM) const;

  /// Sampled model: exact propagation over h with u held.
  void predict(double h, const Vec& u);
  /// Sampled model: correction at a sample instant (weights Q h and kappa Q h as in EdgeObserver).
  /// edge_ok[k] false leaves edge k out (bearing lost); fix_ok false leaves the leader row out.
  void correct(const Vec& gbar, const Vec& p_leader, double h, const std::vector<bool>& edge_ok,
               bool fix_ok);

  const Vec& x() const;
  const Mat& M() const;
  void set(const Vec& x, const Mat& M);
  Vec p_hat() const;  ///< dn
  Vec v_hat() const;  ///< dn

 private:
  /// L_B over the edges with edge_ok[k] (all if empty), + C1 if fix_ok: the position block of C.
  Mat output_matrix(const Vec& gbar, const std::vector<bool>& edge_ok, bool fix_ok) const;

  Graph graph_;
  int d_;
  int leader_;
  RiccatiGains gains_;
  Vec x_;
  Mat M_;
};

}  // namespace bpe

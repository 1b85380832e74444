#pragma once
// Independent reference for cross-checks: the paper's stacked matrix forms, written once more
// without the per-edge and per-agent classes of bpe::core, as one state vector integrated by a
// fixed-step classical Runge-Kutta 4 with a deterministic step schedule.
//
//   kCentralizedObserver:    eq:observer + riccati, C = [L_B(p) + C1, 0], L_B = Hbar^T Pi Hbar.
//   kDecentralizedObserver:  the PE edge observers stacked (eq:observer_ij + relativeM with
//                            Cbar = blockdiag(pi_{gbar_k}) [I 0] and one dense Riccati matrix),
//                            then eq:dist_observer in matrix form.
//   kDecentralizedClosedLoop: the decentralized observer, eq:control and the true double
//                            integrators (eq:n-systems) integrated together.
//
// Conventions as in docs/math.md: pbar_k = p_i - p_j, ubar_k = u_i - u_j, leader term
// Lambda C1 (p - p^), zero initial relative estimates unless given. Noise off, no delay.
//
// Usage:
//   DenseReferenceConfig cfg = ...;            // graph, gains, motion, initial conditions
//   DenseReference ref(cfg);
//   std::vector<DenseSample> out = ref.run(2.0, 0.5);   // t = 0, 0.5, ..., 2.0

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <stdexcept>
#include <utility>
#include <vector>

#include "bpe/core/controller.hpp"
#include "bpe/core/graph.hpp"
#include "bpe/core/observers.hpp"
#include "bpe/core/trajectory.hpp"
#include "bpe/core/types.hpp"

namespace bpe::test {

/// Stacked (dn) position, velocity and acceleration of a formation at one time.
struct StackedMotion {
  Vec p, v, a;
};
using MotionFunction = std::function<StackedMotion(double t)>;

/// Stacks per-agent trajectories (e.g. a Scenario's) into one MotionFunction.
inline MotionFunction stack_trajectories(std::vector<Trajectory> agents) {
  return [agents = std::move(agents)](double t) {
    const int n = static_cast<int>(agents.size());
    const int d = agents.front().dim();
    StackedMotion m{Vec(d * n), Vec(d * n), Vec(d * n)};
    for (int i = 0; i < n; ++i) {
      m.p.segment(d * i, d) = agents[i].position(t);
      m.v.segment(d * i, d) = agents[i].velocity(t);
      m.a.segment(d * i, d) = agents[i].acceleration(t);
    }
    return m;
  };
}

struct DenseReferenceConfig {
  enum class Mode { kCentralizedObserver, kDecentralizedObserver, kDecentralizedClosedLoop };
  Mode mode = Mode::kDecentralizedObserver;
  Graph graph{2, {{0, 1}}};
  int d = 3;
  int leader = 0;
  RiccatiGains centralized_gains{10.0, 1.0, 10.0, 0.01};
  RiccatiGains edge_gains{10.0, 100.0, 10.0, 0.01};
  double kappa_o1 = 10.0;
  double kappa_o2 = 5.0;
  ControllerGains controller;
  std::vector<bool> pe_edge;  ///< per edge; decentralized modes only
  /// Observer-only modes: the true motion. Closed loop: the desired motion (p*, v*, u*).
  MotionFunction motion;
  Vec p0, v0;                ///< closed loop: initial true state (dn); ignored otherwise
  Vec p_hat0, v_hat0;        ///< initial estimates (dn)
  Vec pbar_hat0, vbar_hat0;  ///< initial relative estimates (dm, PE entries used); empty = 0
  /// RK4 schedule: `stiff_step` up to `stiff_until` (the edge Riccati gain ~ kappa q m0 at start),
  /// `step` afterwards. Each output interval is split into equal steps no longer than these.
  double stiff_step = 1e-5;
  double stiff_until = 0.05;
  double step = 1e-4;
};

/// One output time of the reference. p, v are the truth; pbar_hat, vbar_hat (dm) the edge
/// observers' estimates (zero on non-PE edges, empty for the centralized observer).
struct DenseSample {
  double t = 0.0;
  Vec p_hat, v_hat, p, v;
  Vec pbar_hat, vbar_hat;
  Mat M;  ///< centralized: the 2dn x 2dn Riccati matrix; decentralized: the stacked edge one
};

class DenseReference {
 public:
  /// @throws std::invalid_argument on inconsistent sizes in the configuration.
  explicit DenseReference(DenseReferenceConfig cfg) : cfg_(std::move(cfg)) {
    const int d = cfg_.d, n = cfg_.graph.num_agents(), m = cfg_.graph.num_edges();
    dn_ = d * n;
    if (!cfg_.motion) throw std::invalid_argument("dense reference: no motion function");
    if (cfg_.p_hat0.size() != dn_ || cfg_.v_hat0.size() != dn_) {
      throw std::invalid_argument("dense reference: p_hat0 and v_hat0 need d n entries");
    }
    if (closed_loop() && (cfg_.p0.size() != dn_ || cfg_.v0.size() != dn_)) {
      throw std::invalid_argument("dense reference: closed loop needs p0 and v0 (d n entries)");
    }
    // Hbar = H (x) I_d, written out from the edge list (eq:Laplacian).
    Hbar_ = Mat::Zero(d * m, dn_);
    for (int k = 0; k < m; ++k) {
      const Edge& e = cfg_.graph.edge(k);
      Hbar_.block(d * k, d * e.i, d, d) = Mat::Identity(d, d);
      Hbar_.block(d * k, d * e.j, d, d) = -Mat::Identity(d, d);
    }
    C1_ = Mat::Zero(dn_, dn_);
    C1_.block(d * cfg_.leader, d * cfg_.leader, d, d) = Mat::Identity(d, d);
    if (!centralized()) {
      if (static_cast<int>(cfg_.pe_edge.size()) != m) {
        throw std::invalid_argument("dense reference: pe_edge needs one flag per edge");
      }
      for (int k = 0; k < m; ++k) {
        if (cfg_.pe_edge[k]) pe_.push_back(k);
      }
    }
    nm_ = d * static_cast<int>(pe_.size());  // size of the stacked relative position
    // Selects the PE edges' blocks out of a dm stack.
    Spe_ = Mat::Zero(nm_, d * m);
    for (int l = 0; l < static_cast<int>(pe_.size()); ++l) {
      Spe_.block(d * l, d * pe_[l], d, d) = Mat::Identity(d, d);
    }
  }

  const DenseReferenceConfig& config() const { return cfg_; }

  /// Integrates from 0 to t_end; samples at t = 0, dt_out, 2 dt_out, ... (t_end included).
  std::vector<DenseSample> run(double t_end, double dt_out) const {
    if (!(t_end > 0.0) || !(dt_out > 0.0)) {
      throw std::invalid_argument("dense reference: t_end and dt_out must be positive");
    }
    Vec y = initial_state();
    std::vector<DenseSample> out;
    out.push_back(sample(0.0, y));
    const long n_out = std::lround(std::ceil(t_end / dt_out - 1e-9));
    double t = 0.0;
    for (long o = 1; o <= n_out; ++o) {
      const double t_next = std::min(t_end, o * dt_out);
      while (t < t_next) {
        // Deterministic schedule: the stiff step until stiff_until, never crossing it or t_next.
        const bool stiff = t < cfg_.stiff_until;
        const double t_stop = stiff ? std::min(t_next, cfg_.stiff_until) : t_next;
        const double h_max = stiff ? cfg_.stiff_step : cfg_.step;
        const long steps = std::max(1L, std::lround(std::ceil((t_stop - t) / h_max - 1e-9)));
        const double h = (t_stop - t) / static_cast<double>(steps);
        for (long s = 0; s < steps; ++s) rk4_step(t + s * h, h, y);
        t = t_stop;
      }
      out.push_back(sample(t, y));
    }
    return out;
  }

  /// The right-hand side of the whole system (exposed for tests of the reference itself).
  void rhs(double t, const Vec& y, Vec& dy) const {
    const int d = cfg_.d, m = cfg_.graph.num_edges();
    dy.setZero(y.size());
    // Truth.
    const StackedMotion motion = cfg_.motion(t);
    Vec p, v;
    if (closed_loop()) {
      p = y.segment(0, dn_);
      v = y.segment(dn_, dn_);
    } else {
      p = motion.p;
      v = motion.v;
    }
    const int o = observer_offset();
    const Vec p_hat = y.segment(o, dn_), v_hat = y.segment(o + dn_, dn_);
    // Input: prescribed accelerations, or eq:control with the observer's estimates.
    Vec u = motion.a;
    if (closed_loop()) {
      u = -cfg_.controller.kp * (p_hat - motion.p) - cfg_.controller.kv * (v_hat - motion.v) +
          motion.a;
      dy.segment(0, dn_) = v;  // eq:n-systems
      dy.segment(dn_, dn_) = u;
    }
    // Bearings and Pi = diag(pi_{gbar_k}).
    const Vec pbar = Hbar_ * p;
    Mat Pi = Mat::Zero(d * m, d * m);
    for (int k = 0; k < m; ++k) {
      const Vec g = pbar.segment(d * k, d) / pbar.segment(d * k, d).norm();
      Pi.block(d * k, d * k, d, d) = Mat::Identity(d, d) - g * g.transpose();
    }
    if (centralized()) {
      const RiccatiGains& G = cfg_.centralized_gains;
      const int nx = 2 * dn_;
      const Mat M = Eigen::Map<const Mat>(y.data() + o + nx, nx, nx);
      Mat C = Mat::Zero(dn_, nx);
      C.leftCols(dn_) = Hbar_.transpose() * Pi * Hbar_ + C1_;  // eq:LB, eq:n-systems
      const Vec y_out = C1_ * p;
      const Mat Q = G.q * Mat::Identity(dn_, dn_);
      const Mat A = system_matrix(dn_);
      Vec x(nx);
      x << p_hat, v_hat;
      Mat B = Mat::Zero(nx, dn_);
      B.bottomRows(dn_) = Mat::Identity(dn_, dn_);
      // eq:observer, riccati.
      const Mat K = G.kappa * M * C.transpose() * Q;
      dy.segment(o, nx) = A * x + B * u + K * (y_out - C * x);
      const Mat dM =
          A * M + M * A.transpose() - M * C.transpose() * Q * C * M + G.s * Mat::Identity(nx, nx);
      Eigen::Map<Mat>(dy.data() + o + nx, nx, nx) = dM;
      return;
    }
    // Stacked edge observers over the PE edges: xbar = (pbar^_PE, vbar^_PE), 2 nm.
    const RiccatiGains& G = cfg_.edge_gains;
    const int ne = 2 * nm_;
    const int oe = o + 2 * dn_;
    const Vec xbar = y.segment(oe, ne);
    const Mat Mbar = Eigen::Map<const Mat>(y.data() + oe + ne, ne, ne);
    Mat Cbar = Mat::Zero(nm_, ne);
    Cbar.leftCols(nm_) = Spe_ * Pi * Spe_.transpose();  // blockdiag(pi_{gbar_k}) [I 0]
    const Mat Abar = system_matrix(nm_);
    Mat Bbar = Mat::Zero(ne, nm_);
    Bbar.bottomRows(nm_) = Mat::Identity(nm_, nm_);
    const Vec ubar = Spe_ * Hbar_ * u;  // ubar_k = u_i - u_j
    const Mat Qbar = G.q * Mat::Identity(nm_, nm_);
    // eq:observer_ij (implicit output 0), relativeM.
    const Mat Kbar = G.kappa * Mbar * Cbar.transpose() * Qbar;
    dy.segment(oe, ne) = Abar * xbar + Bbar * ubar - Kbar * Cbar * xbar;
    Eigen::Map<Mat>(dy.data() + oe + ne, ne, ne) = Abar * Mbar + Mbar * Abar.transpose() -
                                                   Mbar * Cbar.transpose() * Qbar * Cbar * Mbar +
                                                   G.s * Mat::Identity(ne, ne);
    // eq:dist_observer: Sigmabar = diag(sigma_k), sigma_k = I on PE edges, pi otherwise;
    // pbar^ = 0 on non-PE edges.
    Mat Sigma = Pi;
    for (int k : pe_) Sigma.block(d * k, d * k, d, d) = Mat::Identity(d, d);
    const Vec pbar_hat = Spe_.transpose() * xbar.head(nm_);
    const Vec e = Hbar_.transpose() * Sigma * (pbar_hat - Hbar_ * p_hat) + C1_ * (p - p_hat);
    dy.segment(o, dn_) = v_hat + cfg_.kappa_o1 * e;
    dy.segment(o + dn_, dn_) = u + cfg_.kappa_o2 * e;
  }

 private:
  bool centralized() const { return cfg_.mode == DenseReferenceConfig::Mode::kCentralizedObserver; }
  bool closed_loop() const {
    return cfg_.mode == DenseReferenceConfig::Mode::kDecentralizedClosedLoop;
  }
  int observer_offset() const { return closed_loop() ? 2 * dn_ : 0; }

  static Mat system_matrix(int k) {  // A = [0 I; 0 0]
    Mat A = Mat::Zero(2 * k, 2 * k);
    A.topRightCorner(k, k) = Mat::Identity(k, k);
    return A;
  }

  Vec initial_state() const {
    const int o = observer_offset();
    const int ne = 2 * nm_;
    const int size = centralized() ? o + 2 * dn_ + 4 * dn_ * dn_ : o + 2 * dn_ + ne + ne * ne;
    Vec y = Vec::Zero(size);
    if (closed_loop()) y << cfg_.p0, cfg_.v0, Vec::Zero(size - 2 * dn_);
    y.segment(o, dn_) = cfg_.p_hat0;
    y.segment(o + dn_, dn_) = cfg_.v_hat0;
    if (centralized()) {
      const int nx = 2 * dn_;
      Eigen::Map<Mat>(y.data() + o + nx, nx, nx) =
          cfg_.centralized_gains.m0 * Mat::Identity(nx, nx);
    } else {
      const int oe = o + 2 * dn_;
      if (cfg_.pbar_hat0.size() > 0) y.segment(oe, nm_) = Spe_ * cfg_.pbar_hat0;
      if (cfg_.vbar_hat0.size() > 0) y.segment(oe + nm_, nm_) = Spe_ * cfg_.vbar_hat0;
      Eigen::Map<Mat>(y.data() + oe + ne, ne, ne) = cfg_.edge_gains.m0 * Mat::Identity(ne, ne);
    }
    return y;
  }

  void rk4_step(double t, double h, Vec& y) const {
    Vec k1, k2, k3, k4;
    rhs(t, y, k1);
    rhs(t + 0.5 * h, y + 0.5 * h * k1, k2);
    rhs(t + 0.5 * h, y + 0.5 * h * k2, k3);
    rhs(t + h, y + h * k3, k4);
    y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }

  DenseSample sample(double t, const Vec& y) const {
    DenseSample s;
    s.t = t;
    const int o = observer_offset();
    if (closed_loop()) {
      s.p = y.segment(0, dn_);
      s.v = y.segment(dn_, dn_);
    } else {
      const StackedMotion motion = cfg_.motion(t);
      s.p = motion.p;
      s.v = motion.v;
    }
    s.p_hat = y.segment(o, dn_);
    s.v_hat = y.segment(o + dn_, dn_);
    if (centralized()) {
      const int nx = 2 * dn_;
      s.M = Eigen::Map<const Mat>(y.data() + o + nx, nx, nx);
    } else {
      const int oe = o + 2 * dn_;
      const int ne = 2 * nm_;
      s.pbar_hat = Spe_.transpose() * y.segment(oe, nm_);
      s.vbar_hat = Spe_.transpose() * y.segment(oe + nm_, nm_);
      s.M = Eigen::Map<const Mat>(y.data() + oe + ne, ne, ne);
    }
    return s;
  }

  DenseReferenceConfig cfg_;
  int dn_ = 0;
  int nm_ = 0;
  std::vector<int> pe_;
  Mat Hbar_, C1_, Spe_;
};

/// The paper's Section VI (sec:sim) setup: 4 agents in 3-D, H rows (1,2), (2,3), (3,4), (1,4),
/// agent 1 (index 0) the leader, bearings g_12 and g_14 PE, g_23 and g_34 constant.
namespace section6 {

inline constexpr int kD = 3;
inline constexpr int kN = 4;
inline const double kR = 2.0 * std::sqrt(2.0);
inline constexpr double kOmega = 2.0 * 3.14159265358979323846;  // sin(t / f), f = 1 / (2 pi)

inline Graph graph() { return Graph(kN, {{0, 1}, {1, 2}, {2, 3}, {0, 3}}); }
inline std::vector<bool> pe_edges() { return {true, false, false, true}; }

/// p_1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0], p_2 = [0, r, 0], p_3 = 0, p_4 = [r, 0, 0]: the
/// observer-only truth and the closed loop's desired formation.
inline StackedMotion motion(double t) {
  StackedMotion m{Vec::Zero(kD * kN), Vec::Zero(kD * kN), Vec::Zero(kD * kN)};
  const double s = std::sin(kOmega * t), c = std::cos(kOmega * t);
  for (int r = 0; r < 2; ++r) {
    m.p(r) = kR + 0.5 * kR * s;
    m.v(r) = 0.5 * kR * kOmega * c;
    m.a(r) = -0.5 * kR * kOmega * kOmega * s;
  }
  m.p(3 + 1) = kR;  // p_2
  m.p(9 + 0) = kR;  // p_4
  return m;
}

inline Vec stack(std::initializer_list<std::initializer_list<double>> rows) {
  Vec v(kD * static_cast<int>(rows.size()));
  int i = 0;
  for (const auto& row : rows) {
    for (double x : row) v(i++) = x;
  }
  return v;
}

/// Initial estimates of sec:sim (both observers and the closed loop).
inline Vec p_hat0() { return stack({{0, 1, 0}, {2, 0, 1}, {0, -1, 1}, {0, 0, 0}}); }
inline Vec v_hat0() { return stack({{0, 0, 0}, {1, 0, 0}, {1, -1, 0}, {0, 1, 0}}); }
/// Initial true state of the closed loop (sec:sim).
inline Vec p0_closed_loop() { return stack({{1, 0, 0}, {-1, 1, 1}, {0, 1, 0}, {0, 0, 0}}); }
inline Vec v0_closed_loop() { return stack({{0, 0, 1}, {1, -1, -1}, {1, 0, 1}, {0, 0, 0}}); }

/// Gains of Fig. 2 (centralized: kappa = 10, M(0) = I, Q = 10 I, S = 0.01 I), Fig. 3 (edge:
/// kappa_k = 10, M_k(0) = 100 I, Q_k = 10 I, S_k = 0.01 I, kappa_o1 = 10, kappa_o2 = 5) and Fig. 4
/// (kp = 5, kv = 2): the defaults of DenseReferenceConfig.
inline DenseReferenceConfig config(DenseReferenceConfig::Mode mode) {
  DenseReferenceConfig cfg;
  cfg.mode = mode;
  cfg.graph = graph();
  cfg.d = kD;
  cfg.leader = 0;
  cfg.pe_edge = pe_edges();
  cfg.motion = motion;
  cfg.p_hat0 = p_hat0();
  cfg.v_hat0 = v_hat0();
  cfg.p0 = p0_closed_loop();
  cfg.v0 = v0_closed_loop();
  return cfg;
}

}  // namespace section6

}  // namespace bpe::test

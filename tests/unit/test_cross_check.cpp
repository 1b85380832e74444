// Cross-check of the per-edge / per-agent classes against the dense stacked formulation of
// support/dense_reference.hpp (eq:observer + riccati; eq:observer_ij + relativeM stacked with
// eq:dist_observer; + eq:control and eq:n-systems for the closed loop), noise off, no delay, on
// the paper's Section VI scenario. The classes' derivative functions are assembled into one ODE
// integrated by core's integrate_dopri5 with tight tolerances; the reference is a fixed-step RK4.

#include <gtest/gtest.h>

#include <vector>

#include "bpe/core/centralized_observer.hpp"
#include "bpe/core/controller.hpp"
#include "bpe/core/distributed_observer.hpp"
#include "bpe/core/edge_observer.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/core/integrator.hpp"
#include "compare.hpp"
#include "dense_reference.hpp"

namespace bpe {
namespace {

namespace s6 = test::section6;
using test::CompareMatrices;
using test::DenseReference;
using test::DenseReferenceConfig;
using test::DenseSample;
using test::kCrossCheckTolerance;
using Mode = DenseReferenceConfig::Mode;

constexpr int D = s6::kD;
using VecDd = VecD<D>;
using MatDd = MatD<D>;

constexpr double kHorizon = 2.0;
constexpr double kDtOut = 0.5;

IntegratorOptions tight_options() {
  IntegratorOptions opt;
  opt.rel_tol = 1e-11;
  opt.abs_tol = 1e-13;
  opt.max_step = 1e-2;
  return opt;
}

// Integrates an assembled system and samples it at the reference's output times.
template <class System>
std::vector<DenseSample> run_assembled(const System& sys, double t_end, double dt_out) {
  Vec y = sys.initial_state();
  double h = 0.0;
  std::vector<DenseSample> out{sys.sample(0.0, y)};
  const long n_out = std::lround(t_end / dt_out);
  for (long o = 1; o <= n_out; ++o) {
    integrate_dopri5([&sys](double t, const Vec& s, Vec& ds) { sys.rhs(t, s, ds); },
                     (o - 1) * dt_out, o * dt_out, y, h, tight_options());
    out.push_back(sys.sample(o * dt_out, y));
  }
  return out;
}

// thm:centralize through CentralizedObserver::derivative.
class AssembledCentralized {
 public:
  explicit AssembledCentralized(const DenseReferenceConfig& cfg)
      : cfg_(cfg),
        obs_(cfg.graph, cfg.d, cfg.leader, cfg.centralized_gains, cfg.p_hat0, cfg.v_hat0),
        nx_(2 * cfg.d * cfg.graph.num_agents()) {}
  Vec initial_state() const {
    Vec y(nx_ + nx_ * nx_);
    y << obs_.x(), obs_.M().reshaped();
    return y;
  }
  void rhs(double t, const Vec& y, Vec& dy) const {
    const test::StackedMotion m = cfg_.motion(t);
    Vec dx;
    Mat dM;
    obs_.derivative(y.head(nx_), y.tail(nx_ * nx_).reshaped(nx_, nx_),
                    edge_bearings(cfg_.graph, m.p, cfg_.d),
                    m.p.segment(cfg_.d * cfg_.leader, cfg_.d), m.a, dx, dM);
    dy.resize(y.size());
    dy << dx, dM.reshaped();
  }
  DenseSample sample(double t, const Vec& y) const {
    DenseSample s;
    s.t = t;
    const test::StackedMotion m = cfg_.motion(t);
    s.p = m.p;
    s.v = m.v;
    s.p_hat = y.head(nx_ / 2);
    s.v_hat = y.segment(nx_ / 2, nx_ / 2);
    s.M = y.tail(nx_ * nx_).reshaped(nx_, nx_);
    return s;
  }

 private:
  DenseReferenceConfig cfg_;
  CentralizedObserver obs_;
  int nx_;
};

// lem:estimator_ij + TH-dec (+ eq:control) through EdgeObserver<3>::derivative and
// DistributedObserver<3>::derivative, agent by agent, edge by edge. State: [p, v (closed loop)],
// p^ (dn), v^ (dn), then per PE edge (x_k, M_k).
class AssembledDecentralized {
 public:
  static constexpr int kEdgeSize = 2 * D + 4 * D * D;
  explicit AssembledDecentralized(const DenseReferenceConfig& cfg)
      : cfg_(cfg), n_(cfg.graph.num_agents()), dn_(D * n_) {
    for (int k = 0; k < cfg.graph.num_edges(); ++k) {
      if (cfg.pe_edge[k]) {
        pe_index_.push_back(static_cast<int>(edges_.size()));
        edges_.emplace_back(D, cfg.edge_gains, VecDd::Zero(), VecDd::Zero());
      } else {
        pe_index_.push_back(-1);
      }
    }
    for (int a = 0; a < n_; ++a) {
      agents_.emplace_back(D, cfg.kappa_o1, cfg.kappa_o2, cfg.p_hat0.segment<D>(D * a),
                           cfg.v_hat0.segment<D>(D * a));
    }
  }
  bool closed_loop() const { return cfg_.mode == Mode::kDecentralizedClosedLoop; }
  int offset() const { return closed_loop() ? 2 * dn_ : 0; }
  int edge_offset(int k) const { return offset() + 2 * dn_ + kEdgeSize * pe_index_[k]; }

  Vec initial_state() const {
    Vec y(offset() + 2 * dn_ + kEdgeSize * static_cast<int>(edges_.size()));
    if (closed_loop()) y.head(2 * dn_) << cfg_.p0, cfg_.v0;
    y.segment(offset(), 2 * dn_) << cfg_.p_hat0, cfg_.v_hat0;
    for (int k = 0; k < cfg_.graph.num_edges(); ++k) {
      if (pe_index_[k] < 0) continue;
      const EdgeObserver<D>& e = edges_[pe_index_[k]];
      y.segment(edge_offset(k), kEdgeSize) << e.x(), e.M().reshaped();
    }
    return y;
  }

  void rhs(double t, const Vec& y, Vec& dy) const {
    dy.resize(y.size());
    const test::StackedMotion m = cfg_.motion(t);
    const Vec p = closed_loop() ? Vec(y.head(dn_)) : m.p;
    const int o = offset();
    auto p_hat = [&](int a) -> VecDd { return y.segment<D>(o + D * a); };
    auto v_hat = [&](int a) -> VecDd { return y.segment<D>(o + dn_ + D * a); };
    // Inputs: prescribed, or eq:control from the agent's own estimate.
    Vec u(dn_);
    for (int a = 0; a < n_; ++a) {
      u.segment<D>(D * a) =
          closed_loop() ? control(cfg_.controller, p_hat(a), v_hat(a), VecDd(m.p.segment<D>(D * a)),
                                  VecDd(m.v.segment<D>(D * a)), VecDd(m.a.segment<D>(D * a)))
                        : VecDd(m.a.segment<D>(D * a));
    }
    if (closed_loop()) dy.head(2 * dn_) << y.segment(dn_, dn_), u;
    const Vec gbar = edge_bearings(cfg_.graph, p, D);
    // Edge observers, owned by the edge's tail.
    for (int k = 0; k < cfg_.graph.num_edges(); ++k) {
      if (pe_index_[k] < 0) continue;
      const Edge& e = cfg_.graph.edge(k);
      const EdgeObserver<D>& obs = edges_[pe_index_[k]];
      const int oe = edge_offset(k);
      EdgeObserver<D>::State dx;
      EdgeObserver<D>::Cov dM;
      obs.derivative(y.segment<2 * D>(oe), y.segment<4 * D * D>(oe + 2 * D).reshaped(2 * D, 2 * D),
                     gbar.segment<D>(D * k), u.segment<D>(D * e.i) - u.segment<D>(D * e.j), dx, dM);
      dy.segment(oe, kEdgeSize) << dx, dM.reshaped();
    }
    // Distributed observers.
    for (int a = 0; a < n_; ++a) {
      DistributedObserver<D>::Innovation inn(D);
      for (int k : cfg_.graph.incident_edges(a)) {
        const Edge& e = cfg_.graph.edge(k);
        const int j = e.i == a ? e.j : e.i;
        if (pe_index_[k] >= 0) {
          inn.add_edge(MatDd::Identity(), cfg_.graph.sign(k, a) * y.segment<D>(edge_offset(k)),
                       p_hat(j));
        } else {
          inn.add_edge(projection(VecDd(gbar.segment<D>(D * k))), VecDd::Zero(), p_hat(j));
        }
      }
      if (a == cfg_.leader) inn.add_leader_fix(p.segment<D>(D * a));
      VecDd dp, dv;
      agents_[a].derivative(p_hat(a), v_hat(a), inn, u.segment<D>(D * a), dp, dv);
      dy.segment<D>(o + D * a) = dp;
      dy.segment<D>(o + dn_ + D * a) = dv;
    }
  }

  DenseSample sample(double t, const Vec& y) const {
    DenseSample s;
    s.t = t;
    if (closed_loop()) {
      s.p = y.head(dn_);
      s.v = y.segment(dn_, dn_);
    } else {
      const test::StackedMotion m = cfg_.motion(t);
      s.p = m.p;
      s.v = m.v;
    }
    s.p_hat = y.segment(offset(), dn_);
    s.v_hat = y.segment(offset() + dn_, dn_);
    const int m = cfg_.graph.num_edges();
    s.pbar_hat = Vec::Zero(D * m);
    s.vbar_hat = Vec::Zero(D * m);
    for (int k = 0; k < m; ++k) {
      if (pe_index_[k] < 0) continue;
      s.pbar_hat.segment<D>(D * k) = y.segment<D>(edge_offset(k));
      s.vbar_hat.segment<D>(D * k) = y.segment<D>(edge_offset(k) + D);
    }
    return s;
  }

 private:
  DenseReferenceConfig cfg_;
  int n_, dn_;
  std::vector<int> pe_index_;
  std::vector<EdgeObserver<D>> edges_;
  std::vector<DistributedObserver<D>> agents_;
};

void expect_agree(const std::vector<DenseSample>& assembled, const std::vector<DenseSample>& dense,
                  bool with_edges) {
  ASSERT_EQ(assembled.size(), dense.size());
  for (size_t i = 1; i < dense.size(); ++i) {
    SCOPED_TRACE(dense[i].t);
    EXPECT_NEAR(assembled[i].t, dense[i].t, 1e-12);
    EXPECT_TRUE(CompareMatrices(assembled[i].p_hat, dense[i].p_hat, kCrossCheckTolerance));
    EXPECT_TRUE(CompareMatrices(assembled[i].v_hat, dense[i].v_hat, kCrossCheckTolerance));
    EXPECT_TRUE(CompareMatrices(assembled[i].p, dense[i].p, kCrossCheckTolerance));
    EXPECT_TRUE(CompareMatrices(assembled[i].v, dense[i].v, kCrossCheckTolerance));
    if (with_edges) {
      EXPECT_TRUE(CompareMatrices(assembled[i].pbar_hat, dense[i].pbar_hat, kCrossCheckTolerance));
      EXPECT_TRUE(CompareMatrices(assembled[i].vbar_hat, dense[i].vbar_hat, kCrossCheckTolerance));
    }
  }
}

// thm:centralize: CentralizedObserver (L_B and C1 assembled edge by edge, M C^T from blocks) agrees
// with eq:observer / riccati written with Hbar^T Pi Hbar and full matrix products.
TEST(CrossCheck, CentralizedObserverMatchesDenseStackedForm) {
  const DenseReferenceConfig cfg = s6::config(Mode::kCentralizedObserver);
  const auto dense = DenseReference(cfg).run(kHorizon, kDtOut);
  const auto assembled = run_assembled(AssembledCentralized(cfg), kHorizon, kDtOut);
  expect_agree(assembled, dense, false);
  EXPECT_TRUE(CompareMatrices(assembled.back().M, dense.back().M, kCrossCheckTolerance));
}

// lem:estimator_ij + TH-dec: the per-edge observers and per-agent innovations agree with the
// stacked edge Riccati observer and the matrix form of eq:dist_observer.
TEST(CrossCheck, DecentralizedObserverMatchesDenseStackedForm) {
  const DenseReferenceConfig cfg = s6::config(Mode::kDecentralizedObserver);
  const auto dense = DenseReference(cfg).run(kHorizon, kDtOut);
  const auto assembled = run_assembled(AssembledDecentralized(cfg), kHorizon, kDtOut);
  expect_agree(assembled, dense, true);
}

// eq:control closed over the decentralized observer, with the true double integrators.
TEST(CrossCheck, DecentralizedClosedLoopMatchesDenseStackedForm) {
  const DenseReferenceConfig cfg = s6::config(Mode::kDecentralizedClosedLoop);
  const auto dense = DenseReference(cfg).run(kHorizon, kDtOut);
  const auto assembled = run_assembled(AssembledDecentralized(cfg), kHorizon, kDtOut);
  expect_agree(assembled, dense, true);
}

// The reference's own step schedule is converged: halving both steps moves the result by far
// less than the cross-check tolerance.
TEST(CrossCheck, DenseReferenceScheduleIsConverged) {
  DenseReferenceConfig cfg = s6::config(Mode::kDecentralizedClosedLoop);
  const auto coarse = DenseReference(cfg).run(kHorizon / 2, kHorizon / 2);
  cfg.stiff_step /= 2.0;
  cfg.step /= 2.0;
  const auto fine = DenseReference(cfg).run(kHorizon / 2, kHorizon / 2);
  EXPECT_TRUE(CompareMatrices(coarse.back().p_hat, fine.back().p_hat, 0.1 * kCrossCheckTolerance));
  EXPECT_TRUE(CompareMatrices(coarse.back().v_hat, fine.back().v_hat, 0.1 * kCrossCheckTolerance));
  EXPECT_TRUE(CompareMatrices(coarse.back().p, fine.back().p, 0.1 * kCrossCheckTolerance));
}

// TH-dec through the classes: the continuous decentralized cascade converges on Section VI.
TEST(CrossCheck, ContinuousDecentralizedCascadeConvergesOnSectionVI) {
  const DenseReferenceConfig cfg = s6::config(Mode::kDecentralizedObserver);
  constexpr double kEnd = 12.0, kWindow = 3.0;
  const auto out = run_assembled(AssembledDecentralized(cfg), kEnd, kWindow);
  const double e0 = (out.front().p_hat - out.front().p).norm();
  for (size_t i = 1; i < out.size(); ++i) {
    const double e = (out[i].p_hat - out[i].p).norm() + (out[i].v_hat - out[i].v).norm();
    const double e_prev =
        (out[i - 1].p_hat - out[i - 1].p).norm() + (out[i - 1].v_hat - out[i - 1].v).norm();
    EXPECT_LT(e, 0.7 * e_prev) << out[i].t;
  }
  EXPECT_LT((out.back().p_hat - out.back().p).norm(), 5e-2 * e0);
}

}  // namespace
}  // namespace bpe

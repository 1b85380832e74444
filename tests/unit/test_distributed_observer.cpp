// Properties of the distributed observer, TH-dec (eq:dist_observer, eq:estimator_pi), and of the
// whole decentralized cascade (lem:estimator_ij edge observers feeding it) in the sampled model.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "bpe/core/distributed_observer.hpp"
#include "bpe/core/edge_observer.hpp"
#include "bpe/core/geometry.hpp"
#include "compare.hpp"
#include "dense_reference.hpp"

namespace bpe {
namespace {

namespace s6 = test::section6;
using test::CompareMatrices;
using test::kLooseTolerance;
using test::kTightTolerance;

constexpr std::uint32_t kSeed = 1234;
constexpr double kKappaO1 = 10.0, kKappaO2 = 5.0;  // Fig. 3 caption

template <class T>
class DistributedObserverTest : public ::testing::Test {};
using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(DistributedObserverTest, Dimensions);

// A random symmetric D with the given eigenvalues.
template <int D>
MatD<D> with_eigenvalues(const VecD<D>& lambda, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  MatD<D> G;
  for (Eigen::Index i = 0; i < G.size(); ++i) G.data()[i] = normal(rng);
  const MatD<D> V = Eigen::HouseholderQR<MatD<D>>(G).householderQ();
  return V * lambda.asDiagonal() * V.transpose();
}

// The linear map of one sampled step on the error (p^ - p, v^ - v) with exact neighbour data
// (b = D p, u known): its columns are the step applied to unit errors around p = v = u = 0.
template <int D>
Eigen::Matrix<double, 2 * D, 2 * D> error_transition(const MatD<D>& Dm, double h) {
  Eigen::Matrix<double, 2 * D, 2 * D> T;
  typename DistributedObserver<D>::Innovation inn(D);
  inn.Dm = Dm;
  for (int c = 0; c < 2 * D; ++c) {
    VecD<2 * D> e = VecD<2 * D>::Unit(c);
    DistributedObserver<D> obs(D, kKappaO1, kKappaO2, e.template head<D>(), e.template tail<D>());
    obs.step(h, inn, VecD<D>::Zero());
    T.col(c) << obs.p_hat(), obs.v_hat();
  }
  return T;
}

// A_cl = [-kappa_o1 D, I; -kappa_o2 D, 0]: the continuous error dynamics of eq:delta_unforce for
// one agent with its neighbours exact.
template <int D>
Eigen::Matrix<double, 2 * D, 2 * D> closed_loop_matrix(const MatD<D>& Dm) {
  Eigen::Matrix<double, 2 * D, 2 * D> A;
  A << -kKappaO1 * Dm, MatD<D>::Identity(), -kKappaO2 * Dm, MatD<D>::Zero();
  return A;
}

// The sampled step's error dynamics are stable for the paper's gains at every sample interval
// and for eigenvalues of D over six decades (docs/math.md): the transition is (I - h A_cl)^{-1},
// whose eigenvalues 1 / (1 - h s) lie inside the unit circle for every eigenvalue s of A_cl
// (Re s < 0 when D > 0).
TYPED_TEST(DistributedObserverTest, SampledErrorDynamicsStableForAnyStepAndEigenvalue) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(kSeed);
  for (double lambda_min : {1e-3, 1e-2, 0.1, 0.2, 1.0, 10.0, 1e3}) {
    VecD<D> lambda;
    for (int i = 0; i < D; ++i) lambda(i) = lambda_min * std::pow(3.0, i);
    const MatD<D> Dm = with_eigenvalues<D>(lambda, rng);
    for (double h : {1e-3, 0.01, 0.02, 0.05, 0.5, 2.0, 10.0}) {
      SCOPED_TRACE(::testing::Message() << "lambda_min " << lambda_min << " h " << h);
      const auto T = error_transition<D>(Dm, h);
      const double rho = T.eigenvalues().cwiseAbs().maxCoeff();
      EXPECT_LT(rho, 1.0);
      const Eigen::Matrix<double, 2 * D, 2 * D> expected =
          (Eigen::Matrix<double, 2 * D, 2 * D>::Identity() - h * closed_loop_matrix<D>(Dm))
              .inverse();
      EXPECT_TRUE(CompareMatrices(T, expected, kLooseTolerance));
    }
  }
}

// With D = 0 (no information in some direction) the step is the exact double integrator with u
// held, as the continuous model is.
TYPED_TEST(DistributedObserverTest, SampledStepWithoutInformationIsExactDoubleIntegrator) {
  constexpr int D = TypeParam::value;
  const VecD<D> p0 = VecD<D>::LinSpaced(1.0, 2.0), v0 = VecD<D>::Constant(-0.5),
                u = VecD<D>::LinSpaced(0.3, -0.7);
  DistributedObserver<D> obs(D, kKappaO1, kKappaO2, p0, v0);
  constexpr double h = 0.3;
  obs.step(h, typename DistributedObserver<D>::Innovation(D), u);
  EXPECT_TRUE(CompareMatrices(obs.p_hat(), p0 + h * v0 + 0.5 * h * h * u, kTightTolerance));
  EXPECT_TRUE(CompareMatrices(obs.v_hat(), v0 + h * u, kTightTolerance));
}

// Sampled -> continuous as h -> 0: against the exact flow of the continuous model with b and u
// held (matrix exponential of the affine system), the local error of one step is O(h^2).
TYPED_TEST(DistributedObserverTest, SampledStepConvergesToContinuousFlowAsStepShrinks) {
  constexpr int D = TypeParam::value;
  std::mt19937 rng(kSeed + 1);
  const MatD<D> Dm = with_eigenvalues<D>(VecD<D>::LinSpaced(0.5, 2.0), rng);
  typename DistributedObserver<D>::Innovation inn(D);
  inn.Dm = Dm;
  inn.b = VecD<D>::LinSpaced(1.0, -1.0);
  const VecD<D> p0 = VecD<D>::Constant(0.2), v0 = VecD<D>::LinSpaced(-1.0, 1.0),
                u = VecD<D>::Constant(0.4);
  // z = (p, v, 1), z' = [A_cl w; 0 0] z with w = (kappa_o1 b, u + kappa_o2 b).
  Eigen::Matrix<double, 2 * D + 1, 2 * D + 1> Az =
      Eigen::Matrix<double, 2 * D + 1, 2 * D + 1>::Zero();
  Az.template topLeftCorner<2 * D, 2 * D>() = closed_loop_matrix<D>(Dm);
  Az.template block<D, 1>(0, 2 * D) = kKappaO1 * inn.b;
  Az.template block<D, 1>(D, 2 * D) = u + kKappaO2 * inn.b;
  Eigen::Matrix<double, 2 * D + 1, 1> z0;
  z0 << p0, v0, 1.0;
  std::vector<double> local_error;
  for (double h : {8e-3, 4e-3, 2e-3, 1e-3}) {
    DistributedObserver<D> obs(D, kKappaO1, kKappaO2, p0, v0);
    obs.step(h, inn, u);
    const Eigen::Matrix<double, 2 * D + 1, 2 * D + 1> Phi = (h * Az).exp();
    const Eigen::Matrix<double, 2 * D + 1, 1> z = Phi * z0;
    local_error.push_back((obs.p_hat() - z.template head<D>()).norm() +
                          (obs.v_hat() - z.template segment<D>(D)).norm());
  }
  for (size_t k = 1; k < local_error.size(); ++k) {
    const double order = std::log2(local_error[k - 1] / local_error[k]);
    EXPECT_GT(order, 1.8) << k;
    EXPECT_LT(order, 2.2) << k;
  }
}

// eq:estimator_pi is agent a's block of eq:dist_observer: b - D p^_a assembled by Innovation equals
// the rows of Hbar^T Sigmabar (pbar^ - Hbar p^) + C1 (p - p^) (pbar^ = 0 on non-PE edges).
TEST(DistributedObserverInnovation, EqualsRowsOfMatrixForm) {
  constexpr int D = s6::kD;
  const Graph g = s6::graph();
  const std::vector<bool> pe = s6::pe_edges();
  std::mt19937 rng(kSeed + 2);
  std::normal_distribution<double> normal;
  const test::StackedMotion m = s6::motion(0.3);
  Vec p_hat(D * s6::kN), pbar_hat = Vec::Zero(D * g.num_edges());
  for (Eigen::Index i = 0; i < p_hat.size(); ++i) p_hat(i) = normal(rng);
  for (int k = 0; k < g.num_edges(); ++k) {
    if (pe[k]) {
      for (int r = 0; r < D; ++r) pbar_hat(D * k + r) = normal(rng);
    }
  }
  const Vec gbar = edge_bearings(g, m.p, D);
  Mat Sigma = Mat::Zero(D * g.num_edges(), D * g.num_edges());
  for (int k = 0; k < g.num_edges(); ++k) {
    Sigma.block<D, D>(D * k, D * k) =
        pe[k] ? Mat(Mat::Identity(D, D)) : Mat(projection(gbar.segment<D>(D * k)));
  }
  const Mat Hbar = g.incidence_bar(D);
  const Vec expected = Hbar.transpose() * Sigma * (pbar_hat - Hbar * p_hat) +
                       leader_selector(s6::kN, D, 0) * (m.p - p_hat);
  for (int a = 0; a < s6::kN; ++a) {
    DistributedObserver<D>::Innovation inn(D);
    for (int k : g.incident_edges(a)) {
      const Edge& e = g.edge(k);
      const int j = e.i == a ? e.j : e.i;
      inn.add_edge(Sigma.block<D, D>(D * k, D * k), g.sign(k, a) * pbar_hat.segment<D>(D * k),
                   p_hat.segment<D>(D * j));
    }
    if (a == 0) inn.add_leader_fix(m.p.head<D>());
    EXPECT_TRUE(CompareMatrices(inn.evaluate(p_hat.segment<D>(D * a)), expected.segment<D>(D * a),
                                kLooseTolerance))
        << a;
  }
}

// The network's error dynamics in the sampled tick protocol, edge estimates exact: each agent
// steps with its neighbours' estimates one sample old, predicted to t_k with the double-integrator
// model (p^_j + h v^_j; inputs exact). This is one linear map of the stacked error (delta_p,
// delta_v). On Section VI with the Fig. 3 gains it is stable up to h = 0.5 s (it loses stability
// near 0.6 s, docs/math.md), and at 50 Hz and faster its decay rate is that of the continuous
// eq:delta_unforce, max Re eig(A - Lambda (Lbar_B + C1) [I 0]), within 5 %.
TEST(DistributedObserverNetwork, SampledErrorDynamicsWithDelayedNeighboursStable) {
  constexpr int D = s6::kD, n = s6::kN, N = 2 * D * n;
  const Graph g = s6::graph();
  const std::vector<bool> pe = s6::pe_edges();
  const Vec gbar = edge_bearings(g, s6::motion(0.0).p, D);  // non-PE bearings are constant
  const Mat Lbar = pseudo_bearing_laplacian(g, gbar, D, pe) + leader_selector(n, D, 0);
  Mat A = Mat::Zero(N, N);
  A.topLeftCorner(D * n, D * n) = -kKappaO1 * Lbar;
  A.topRightCorner(D * n, D * n).setIdentity();
  A.bottomLeftCorner(D * n, D * n) = -kKappaO2 * Lbar;
  const double continuous_rate = -A.eigenvalues().real().maxCoeff();
  ASSERT_GT(continuous_rate, 0.0);
  for (double h : {1e-3, 0.01, 0.02, 0.05, 0.1, 0.5}) {
    SCOPED_TRACE(h);
    Mat T(N, N);
    for (int c = 0; c < N; ++c) {
      const Vec z = Vec::Unit(N, c);  // per agent a: (delta_p_a, delta_v_a)
      for (int a = 0; a < n; ++a) {
        DistributedObserver<D> obs(D, kKappaO1, kKappaO2, z.segment<D>(2 * D * a),
                                   z.segment<D>(2 * D * a + D));
        DistributedObserver<D>::Innovation inn(D);
        for (int k : g.incident_edges(a)) {
          const Edge& e = g.edge(k);
          const int j = e.i == a ? e.j : e.i;
          const MatD<D> sigma =
              pe[k] ? MatD<D>(MatD<D>::Identity()) : MatD<D>(projection(gbar.segment<D>(D * k)));
          inn.add_edge(sigma, VecD<D>::Zero(),
                       z.segment<D>(2 * D * j) + h * z.segment<D>(2 * D * j + D));
        }
        if (a == 0) inn.add_leader_fix(VecD<D>::Zero());
        obs.step(h, inn, VecD<D>::Zero());
        T.col(c).segment<D>(2 * D * a) = obs.p_hat();
        T.col(c).segment<D>(2 * D * a + D) = obs.v_hat();
      }
    }
    const double rho = T.eigenvalues().cwiseAbs().maxCoeff();
    EXPECT_LT(rho, 1.0);
    if (h <= 0.02) {
      EXPECT_NEAR(-std::log(rho) / h, continuous_rate, 0.05 * continuous_rate);
    }
  }
}

// The decentralized cascade of TH-dec in the sampled tick protocol (docs/architecture.md): edge
// observers on the PE edges (1,2), (1,4) run by their tail, neighbour estimates one sample old
// predicted to the current time with the double-integrator model, Fig. 3 gains.
class SampledCascade {
 public:
  static constexpr int D = s6::kD;
  using VecDd = VecD<D>;

  explicit SampledCascade(double rate) : h_(1.0 / rate), graph_(s6::graph()), pe_(s6::pe_edges()) {
    const RiccatiGains edge_gains{10.0, 100.0, 10.0, 0.01};
    for (int k = 0; k < graph_.num_edges(); ++k) {
      edge_index_.push_back(pe_[k] ? static_cast<int>(edges_.size()) : -1);
      if (pe_[k]) edges_.emplace_back(D, edge_gains, VecDd::Zero(), VecDd::Zero());
    }
    const Vec p_hat0 = s6::p_hat0(), v_hat0 = s6::v_hat0();
    for (int a = 0; a < s6::kN; ++a) {
      agents_.emplace_back(D, kKappaO1, kKappaO2, p_hat0.segment<D>(D * a),
                           v_hat0.segment<D>(D * a));
    }
    // Tick 0: correct the edge observers with the first bearings and publish.
    const Vec gbar = edge_bearings(graph_, s6::motion(0.0).p, D);
    for (int k = 0; k < graph_.num_edges(); ++k) {
      if (pe_[k]) edges_[edge_index_[k]].correct(gbar.segment<D>(D * k), h_);
    }
    u_ = input(0);
    publish();
  }

  double h() const { return h_; }

  // One tick k >= 1: returns |p^ - p| stacked at t_k.
  double tick(long k) {
    const double t = k * h_;
    const test::StackedMotion m = s6::motion(t);
    const Vec gbar = edge_bearings(graph_, m.p, D);
    // Edge observers: predict with ubar = u_i - u_j held over the interval (u_j from j's message).
    for (int k_e = 0; k_e < graph_.num_edges(); ++k_e) {
      if (!pe_[k_e]) continue;
      const Edge& e = graph_.edge(k_e);
      EdgeObserver<D>& obs = edges_[edge_index_[k_e]];
      obs.predict(h_, u_.segment<D>(D * e.i) - sent_[e.j].u);
      obs.correct(gbar.segment<D>(D * k_e), h_);
    }
    for (int a = 0; a < s6::kN; ++a) {
      DistributedObserver<D>::Innovation inn(D);
      for (int k_e : graph_.incident_edges(a)) {
        const Edge& e = graph_.edge(k_e);
        const int j = e.i == a ? e.j : e.i;
        const Message& nj = sent_[j];
        const VecDd p_j = nj.p + h_ * nj.v + 0.5 * h_ * h_ * nj.u;  // predicted to t_k
        if (!pe_[k_e]) {
          inn.add_edge(projection(VecDd(gbar.segment<D>(D * k_e))), VecDd::Zero(), p_j);
          continue;
        }
        VecDd pbar_hat;
        if (e.i == a) {
          pbar_hat = edges_[edge_index_[k_e]].pbar();  // own edge observer, at t_k
        } else {  // the tail's estimate, one sample old, predicted with ubar = u_i - u_a
          const VecDd ubar = nj.u - u_.segment<D>(D * a);
          pbar_hat = nj.pbar[k_e] + h_ * nj.vbar[k_e] + 0.5 * h_ * h_ * ubar;
        }
        inn.add_edge(MatD<D>::Identity(), graph_.sign(k_e, a) * pbar_hat, p_j);
      }
      if (a == 0) inn.add_leader_fix(m.p.head<D>());
      agents_[a].step(h_, inn, u_.segment<D>(D * a));
    }
    u_ = input(t);
    publish();
    double e2 = 0.0;
    for (int a = 0; a < s6::kN; ++a) {
      e2 += (agents_[a].p_hat() - m.p.segment<D>(D * a)).squaredNorm();
    }
    return std::sqrt(e2);
  }

 private:
  struct Message {
    VecDd p = VecDd::Zero(), v = VecDd::Zero(), u = VecDd::Zero();
    std::vector<VecDd> pbar, vbar;  // per edge, owned edges only
  };
  // The input held over [t, t + h): the mean prescribed acceleration (see
  // test_centralized_observer.cpp).
  Vec input(double t) const { return (s6::motion(t + h_).v - s6::motion(t).v) / h_; }
  void publish() {
    sent_.resize(s6::kN);
    for (int a = 0; a < s6::kN; ++a) {
      Message& msg = sent_[a];
      msg.p = agents_[a].p_hat();
      msg.v = agents_[a].v_hat();
      msg.u = u_.segment<D>(D * a);
      msg.pbar.assign(graph_.num_edges(), VecDd::Zero());
      msg.vbar.assign(graph_.num_edges(), VecDd::Zero());
      for (int k : graph_.incident_edges(a)) {
        if (pe_[k] && graph_.edge(k).i == a) {
          msg.pbar[k] = edges_[edge_index_[k]].pbar();
          msg.vbar[k] = edges_[edge_index_[k]].vbar();
        }
      }
    }
  }

  double h_;
  Graph graph_;
  std::vector<bool> pe_;
  std::vector<int> edge_index_;
  std::vector<EdgeObserver<D>> edges_;
  std::vector<DistributedObserver<D>> agents_;
  Vec u_;
  std::vector<Message> sent_;
};

// TH-dec: the sampled decentralized cascade converges on Section VI at 100, 50 and 20 Hz (the
// position error shrinks from each 3 s window to the next and ends below 5 % of its start).
TEST(DecentralizedCascade, SampledConvergesOnSectionVI) {
  const double e0 = (s6::p_hat0() - s6::motion(0.0).p).norm();
  constexpr double kEnd = 12.0, kWindow = 3.0;
  for (double rate : {100.0, 50.0, 20.0}) {
    SCOPED_TRACE(rate);
    SampledCascade cascade(rate);
    const long steps = std::lround(kEnd * rate), per_window = std::lround(kWindow * rate);
    double e_prev = e0, e = e0, window_max = 0.0, previous_window_max = INFINITY;
    for (long k = 1; k <= steps; ++k) {
      e = cascade.tick(k);
      ASSERT_TRUE(std::isfinite(e)) << k;
      window_max = std::max(window_max, e);
      if (k % per_window == 0) {
        EXPECT_LT(window_max, previous_window_max) << k * cascade.h();
        previous_window_max = window_max;
        window_max = 0.0;
        e_prev = e;
      }
    }
    EXPECT_LT(e_prev, 5e-2 * e0);
  }
}

}  // namespace
}  // namespace bpe

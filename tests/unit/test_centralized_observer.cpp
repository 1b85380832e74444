// Properties of the centralized Riccati observer, thm:centralize (eq:observer, riccati), on the
// paper's Section VI observer-only scenario, in the continuous and the sampled model.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bpe/core/centralized_observer.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/core/integrator.hpp"
#include "compare.hpp"
#include "dense_reference.hpp"

namespace bpe {
namespace {

namespace s6 = test::section6;
using test::CompareMatrices;
using test::kLooseTolerance;

constexpr int kNumTrials = 50;
constexpr std::uint32_t kSeed = 7;
const RiccatiGains kPaperCentralGains{10.0, 1.0, 10.0, 0.01};  // Fig. 2 caption

CentralizedObserver paper_observer() {
  return CentralizedObserver(s6::graph(), s6::kD, 0, kPaperCentralGains, s6::p_hat0(),
                             s6::v_hat0());
}

Vec true_state(double t) {
  const test::StackedMotion m = s6::motion(t);
  Vec x(2 * m.p.size());
  x << m.p, m.v;
  return x;
}

// The continuous model: (x, M) of the observer as one ODE state; bearings and the leader's fix
// evaluated from the true motion at every stage.
class ContinuousCentral {
 public:
  explicit ContinuousCentral(const CentralizedObserver& obs)
      : obs_(obs), nx_(2 * obs.dim() * obs.num_agents()) {}
  Vec pack() const {
    Vec y(nx_ + nx_ * nx_);
    y << obs_.x(), obs_.M().reshaped();
    return y;
  }
  Vec x(const Vec& y) const { return y.head(nx_); }
  Mat M(const Vec& y) const { return y.tail(nx_ * nx_).reshaped(nx_, nx_); }
  void advance(double t0, double t1, Vec& y, double& h) const {
    IntegratorOptions opt;
    opt.rel_tol = 1e-9;
    opt.abs_tol = 1e-11;
    opt.max_step = 1e-2;
    integrate_dopri5(
        [this](double t, const Vec& s, Vec& ds) {
          const test::StackedMotion m = s6::motion(t);
          Vec dx;
          Mat dM;
          obs_.derivative(x(s), M(s), edge_bearings(obs_.graph(), m.p, s6::kD), m.p.head(s6::kD),
                          m.a, dx, dM);
          ds.resize(s.size());
          ds << dx, dM.reshaped();
        },
        t0, t1, y, h, opt);
  }

 private:
  const CentralizedObserver& obs_;
  int nx_;
};

// The input held over [t_k, t_k + h) in the sampled model: the mean acceleration over the interval,
// so that the held-input double integrator reproduces the prescribed velocity at every sample.
Vec held_input(double t, double h) { return (s6::motion(t + h).v - s6::motion(t).v) / h; }

struct Band {
  double min_early = INFINITY, max_early = 0.0, min_late = INFINITY, max_late = 0.0;
  double worst_asymmetry = 0.0;
  void add(const Mat& M, bool late) {
    worst_asymmetry = std::max(worst_asymmetry, (M - M.transpose()).cwiseAbs().maxCoeff());
    Eigen::SelfAdjointEigenSolver<Mat> es(M);
    const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
    (late ? min_late : min_early) = std::min(late ? min_late : min_early, lo);
    (late ? max_late : max_early) = std::max(late ? max_late : max_early, hi);
  }
  // thm:centralize's proof needs p_m I <= M <= p_M I: positive, and no drift from one half of the
  // record to the next.
  void expect_bounded() const {
    EXPECT_LE(worst_asymmetry, kLooseTolerance);
    EXPECT_GT(min_early, 0.0);
    EXPECT_GT(min_late, 0.5 * min_early);
    EXPECT_LT(max_late, 2.0 * max_early);
  }
};

constexpr double kSettle = 2.0, kMid = 6.0, kEnd = 10.0;
// With M(0) = I the slowest error mode decays by about 0.7 per 2 s window on this formation.
constexpr double kConvergenceEnd = 20.0, kWindow = 2.0, kWindowFactor = 0.8;

// riccati along the BPE Section VI formation: symmetric, positive definite, uniformly bounded.
TEST(CentralizedObserver, ContinuousRiccatiSymmetricPositiveDefiniteBounded) {
  const CentralizedObserver obs = paper_observer();
  ContinuousCentral sys(obs);
  Vec y = sys.pack();
  double h = 0.0;
  Band band;
  constexpr double kDt = 0.1;
  for (double t = 0.0; t < kEnd - 1e-9; t += kDt) {
    sys.advance(t, t + kDt, y, h);
    if (t + kDt >= kSettle) band.add(sys.M(y), t + kDt > kMid);
  }
  band.expect_bounded();
}

TEST(CentralizedObserver, SampledRiccatiSymmetricPositiveDefiniteBounded) {
  const std::vector<bool> all(s6::graph().num_edges(), true);
  for (double h : {0.01, 0.05}) {
    SCOPED_TRACE(h);
    CentralizedObserver obs = paper_observer();
    Band band;
    const long steps = std::lround(kEnd / h);
    for (long k = 1; k <= steps; ++k) {
      obs.predict(h, held_input((k - 1) * h, h));
      const test::StackedMotion m = s6::motion(k * h);
      obs.correct(edge_bearings(obs.graph(), m.p, s6::kD), m.p.head(s6::kD), h, all, true);
      if (k * h >= kSettle) band.add(obs.M(), k * h > kMid);
    }
    band.expect_bounded();
  }
}

// thm:centralize: the estimation error converges to 0 (exponentially: it shrinks by a fixed factor
// from each 2 s window to the next) on the BPE Section VI formation, initial estimates of sec:sim.
TEST(CentralizedObserver, ContinuousConvergesOnSectionVI) {
  const CentralizedObserver obs = paper_observer();
  ContinuousCentral sys(obs);
  Vec y = sys.pack();
  double h = 0.0;
  const double e0 = (sys.x(y) - true_state(0.0)).norm();
  double e_prev = e0;
  for (double t = 0.0; t < kConvergenceEnd - 1e-9; t += kWindow) {
    sys.advance(t, t + kWindow, y, h);
    const double e = (sys.x(y) - true_state(t + kWindow)).norm();
    EXPECT_LT(e, kWindowFactor * e_prev) << t + kWindow;
    e_prev = e;
  }
  EXPECT_LT(e_prev, 1e-2 * e0);
}

// The same in the sampled model at 100, 50 and 20 Hz. The prescribed motion is not a held-input
// double integrator: the held mean acceleration leaves a position model error O(h^3) per step,
// which puts a floor under the error at 20 Hz (about 0.4 % of the initial error), so the
// window-by-window decay is checked at 100 and 50 Hz only.
TEST(CentralizedObserver, SampledConvergesOnSectionVI) {
  const std::vector<bool> all(s6::graph().num_edges(), true);
  for (double rate : {100.0, 50.0, 20.0}) {
    SCOPED_TRACE(rate);
    const double h = 1.0 / rate;
    CentralizedObserver obs = paper_observer();
    const double e0 = (obs.x() - true_state(0.0)).norm();
    double e_prev = e0;
    const long steps = std::lround(kConvergenceEnd / h), per_window = std::lround(kWindow / h);
    for (long k = 1; k <= steps; ++k) {
      obs.predict(h, held_input((k - 1) * h, h));
      const test::StackedMotion m = s6::motion(k * h);
      obs.correct(edge_bearings(obs.graph(), m.p, s6::kD), m.p.head(s6::kD), h, all, true);
      if (k % per_window == 0) {
        const double e = (obs.x() - true_state(k * h)).norm();
        if (rate >= 50.0) {
          EXPECT_LT(e, kWindowFactor * e_prev) << k * h;
        }
        e_prev = e;
      }
    }
    EXPECT_LT(e_prev, 1e-2 * e0);
  }
}

// A lost bearing drops its rows: the correction equals that of an observer on the graph without
// the edge. A lost fix drops the leader's C1. Nothing available: the correction changes nothing.
TEST(CentralizedObserver, LostSamplesLeaveTheirRowsOut) {
  const Graph full = s6::graph();
  const test::StackedMotion m = s6::motion(0.37);
  const Vec gbar = edge_bearings(full, m.p, s6::kD);
  constexpr double h = 0.02;
  CentralizedObserver a = paper_observer();
  a.predict(h, m.a);
  for (int lost = 0; lost < full.num_edges(); ++lost) {
    SCOPED_TRACE(lost);
    std::vector<Edge> kept;
    std::vector<bool> ok(full.num_edges(), true);
    ok[lost] = false;
    Vec g_kept(s6::kD * (full.num_edges() - 1));
    for (int k = 0, r = 0; k < full.num_edges(); ++k) {
      if (k == lost) continue;
      kept.push_back(full.edge(k));
      g_kept.segment(s6::kD * r++, s6::kD) = gbar.segment(s6::kD * k, s6::kD);
    }
    CentralizedObserver with_mask = a;
    CentralizedObserver reduced(Graph(full.num_agents(), kept), s6::kD, 0, kPaperCentralGains,
                                a.p_hat(), a.v_hat());
    reduced.set(a.x(), a.M());
    with_mask.correct(gbar, m.p.head(s6::kD), h, ok, true);
    reduced.correct(g_kept, m.p.head(s6::kD), h, std::vector<bool>(kept.size(), true), true);
    EXPECT_TRUE(CompareMatrices(with_mask.x(), reduced.x(), kLooseTolerance));
    EXPECT_TRUE(CompareMatrices(with_mask.M(), reduced.M(), kLooseTolerance));
  }
  CentralizedObserver none = a;
  none.correct(gbar, m.p.head(s6::kD) + Vec::Ones(s6::kD), h,
               std::vector<bool>(full.num_edges(), false), false);
  EXPECT_TRUE(CompareMatrices(none.x(), a.x(), kLooseTolerance));
  EXPECT_TRUE(CompareMatrices(none.M(), a.M(), kLooseTolerance));
  // Without the fix the leader's position is not corrected towards a (wrong) fix.
  CentralizedObserver no_fix = a, bad_fix = a;
  const std::vector<bool> all(full.num_edges(), true);
  no_fix.correct(gbar, m.p.head(s6::kD), h, all, false);
  bad_fix.correct(gbar, m.p.head(s6::kD) + Vec::Ones(s6::kD), h, all, false);
  EXPECT_TRUE(CompareMatrices(no_fix.x(), bad_fix.x(), kLooseTolerance));
}

// The sampled correction is a contraction in the M^{-1} norm (kappa >= 1/2, docs/math.md) when the
// true state satisfies the output equation y = C x: random Riccati matrices and estimates.
TEST(CentralizedObserver, SampledCorrectionIsContractionInInformationNorm) {
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> normal;
  const test::StackedMotion m = s6::motion(0.81);
  const Vec x_true = true_state(0.81);
  const Vec gbar = edge_bearings(s6::graph(), m.p, s6::kD);
  const std::vector<bool> all(s6::graph().num_edges(), true);
  const int nx = static_cast<int>(x_true.size());
  for (int trial = 0; trial < kNumTrials; ++trial) {
    Mat L(nx, nx);
    Vec x0(nx);
    for (Eigen::Index i = 0; i < L.size(); ++i) L.data()[i] = normal(rng);
    for (Eigen::Index i = 0; i < x0.size(); ++i) x0(i) = x_true(i) + normal(rng);
    const Mat M0 = L * L.transpose() / nx + 1e-2 * Mat::Identity(nx, nx);
    CentralizedObserver obs = paper_observer();
    obs.set(x0, M0);
    const double h = std::pow(10.0, -3.0 + 3.0 * trial / kNumTrials);
    obs.correct(gbar, m.p.head(s6::kD), h, all, true);
    const Vec e0 = x0 - x_true, e1 = obs.x() - x_true;
    EXPECT_LE(e1.dot(obs.M().ldlt().solve(e1)),
              e0.dot(M0.ldlt().solve(e0)) * (1 + kLooseTolerance));
  }
}

}  // namespace
}  // namespace bpe

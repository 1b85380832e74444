// Properties of the edge (relative) Riccati observer, lem:estimator_ij (eq:observer_ij,
// relativeM), in its continuous model and its sampled (continuous-discrete) model.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bpe/core/edge_observer.hpp"
#include "bpe/core/integrator.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::CompareMatrices;
using test::kLooseTolerance;

constexpr int kNumTrials = 200;
constexpr std::uint32_t kSeed = 20240611;
const RiccatiGains kPaperEdgeGains{10.0, 100.0, 10.0, 0.01};  // Fig. 3 caption

// Relative motion on a circle of radius a in the (e1, e2) plane: pbar(t) = a (cos wt, sin wt, 0..).
// Its bearing rotates, so pi_{gbar} is PE (def:pe) in every dimension >= 2.
template <int D>
struct RotatingEdge {
  double a = 2.0;
  double w = 2.0 * M_PI;
  VecD<D> pbar(double t) const { return planar(a * std::cos(w * t), a * std::sin(w * t)); }
  VecD<D> vbar(double t) const { return planar(-a * w * std::sin(w * t), a * w * std::cos(w * t)); }
  VecD<D> ubar(double t) const { return -w * w * pbar(t); }
  VecD<D> g(double t) const { return pbar(t).normalized(); }
  static VecD<D> planar(double x, double y) {
    VecD<D> v = VecD<D>::Zero();
    v(0) = x;
    v(1) = y;
    return v;
  }
};

// Motion along a fixed direction g0: pbar(t) = (2 + sin t) g0, a constant bearing (not PE).
template <int D>
struct ConstantBearingEdge {
  VecD<D> g0 = VecD<D>::Ones().normalized();
  VecD<D> pbar(double t) const { return (2.0 + std::sin(t)) * g0; }
  VecD<D> vbar(double t) const { return std::cos(t) * g0; }
  VecD<D> ubar(double t) const { return -std::sin(t) * g0; }
  VecD<D> g(double) const { return g0; }
};

// Packs (x, M) of one edge observer into one ODE state for integrate_dopri5.
template <int D, class Truth>
class ContinuousEdge {
 public:
  using Obs = EdgeObserver<D>;
  static constexpr int N = 2 * D;
  ContinuousEdge(const Obs& obs, const Truth& truth) : obs_(obs), truth_(truth) {}

  Vec pack(const typename Obs::State& x, const typename Obs::Cov& M) const {
    Vec y(N + N * N);
    y.head(N) = x;
    y.tail(N * N) = M.reshaped();
    return y;
  }
  typename Obs::State x(const Vec& y) const { return y.head(N); }
  typename Obs::Cov M(const Vec& y) const { return y.tail(N * N).reshaped(N, N); }

  // Advances y from t0 to t1 with tolerances far below what the tests resolve.
  void advance(double t0, double t1, Vec& y, double& h) const {
    IntegratorOptions opt;
    opt.rel_tol = 1e-10;
    opt.abs_tol = 1e-12;
    opt.max_step = 1e-2;
    integrate_dopri5(
        [this](double t, const Vec& s, Vec& ds) {
          typename Obs::State dx;
          typename Obs::Cov dM;
          obs_.derivative(x(s), M(s), truth_.g(t), truth_.ubar(t), dx, dM);
          ds.resize(s.size());
          ds.head(N) = dx;
          ds.tail(N * N) = dM.reshaped();
        },
        t0, t1, y, h, opt);
  }

 private:
  const Obs& obs_;
  Truth truth_;
};

template <int D>
VecD<2 * D> true_state(const VecD<D>& p, const VecD<D>& v) {
  VecD<2 * D> s;
  s << p, v;
  return s;
}

// Extreme eigenvalues of a symmetric matrix.
template <class M>
std::pair<double, double> eig_range(const M& A) {
  Eigen::SelfAdjointEigenSolver<M> es(A);
  return {es.eigenvalues().minCoeff(), es.eigenvalues().maxCoeff()};
}

// Uniform bounds of M along a run, tracked in two halves of the record after a settling time.
struct RiccatiBand {
  double min_early = INFINITY, max_early = 0.0, min_late = INFINITY, max_late = 0.0;
  double worst_asymmetry = 0.0;
  template <class M>
  void add(const M& Mk, bool late) {
    worst_asymmetry = std::max(worst_asymmetry, (Mk - Mk.transpose()).cwiseAbs().maxCoeff());
    const auto [lo, hi] = eig_range(Mk);
    if (late) {
      min_late = std::min(min_late, lo);
      max_late = std::max(max_late, hi);
    } else {
      min_early = std::min(min_early, lo);
      max_early = std::max(max_early, hi);
    }
  }
  // Bounded above and below: positive, and the second half of the record stays inside a band
  // of the first half (no drift to 0 or to infinity), as lem:estimator_ij's proof requires.
  void expect_bounded() const {
    EXPECT_LE(worst_asymmetry, kLooseTolerance);
    EXPECT_GT(min_early, 0.0);
    EXPECT_GT(min_late, 0.5 * min_early);
    EXPECT_LT(max_late, 2.0 * max_early);
  }
};

template <class T>
class EdgeObserverTest : public ::testing::Test {};
using Dimensions = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(EdgeObserverTest, Dimensions);

// relativeM on a PE bearing: M stays symmetric, positive definite and uniformly bounded above and
// below (the condition p_m I <= M_k <= p_M I used in the proof of lem:estimator_ij).
TYPED_TEST(EdgeObserverTest, ContinuousRiccatiSymmetricPositiveDefiniteBoundedOnPeBearing) {
  constexpr int D = TypeParam::value;
  const RotatingEdge<D> truth;
  EdgeObserver<D> obs(D, kPaperEdgeGains, VecD<D>::Zero(), VecD<D>::Zero());
  ContinuousEdge<D, RotatingEdge<D>> sys(obs, truth);
  Vec y = sys.pack(obs.x(), obs.M());
  double h = 0.0;
  RiccatiBand band;
  constexpr double kSettle = 3.0, kMid = 8.0, kEnd = 13.0, kDt = 0.05;
  for (double t = 0.0; t < kEnd - 1e-9; t += kDt) {
    sys.advance(t, t + kDt, y, h);
    if (t + kDt >= kSettle) band.add(sys.M(y), t + kDt > kMid);
  }
  band.expect_bounded();
}

// The same for the sampled model (predict + correct): the information update keeps M symmetric
// positive definite and the band is uniform.
TYPED_TEST(EdgeObserverTest, SampledRiccatiSymmetricPositiveDefiniteBoundedOnPeBearing) {
  constexpr int D = TypeParam::value;
  const RotatingEdge<D> truth;
  for (double h : {1e-3, 0.02, 0.05}) {
    EdgeObserver<D> obs(D, kPaperEdgeGains, VecD<D>::Zero(), VecD<D>::Zero());
    RiccatiBand band;
    const long steps = std::lround(13.0 / h);
    for (long k = 1; k <= steps; ++k) {
      obs.predict(h, truth.ubar((k - 1) * h));
      obs.correct(truth.g(k * h), h);
      const double t = k * h;
      if (t >= 3.0) band.add(obs.M(), t > 8.0);
    }
    SCOPED_TRACE(h);
    band.expect_bounded();
  }
}

// lem:estimator_ij: on a PE bearing the relative estimation error converges to 0 (from the zero
// initial estimate, docs/math.md), exponentially: it keeps shrinking from one window to the next.
TYPED_TEST(EdgeObserverTest, ConvergesOnPersistentlyExcitingBearing) {
  constexpr int D = TypeParam::value;
  const RotatingEdge<D> truth;
  EdgeObserver<D> obs(D, kPaperEdgeGains, VecD<D>::Zero(), VecD<D>::Zero());
  ContinuousEdge<D, RotatingEdge<D>> sys(obs, truth);
  Vec y = sys.pack(obs.x(), obs.M());
  double h = 0.0;
  auto error = [&](double t) {
    return (sys.x(y) - true_state<D>(truth.pbar(t), truth.vbar(t))).norm();
  };
  const double e0 = error(0.0);
  std::vector<double> e_at;
  for (int w = 0; w < 4; ++w) {
    sys.advance(3.0 * w, 3.0 * (w + 1), y, h);
    e_at.push_back(error(3.0 * (w + 1)));
  }
  for (size_t w = 1; w < e_at.size(); ++w) EXPECT_LT(e_at[w], 0.5 * e_at[w - 1]) << w;
  EXPECT_LT(e_at.back(), 1e-3 * e0);
}

// Without PE (constant bearing g0) the component of the error along g0 is unobservable
// (C_k = pi_{g0} [I 0] annihilates it), so it does not converge; the orthogonal part does.
TYPED_TEST(EdgeObserverTest, DoesNotConvergeAlongConstantBearing) {
  constexpr int D = TypeParam::value;
  const ConstantBearingEdge<D> truth;
  EdgeObserver<D> obs(D, kPaperEdgeGains, VecD<D>::Zero(), VecD<D>::Zero());
  ContinuousEdge<D, ConstantBearingEdge<D>> sys(obs, truth);
  Vec y = sys.pack(obs.x(), obs.M());
  double h = 0.0;
  constexpr double kEnd = 10.0;
  sys.advance(0.0, kEnd, y, h);
  const VecD<D> dp = sys.x(y).head(D) - truth.pbar(kEnd);
  const double along0 = std::abs(truth.g0.dot(VecD<D>::Zero() - truth.pbar(0.0)));
  const double along = std::abs(truth.g0.dot(dp));
  EXPECT_GT(along, 0.5 * along0);                                       // persists
  EXPECT_LT((dp - truth.g0.dot(dp) * truth.g0).norm(), 1e-3 * along0);  // the rest converges
}

// Piecewise-constant acceleration held over windows of kWindow, so that the double integrator
// with input held over any sample interval dividing kWindow is exact, and the sampled model has
// no model error: what is left is the filter. u = -k p_n - c v_n with c = k H / 2 makes the
// window map a rotation by 90 degrees (det 1, trace 0 for k H^2 = 2): a bounded orbit around 0.
template <int D>
class SampledOrbit {
 public:
  static constexpr double kWindow = 2.0;
  SampledOrbit() {
    p_.push_back(RotatingEdge<D>::planar(2.0, 0.0));
    v_.push_back(RotatingEdge<D>::planar(0.3, 1.2));
  }
  // Exact state at time t >= 0.
  void at(double t, VecD<D>& p, VecD<D>& v, VecD<D>& u) {
    const long n = static_cast<long>(std::floor(t / kWindow + 1e-12));
    while (static_cast<long>(p_.size()) <= n + 1) {
      const VecD<D> un = input(p_.back(), v_.back());
      p_.push_back(p_.back() + kWindow * v_.back() + 0.5 * kWindow * kWindow * un);
      v_.push_back(v_.back() + kWindow * un);
    }
    u = input(p_[n], v_[n]);
    const double s = t - n * kWindow;
    p = p_[n] + s * v_[n] + 0.5 * s * s * u;
    v = v_[n] + s * u;
  }

 private:
  static VecD<D> input(const VecD<D>& p, const VecD<D>& v) {
    constexpr double k = 2.0 / (kWindow * kWindow), c = k * kWindow / 2.0;
    return -k * p - c * v;
  }
  std::vector<VecD<D>> p_, v_;
};

// The sampled edge observer is stable at every sample interval with the paper's gains: the
// Lyapunov function delta^T M^{-1} delta never increases (predict and correct are each
// non-expansive, docs/math.md) and the error decays, at h from 1 ms to 2 s.
TYPED_TEST(EdgeObserverTest, SampledStableAtEverySampleInterval) {
  constexpr int D = TypeParam::value;
  for (double h : {1e-3, 0.02, 0.05, 0.5, 2.0}) {
    SCOPED_TRACE(h);
    SampledOrbit<D> truth;
    EdgeObserver<D> obs(D, kPaperEdgeGains, VecD<D>::Zero(), VecD<D>::Zero());
    VecD<D> p, v, u;
    truth.at(0.0, p, v, u);
    auto lyapunov = [&](const VecD<D>& pt, const VecD<D>& vt) {
      const VecD<2 * D> e = obs.x() - true_state<D>(pt, vt);
      return e.dot(obs.M().ldlt().solve(e));
    };
    const double e0 = (obs.x() - true_state<D>(p, v)).norm();
    double V = lyapunov(p, v);
    double e_max = 0.0;
    constexpr double kEnd = 40.0;
    const long steps = std::lround(kEnd / h);
    for (long k = 1; k <= steps; ++k) {
      VecD<D> u_held = u;
      obs.predict(h, u_held);
      truth.at(k * h, p, v, u);
      const double V_pred = lyapunov(p, v);
      obs.correct(p.normalized(), h);
      const double V_corr = lyapunov(p, v);
      ASSERT_LE(V_pred, V * (1.0 + kLooseTolerance) + kLooseTolerance) << k;
      ASSERT_LE(V_corr, V_pred * (1.0 + kLooseTolerance) + kLooseTolerance) << k;
      V = V_corr;
      e_max = std::max(e_max, (obs.x() - true_state<D>(p, v)).norm());
    }
    const double e_end = (obs.x() - true_state<D>(p, v)).norm();
    EXPECT_TRUE(std::isfinite(e_max));
    EXPECT_LT(e_end, 1e-2 * e0);
  }
}

// The correction is a contraction in the M^{-1} norm for kappa >= 1/2 (docs/math.md): with
// e = x - x_true, C x_true = 0, the update gives e+^T M+^{-1} e+ <= e^T M^{-1} e, for random
// states, Riccati matrices, bearings and sample intervals.
TYPED_TEST(EdgeObserverTest, SampledCorrectionIsContractionInInformationNorm) {
  constexpr int D = TypeParam::value;
  constexpr int N = 2 * D;
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> log_h(-4.0, 1.0);
  auto gauss = [&](auto& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  };
  for (double kappa : {0.5, 1.0, 10.0}) {
    for (int trial = 0; trial < kNumTrials; ++trial) {
      RiccatiGains gains = kPaperEdgeGains;
      gains.kappa = kappa;
      EdgeObserver<D> obs(D, gains, VecD<D>::Zero(), VecD<D>::Zero());
      Eigen::Matrix<double, N, N> L;
      gauss(L);
      const Eigen::Matrix<double, N, N> M0 =
          L * L.transpose() + 1e-2 * Eigen::Matrix<double, N, N>::Identity();
      VecD<N> x0;
      gauss(x0);
      VecD<D> g;
      gauss(g);
      g.normalize();
      VecD<D> v_true;
      gauss(v_true);
      VecD<N> x_true;
      x_true << normal(rng) * g, v_true;  // C x_true = pi_g pbar = 0
      obs.set(x0, M0);
      const double h = std::pow(10.0, log_h(rng));
      obs.correct(g, h);
      const VecD<N> e0 = x0 - x_true, e1 = obs.x() - x_true;
      const double V0 = e0.dot(M0.ldlt().solve(e0));
      const double V1 = e1.dot(obs.M().ldlt().solve(e1));
      EXPECT_LE(V1, V0 * (1.0 + kLooseTolerance)) << "kappa " << kappa << " h " << h;
      // And the information grows by exactly C^T Q h C (Joseph form = information form).
      Eigen::Matrix<double, N, N> info = M0.inverse();
      const MatD<D> P = MatD<D>::Identity() - g * g.transpose();
      info.template topLeftCorner<D, D>() += gains.q * h * P;
      EXPECT_TRUE(CompareMatrices(obs.M().inverse(), info, 1e-6 * info.norm()));
    }
  }
}

// Sampled -> continuous as h -> 0: one predict + correct step against a fine continuous
// integration over the same interval has a local error O(h^2) (first-order splitting), so halving
// h divides it by about 4.
TYPED_TEST(EdgeObserverTest, SampledStepConvergesToContinuousAsStepShrinks) {
  constexpr int D = TypeParam::value;
  const RotatingEdge<D> truth;
  RiccatiGains gains = kPaperEdgeGains;
  gains.m0 = 1.0;  // a moderate gain, so that the asymptotic regime starts at millisecond steps
  // An estimate off the measurement (C x != 0), so that the state correction is exercised too.
  EdgeObserver<D> base(D, gains, VecD<D>::LinSpaced(1.0, -0.5), VecD<D>::Constant(0.3));
  ContinuousEdge<D, RotatingEdge<D>> sys(base, truth);
  constexpr double t0 = 0.3;
  std::vector<double> local_error;
  for (double h : {1e-3, 5e-4, 2.5e-4, 1.25e-4}) {
    Vec y = sys.pack(base.x(), base.M());
    double hh = 0.0;
    sys.advance(t0, t0 + h, y, hh);
    EdgeObserver<D> sampled = base;
    sampled.predict(h, truth.ubar(t0));
    sampled.correct(truth.g(t0 + h), h);
    local_error.push_back((sampled.x() - sys.x(y)).norm() + (sampled.M() - sys.M(y)).norm());
  }
  for (size_t k = 1; k < local_error.size(); ++k) {
    const double order = std::log2(local_error[k - 1] / local_error[k]);
    EXPECT_GT(order, 1.7) << k;
    EXPECT_LT(order, 2.3) << k;
  }
}

// The Eigen::Dynamic instantiation computes the same as the fixed-size one.
TEST(EdgeObserverDynamic, MatchesFixedSize) {
  const RotatingEdge<3> truth;
  EdgeObserver<3> fixed(3, kPaperEdgeGains, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 1, 0));
  EdgeObserver<Eigen::Dynamic> dynamic(3, kPaperEdgeGains, Vec(fixed.pbar()), Vec(fixed.vbar()));
  constexpr double h = 0.02;
  for (int k = 1; k <= 50; ++k) {
    fixed.predict(h, truth.ubar(k * h));
    dynamic.predict(h, Vec(truth.ubar(k * h)));
    fixed.correct(truth.g(k * h), h);
    dynamic.correct(Vec(truth.g(k * h)), h);
  }
  EXPECT_TRUE(CompareMatrices(dynamic.x(), fixed.x(), kLooseTolerance));
  EXPECT_TRUE(CompareMatrices(dynamic.M(), fixed.M(), kLooseTolerance));
  Vec dx;
  Mat dM;
  Eigen::Matrix<double, 6, 1> dx_f;
  Eigen::Matrix<double, 6, 6> dM_f;
  fixed.derivative(fixed.x(), fixed.M(), truth.g(0.1), truth.ubar(0.1), dx_f, dM_f);
  dynamic.derivative(dynamic.x(), dynamic.M(), Vec(truth.g(0.1)), Vec(truth.ubar(0.1)), dx, dM);
  EXPECT_TRUE(CompareMatrices(dx, dx_f, kLooseTolerance));
  EXPECT_TRUE(CompareMatrices(dM, dM_f, kLooseTolerance));
}

}  // namespace
}  // namespace bpe

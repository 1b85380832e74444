#include "bpe/core/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bpe {

namespace {

// Dormand & Prince (1980) 5(4) tableau; the 5th-order weights are the last row (FSAL).
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                 a76 = 11.0 / 84;
// Error weights: 5th-order minus embedded 4th-order solution.
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;

// Step-size control as in Hairer, Norsett & Wanner, Solving ODEs I, II.4 (code DOPRI5): safety 0.9,
// factor in [0.2, 10], PI (Lund) stabilization with beta = 0.04, which keeps the step steady on the
// stability boundary while the edge Riccati observers are stiff.
constexpr double kSafety = 0.9;
constexpr double kFacMin = 0.2;
constexpr double kFacMax = 10.0;
constexpr double kBeta = 0.04;
constexpr double kExpo1 = 0.2 - kBeta * 0.75;

// RMS of e_i / (abs_tol + rel_tol max(|y_i|, |z_i|)); a loop, so no allocation per step.
double error_norm(const Vec& e, const Vec& y, const Vec& z, const IntegratorOptions& opt) {
  if (e.size() == 0) return 0.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    const double scale = opt.abs_tol + opt.rel_tol * std::max(std::abs(y(i)), std::abs(z(i)));
    const double r = e(i) / scale;
    sum += r * r;
  }
  return std::sqrt(sum / static_cast<double>(e.size()));
}

// Initial step of HNW II.4 (HINIT): from the size of f and of its change over a trial step.
double initial_step(const OdeFunction& f, double t0, const Vec& y0, const Vec& f0, double span,
                    const IntegratorOptions& opt, long& evaluations) {
  const double d0 = error_norm(y0, y0, y0, opt);
  const double d1 = error_norm(f0, y0, y0, opt);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min({h0, opt.max_step, span});
  const Vec y1 = y0 + h0 * f0;
  Vec f1(y0.size());
  f(t0 + h0, y1, f1);
  ++evaluations;
  const double d2 = error_norm(f1 - f0, y0, y0, opt) / h0;
  const double dmax = std::max(d1, d2);
  const double h1 = dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 0.2);
  double h = std::min({100.0 * h0, h1, opt.max_step, span});
  if (!std::isfinite(h) || h <= 0.0) h = std::min(opt.max_step, span);
  return h;
}

}  // namespace

void integrate_dopri5(const OdeFunction& f, double t0, double t1, Vec& y, double& h,
                      const IntegratorOptions& opt, IntegratorStats* stats) {
  BPE_DEMAND(t1 >= t0);
  BPE_DEMAND(opt.rel_tol >= 0.0 && opt.abs_tol >= 0.0 && opt.rel_tol + opt.abs_tol > 0.0);
  BPE_DEMAND(opt.max_step > 0.0 && opt.min_step > 0.0 && opt.min_step <= opt.max_step);
  BPE_DEMAND(h >= 0.0);
  if (t1 == t0) return;

  const Eigen::Index n = y.size();
  Vec k1(n), k2(n), k3(n), k4(n), k5(n), k6(n), k7(n), ys(n), y_new(n), err(n);
  long steps = 0, rejected = 0, evaluations = 0;

  f(t0, y, k1);
  ++evaluations;
  if (h == 0.0) h = initial_step(f, t0, y, k1, t1 - t0, opt, evaluations);
  h = std::min(h, opt.max_step);

  // On failure y keeps the last accepted state (at t_at) and the statistics are still reported.
  const auto underflow = [&](double t_at, double h_at, double e) {
    if (stats != nullptr) {
      stats->steps += steps;
      stats->rejected += rejected;
      stats->evaluations += evaluations;
    }
    std::ostringstream os;
    os << "integrate_dopri5: step size underflow at t = " << t_at << " (step " << h_at
       << ", min_step " << opt.min_step << ", error norm " << e
       << "): the solution blows up or the problem is too stiff for rel_tol " << opt.rel_tol
       << ", abs_tol " << opt.abs_tol;
    throw std::runtime_error(os.str());
  };

  double t = t0;
  double fac_old = 1e-4;  // previous accepted error, for the PI controller
  bool last_rejected = false;
  while (t < t1) {
    // Land exactly on t1; also absorb a last sliver shorter than min_step into this step.
    const double remaining = t1 - t;
    const bool lands = h >= remaining || remaining - h < opt.min_step;
    const double h_try = lands ? remaining : h;
    if (!lands && (h_try < opt.min_step || t + h_try == t)) underflow(t, h_try, 0.0);

    ys = y + h_try * a21 * k1;
    f(t + c2 * h_try, ys, k2);
    ys = y + h_try * (a31 * k1 + a32 * k2);
    f(t + c3 * h_try, ys, k3);
    ys = y + h_try * (a41 * k1 + a42 * k2 + a43 * k3);
    f(t + c4 * h_try, ys, k4);
    ys = y + h_try * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
    f(t + c5 * h_try, ys, k5);
    ys = y + h_try * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
    const double t_new = lands ? t1 : t + h_try;
    f(t_new, ys, k6);
    y_new = y + h_try * (a71 * k1 + a73 * k3 + a74 * k4 + a75 * k5 + a76 * k6);
    f(t_new, y_new, k7);
    evaluations += 6;
    err = h_try * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double e = error_norm(err, y, y_new, opt);
    if (!std::isfinite(e)) e = 1e10;  // overflow or NaN in f: reject and shrink hard

    // The proposal is relative to the step taken; the growth limit to the step proposed (h), so
    // a short landing step does not leave a short step for the next call.
    const double fac11 = std::pow(e, kExpo1);
    if (e <= 1.0) {
      const double fac = fac11 / std::pow(fac_old, kBeta) / kSafety;  // h_new = h_try / fac
      double h_new = h_try / std::clamp(fac, h_try / (kFacMax * h), 1.0 / kFacMin);
      if (last_rejected) h_new = std::min(h_new, h_try);
      fac_old = std::max(e, 1e-4);
      y.swap(y_new);
      k1.swap(k7);  // FSAL
      t = t_new;
      ++steps;
      last_rejected = false;
      h = std::min(h_new, opt.max_step);
    } else {
      const double h_new = h_try / std::min(1.0 / kFacMin, fac11 / kSafety);
      ++rejected;
      last_rejected = true;
      if (h_new < opt.min_step) underflow(t, h_new, e);
      h = h_new;
    }
  }

  if (stats != nullptr) {
    stats->steps += steps;
    stats->rejected += rejected;
    stats->evaluations += evaluations;
  }
}

}  // namespace bpe

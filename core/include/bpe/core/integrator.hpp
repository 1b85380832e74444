#pragma once
// Adaptive Dormand-Prince 5(4) integration of y' = f(t, y), used by the continuous time model.
// The edge Riccati observers are stiff at start (gain ~1e4 1/s with the paper's gains), so a fixed
// explicit step diverges; error control takes small steps while the stiffness lasts.

#include <functional>

#include "bpe/core/types.hpp"

namespace bpe {

struct IntegratorOptions {
  double rel_tol = 1e-9;
  double abs_tol = 1e-11;
  double max_step = 1e-2;   ///< never step further than this (the output interval, typically)
  double min_step = 1e-12;  ///< @throws std::runtime_error below this
};

using OdeFunction = std::function<void(double t, const Vec& y, Vec& dydt)>;

struct IntegratorStats {
  long steps = 0;
  long rejected = 0;
  long evaluations = 0;
};

/// Advances y from t0 to t1 (t1 > t0). `h` carries the step size from one call to the next
/// (0 on the first call picks one). Deterministic for the same inputs. Every evaluation of f is at
/// a time in [t0, t1]; the last step ends at t1 exactly.
/// @throws std::runtime_error when the step falls below min_step (or below the resolution of t):
/// y then holds the last accepted state.
void integrate_dopri5(const OdeFunction& f, double t0, double t1, Vec& y, double& h,
                      const IntegratorOptions& opt, IntegratorStats* stats = nullptr);

}  // namespace bpe

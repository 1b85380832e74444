#pragma once
// Prescribed and desired trajectories: sums of a few closed-form terms, with exact derivatives.

#include <vector>

#include "bpe/core/types.hpp"

namespace bpe {

/// One closed-form term of a trajectory in R^d.
struct TrajectoryTerm {
  enum class Kind { kConstant, kSinusoid, kCircle, kPolynomial };
  Kind kind = Kind::kConstant;
  Vec value;                ///< constant: the value
  Vec amplitude;            ///< sinusoid: a in a * sin(omega t + phase), per component
  double omega = 0.0;       ///< sinusoid, circle: angular rate (rad/s)
  double phase = 0.0;       ///< sinusoid, circle: phase (rad)
  Vec center;               ///< circle: center + radius (cos(.) e1 + sin(.) e2)
  double radius = 0.0;      ///< circle
  Vec axis1, axis2;         ///< circle: orthonormal plane vectors e1, e2
  std::vector<Vec> coeffs;  ///< polynomial: sum_k coeffs[k] t^k
};

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(int d, std::vector<TrajectoryTerm> terms = {});

  static Trajectory constant(const Vec& value);

  int dim() const { return d_; }
  const std::vector<TrajectoryTerm>& terms() const { return terms_; }
  /// The order-th derivative (0 position, 1 velocity, 2 acceleration) at t, written into out
  /// (dim() entries; no allocation for d <= 3).
  void evaluate(double t, int order, Eigen::Ref<Vec> out) const;
  Vec position(double t) const;
  Vec velocity(double t) const;
  Vec acceleration(double t) const;

 private:
  int d_ = 0;
  std::vector<TrajectoryTerm> terms_;
};

}  // namespace bpe

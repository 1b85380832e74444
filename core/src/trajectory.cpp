#include "bpe/core/trajectory.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace bpe {

namespace {

// Tolerance on the orthonormality of a circle's plane vectors (they come from files).
constexpr double kAxisTolerance = 1e-6;

void check_size(const Vec& v, int d, int term, const char* what) {
  if (v.size() != d) {
    throw std::invalid_argument("trajectory term " + std::to_string(term + 1) + ": " + what +
                                " has " + std::to_string(v.size()) + " components, expected " +
                                std::to_string(d));
  }
}

void validate(const TrajectoryTerm& term, int d, int index) {
  using Kind = TrajectoryTerm::Kind;
  switch (term.kind) {
    case Kind::kConstant:
      check_size(term.value, d, index, "value");
      break;
    case Kind::kSinusoid:
      check_size(term.amplitude, d, index, "amplitude");
      break;
    case Kind::kCircle: {
      check_size(term.center, d, index, "center");
      check_size(term.axis1, d, index, "axis1");
      check_size(term.axis2, d, index, "axis2");
      const double off =
          std::max({std::abs(term.axis1.norm() - 1.0), std::abs(term.axis2.norm() - 1.0),
                    std::abs(term.axis1.dot(term.axis2))});
      if (off > kAxisTolerance) {
        throw std::invalid_argument("trajectory term " + std::to_string(index + 1) +
                                    ": circle axes must be orthonormal (unit length, orthogonal)");
      }
      break;
    }
    case Kind::kPolynomial:
      for (const Vec& c : term.coeffs) check_size(c, d, index, "polynomial coefficient");
      break;
  }
}

// Adds the order-th derivative (0, 1, 2) of one term at t to out (no allocation for d <= 3).
void accumulate(const TrajectoryTerm& term, double t, int order, Eigen::Ref<Vec> out) {
  using Kind = TrajectoryTerm::Kind;
  switch (term.kind) {
    case Kind::kConstant:
      if (order == 0) out += term.value;
      break;
    case Kind::kSinusoid: {
      // d^r/dt^r a sin(w t + phi) = a w^r sin(w t + phi + r pi/2)
      const double arg = term.omega * t + term.phase;
      const double w = term.omega;
      const double f = order == 0   ? std::sin(arg)
                       : order == 1 ? w * std::cos(arg)
                                    : -w * w * std::sin(arg);
      out += f * term.amplitude;
      break;
    }
    case Kind::kCircle: {
      const double arg = term.omega * t + term.phase;
      const double s = std::sin(arg), c = std::cos(arg);
      const double w = term.omega, R = term.radius;
      if (order == 0) {
        out += term.center + R * (c * term.axis1 + s * term.axis2);
      } else if (order == 1) {
        out += R * w * (-s * term.axis1 + c * term.axis2);
      } else {
        out += -R * w * w * (c * term.axis1 + s * term.axis2);
      }
      break;
    }
    case Kind::kPolynomial: {
      // sum_k c_k k (k-1) .. (k-order+1) t^(k-order), by Horner from the top coefficient.
      auto horner = [&](auto acc) {
        for (int k = static_cast<int>(term.coeffs.size()) - 1; k >= order; --k) {
          double falling = 1.0;
          for (int r = 0; r < order; ++r) falling *= static_cast<double>(k - r);
          acc *= t;
          acc += falling * term.coeffs[k];
        }
        out += acc;
      };
      if (out.size() <= 3) {
        horner(Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>::Zero(out.size()).eval());
      } else {
        horner(Vec(Vec::Zero(out.size())));
      }
      break;
    }
  }
}

}  // namespace

Trajectory::Trajectory(int d, std::vector<TrajectoryTerm> terms) : d_(d), terms_(std::move(terms)) {
  if (d_ < 1) throw std::invalid_argument("trajectory: dimension must be >= 1");
  for (int k = 0; k < static_cast<int>(terms_.size()); ++k) validate(terms_[k], d_, k);
}

Trajectory Trajectory::constant(const Vec& value) {
  TrajectoryTerm term;
  term.kind = TrajectoryTerm::Kind::kConstant;
  term.value = value;
  return Trajectory(static_cast<int>(value.size()), {term});
}

void Trajectory::evaluate(double t, int order, Eigen::Ref<Vec> out) const {
  if (order < 0 || order > 2) throw std::invalid_argument("trajectory: derivative order 0..2");
  if (out.size() != d_) throw std::invalid_argument("trajectory: output of the wrong size");
  out.setZero();
  for (const TrajectoryTerm& term : terms_) accumulate(term, t, order, out);
}

Vec Trajectory::position(double t) const {
  Vec out(d_);
  evaluate(t, 0, out);
  return out;
}

Vec Trajectory::velocity(double t) const {
  Vec out(d_);
  evaluate(t, 1, out);
  return out;
}

Vec Trajectory::acceleration(double t) const {
  Vec out(d_);
  evaluate(t, 2, out);
  return out;
}

}  // namespace bpe

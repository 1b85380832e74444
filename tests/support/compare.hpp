#pragma once
// The one matrix-compare helper of the test suite: NaN-aware, prints both sides on failure.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace bpe::test {

/// Named tolerances; tests use these, never bare literals.
inline constexpr double kTightTolerance = 1e-12;
inline constexpr double kLooseTolerance = 1e-9;
inline constexpr double kCrossCheckTolerance = 1e-6;

/// |a - b| <= tol elementwise (absolute), same shape, no NaN on either side.
template <class A, class B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a,
                                           const Eigen::MatrixBase<B>& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shape " << a.rows() << "x" << a.cols() << " vs "
                                         << b.rows() << "x" << b.cols();
  }
  double worst = 0.0;
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      const double x = a(r, c), y = b(r, c);
      if (std::isnan(x) || std::isnan(y)) {
        std::ostringstream os;
        os << "NaN at (" << r << "," << c << ")\nlhs:\n" << a << "\nrhs:\n" << b;
        return ::testing::AssertionFailure() << os.str();
      }
      worst = std::max(worst, std::abs(x - y));
    }
  }
  if (worst <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "max |lhs - rhs| = " << worst << " > " << tol << "\nlhs:\n" << a << "\nrhs:\n" << b;
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace bpe::test

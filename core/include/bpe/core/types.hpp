#pragma once
// Shared Eigen aliases and small checks of the core library. The core depends on Eigen alone.

#include <Eigen/Dense>
#include <cstdio>
#include <cstdlib>

namespace bpe {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
template <int D>
using VecD = Eigen::Matrix<double, D, 1>;
template <int D>
using MatD = Eigen::Matrix<double, D, D>;

/// 2*D at compile time, Eigen::Dynamic stays Dynamic.
constexpr int twice(int D) { return D == Eigen::Dynamic ? Eigen::Dynamic : 2 * D; }

}  // namespace bpe

/// Always-on check for programming errors (wrong dimensions, bad indices from our own code):
/// prints the condition and aborts. Data and input errors throw instead.
#define BPE_DEMAND(cond)                                                                 \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: BPE_DEMAND failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

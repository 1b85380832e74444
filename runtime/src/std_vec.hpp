#pragma once
// Eigen vectors to the std::vector<double> and Payload fields of the messages
// (runtime/messages.hpp).

#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"

namespace bpe::detail {

inline std::vector<double> to_std(const Eigen::Ref<const Vec>& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

inline Payload to_payload(const Eigen::Ref<const Vec>& v) {
  return Payload(v.data(), v.data() + v.size());
}

/// Copies v into x, reusing x's storage (no allocation when x is large enough).
inline void assign(std::vector<double>& x, const Eigen::Ref<const Vec>& v) {
  x.assign(v.data(), v.data() + v.size());
}

inline void assign(Payload& x, const Eigen::Ref<const Vec>& v) {
  x.assign(v.data(), v.data() + v.size());
}

}  // namespace bpe::detail

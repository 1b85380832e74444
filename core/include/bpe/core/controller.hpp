#pragma once
// Observer-based formation tracking controller (eq:control), per vehicle.

#include "bpe/core/types.hpp"

namespace bpe {

struct ControllerGains {
  double kp = 5.0;  ///< kappa_{p_i}
  double kv = 2.0;  ///< kappa_{v_i} (the paper's caption writes k_{p_i} twice; the second is k_v)
};

/// u_i = -kp (p^_i - p*_i) - kv (v^_i - v*_i) + u*_i
template <class V>
V control(const ControllerGains& k, const V& p_hat, const V& v_hat, const V& p_star,
          const V& v_star, const V& u_star) {
  return -k.kp * (p_hat - p_star) - k.kv * (v_hat - v_star) + u_star;
}

}  // namespace bpe

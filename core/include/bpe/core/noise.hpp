#pragma once
// Bearing noise model of sec:sim: g_m = (I + (sigma w)x) g / |(I + (sigma w)x) g|, w ~ N(0, I_3).
// For d != 3 we use g_m = (g + sigma pi_g w) / |...|, which has the same distribution in d = 3
// (w x g and pi_g w are both Gaussian with covariance pi_g).

#include <cstdint>

#include "bpe/core/types.hpp"

namespace bpe {

/// Noisy copy of unit bearing g; draws are keyed by (seed, tick, key) through random.hpp:
/// (w_{2m}, w_{2m+1}) = standard_normal_pair(seed, kBearingNoise, tick, key * d + 2m), so
/// distinct keys (the caller builds one per (agent, neighbour)) never share draws. sigma = 0
/// returns g bit for bit.
Vec noisy_bearing(const Eigen::Ref<const Vec>& g, double sigma, std::uint64_t seed,
                  std::uint64_t tick, std::uint64_t key);
/// The same value written into `out` (g.size() entries; may be g itself, the world draws in
/// place); no allocation for d <= 3.
void noisy_bearing(const Eigen::Ref<const Vec>& g, double sigma, std::uint64_t seed,
                   std::uint64_t tick, std::uint64_t key, Eigen::Ref<Vec> out);

}  // namespace bpe

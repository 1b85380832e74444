#include "bpe/core/noise.hpp"

#include "bpe/core/geometry.hpp"
#include "bpe/core/random.hpp"

namespace bpe {

Vec noisy_bearing(const Eigen::Ref<const Vec>& g, double sigma, std::uint64_t seed,
                  std::uint64_t tick, std::uint64_t key) {
  BPE_DEMAND(g.size() >= 1 && sigma >= 0.0);
  if (sigma == 0.0) return g;  // exactly the true bearing, no renormalization
  const auto d = static_cast<std::uint64_t>(g.size());
  // w ~ N(0, I_d), component c drawn at index key d + c on the bearing-noise stream.
  Vec w(g.size());
  for (std::uint64_t c = 0; c < d; ++c) {
    w(static_cast<Eigen::Index>(c)) = standard_normal(
        seed, static_cast<std::uint64_t>(RandomStream::kBearingNoise), tick, key * d + c);
  }
  Vec g_m(g.size());
  if (g.size() == 3) {
    // sec:sim: g_m = (I_3 + (sigma w)x) g / |...| = (g + sigma w x g) / |...|.
    const Eigen::Vector3d g3 = g;
    const Eigen::Vector3d w3 = w;
    g_m = g3 + sigma * w3.cross(g3);
  } else {
    // Same law as in d = 3: the perturbation is Gaussian with covariance sigma^2 pi_g.
    g_m = g + sigma * (projection(g) * w);
  }
  return g_m / g_m.norm();
}

}  // namespace bpe

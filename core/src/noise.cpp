#include "bpe/core/noise.hpp"

#include "bpe/core/geometry.hpp"
#include "bpe/core/random.hpp"

namespace bpe {

void noisy_bearing(const Eigen::Ref<const Vec>& g, double sigma, std::uint64_t seed,
                   std::uint64_t tick, std::uint64_t key, Eigen::Ref<Vec> out) {
  BPE_DEMAND(g.size() >= 1 && sigma >= 0.0 && out.size() == g.size());
  if (sigma == 0.0) {  // exactly the true bearing, no renormalization
    out = g;
    return;
  }
  const auto d = static_cast<std::uint64_t>(g.size());
  // w ~ N(0, I_d): components 2m and 2m + 1 are the pair drawn at index key d + 2m on the
  // bearing-noise stream (so w_{2m} = standard_normal(..., key d + 2m)); up to 3 entries on the
  // stack.
  using Small = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
  auto draw = [&](auto& w) {
    for (std::uint64_t c = 0; c < d; c += 2) {
      const NormalPair z = standard_normal_pair(
          seed, static_cast<std::uint64_t>(RandomStream::kBearingNoise), tick, key * d + c);
      w(static_cast<Eigen::Index>(c)) = z.first;
      if (c + 1 < d) w(static_cast<Eigen::Index>(c + 1)) = z.second;
    }
  };
  if (g.size() == 3) {
    // sec:sim: g_m = (I_3 + (sigma w)x) g / |...| = (g + sigma w x g) / |...|.
    Eigen::Vector3d w3;
    draw(w3);
    const Eigen::Vector3d g3 = g;
    const Eigen::Vector3d g_m = g3 + sigma * w3.cross(g3);
    out = g_m / g_m.norm();
  } else if (g.size() < 3) {
    // Same law as in d = 3: the perturbation is Gaussian with covariance sigma^2 pi_g.
    Small w(g.size());
    draw(w);
    const Small g_m = g + sigma * (projection(g) * w);
    out = g_m / g_m.norm();
  } else {
    Vec w(g.size());
    draw(w);
    const Vec g_m = g + sigma * (projection(g) * w);
    out = g_m / g_m.norm();
  }
}

Vec noisy_bearing(const Eigen::Ref<const Vec>& g, double sigma, std::uint64_t seed,
                  std::uint64_t tick, std::uint64_t key) {
  Vec out(g.size());
  noisy_bearing(g, sigma, seed, tick, key, out);
  return out;
}

}  // namespace bpe

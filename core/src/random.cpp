#include "bpe/core/random.hpp"

#include <cmath>
#include <numbers>

namespace bpe {

namespace {

// splitmix64 (Steele, Lea, Flood 2014): add the golden-ratio increment, then the finalizer.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t hash_u64(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                       std::uint64_t index) {
  // Chained mixing: each word goes through a full avalanche before the next is folded in, so keys
  // differing in any one word give unrelated outputs. Integer arithmetic only: same bits anywhere.
  std::uint64_t h = splitmix64(seed);
  h = splitmix64(h ^ stream);
  h = splitmix64(h ^ counter);
  return splitmix64(h ^ index);
}

double uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                 std::uint64_t index) {
  // The top 53 bits scaled by 2^-53: every double k 2^-53, k < 2^53, so in [0, 1).
  return static_cast<double>(hash_u64(seed, stream, counter, index) >> 11) * 0x1.0p-53;
}

double standard_normal(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                       std::uint64_t index) {
  return standard_normal_pair(seed, stream, counter, index).first;
}

NormalPair standard_normal_pair(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                                std::uint64_t index) {
  // Box-Muller over the uniform draws at sub-indices 2 index and 2 index + 1 of the same key.
  // 1 - u1 lies in (0, 1], so the logarithm is finite.
  const double u1 = uniform01(seed, stream, counter, 2 * index);
  const double u2 = uniform01(seed, stream, counter, 2 * index + 1);
  const double radius = std::sqrt(-2.0 * std::log(1.0 - u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  return {radius * std::cos(angle), radius * std::sin(angle)};
}

}  // namespace bpe

#pragma once
// Counter-based random numbers: a draw depends only on (seed, stream, counter, index), never on
// the order of calls, so that separate processes make the same decisions as the in-process run.

#include <cstdint>

namespace bpe {

/// splitmix64 finalizer over the combined key; uniform 64-bit value.
std::uint64_t hash_u64(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                       std::uint64_t index);
/// Uniform in [0, 1).
double uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                 std::uint64_t index);
/// Standard normal (Box-Muller over the uniform draws at indices 2 index and 2 index + 1 of the
/// same (seed, stream, counter); so do not mix uniform01 and standard_normal on one stream).
double standard_normal(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                       std::uint64_t index);
/// Both Box-Muller outputs of the same two uniform draws: `first` equals standard_normal(seed,
/// stream, counter, index); `second` is independent of it. Half the cost per normal.
struct NormalPair {
  double first, second;
};
NormalPair standard_normal_pair(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter,
                                std::uint64_t index);

/// Stream identifiers, so that different uses never share draws.
enum class RandomStream : std::uint64_t {
  kBearingNoise = 1,
  kSensingLoss = 2,
  kSensingDelay = 3,
  kLinkLoss = 4,
  kLinkDelay = 5,
  /// Fault f of a schedule, sub-stream q (0..7): kFault + 8 f + q (network_emulator.cpp).
  kFault = 64,
};

}  // namespace bpe

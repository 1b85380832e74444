#include "bpe/runtime/network_emulator.hpp"

#include <algorithm>
#include <cmath>

#include "bpe/core/random.hpp"

namespace bpe {

namespace {

// Key of an ordered pair of ids for the counter RNG (ids are small and non-negative).
std::uint64_t pair_index(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

constexpr auto kLoss = static_cast<std::uint64_t>(RandomStream::kLinkLoss);
constexpr auto kDelay = static_cast<std::uint64_t>(RandomStream::kLinkDelay);
constexpr auto kSLoss = static_cast<std::uint64_t>(RandomStream::kSensingLoss);
constexpr auto kSDelay = static_cast<std::uint64_t>(RandomStream::kSensingDelay);

}  // namespace

std::int64_t delay_ticks(double delay, double h) {
  return static_cast<std::int64_t>(std::ceil(delay / h - 1e-9));
}

NetworkEmulator::NetworkEmulator(const NetworkSpec& spec, double h, std::uint64_t seed)
    : spec_(spec), h_(h), seed_(seed) {
  BPE_DEMAND(h > 0.0);
  auto worst = [&](const LinkImpairment& l) { return delay_ticks(l.latency + l.jitter, h); };
  max_neighbor_lag_ = std::max<std::int64_t>(1, worst(spec_.neighbor));
  for (const auto& [key, l] : spec_.links) {
    max_neighbor_lag_ = std::max(max_neighbor_lag_, worst(l));
  }
  max_sensing_lag_ = std::max<std::int64_t>(0, worst(spec_.sensing));
}

LinkDecision NetworkEmulator::decide(const LinkImpairment& imp, std::uint64_t loss_stream,
                                     std::uint64_t delay_stream, std::uint64_t index,
                                     std::int64_t stamp, bool at_least_one) const {
  const auto counter = static_cast<std::uint64_t>(stamp);
  LinkDecision out;
  out.dropped = imp.loss > 0.0 && uniform01(seed_, loss_stream, counter, index) < imp.loss;
  out.delay = imp.latency;
  if (imp.jitter > 0.0) out.delay += imp.jitter * uniform01(seed_, delay_stream, counter, index);
  std::int64_t lag = delay_ticks(out.delay, h_);
  if (at_least_one) lag = std::max<std::int64_t>(1, lag);
  lag = std::max<std::int64_t>(0, lag);
  out.delivery_tick = stamp + lag;
  out.arrival_time = static_cast<double>(stamp) * h_ + out.delay;
  return out;
}

LinkDecision NetworkEmulator::neighbor(int from, int to, std::int64_t stamp) const {
  return decide(spec_.link(from, to), kLoss, kDelay, pair_index(from, to), stamp, true);
}

LinkDecision NetworkEmulator::sensing(int agent, int neighbor, std::int64_t stamp) const {
  return decide(spec_.sensing, kSLoss, kSDelay, pair_index(agent, neighbor), stamp, false);
}

}  // namespace bpe

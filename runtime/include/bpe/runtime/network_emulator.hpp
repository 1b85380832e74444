#pragma once
// Seeded emulation of link latency, jitter and loss. Every decision is a pure function of
// (seed, sender, receiver, stamp tick) through the counter RNG (core random.hpp), so the
// in-process simulator and one-process-per-vehicle lockstep over DDS decide identically,
// whatever the order in which samples arrive.

#include <cstdint>

#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// What the emulated link does with one sample.
struct LinkDecision {
  bool dropped = false;
  double delay = 0.0;              ///< seconds: latency + U[0, jitter]
  std::int64_t delivery_tick = 0;  ///< lockstep: the tick at which the receiver may use it
  double arrival_time = 0.0;       ///< real time: stamp time + delay (scenario seconds)
};

class NetworkEmulator {
 public:
  /// h = 1 / rate (the tick), seed = the run's seed. Settings from spec (defaults + `links`).
  NetworkEmulator(const NetworkSpec& spec, double h, std::uint64_t seed);

  double h() const { return h_; }

  /// Neighbour data (EstimateMsg) sent by agent `from` at tick `stamp` to agent `to`, with the
  /// impairment spec.link(from, to). Streams kLinkLoss / kLinkDelay. Neighbour data always takes
  /// at least one sample: delivery_tick = stamp + max(1, ceil(delay / h - 1e-9)).
  LinkDecision neighbor(int from, int to, std::int64_t stamp) const;

  /// World -> agent sensing: the bearing g_{agent,neighbor} measured at tick `stamp`, or the
  /// leader's fix when neighbor == agent. Impairment spec.sensing, streams kSensingLoss /
  /// kSensingDelay. delivery_tick = stamp + ceil(delay / h - 1e-9): 0 latency -> the same tick.
  LinkDecision sensing(int agent, int neighbor, std::int64_t stamp) const;

  /// Upper bound on delivery_tick - stamp over every neighbour link (>= 1).
  std::int64_t max_neighbor_lag() const { return max_neighbor_lag_; }
  /// Upper bound on delivery_tick - stamp of sensing (>= 0).
  std::int64_t max_sensing_lag() const { return max_sensing_lag_; }

 private:
  LinkDecision decide(const LinkImpairment& imp, std::uint64_t loss_stream,
                      std::uint64_t delay_stream, std::uint64_t index, std::int64_t stamp,
                      bool at_least_one) const;

  NetworkSpec spec_;
  double h_;
  std::uint64_t seed_;
  std::int64_t max_neighbor_lag_ = 1;
  std::int64_t max_sensing_lag_ = 0;
};

/// Lag in ticks for a delay: ceil(delay / h - 1e-9) (the tolerance absorbs rounding of delays
/// that are whole multiples of h).
std::int64_t delay_ticks(double delay, double h);

}  // namespace bpe

#pragma once
// The link model: the scenario's base `network:` settings composed with its fault schedule
// (`faults:`). Every decision is a pure function of (seed, sender, receiver, stamp tick) through
// the counter RNG (core random.hpp), so the in-process simulator and one-process-per-vehicle
// lockstep over DDS decide identically, whatever the order in which samples arrive. The only
// state is a cache of the Gilbert-Elliott chains (burst_loss), which are a function of the same
// keys evaluated from the start of their window.
//
// What each fault kind does to a neighbour sample stamped in its window (docs/robustness.md):
//   loss, burst_loss   dropped (Bernoulli; two-state Markov chain per directed link)
//   delay              latency + U[0, jitter] added to the base delay
//   duplicate          delivered a second time one tick after the first copy
//   reorder            held back `extra` seconds: later samples overtake it; the receiver uses it
//                      only if nothing newer is in hand (else counted as superseded)
//   bandwidth          the link carries the first sample of every 1/rate slot, drops the others
//   partition          dropped between groups
//   crash, pause       the sender is down: it sends nothing (not waited for in lockstep)
// and to sensing: sensing_outage drops the bearings of its agents, fix_outage the leader's fix.

#include <cstdint>
#include <vector>

#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// Why a sample is not delivered.
enum class DropCause : std::uint8_t {
  kNone = 0,
  kLoss,        ///< base network loss
  kFaultLoss,   ///< loss or burst_loss fault
  kBandwidth,   ///< bandwidth fault
  kPartition,   ///< partition fault
  kOutage,      ///< sensing_outage / fix_outage
  kSenderDown,  ///< crash / pause of the sender: nothing was sent
};

/// What the emulated link does with one sample.
struct LinkDecision {
  bool dropped = false;
  double delay = 0.0;              ///< seconds: latency + U[0, jitter] (+ fault delays)
  std::int64_t delivery_tick = 0;  ///< lockstep: the tick at which the receiver may use it
  double arrival_time = 0.0;       ///< real time: stamp time + delay (scenario seconds)
  DropCause cause = DropCause::kNone;
  bool duplicate = false;  ///< a second copy arrives one tick (h) after the first
  bool held = false;       ///< reorder: held back by the fault's `extra`
};

class NetworkEmulator {
 public:
  /// The run's link model: s.network, s.faults, h = 1 / s.rate_hz, s.seed.
  explicit NetworkEmulator(const Scenario& s);
  /// Base settings only (no faults): for tests.
  NetworkEmulator(const NetworkSpec& spec, double h, std::uint64_t seed);
  /// Base settings and a fault schedule.
  NetworkEmulator(const NetworkSpec& spec, double h, std::uint64_t seed,
                  std::vector<FaultSpec> faults);

  double h() const { return h_; }

  /// Neighbour data (EstimateMsg) sent by agent `from` at tick `stamp` to agent `to`, with the
  /// impairment spec.link(from, to) and the faults active at the stamp. Streams kLinkLoss /
  /// kLinkDelay (base) and kFault* (faults, keyed by fault index). Neighbour data always takes at
  /// least one sample: delivery_tick = stamp + max(1, ceil(delay / h - 1e-9)).
  LinkDecision neighbor(int from, int to, std::int64_t stamp) const;

  /// World -> agent sensing: the bearing g_{agent,neighbor} measured at tick `stamp`, or the
  /// leader's fix when neighbor == agent. Impairment spec.sensing and the outages, streams
  /// kSensingLoss / kSensingDelay. delivery_tick = stamp + ceil(delay / h - 1e-9): 0 latency ->
  /// the same tick.
  LinkDecision sensing(int agent, int neighbor, std::int64_t stamp) const;

  /// Process faults (crash, pause) of `agent` at tick k: its process neither computes nor sends.
  bool down(int agent, std::int64_t k) const;
  /// The tick at which the incarnation of `agent` that runs tick k started: 0, or the tick of
  /// the latest crash restart at or before k. A node of that incarnation ignores samples
  /// stamped before it (they were sent to the process that died).
  std::int64_t incarnation_start(int agent, std::int64_t k) const;
  /// Ticks at which `agent` restarts after a crash, ascending.
  std::vector<std::int64_t> restarts(int agent) const;
  /// Any crash or pause in the schedule.
  bool has_process_faults() const;

  /// First tick whose stamp time is >= t (the tick a fault window starts or ends at).
  std::int64_t tick_at(double t) const;
  /// Fault `f` is active for samples stamped at tick s.
  bool active(std::size_t f, std::int64_t s) const;
  const std::vector<FaultSpec>& faults() const { return faults_; }

  /// Upper bound on delivery_tick - stamp over every neighbour link, faults included (>= 1).
  std::int64_t max_neighbor_lag() const { return max_neighbor_lag_; }
  /// Upper bound on delivery_tick - stamp of sensing (>= 0).
  std::int64_t max_sensing_lag() const { return max_sensing_lag_; }

 private:
  LinkDecision decide(const LinkImpairment& imp, std::uint64_t loss_stream,
                      std::uint64_t delay_stream, std::uint64_t index, std::int64_t stamp,
                      bool at_least_one) const;
  bool burst_lost(std::size_t f, int from, int to, std::int64_t stamp) const;
  void init();

  NetworkSpec spec_;
  double h_;
  std::uint64_t seed_;
  std::vector<FaultSpec> faults_;
  std::vector<std::int64_t> from_tick_, until_tick_;  ///< per fault: [from, until) in ticks
  std::int64_t max_neighbor_lag_ = 1;
  std::int64_t max_sensing_lag_ = 0;
  /// Gilbert-Elliott chains: per (burst fault, directed link), the state (1 = bad) of every tick
  /// from the window's first, extended on demand.
  struct Chain {
    std::size_t fault;
    int from, to;
    std::vector<std::uint8_t> bad;
  };
  mutable std::vector<Chain> chains_;
};

/// Lag in ticks for a delay: ceil(delay / h - 1e-9) (the tolerance absorbs rounding of delays
/// that are whole multiples of h).
std::int64_t delay_ticks(double delay, double h);

}  // namespace bpe

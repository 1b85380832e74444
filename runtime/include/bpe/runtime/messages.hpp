#pragma once
// The samples that travel between processes. idl/bpe.idl defines the same types for Cyclone DDS;
// bpe::dds converts between the two bit for bit. Agent ids are 0-based in code (1-based in files
// and outputs). Every sample carries its sender, the sender's incarnation (changes when a
// process restarts) and a per-sender, per-topic sequence number.

#include <cstdint>
#include <vector>

namespace bpe {

struct Header {
  std::int32_t sender = -1;       ///< agent id, or kWorldId / kMonitorId / kLauncherId
  std::uint32_t incarnation = 0;
  std::uint64_t seq = 0;
};

inline constexpr std::int32_t kWorldId = 1000;
inline constexpr std::int32_t kMonitorId = 1001;

/// One bearing g_ij measured by agent i towards neighbour j at tick `tick`.
struct BearingSample {
  std::int32_t neighbor = -1;
  std::int64_t tick = 0;  ///< measurement tick (may be older than the delivery tick under latency)
  double t = 0.0;         ///< measurement time
  std::vector<double> g;  ///< unit vector, d entries
};

/// World -> agent i at delivery tick `tick`: the bearings that arrive at that tick.
/// Sent every tick even when empty, so that a lockstep receiver knows the tick is complete.
struct SensingMsg {
  Header header;
  std::int32_t agent = -1;
  std::int64_t tick = 0;
  double t = 0.0;
  std::vector<BearingSample> bearings;
  bool has_fix = false;        ///< leader only: a position fix arrives at this tick
  std::int64_t fix_tick = 0;   ///< measurement tick of the fix
  std::vector<double> fix_p;   ///< d entries
};

/// Relative estimate of an edge owned by the sender (its tail i runs the edge observer).
struct EdgeEstimate {
  std::int32_t edge = -1;
  std::vector<double> pbar;  ///< estimate of p_i - p_j
  std::vector<double> vbar;  ///< estimate of v_i - v_j
};

/// Agent -> neighbours (and monitor): its estimate at tick `tick`, the input it applies over the
/// next interval, and its owned edges. In the centralized observer the estimator process sends one
/// of these per agent (`agent` = the estimated agent, header.sender = the estimator).
struct EstimateMsg {
  Header header;
  std::int32_t agent = -1;
  std::int64_t tick = 0;
  double t = 0.0;
  std::vector<double> p_hat, v_hat, u;  ///< d entries each
  std::vector<EdgeEstimate> edges;
};

/// Agent -> world: the acceleration input held over [t_tick, t_tick+1).
struct CommandMsg {
  Header header;
  std::int32_t agent = -1;
  std::int64_t tick = 0;
  std::vector<double> u;
};

/// World -> monitor: ground truth and desired state at tick `tick` (stacked dn).
struct TruthMsg {
  Header header;
  std::int64_t tick = 0;
  double t = 0.0;
  std::vector<double> p, v, p_star, v_star;
};

/// World -> everyone: lockstep clock. state: 0 running, 1 finished (all stop).
struct ClockMsg {
  Header header;
  std::int64_t tick = 0;
  double t = 0.0;
  std::int32_t state = 0;
};

/// Heartbeat and counters of every process.
struct StatusMsg {
  Header header;
  std::int32_t role = 0;    ///< 0 world, 1 agent, 2 leader, 3 monitor
  std::int32_t state = 0;   ///< 0 starting, 1 running, 2 done, 3 failed
  std::int64_t tick = 0;
  std::uint64_t rejected = 0;  ///< samples rejected by validation
  std::uint64_t overruns = 0;  ///< real-time ticks overrun
  std::uint64_t received = 0;  ///< neighbour samples received (before emulated loss)
  std::uint64_t delivered = 0; ///< neighbour samples delivered (after emulated loss)
};

}  // namespace bpe

#pragma once
// The samples that travel between processes. idl/bpe.idl defines the same types for Cyclone DDS;
// bpe::dds converts between the two bit for bit. Agent ids are 0-based in code (1-based in files
// and outputs). Every sample carries its sender, the sender's incarnation (changes when a
// process restarts) and a per-sender, per-topic sequence number.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace bpe {

/// The largest dimension d of a scenario (the loader refuses others; idl/bpe.idl kMaxDim).
inline constexpr std::size_t kMaxPayloadDim = 3;

/// A short vector of doubles stored inline (no heap): the d-entry payloads of the samples, which
/// are copied into every receiver's queues. The interface is the part of std::vector<double>
/// the code uses. More than N entries never fit: resize, assign and push_back beyond N throw
/// std::length_error (a sample of the DDS bus with more entries is refused before it is
/// converted, dds/convert.cpp `fits`), so nothing is ever truncated.
template <std::size_t N>
class InlineVec {
 public:
  using value_type = double;
  using size_type = std::size_t;
  using iterator = double*;
  using const_iterator = const double*;

  InlineVec() = default;
  InlineVec(std::initializer_list<double> values) { assign(values.begin(), values.end()); }
  explicit InlineVec(size_type count, double value = 0.0) { assign(count, value); }
  template <std::forward_iterator It>
  InlineVec(It first, It last) {
    assign(first, last);
  }

  static constexpr size_type capacity() { return N; }
  static constexpr size_type max_size() { return N; }
  size_type size() const { return size_; }
  bool empty() const { return size_ == 0; }
  double* data() { return v_.data(); }
  const double* data() const { return v_.data(); }
  double& operator[](size_type k) { return v_[k]; }
  const double& operator[](size_type k) const { return v_[k]; }
  double* begin() { return v_.data(); }
  double* end() { return v_.data() + size_; }
  const double* begin() const { return v_.data(); }
  const double* end() const { return v_.data() + size_; }

  void clear() { size_ = 0; }
  /// New entries are 0 (as std::vector's value-initialised ones).
  void resize(size_type count, double value = 0.0) {
    check(count);
    std::fill(v_.begin() + static_cast<std::ptrdiff_t>(std::min<size_type>(size_, count)),
              v_.begin() + static_cast<std::ptrdiff_t>(count), value);
    size_ = static_cast<std::uint32_t>(count);
  }
  void assign(size_type count, double value) {
    check(count);
    std::fill(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(count), value);
    size_ = static_cast<std::uint32_t>(count);
  }
  /// Checks the count first: a refused assign leaves the payload as it was.
  template <std::forward_iterator It>
  void assign(It first, It last) {
    const auto count = static_cast<size_type>(std::distance(first, last));
    check(count);
    std::copy(first, last, v_.begin());
    size_ = static_cast<std::uint32_t>(count);
  }
  void assign(std::initializer_list<double> values) { assign(values.begin(), values.end()); }
  void push_back(double x) {
    check(size_ + 1);
    v_[size_++] = x;
  }

  friend bool operator==(const InlineVec& a, const InlineVec& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end());
  }

 private:
  static void check(size_type count) {
    if (count > N) throw std::length_error("InlineVec: more entries than its capacity");
  }

  std::array<double, N> v_{};
  std::uint32_t size_ = 0;
};

/// A d-entry payload (d <= 3) of a sample.
using Payload = InlineVec<kMaxPayloadDim>;

struct Header {
  std::int32_t sender = -1;  ///< agent id, or kWorldId / kMonitorId / kLauncherId
  std::uint32_t incarnation = 0;
  std::uint64_t seq = 0;
};

inline constexpr std::int32_t kWorldId = 1000;
inline constexpr std::int32_t kMonitorId = 1001;
/// The centralized observer (hosted by the leader's process); sends one EstimateMsg per agent.
inline constexpr std::int32_t kEstimatorId = 1002;
inline constexpr std::int32_t kLauncherId = 1003;

/// StatusMsg::role.
inline constexpr std::int32_t kRoleWorld = 0;
inline constexpr std::int32_t kRoleAgent = 1;
inline constexpr std::int32_t kRoleLeader = 2;  ///< the leader agent's process (+ estimator)
inline constexpr std::int32_t kRoleMonitor = 3;
inline constexpr std::int32_t kRoleEstimator = 4;

/// StatusMsg::state.
inline constexpr std::int32_t kStateStarting = 0;
inline constexpr std::int32_t kStateRunning = 1;
inline constexpr std::int32_t kStateDone = 2;
inline constexpr std::int32_t kStateFailed = 3;

/// ClockMsg::state.
inline constexpr std::int32_t kClockRunning = 0;
inline constexpr std::int32_t kClockFinished = 1;

/// One bearing g_ij measured by agent i towards neighbour j at tick `tick`.
struct BearingSample {
  std::int32_t neighbor = -1;
  std::int64_t tick = 0;  ///< measurement tick (may be older than the delivery tick under latency)
  double t = 0.0;         ///< measurement time
  Payload g;              ///< unit vector, d entries
};

/// World -> agent i at delivery tick `tick`: the bearings that arrive at that tick.
/// Sent every tick even when empty, so that a lockstep receiver knows the tick is complete.
struct SensingMsg {
  Header header;
  std::int32_t agent = -1;
  std::int64_t tick = 0;
  double t = 0.0;
  std::vector<BearingSample> bearings;
  bool has_fix = false;       ///< leader only: a position fix arrives at this tick
  std::int64_t fix_tick = 0;  ///< measurement tick of the fix
  Payload fix_p;              ///< d entries
};

/// Relative estimate of an edge owned by the sender (its tail i runs the edge observer).
struct EdgeEstimate {
  std::int32_t edge = -1;
  Payload pbar;  ///< estimate of p_i - p_j
  Payload vbar;  ///< estimate of v_i - v_j
};

/// At most this many PastEstimate in one EstimateMsg (idl/bpe.idl kMaxRevised).
inline constexpr std::size_t kMaxRevised = 4;

/// The sender's estimate of an earlier tick as revised by the late data that came since
/// (`delay_compensation: replay`, docs/math.md "Late neighbour data").
struct PastEstimate {
  std::int64_t tick = 0;
  Payload p_hat, v_hat, u;  ///< d entries each; u: the input held over that tick
};

/// At most this many Heard in one EstimateMsg: an agent's incoming links, its neighbours (at most
/// kMaxAgents - 1) or the estimator, and the world (idl/bpe.idl kMaxLinks).
inline constexpr std::size_t kMaxHeard = 258;

/// Real time: the newest sample of one incoming link that the sender of an EstimateMsg had
/// received when it ran the message's tick (docs/recording.md, "Replay"). Samples of one DDS
/// writer reach a reader in order (reliable), so the newest received says which arrived.
struct Heard {
  std::int32_t sender = -1;  ///< a neighbour agent, kEstimatorId, or kWorldId (the sensing)
  std::int64_t tick = -1;    ///< its newest stamp tick received (sensing: delivery tick); -1 none
};

/// Agent -> neighbours (and monitor): its estimate at tick `tick`, the input it applies over the
/// next interval, and its owned edges. In the centralized observer the estimator process sends one
/// of these per agent (`agent` = the estimated agent, header.sender = the estimator).
struct EstimateMsg {
  Header header;
  std::int32_t agent = -1;
  std::int64_t tick = 0;
  double t = 0.0;
  Payload p_hat, v_hat, u;  ///< d entries each
  std::vector<EdgeEstimate> edges;
  /// replay under neighbour latency: the sender's revised estimates of earlier ticks (empty
  /// otherwise), oldest last.
  std::vector<PastEstimate> revised;
  /// Real time only (empty in lockstep): per incoming link of the node that ran the tick,
  /// ascending sender, the newest sample it had received by then. The estimator's message about
  /// agent a carries its links from a and from the world's sensing of a. Recorded for the replay;
  /// no receiver uses it.
  std::vector<Heard> heard;
  /// Real time: the sender's run clock (scenario seconds) when it ran the tick; 0 in lockstep.
  double ran_at = 0.0;
};

/// Agent -> world: the acceleration input held over [t_tick, t_tick+1).
struct CommandMsg {
  Header header;
  std::int32_t agent = -1;
  std::int64_t tick = 0;
  Payload u;  ///< d entries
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

/// Reception statistics of one incoming link (sender -> the StatusMsg's sender), over the run so
/// far. For an agent: one per neighbour (EstimateMsg) plus one for the world (sender kWorldId,
/// counting bearing samples and fixes of SensingMsg). Latency is the emulated delay from the
/// sample's time stamp to the tick (lockstep) or wall-clock instant (real time) it was used at;
/// the age of information is t_k minus the stamp time of the newest sample in hand at tick k,
/// averaged over ticks.
/// Samples of one link stamped inside one fault window (LinkStats::windows).
struct WindowCount {
  std::uint64_t sent = 0;       ///< stamps in the window at which the sender was up (it sends one
                                ///< sample per tick per link; sensing: one per bearing and fix)
  std::uint64_t delivered = 0;  ///< of those, samples handed to the receiving node
};

struct LinkStats {
  std::int32_t sender = -1;
  std::uint64_t received = 0;   ///< samples that passed validation (before emulated loss)
  std::uint64_t delivered = 0;  ///< samples handed to the node (after emulated loss)
  std::uint64_t dropped = 0;    ///< samples dropped by the emulated loss
  std::uint64_t rejected = 0;   ///< samples of this sender rejected by validation
  double latency_p50 = 0.0;     ///< seconds, over delivered samples (0 if none)
  double latency_p90 = 0.0;
  double latency_p99 = 0.0;
  double latency_mean = 0.0;
  double aoi_mean = 0.0;         ///< mean age of information, seconds
  std::uint64_t duplicates = 0;  ///< second copies delivered (duplicate fault), not used
  std::uint64_t superseded = 0;  ///< delivered after a newer sample (reorder); used only by
                                 ///< delay_compensation: replay, at its own tick
  /// Per fault of the scenario's schedule (same order), the samples stamped in its window.
  std::vector<WindowCount> windows;
};

/// The excitation of one edge owned by a vehicle, from its measured bearings over the last
/// window: the PE level (def:pe) and the windowed mean of pi_g = I - g g^T (upper triangle,
/// row by row: d (d + 1) / 2 entries).
struct EdgeExcitation {
  std::int32_t edge = -1;  ///< index in the scenario's edges
  double level = 0.0;
  std::vector<double> mean_pi;
};

/// Heartbeat and counters of every process.
struct StatusMsg {
  Header header;
  std::int32_t role = 0;   ///< kRoleWorld, kRoleAgent, kRoleLeader, kRoleMonitor, kRoleEstimator
  std::int32_t state = 0;  ///< kStateStarting, kStateRunning, kStateDone, kStateFailed
  std::int64_t tick = 0;   ///< last tick completed
  std::uint64_t rejected = 0;   ///< samples rejected by validation (all kinds, all senders)
  std::uint64_t overruns = 0;   ///< real-time ticks overrun
  std::uint64_t received = 0;   ///< neighbour samples received (before emulated loss)
  std::uint64_t delivered = 0;  ///< neighbour samples delivered (after emulated loss)
  std::uint64_t dropped = 0;    ///< neighbour samples dropped by the emulated loss
  /// Rejections per kind, indexed by bpe::RejectKind (validation.hpp); kRejectKinds entries.
  std::vector<std::uint64_t> rejected_by_kind;
  std::vector<LinkStats> links;  ///< incoming links, ascending sender
  /// Run fingerprint of the sender (bpe/dds/fingerprint.hpp), 0 if it announces none (the
  /// in-process simulator's nodes); a process refuses the statuses of another fingerprint.
  std::uint64_t fingerprint = 0;
  /// Vehicles: the windowed excitation of the edges they own, once a window of bearings is in.
  std::vector<EdgeExcitation> excitation;
};

}  // namespace bpe

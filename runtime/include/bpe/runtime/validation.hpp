#pragma once
// Checks every received sample, on every topic (sensing, estimate, command, truth, clock, status),
// before a node uses it. A sample that fails is counted per kind and dropped. Samples that are
// valid but not for this receiver (another agent's sensing, a non-neighbour's estimate) are
// "ignored", not rejected: every topic reaches every reader.
//
// What a sample must satisfy to be accepted (docs/architecture.md, "Validation"):
//  - a known sender (agent 0..n-1, kWorldId, kMonitorId, kEstimatorId) allowed to publish the
//    topic (sensing, truth, clock: the world only; commands: an agent about itself; statuses:
//    with the role of its sender);
//  - every number finite; vectors of d (truth: dn) entries; unit bearings;
//  - tick in [0, K+1], K = round(duration * rate) (statuses: [-1, K+1]; a running clock at most
//    K, a finished one exactly K+1), bearing and fix ticks in [0, tick], and
//    |t - tick h| <= kTimeTolerance + kTimeTolerance |tick h| wherever a t is carried;
//  - |x| <= magnitude_limit() for every position, velocity and input entry (see there);
//  - status vectors bounded: rejected_by_kind of kRejectKinds entries, at most n + 2 links,
//    at most one window count per fault of the scenario;
//  - seq increasing within the sender's incarnation, per (sender, topic), by at most
//    max_seq_jump() (a forged seq of 2^62 under a stolen incarnation cannot make the genuine
//    samples that follow stale).
// Every table is bounded by the scenario, never by what is received: rejections of unknown
// senders share one counter.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "bpe/runtime/messages.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

enum class RejectKind : int {
  kUnknownSender = 0,  ///< header.sender is no agent and no known process
  kWrongRole,       ///< known sender, but it may not publish this topic (e.g. sensing not from the
                    ///< world)
  kNonFinite,       ///< a NaN or infinity anywhere
  kWrongLength,     ///< a vector without d (or dn) entries
  kNotUnitBearing,  ///< | |g| - 1 | > kUnitTolerance
  kNotNeighbor,     ///< bearing to a non-neighbour, or an edge estimate not owned by the sender
  kBadIndex,        ///< agent or edge index out of range, or agent != sender
  kStaleSequence,   ///< seq not increasing within the sender's incarnation (duplicate, replay)
  kBadTick,         ///< tick outside [0, K+1] (statuses: [-1, K+1]), a bearing/fix tick outside
                    ///< [0, tick], or a finished clock not at K+1 / a running one after K
  kBadTime,         ///< |t - tick h| above the tolerance
  kTooLarge,        ///< a position, velocity or input entry above magnitude_limit()
  kSequenceJump,    ///< seq more than max_seq_jump() ahead of the last accepted one
  kBadState,        ///< a status or clock state out of range
};
inline constexpr int kRejectKinds = 13;
const char* to_string(RejectKind kind);

/// Outcome of a check: accepted, ignored (valid but not addressed to this receiver), or rejected.
enum class Verdict { kAccept, kIgnore, kReject };

struct CheckResult {
  Verdict verdict = Verdict::kAccept;
  RejectKind kind = RejectKind::kUnknownSender;  ///< meaningful when rejected
  bool first_of_kind = false;  ///< first rejection of this kind: the caller may log it once
};

/// One per receiving node. `self` is the receiver: an agent id (0-based), kWorldId, kMonitorId or
/// kEstimatorId. The sequence check is per (sender, topic); a new incarnation of a sender starts
/// its sequence afresh.
class Validator {
 public:
  static constexpr double kUnitTolerance = 1e-6;
  /// |t - tick h| <= kTimeTolerance (1 + |tick h|): every sender computes t = tick * h exactly.
  static constexpr double kTimeTolerance = 1e-9;
  /// magnitude_limit() = kMagnitudeFactor * the scenario's scale (see there).
  static constexpr double kMagnitudeFactor = 1e6;
  /// max_seq_jump() is at least this.
  static constexpr std::uint64_t kMinSeqJump = std::uint64_t{1} << 20;

  Validator(const Scenario& scenario, std::int32_t self);

  /// SensingMsg: from the world; for an agent receiver, msg.agent == self else ignored.
  CheckResult check(const SensingMsg& m);
  /// EstimateMsg: from an agent about itself (decentralized: agents accept neighbours, the
  /// estimator accepts all) or from kEstimatorId about any agent (centralized: an agent accepts
  /// the one about itself). Owned edges must be PE edges whose tail is the sender.
  CheckResult check(const EstimateMsg& m);
  /// CommandMsg: from an agent about itself; only the world and the monitor use them.
  CheckResult check(const CommandMsg& m);
  /// TruthMsg: from the world, dn entries per vector.
  CheckResult check(const TruthMsg& m);
  /// ClockMsg: from the world only; finite t = tick h; tick in [0, K] while running, K+1 when
  /// finished; state kClockRunning or kClockFinished.
  CheckResult check(const ClockMsg& m);
  /// StatusMsg: from an agent (role kRoleLeader for the leader, kRoleAgent otherwise), the world
  /// (kRoleWorld), the monitor (kRoleMonitor) or the estimator (kRoleEstimator); state
  /// kStateStarting..kStateFailed; tick in [-1, K+1]; rejected_by_kind of kRejectKinds entries,
  /// at most n + 2 links, each from an agent, the world or the estimator, with finite figures and
  /// at most one window per fault of the scenario.
  CheckResult check(const StatusMsg& m);

  /// Bound on |x| of every position, velocity and input entry: kMagnitudeFactor (1e6) x the
  /// scale of the scenario, the largest of 1 and the absolute entries of the initial states and
  /// estimates (p0, v0, p_hat0, v_hat0, edge pbar/vbar_hat0) and of each trajectory's position,
  /// velocity and acceleration sampled at 65 instants over [0, duration]. A healthy run stays
  /// within a few times the scale (gains times errors of the order of the scale), and squares of
  /// 1e6 x the scale stay far from overflow.
  double magnitude_limit() const { return max_abs_; }
  /// Largest accepted step of seq within one incarnation: the larger of kMinSeqJump (2^20) and
  /// (n + 1) (K + 2), more than any sender publishes on one topic in a whole run (the world and
  /// the estimator publish n samples a tick), so that no loss, partition or outage can make a
  /// genuine sample look like a jump.
  std::uint64_t max_seq_jump() const { return max_seq_jump_; }
  /// K = round(duration * rate): the last tick of the run (the finish clock is at K + 1).
  std::int64_t last_tick() const { return K_; }

  std::uint64_t rejected() const { return total_; }
  std::uint64_t rejected(RejectKind kind) const { return by_kind_[static_cast<int>(kind)]; }
  /// Rejections attributed to a sender id (header.sender as received). Unknown senders share
  /// one counter: rejected_from(any unknown id) is the total for all of them.
  std::uint64_t rejected_from(std::int32_t sender) const;
  const std::array<std::uint64_t, kRejectKinds>& by_kind() const { return by_kind_; }
  /// Entries of the tables keyed by sender (rejection counters and sequence state): fixed by the
  /// scenario at construction, whatever is received.
  std::size_t table_size() const { return by_sender_.size() + last_seq_.size(); }

 private:
  CheckResult reject(RejectKind kind, std::int32_t sender);
  /// true, or false with the kind of the failed check (kStaleSequence, kSequenceJump).
  bool sequence_ok(std::int32_t sender, int topic, const Header& h, RejectKind& kind);
  bool is_agent(std::int32_t id) const { return id >= 0 && id < n_; }
  bool known(std::int32_t id) const;
  /// Index in by_sender_: agents, then world, monitor, estimator, launcher, then "unknown".
  std::size_t slot(std::int32_t id) const;
  bool vec_ok(const std::vector<double>& v, std::size_t len, RejectKind& kind) const;
  /// vec_ok and every |x| <= magnitude_limit().
  bool state_ok(const std::vector<double>& v, std::size_t len, RejectKind& kind) const;
  bool tick_ok(std::int64_t tick) const { return tick >= 0 && tick <= K_ + 1; }
  bool time_ok(std::int64_t tick, double t) const;

  const Scenario* scenario_;
  std::int32_t self_;
  int n_;
  std::size_t d_;
  std::int64_t K_;
  double h_;
  double max_abs_;
  std::uint64_t max_seq_jump_;
  std::array<std::uint64_t, kRejectKinds> by_kind_{};
  std::uint64_t total_ = 0;
  std::vector<std::uint64_t> by_sender_;  ///< per slot()
  /// Per (sender slot, topic): incarnation and last seq; slots: agents, then the processes.
  struct Seq {
    bool seen = false;
    std::uint32_t incarnation = 0;
    std::uint64_t seq = 0;
  };
  std::vector<Seq> last_seq_;
};

}  // namespace bpe

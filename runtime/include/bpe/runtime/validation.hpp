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
//
// At the bus boundary (DdsBus with a scenario: the first check of every sample, before the bus
// reorders or keeps anything), the validator runs in boundary mode (set_boundary) and adds:
//  - a tick window around the receiver's own tick (advance(): the newest tick it published, or
//    for the monitor the newest truth it accepted), a finished clock only at the end of it:
//    sensing, estimates and commands older than the past window are ignored (too_old()), any
//    sample except statuses more than the lookahead ahead is rejected (kOutOfWindow);
//  - an anti-replay window of seq instead of strictly increasing seq (the bus reorders after
//    this check): a seq seen before or more than kSeqWindow behind the newest is stale, and the
//    newest seq may not run ahead of what the sender can have published by the receiver's own
//    tick (rate x ticks elapsed), so that a jump under a stolen incarnation leaves the genuine
//    samples inside the window;
//  - the incarnation rule (docs/architecture.md, "Validation"): a sender's incarnation may change
//    only after the current one was lost (note_lost()) or fell silent for kSilenceSeconds, never
//    back to one of its last kRetired incarnations, and the new one's first sample may not carry
//    an older tick than the last one accepted from the sender.

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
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
  kOutOfWindow,     ///< boundary: tick more than the lookahead ahead of the receiver's own tick
  kIncarnation,     ///< boundary: an incarnation change the rule refuses (replay, alternation)
  kForeignOrigin,   ///< DDS Security: not from the writer (participant) of the claimed id's
                    ///< partition (dds::OriginCheck; counted through Validator::count_refused)
};
inline constexpr int kRejectKinds = 16;

/// A receiver id for the bus boundary: every sample is checked fully, none is ignored as meant
/// for another receiver (the process's nodes sort that out behind the bus).
inline constexpr std::int32_t kAnyReceiver = -2;
const char* to_string(RejectKind kind);

/// Outcome of a check: accepted, ignored (valid but not addressed to this receiver), or rejected.
enum class Verdict { kAccept, kIgnore, kReject };

struct CheckResult {
  Verdict verdict = Verdict::kAccept;
  RejectKind kind = RejectKind::kUnknownSender;  ///< meaningful when rejected
  bool first_of_kind = false;  ///< first rejection of this kind: the caller may log it once
};

/// The scale of a scenario's states: the largest entry of its initial states and estimates, and
/// of every trajectory's position, velocity and acceleration at 65 instants over the run (at
/// least 1). O(n) trajectory evaluations.
double scenario_scale(const Scenario& scenario);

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

  /// Boundary mode: anti-replay window of seq (bits), retired incarnations kept per sender, and
  /// silence after which another incarnation may take over.
  static constexpr std::uint64_t kSeqWindow = 1024;
  /// Boundary mode: seq may run this far past what the sender can have published by the
  /// receiver's own tick (see boundary_sequence_ok).
  static constexpr std::uint64_t kSeqSlack = 64;
  static constexpr int kRetired = 4;
  static constexpr double kSilenceSeconds = 0.5;
  /// The same for statuses, heartbeats of 1 s (silent past 2 s).
  static constexpr double kStatusSilenceSeconds = 2.5;
  /// Boundary mode: lookahead of the tick window in seconds of run time, at least
  /// kMinLookaheadTicks (plus 2 ticks).
  static constexpr double kLookaheadSeconds = 0.5;
  /// The lookahead's floor in ticks: in lockstep the truth and the estimates' copies the monitor
  /// reads leave in batches of 16 ticks from different processes (world/main.cpp,
  /// dds/src/vehicle.cpp kRecordBatch), so at low rates an estimate can arrive that many ticks
  /// before the truth of its tick, which sets the monitor's own tick.
  static constexpr std::int64_t kMinLookaheadTicks = 40;
  /// Boundary mode: a finished clock (tick K + 1) is accepted only once the receiver's own tick
  /// is at least K + 1 - kFinishSlack (the world may finish before the slowest agent's last
  /// tick, and the monitor's own tick is the newest truth it took). Within that slack a forged
  /// finish passes; a lockstep vehicle with ticks left ends on it only once the world's status
  /// says it is done too (dds/src/vehicle.cpp), a real-time one ends up to kFinishSlack ticks
  /// early.
  static constexpr std::int64_t kFinishSlack = 4;

  Validator(const Scenario& scenario, std::int32_t self);
  /// The same with the scenario's scale given (scenario_scale, computed once for the many
  /// validators of one process: one per agent in bpe-sim).
  Validator(const Scenario& scenario, std::int32_t self, double scale);

  /// Boundary mode with a past window of `history` ticks (the replay history depth of the
  /// receiver's nodes) plus the lookahead; see the header comment.
  void set_boundary(std::int64_t history);
  bool boundary() const { return boundary_; }
  /// Boundary mode: the receiver's own tick is at least `tick` (the bus calls it for every
  /// ticked sample the process publishes). Before the first call no window applies.
  void advance(std::int64_t tick) { own_ = std::max(own_, tick); }
  std::int64_t own_tick() const { return own_; }
  /// Boundary mode: the receiver's wall clock in seconds (for kSilenceSeconds).
  void set_now(double seconds) { now_ = seconds; }
  /// Boundary mode: every writer of `sender` was lost (its liveliness expired or it exited): its
  /// next sample may come under a new incarnation. Outside boundary mode it changes nothing (an
  /// incarnation change is always accepted there).
  void note_lost(std::int32_t sender);
  /// An agent of the scenario or a process with a fixed id.
  bool is_known(std::int32_t id) const { return known(id); }
  /// Counts a rejection found outside check() (an oversize sequence seen by the bus).
  CheckResult refuse(RejectKind kind, std::int32_t sender) { return reject(kind, sender); }
  /// Boundary mode: the tick window's extent in ticks.
  std::int64_t past_window() const { return past_; }
  std::int64_t lookahead() const { return future_; }
  /// Samples ignored because older than the past window.
  std::uint64_t too_old() const { return too_old_; }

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

  /// A sample refused before it reached the checks (DDS Security's origin check): counted as a
  /// rejection of `kind` from `sender` (as claimed), like the checks' own.
  CheckResult count_refused(RejectKind kind, std::int32_t sender) { return reject(kind, sender); }

  std::uint64_t rejected() const { return total_; }
  std::uint64_t rejected(RejectKind kind) const { return by_kind_[static_cast<int>(kind)]; }
  /// Rejections attributed to a sender id (header.sender as received). Unknown senders share
  /// one counter: rejected_from(any unknown id) is the total for all of them.
  std::uint64_t rejected_from(std::int32_t sender) const;
  const std::array<std::uint64_t, kRejectKinds>& by_kind() const { return by_kind_; }
  /// Entries of the tables keyed by sender (rejection counters and sequence state): fixed by the
  /// scenario at construction, whatever is received.
  /// (The sequence state counts (n + 4) x 6 entries, one per known sender and topic, however it
  /// is held; boundary mode's incarnation table is allocated by set_boundary.)
  std::size_t table_size() const { return by_sender_.size() + seq_entries_ + life_.size(); }

 private:
  CheckResult reject(RejectKind kind, std::int32_t sender);
  /// true, or false with the kind of the failed check (kStaleSequence, kSequenceJump,
  /// kIncarnation). `tick` is the sample's (-1 for a status before the run).
  bool sequence_ok(std::int32_t sender, int topic, const Header& h, std::int64_t tick,
                   RejectKind& kind);
  bool boundary_sequence_ok(std::int32_t sender, int topic, const Header& h, std::int64_t tick,
                            RejectKind& kind);
  /// Boundary mode: Accept, Ignore (older than the past window) or a kOutOfWindow rejection.
  Verdict window(std::int64_t tick, bool past_applies) const;
  /// Most samples `sender` publishes on `topic` per tick (the seq rate of boundary mode).
  std::uint64_t per_tick(std::int32_t sender, int topic) const;
  bool is_agent(std::int32_t id) const { return id >= 0 && id < n_; }
  bool known(std::int32_t id) const;
  /// Index in by_sender_: agents, then world, monitor, estimator, launcher, then "unknown".
  std::size_t slot(std::int32_t id) const;
  bool vec_ok(std::span<const double> v, std::size_t len, RejectKind& kind) const;
  /// vec_ok and every |x| <= magnitude_limit().
  bool state_ok(std::span<const double> v, std::size_t len, RejectKind& kind) const;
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
  /// 16 bytes an entry: a process of 1000 agents holds 1000 validators of (n + 4) x 6 entries.
  struct Last {
    bool seen = false;
    std::uint32_t incarnation = 0;
    std::uint64_t seq = 0;  ///< the newest accepted
  };
  /// Outside boundary mode. An agent receiver keeps its neighbours', its own and the processes'
  /// entries in near_seq_ (near_: those agents, ascending; then the processes), a few hundred
  /// bytes that stay in cache (1000 dense tables of 96 KB made every accepted sample a cache and
  /// TLB miss); last_seq_ holds every other sender's (slot order), allocated on the first sample
  /// of one. A receiver that is no agent uses last_seq_ only.
  std::vector<std::int32_t> near_;
  std::vector<Last> near_seq_;
  std::vector<Last> last_seq_;
  std::size_t seq_entries_ = 0;  ///< (n + kProcesses) x topics
  /// The entry of (slot, topic) outside boundary mode; `create`: allocate last_seq_ if needed
  /// (else nullptr when it is not allocated).
  Last* last(std::size_t slot, int topic, bool create);
  /// The same in boundary mode (allocated by set_boundary), with the anti-replay window.
  struct Seq {
    bool seen = false;
    std::uint32_t incarnation = 0;
    std::uint64_t seq = 0;                              ///< the newest accepted
    std::array<std::uint64_t, kSeqWindow / 64> bits{};  ///< bit q: seq - q seen
    std::uint64_t base_seq = 0;                         ///< seq when base_own was taken
    std::int64_t base_own = -1;  ///< the receiver's own tick then (-1: not known yet)
    std::int64_t last_tick = -1;
    double last_time = 0.0;
  };
  std::vector<Seq> window_seq_;
  /// Per sender slot (boundary mode, allocated by set_boundary): incarnations replaced, newest
  /// last, and per topic (bit) whether the sender was lost since that topic last changed
  /// incarnation.
  struct Life {
    std::array<std::uint32_t, kRetired> retired{};
    int count = 0;
    unsigned lost = 0;
  };
  std::vector<Life> life_;
  /// Boundary: per slot, the ticks at which the fault schedule restarts that sender (a crash with
  /// `restart`), and per slot and topic how many of them a new incarnation has used.
  std::vector<std::vector<std::int64_t>> restarts_;
  std::vector<std::size_t> restarts_used_;
  bool boundary_ = false;
  std::int64_t own_ = -1;
  std::int64_t past_ = 0, future_ = 0;
  double now_ = 0.0;
  std::uint64_t too_old_ = 0;
};

}  // namespace bpe

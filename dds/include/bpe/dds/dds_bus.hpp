#pragma once
// bpe::Bus over Cyclone DDS: one participant per process, one topic per message type (qos.hpp).
//
// Partitions keep the traffic linear in the number of agents: within the run's partition P,
// SensingMsg for agent i travels in "P.sensing.i", EstimateMsg about agent i in "P.estimate.i"
// and the StatusMsg of sender s in "P.status.s"; every other topic in "P". A process reads the
// sensing and estimates of the agents it names (or all of them, through the wildcard
// "P.sensing.*"). Different runs on one domain are isolated by P.
//
// The bus moves samples. Headers are filled by the nodes; emulated link impairments happen in the
// nodes (network_emulator.hpp). Given the run's scenario (DdsBusOptions::scenario), the bus is
// also the validation boundary: every sample taken, on every topic, is checked first (its
// sequences against the IDL bounds, then a Validator in boundary mode, runtime/validation.hpp),
// before the bus reorders, holds or hands anything over. A rejected sample is counted by kind,
// logged once per kind and dropped; the counts are added to the statuses the process publishes
// as options.self. The nodes check what passes again (their own validators). Statuses are taken
// after the tick's data and at most 256 per take (a flood of forged sender ids is worked off over
// many polls); an unknown status sender is refused before the sample is converted.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bpe/dds/qos.hpp"
#include "bpe/runtime/bus.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::dds {

/// A set of agents (0-based), or all of them.
struct AgentSet {
  bool all = false;
  std::vector<int> ids;

  static AgentSet none() { return {}; }
  static AgentSet every() { return {true, {}}; }
  static AgentSet of(std::vector<int> ids) { return {false, std::move(ids)}; }
  bool empty() const { return !all && ids.empty(); }
};

struct DdsBusOptions {
  std::int32_t domain = 0;
  std::string partition = "bpe";  ///< the run's partition P (no wildcard '*' or '?')
  QosProfile profile = QosProfile::kLockstep;
  std::string name = "bpe";  ///< for log messages

  /// The run's scenario: when set, every sample taken is validated at the boundary (see above).
  /// Must outlive the bus.
  const Scenario* scenario = nullptr;
  /// The process's own id (an agent id, kWorldId, kMonitorId): its statuses carry the boundary's
  /// rejection counts.
  std::int32_t self = -1;
  /// The process keeps every tick of the run (the monitor's recorder): the boundary ignores no
  /// sample as too old. Otherwise a sample older than the nodes' replay histories is ignored;
  /// for a process that publishes no ticks of its own, its tick is the newest truth taken, which
  /// can run far ahead of the estimates of the same ticks still queued behind it when the
  /// process was starved of CPU. Its data readers keep every sample until taken, in real time
  /// too (reader_qos keep_all).
  bool keep_whole_run = false;

  // What this process reads.
  AgentSet read_sensing;   ///< by SensingMsg::agent
  AgentSet read_estimate;  ///< by EstimateMsg::agent
  bool read_command = false, read_truth = false, read_clock = false;
  /// StatusMsg by header.sender (an agent id, or kWorldId, kMonitorId, kEstimatorId).
  AgentSet read_status;

  // What this process writes. Writers named here are created up front, so that discovery is
  // done by the time the run starts; any other is created at its first publish.
  AgentSet write_sensing, write_estimate;
  bool write_command = false, write_truth = false, write_clock = false;
  /// Status writers by header.sender (created at first publish otherwise).
  std::vector<std::int32_t> write_status;

  /// Lockstep: what only the monitor reads (a copy of every estimate in "P.record.<agent>", and
  /// the truth) is written in batches, which leave at flush_records() (every few ticks) or when a
  /// datagram is full, instead of one datagram per sample; every other sample leaves at once.
  /// Turns on Cyclone's Internal/WriteBatch for this process (appended to CYCLONEDDS_URI).
  bool batch_records = false;
  /// The monitor of such a run: reads the estimates from the "P.record.*" partitions.
  bool read_estimate_records = false;

  /// Topics whose arrival ends the wait of poll() (empty: every topic read). A lockstep agent
  /// needs to wake only for its sensing: the neighbour estimates it uses were sent before it.
  std::vector<TopicKind> wake_on;
};

/// Samples moved per topic, for statistics.
struct TopicCounters {
  std::uint64_t written = 0;
  std::uint64_t taken = 0;
};

class DdsBus final : public Bus {
 public:
  /// Creates the participant on options.domain (configured by CYCLONEDDS_URI), the topics, and
  /// the readers and writers named in `options`.
  /// @throws DdsError when Cyclone refuses (bad configuration, no such interface, ...);
  ///         std::invalid_argument for a malformed partition name.
  explicit DdsBus(DdsBusOptions options);
  ~DdsBus() override;
  DdsBus(const DdsBus&) = delete;
  DdsBus& operator=(const DdsBus&) = delete;

  /// Sends the batched record samples now (batch_records; otherwise does nothing).
  void flush_records();

  /// @throws DdsError if the sample cannot be written (e.g. a reliable writer blocked longer than
  ///         its max_blocking_time).
  void publish(const SensingMsg& m) override;
  void publish(const EstimateMsg& m) override;
  void publish(const CommandMsg& m) override;
  void publish(const TruthMsg& m) override;
  void publish(const ClockMsg& m) override;
  void publish(const StatusMsg& m) override;

  int poll(const BusHandlers& handlers, std::chrono::milliseconds timeout) override;

  /// Until reset, poll() wakes on every topic read, whatever options.wake_on says.
  void wake_on_everything(bool on);

  /// Senders (StatusMsg header.sender) whose status writer was lost since the last call: its
  /// liveliness lease expired (process killed, network cut) or it was deleted (process exited).
  /// Only for the senders in read_status. Filled by poll().
  std::vector<std::int32_t> take_lost();

  /// Deletes every reader of this bus (poll() takes nothing from then on). For the end of a
  /// process, after its final samples are written and before flush(): what peers (or a rogue)
  /// still send no longer fills this process's reader histories while it waits for
  /// acknowledgements and deletes its participant.
  void stop_reading();

  /// Waits until every sample written so far is acknowledged by every matched reader, or
  /// `timeout` (for the whole flush, every writer together). Returns false on timeout. Call
  /// before exiting so that the last samples arrive.
  bool flush(std::chrono::milliseconds timeout);

  /// Writers (of any process, this one included) matched by this process's readers of `kind`.
  int matched_writers(TopicKind kind) const;
  /// Readers matched by this process's writers of `kind`, bpe-record's not counted
  /// (kRecorderUserData).
  int matched_readers(TopicKind kind) const;
  /// bpe-record's readers matched by this process's writers of `kind` (one per writer once the
  /// recorder has matched them all).
  int matched_recorders(TopicKind kind) const;

  const TopicCounters& counters(TopicKind kind) const;
  const DdsBusOptions& options() const;
  /// The boundary's validator (nullptr without options.scenario): what it rejected, by kind.
  const Validator* boundary() const;
  /// Whether this process's reader of `kind` (a keyed topic: sensing, estimate, command, status)
  /// holds a DDS instance for `key` (agent, or status sender): a forged key dropped by the
  /// reader's key filter makes none.
  bool holds_instance(TopicKind kind, std::int32_t key) const;

  /// Run membership, judged before the boundary's validator (ProcessCore::admit_fingerprint and
  /// ProcessCore::refused): a status for which `status_gate` says false, and any other sample of
  /// a (sender, incarnation) for which `refused` says true, is dropped there, so that a process
  /// of another run is refused by its fingerprint and leaves no state in the validator. Set
  /// before the first poll.
  using StatusGate = std::function<bool(const StatusMsg&)>;
  using RefusedGate = std::function<bool(std::int32_t sender, std::uint32_t incarnation)>;
  void set_membership(StatusGate status_gate, RefusedGate refused);

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Real time and DDS Security (program.hpp, waits_for_matches): at most this long for a
/// process's MatchNeeds to be met at the start (the world's readers once every process is up; a
/// vehicle's writers and the monitor's readers, and at most half --start-timeout, before it
/// announces itself), then a warning naming what is unmatched.
inline constexpr double kMatchTimeout = 10.0;  // s

/// A count of matched endpoints a process waits for before a real-time run starts.
struct MatchNeed {
  TopicKind kind;
  int want;
  const char* topic;      ///< the topic's word in messages ("truth")
  bool recorder = false;  ///< bpe-record's readers (matched_recorders), not the run's
};

/// The needs not met yet, e.g. "1 of 4 estimate writers, 0 of 1 truth writers" (empty when every
/// one is): the writers matched by `bus`'s readers (`of_writers`), else the readers matched by its
/// writers (bpe-record's for a need with `recorder`).
std::string unmatched(const DdsBus& bus, const std::vector<MatchNeed>& needs, bool of_writers);

}  // namespace bpe::dds

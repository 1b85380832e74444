#pragma once
// The skeleton every process of a distributed run shares (bpe-world, bpe-monitor, bpe-agent,
// bpe-leader): the stop signals, the heartbeat, the run fingerprint, and the table of the peers
// it watches, bounded to the run's process ids, with their lost and back events. The loops of
// world/main.cpp, monitor/main.cpp and dds/src/vehicle.cpp keep only what is theirs (what a tick
// waits for, what a loss means to them).

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/validation.hpp"

namespace bpe::dds {

/// "agent 3" (1-based), "world", "monitor", "estimator".
std::string process_name(std::int32_t id);

/// What a process knows of one peer, from its accepted StatusMsg samples and the bus.
struct PeerInfo {
  std::int32_t state = -1;  ///< state of the newest accepted status (-1: none yet)
  std::uint32_t incarnation = 0;
  std::int64_t tick = -1;
  double last_seen = 0.0;  ///< wall seconds of the newest accepted status
  bool lost = false;       ///< lost (liveliness or silence) and not back since
  int losses = 0;          ///< times it was lost
  bool done() const { return state >= kStateDone; }
};

/// A status refused for its run fingerprint.
struct Refusal {
  std::int32_t sender = -1;
  std::uint32_t incarnation = 0;
  std::uint64_t fingerprint = 0;
};

class ProcessCore {
 public:
  struct Options {
    std::int32_t self = -1;         ///< this process's status id (kWorldId, an agent, ...)
    std::uint64_t fingerprint = 0;  ///< this run's (run_fingerprint)
    double heartbeat_period = 1.0;  ///< s
    /// The peers kept in the table: statuses of any other sender are not recorded (the table
    /// stays bounded whatever arrives).
    std::vector<std::int32_t> peers;
    /// Peers that a scheduled fault takes down (crash, pause): their loss is logged as expected.
    std::set<std::int32_t> expected_losses;
    /// Called once per loss (after the log line), and when a lost peer is back.
    std::function<void(std::int32_t)> on_lost, on_back;
  };

  /// Installs the SIGINT / SIGTERM handler.
  explicit ProcessCore(Options o);

  /// SIGINT or SIGTERM was received.
  bool stop_requested() const { return stop_.load(); }

  /// True once every heartbeat period (first call: true).
  bool heartbeat_due();
  /// Stamps this process's fingerprint into a status it is about to publish.
  StatusMsg stamped(StatusMsg m) const {
    m.fingerprint = options_.fingerprint;
    return m;
  }
  std::uint64_t fingerprint() const { return options_.fingerprint; }

  /// The fingerprint gate: false when the status `m` carries another run's fingerprint (logged
  /// once per sender and incarnation, remembered in refusals()), unless its incarnation is one
  /// whose statuses of this run were accepted (a forged header: dropped and counted in
  /// forged_count(), the genuine process is not refused). A DdsBus given it (guard) judges it at
  /// its boundary, also on a status the incarnation rule refused, so that a process of another
  /// run is refused by name.
  bool admit_fingerprint(const StatusMsg& m);
  /// Puts the fingerprint gate and refused() at `bus`'s boundary (DdsBus::set_membership).
  /// `on_foreign` (optional) sees each status the gate refuses. This core must outlive the bus's
  /// polls.
  void guard(DdsBus& bus, std::function<void(const StatusMsg&)> on_foreign = {});
  /// A StatusMsg of another process: the fingerprint gate first; then `validate` judges it
  /// (rejects logged once per kind); accepted ones update the peer table (a lost peer heard
  /// again is back). Returns true when accepted.
  bool on_status(const StatusMsg& m, const std::function<CheckResult()>& validate);

  /// Liveliness losses reported by the bus (DdsBus::take_lost): a peer that is known, not done
  /// and not yet lost is lost. When a process of another fingerprint used the same id, the loss
  /// may be that process's: the peer is then lost only if no status of it comes within
  /// kSuspectWindow. Call it every loop (with an empty list too) to judge those.
  void on_bus_lost(const std::vector<std::int32_t>& ids);
  /// Peers among `ids` silent for `timeout` s at wall time `now` are lost; one never heard of
  /// counts from `since`.
  void check_silence(const std::vector<std::int32_t>& ids, double now, double since,
                     double timeout);

  /// Logs a rejected sample once per kind; true if `r` accepts.
  static bool note(const CheckResult& r, const char* topic, std::int32_t sender);

  /// A peer's entry, or nullptr if no status of it was accepted yet.
  const PeerInfo* peer(std::int32_t id) const;
  bool known(std::int32_t id) const { return peer(id) != nullptr; }
  bool done(std::int32_t id) const;
  bool lost(std::int32_t id) const;
  const std::map<std::int32_t, PeerInfo>& peers() const { return table_; }
  /// Peers lost at least once whose loss no scheduled fault explains (in order of id).
  std::vector<std::int32_t> unexpected_losses() const;

  /// The samples of a refused incarnation are to be ignored.
  bool refused(std::int32_t sender, std::uint32_t incarnation) const;
  /// The refused statuses' senders and incarnations (the first kMaxRefusals, each logged once;
  /// a last entry with sender -1 says there were more), and how many statuses were refused.
  const std::deque<Refusal>& refusals() const { return refusals_; }
  std::uint64_t refused_count() const { return refused_count_; }
  /// Statuses with another fingerprint under an incarnation already accepted with this run's
  /// (forged headers): dropped without refusing the genuine process.
  std::uint64_t forged_count() const { return forged_count_; }

  static constexpr std::size_t kMaxRefusals = 64;
  /// s: more than two heartbeats of any process.
  static constexpr double kSuspectWindow = 2.5;

 private:
  void lose(std::int32_t id, const char* how);

  Options options_;
  const std::atomic<bool>& stop_;
  double next_heartbeat_ = 0.0;
  std::set<std::int32_t> watched_;
  std::map<std::int32_t, PeerInfo> table_;  ///< only ids of watched_
  std::deque<Refusal> refusals_;
  std::map<std::int32_t, double> suspects_;  ///< ambiguous losses: since when (wall s)
  std::uint64_t refused_count_ = 0;
  std::uint64_t forged_count_ = 0;
};

}  // namespace bpe::dds

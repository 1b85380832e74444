#pragma once
// Reception counters of one incoming link and the inbox of neighbour samples waiting for their
// emulated delivery (shared by AgentNode and CentralEstimator).

#include <algorithm>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/network_emulator.hpp"

namespace bpe::detail {

/// Latencies of one link in bounded memory: a histogram of log-spaced bins (2% wide, from 1 us
/// to about 6 h, everything below 1 us in one bin), each keeping its count and the largest
/// latency it holds. A quantile is the largest latency of the bin that holds its nearest rank:
/// exact when a bin holds one value (lockstep latencies are whole ticks), otherwise at most 2%
/// high. Memory grows with the bins used, at most kBins, never with the samples.
class LatencyHistogram {
 public:
  static constexpr double kFloor = 1e-6;
  static constexpr double kRatio = 1.02;
  static constexpr int kBins = 1200;
  void add(double latency);
  /// Nearest-rank quantile q in (0, 1]; 0 without samples.
  double quantile(double q) const;
  double mean() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  std::uint64_t count() const { return count_; }
  std::size_t bins_used() const { return bins_.size(); }

 private:
  struct Bin {
    int index = 0;
    std::uint64_t count = 0;
    double max = 0.0;
  };
  std::vector<Bin> bins_;  ///< ascending index
  /// The bin of the last latency added (a link's latencies repeat: whole ticks in lockstep).
  double last_latency_ = -1.0;
  std::size_t last_ = 0;
  std::uint64_t count_ = 0;
  double sum_ = 0.0;  ///< in arrival order: the same sum on every run
};

class LinkCounter {
 public:
  explicit LinkCounter(std::int32_t sender = -1) : sender_(sender) {}
  /// Counts per fault window of `emu`'s schedule: the sender is agent `sender_agent` (sends one
  /// sample per tick while up), or the world (-1), which sends `per_tick` samples per tick.
  void count_windows(const NetworkEmulator* emu, int sender_agent, int per_tick = 1) {
    BPE_DEMAND(emu != nullptr);
    emu_ = emu;
    sender_agent_ = sender_agent;
    per_tick_ = per_tick;
    if (emu_ != nullptr) windows_.assign(emu_->faults().size(), 0);
  }
  void received() { ++received_; }
  void dropped() { ++dropped_; }
  void delivered(double latency) {
    ++delivered_;
    latencies_.add(latency);
  }
  /// A delivered sample stamped at tick s (measurement tick for sensing): per-window counts.
  void delivered_stamp(std::int64_t s) {
    for (std::size_t f = 0; f < windows_.size(); ++f) {
      if (emu_->active(f, s)) ++windows_[f];
    }
  }
  void duplicate() { ++duplicates_; }
  void superseded() { ++superseded_; }
  /// The receiver has run ticks up to `k`: per-window "sent" counts the stamps up to it.
  void ran(std::int64_t k) { last_tick_ = std::max(last_tick_, k); }
  /// The receiving node exists from tick k (a restarted incarnation): "sent" counts from there.
  void first_tick(std::int64_t k) { first_tick_ = k; }
  void age(double aoi) {
    aoi_sum_ += aoi;
    ++aoi_count_;
  }
  /// Statistics so far; `rejected` comes from the node's Validator.
  LinkStats stats(std::uint64_t rejected) const;
  std::int32_t sender() const { return sender_; }
  std::uint64_t num_received() const { return received_; }
  std::uint64_t num_delivered() const { return delivered_; }
  std::uint64_t num_dropped() const { return dropped_; }

 private:
  std::int32_t sender_;
  std::uint64_t received_ = 0, delivered_ = 0, dropped_ = 0;
  std::uint64_t duplicates_ = 0, superseded_ = 0;
  LatencyHistogram latencies_;
  const NetworkEmulator* emu_ = nullptr;
  int sender_agent_ = -1, per_tick_ = 1;
  std::vector<std::uint64_t> windows_;  ///< delivered per fault window
  std::int64_t last_tick_ = -1;
  std::int64_t first_tick_ = 0;
  double aoi_sum_ = 0.0;
  std::uint64_t aoi_count_ = 0;
};

/// The samples of one sender (one per stamp tick) on their way through the emulated link.
class Inbox {
 public:
  /// At most this many samples of the sender wait for their emulated delivery: an emulated lag
  /// of 2 s at 1 kHz, duplicates included (the shipped scenarios and suites keep at most a few
  /// hundred in flight).
  static constexpr std::size_t kMaxQueued = 4096;
  using Decide = std::function<LinkDecision(std::int64_t stamp)>;
  Inbox(std::int32_t sender, Decide decide, double h)
      : counter_(sender), decide_(std::move(decide)), h_(h) {}

  /// A validated sample: dropped by the emulator, or queued until due (twice for a duplicate).
  void receive(const EstimateMsg& m);
  /// A node that starts at tick k (a restarted incarnation) takes nothing stamped before k.
  void start_at(std::int64_t k) {
    start_ = k;
    counter_.first_tick(k);
    checked_ = std::max(checked_, k - 1);
  }
  /// Lockstep: every sample stamped < k that is due by k and not dropped is in hand.
  bool ready(std::int64_t k) const;
  /// Lockstep: the oldest stamp that tick k still waits for, or -1 when ready(k).
  std::int64_t missing(std::int64_t k) const;
  /// Lockstep: hands over what is due by tick k; true if a newer sample than newest() arrived.
  bool take_due(std::int64_t k);
  /// Real time: hands over what has arrived by `now`.
  bool take_arrived(double now);
  /// Records the age of information at time t (call once per tick).
  void record_age(double t);

  bool has() const { return has_; }
  const EstimateMsg& newest() const { return newest_; }
  /// The newest stamp received so far (before the emulated loss), -1 none: what a real-time
  /// estimate reports of this link (EstimateMsg::heard).
  std::int64_t newest_received() const { return newest_received_; }
  /// Replay of late data: also keep every sample the last take_due / take_arrived handed over,
  /// those overtaken by a newer one included (arrived(i), i < num_arrived(), in hand-over order).
  void keep_arrived(bool on) { keep_arrived_ = on; }
  std::size_t num_arrived() const { return num_arrived_; }
  const EstimateMsg& arrived(std::size_t i) const { return arrived_[i]; }
  LinkCounter& counter() { return counter_; }
  const LinkCounter& counter() const { return counter_; }

 private:
  /// Takes m (its storage is swapped with the newest's when it is newer: m is a free slot's).
  void accept(EstimateMsg& m, double latency, bool copy);

  LinkCounter counter_;
  Decide decide_;
  double h_;
  struct Entry {
    EstimateMsg msg;
    LinkDecision dec;
    bool copy = false;  ///< the second copy of a duplicated sample
  };
  void enqueue(const EstimateMsg& m, const LinkDecision& dec, bool copy);
  /// The entries, never moved: a sample is copied into a free one (reusing its capacity) and the
  /// queue orders their indices.
  std::vector<Entry> slots_;
  std::vector<std::uint32_t> queue_;  ///< ascending stamp (samples of one sender arrive in order)
  std::vector<std::uint32_t> free_;   ///< slots not queued
  Entry& at(std::uint32_t q) { return slots_[q]; }
  const Entry& at(std::uint32_t q) const { return slots_[q]; }
  bool queued(std::int64_t stamp) const;
  bool taken(std::int64_t stamp) const;
  /// Stamps above checked_ already handed over (a reordered sample lets later ones pass it).
  std::vector<std::int64_t> taken_;
  std::int64_t checked_ = -1;  ///< every stamp <= checked_ is consumed or dropped
  std::int64_t start_ = 0;     ///< stamps before it are ignored (start_at)
  bool has_ = false;
  std::int64_t newest_received_ = -1;
  EstimateMsg newest_;
  bool keep_arrived_ = false;
  std::vector<EstimateMsg> arrived_;  ///< storage reused from tick to tick
  std::size_t num_arrived_ = 0;
};

}  // namespace bpe::detail

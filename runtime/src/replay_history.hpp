#pragma once
// One replay mechanism for late data (sampled model), shared by the edge observers' histories
// (late bearings, late neighbour inputs: edge_history.hpp), the distributed observer's history
// (late neighbour estimates, agent_decentralized.hpp) and the central estimator (late bearings and
// late agent inputs, central_estimator.cpp).
//
// A history keeps, for each of the last ticks, what the observer needs to run that tick again:
// its state as the tick found it and the data the tick used. A sample stamped at an earlier tick
// s that arrives now is written into the entries it concerns, and mark(s) asks for the ticks from
// s on to be recomputed; replay() then hands the entries from there to the newest to the caller,
// in order, who restores the state of the first one and runs each tick again on its (updated)
// data, saving the state it reaches into the next entry. The result is what the observer would
// hold had every sample come on time, and only the ticks whose data is still missing are
// predicted. Entries live in a ring of depth + 1 slots whose storage is reused (no allocation once
// warm); the ring keeps one more entry than the depth so that the oldest tick can still take a
// late sample in the tick that pushes a new one (trim() after the replay).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "bpe/runtime/network_emulator.hpp"

namespace bpe::detail {

/// How many ticks a replay history keeps for a lag of `lag` ticks: none for 0, else the ticks a
/// late sample can reach back to plus a margin for the transport's own delay in real time.
inline std::size_t replay_depth(std::int64_t lag) {
  constexpr std::size_t kMargin = 4;
  return lag > 0 ? static_cast<std::size_t>(lag) + kMargin : 0;
}

/// The depth for late sensing (edge histories, the leader's fix, the central estimator).
inline std::size_t history_depth(const NetworkEmulator& emu) {
  return replay_depth(emu.max_sensing_lag());
}

template <class Entry>
class ReplayHistory {
 public:
  static constexpr std::int64_t kClean = std::numeric_limits<std::int64_t>::max();

  /// Keeps the last `depth` ticks; 0 turns it off (nothing is recorded).
  explicit ReplayHistory(std::size_t depth = 0) : depth_(depth), ring_(depth > 0 ? depth + 1 : 0) {}
  bool enabled() const { return depth_ > 0; }
  std::size_t depth() const { return depth_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  /// Appends the entry of tick k (ticks ascending) and returns it for the caller to fill; its
  /// storage is that of the entry it replaces (fields keep their capacity). A full ring drops its
  /// oldest entry.
  Entry& push(std::int64_t k) {
    BPE_DEMAND(enabled() && (size_ == 0 || k > tick(size_ - 1)));
    if (size_ == ring_.size()) {
      head_ = wrap(head_ + 1);
      --size_;
    }
    Slot& s = ring_[wrap(head_ + size_)];
    ++size_;
    s.tick = k;
    return s.entry;
  }
  /// Drops the oldest entries beyond the depth (call after the replay of the tick).
  void trim() {
    while (size_ > depth_) {
      head_ = wrap(head_ + 1);
      --size_;
    }
    if (size_ == 0) dirty_ = kClean;
  }

  // ---- Entries by position (0 = oldest) and by tick.
  std::int64_t tick(std::size_t i) const { return slot(i).tick; }
  Entry& at(std::size_t i) { return slot(i).entry; }
  const Entry& at(std::size_t i) const { return slot(i).entry; }
  std::int64_t oldest_tick() const { return tick(0); }
  std::int64_t newest_tick() const { return tick(size_ - 1); }
  /// Position of the entry of tick k, or size() when it is not (or no longer) kept.
  std::size_t find(std::int64_t k) const {
    if (size_ == 0 || k < tick(0) || k > tick(size_ - 1)) return size_;
    for (std::size_t i = size_; i-- > 0;) {
      if (tick(i) == k) return i;
      if (tick(i) < k) break;
    }
    return size_;
  }
  /// Position of the first entry of a tick >= k (size() when none): the ticks a sample stamped k
  /// concerns when ticks may have been skipped (real time).
  std::size_t lower_bound(std::int64_t k) const {
    std::size_t i = size_;
    while (i > 0 && tick(i - 1) >= k) --i;
    return i;
  }

  // ---- Replay.
  /// The entries of the ticks >= k must be recomputed.
  void mark(std::int64_t k) {
    if (k < dirty_) dirty_ = k;
  }
  bool dirty() const { return dirty_ != kClean && lower_bound(dirty_) < size_; }
  /// The oldest tick to recompute (kClean when none).
  std::int64_t dirty_from() const { return dirty() ? tick(lower_bound(dirty_)) : kClean; }
  /// Calls f(tick, entry, first) for every entry from the oldest marked tick to the newest, in
  /// order (`first` for the one to restore from), then clears the mark. Nothing when clean.
  template <class F>
  void replay(F&& f) {
    if (dirty()) {
      for (std::size_t i = lower_bound(dirty_), first = i; i < size_; ++i) {
        f(tick(i), at(i), i == first);
      }
    }
    dirty_ = kClean;
  }

 private:
  struct Slot {
    std::int64_t tick = 0;
    Entry entry{};
  };
  std::size_t wrap(std::size_t j) const { return j >= ring_.size() ? j - ring_.size() : j; }
  const Slot& slot(std::size_t i) const { return ring_[wrap(head_ + i)]; }
  Slot& slot(std::size_t i) { return ring_[wrap(head_ + i)]; }

  std::size_t depth_;
  std::vector<Slot> ring_;
  std::size_t head_ = 0, size_ = 0;
  std::int64_t dirty_ = kClean;
};

}  // namespace bpe::detail

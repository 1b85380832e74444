#pragma once
// Late bearings for an edge observer (sampled model). A bearing measured at tick s that the
// emulated network delivers at tick k > s must correct the observer as it was at t_s, not at t_k:
// the edge has moved meanwhile, and correcting the state at t_k with the direction of t_s biases
// it. The history keeps, for the last ticks, the observer's state after its prediction to that
// tick, the interval and relative input of that prediction, and the bearing used there (if any).
// A late bearing restores the state of its tick, corrects it, then predicts and corrects again
// through every later tick: the result is what the observer would hold had the bearing come on
// time (out-of-sequence measurement by replay; the distributed observer is not replayed, it uses
// the edge estimate from now on).

#include <cstddef>
#include <cstdint>
#include <deque>

#include "bpe/core/edge_observer.hpp"
#include "bpe/runtime/network_emulator.hpp"

namespace bpe::detail {

/// How many ticks a replay history keeps: none without emulated sensing latency, else the ticks
/// a late sample can reach back to plus a margin for the transport's own delay in real time.
/// Shared by the edge histories, the leader's fix history and the central estimator.
inline std::size_t history_depth(const NetworkEmulator& emu) {
  constexpr std::size_t kMargin = 4;
  const std::int64_t lag = emu.max_sensing_lag();
  return lag > 0 ? static_cast<std::size_t>(lag) + kMargin : 0;
}

template <int D>
class EdgeHistory {
 public:
  using Observer = EdgeObserver<D>;
  using VecDd = typename Observer::VecDd;

  /// Keeps the last `depth` ticks; 0 turns it off (every bearing corrects at once).
  explicit EdgeHistory(std::size_t depth = 0) : depth_(depth) {}
  bool enabled() const { return depth_ > 0; }

  /// Tick k's prediction is done (over dt with ubar; dt = 0 at the first tick): record the state.
  void record(std::int64_t k, double dt, const VecDd& ubar, const Observer& eo) {
    if (!enabled()) return;
    hist_.push_back({k, dt, ubar, eo.x(), eo.M(), false, VecDd::Zero(ubar.size())});
    while (hist_.size() > depth_) hist_.pop_front();
  }

  /// Corrects `eo` with bearing g measured at tick s (h weighs the measurement, as in
  /// EdgeObserver::correct). A recorded tick (the current one included) is corrected there and
  /// replayed to now; a second bearing for a tick that has one is ignored. A tick no longer (or
  /// never) in the history corrects the current state, and is not replayed by later bearings.
  /// Hand the bearings of one tick newest first, so that the current tick's is recorded first.
  void correct(std::int64_t s, const VecDd& g, double h, Observer& eo) {
    std::size_t q = hist_.size();
    for (std::size_t i = 0; i < hist_.size(); ++i) {
      if (hist_[i].k == s) q = i;
    }
    if (q == hist_.size()) {
      eo.correct(g, h);
      return;
    }
    if (hist_[q].has_g) return;
    hist_[q].has_g = true;
    hist_[q].g = g;
    eo.set(hist_[q].x, hist_[q].M);
    eo.correct(g, h);
    for (std::size_t i = q + 1; i < hist_.size(); ++i) {
      Entry& e = hist_[i];
      if (e.dt > 0.0) eo.predict(e.dt, e.ubar);
      e.x = eo.x();
      e.M = eo.M();
      if (e.has_g) eo.correct(e.g, h);
    }
  }

  std::size_t size() const { return hist_.size(); }

 private:
  struct Entry {
    std::int64_t k;
    double dt;
    VecDd ubar;
    typename Observer::State x;  ///< after the prediction to t_k, before any correction at t_k
    typename Observer::Cov M;
    bool has_g;
    VecDd g;  ///< the bearing that corrected tick k (when has_g)
  };
  std::size_t depth_;
  std::deque<Entry> hist_;
};

}  // namespace bpe::detail

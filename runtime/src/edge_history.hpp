#pragma once
// Late bearings for an edge observer (sampled model). A bearing measured at tick s that the
// emulated network delivers at tick k > s must correct the observer as it was at t_s, not at t_k:
// the edge has moved meanwhile, and correcting the state at t_k with the direction of t_s biases
// it. The history (a ReplayHistory, replay_history.hpp) keeps, for the last ticks, the observer's
// state after its prediction to that tick, the interval and relative input of that prediction,
// and the bearing used there (if any). A late bearing restores the state of its tick, corrects
// it, then predicts and corrects again through every later tick: the result is what the observer
// would hold had the bearing come on time (out-of-sequence measurement by replay). Under
// `delay_compensation: replay` a neighbour's input that arrives late revises the relative input
// of the ticks it was held over, replayed the same way (revise_ubar).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "bpe/core/edge_observer.hpp"
#include "replay_history.hpp"

namespace bpe::detail {

template <int D>
class EdgeHistory {
 public:
  using Observer = EdgeObserver<D>;
  using VecDd = typename Observer::VecDd;

  /// Keeps the last `depth` ticks; 0 turns it off (every bearing corrects at once).
  explicit EdgeHistory(std::size_t depth = 0) : hist_(depth) {}
  bool enabled() const { return hist_.enabled(); }

  /// Tick k's prediction is done (over dt with ubar; dt = 0 at the first tick): record the state.
  void record(std::int64_t k, double dt, const VecDd& ubar, const Observer& eo) {
    if (!enabled()) return;
    Entry& e = hist_.push(k);
    e.dt = dt;
    e.ubar = ubar;
    e.x = eo.x();
    e.M = eo.M();
    e.has_g = false;
    e.pbar = eo.pbar();
    hist_.trim();
  }

  /// Corrects `eo` with bearing g measured at tick s (h weighs the measurement, as in
  /// EdgeObserver::correct). A recorded tick (the current one included) is corrected there and
  /// replayed to now; a second bearing for a tick that has one is ignored. A tick no longer (or
  /// never) in the history corrects the current state, and is not replayed by later bearings.
  /// Hand the bearings of one tick newest first, so that the current tick's is recorded first.
  void correct(std::int64_t s, const VecDd& g, double h, Observer& eo) {
    const std::size_t q = hist_.find(s);
    if (q == hist_.size()) {
      eo.correct(g, h);
      return;
    }
    Entry& e = hist_.at(q);
    if (e.has_g) return;
    e.has_g = true;
    e.g = g;
    hist_.mark(s);
    replay(h, eo);
  }

  /// The relative input held over the interval that ends at recorded tick s becomes `ubar` (a
  /// neighbour's input that arrived late); replay() recomputes from there. False when s is not
  /// kept.
  bool revise_ubar(std::int64_t s, const VecDd& ubar) {
    const std::size_t q = hist_.find(s);
    if (q == hist_.size()) return false;
    Entry& e = hist_.at(q);
    if (e.dt <= 0.0 || e.ubar == ubar) return true;
    e.ubar = ubar;
    hist_.mark(s);
    return true;
  }

  /// Recomputes the marked ticks (restores the oldest, then predicts and corrects to now) and
  /// notes the oldest tick recomputed since the last take_replayed().
  void replay(double h, Observer& eo) {
    replayed_ = std::min(replayed_, hist_.dirty_from());
    hist_.replay([&](std::int64_t, Entry& e, bool first) {
      if (first) {
        eo.set(e.x, e.M);
      } else {
        if (e.dt > 0.0) eo.predict(e.dt, e.ubar);
        e.x = eo.x();
        e.M = eo.M();
      }
      if (e.has_g) eo.correct(e.g, h);
      e.pbar = eo.pbar();
    });
  }

  /// The oldest tick recomputed since the last call (ReplayHistory::kClean when none).
  std::int64_t take_replayed() { return std::exchange(replayed_, ReplayHistory<int>::kClean); }
  /// The relative position estimate after the correction of recorded tick s (nullptr when s is
  /// not kept).
  const VecDd* pbar_at(std::int64_t s) const {
    const std::size_t q = hist_.find(s);
    return q == hist_.size() ? nullptr : &hist_.at(q).pbar;
  }

  std::size_t size() const { return hist_.size(); }

 private:
  struct Entry {
    double dt = 0.0;
    VecDd ubar;
    typename Observer::State x;  ///< after the prediction to t_k, before any correction at t_k
    typename Observer::Cov M;
    bool has_g = false;
    VecDd g;     ///< the bearing that corrected tick k (when has_g)
    VecDd pbar;  ///< the relative position estimate after tick k's correction
  };
  ReplayHistory<Entry> hist_;
  std::int64_t replayed_ = ReplayHistory<int>::kClean;
};

}  // namespace bpe::detail

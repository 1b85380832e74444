#pragma once
// The sensing samples a node has received and not yet used, by tick (sampled model): what a tick
// of an agent (agent_common.hpp) or of the central estimator (central_estimator.cpp) consumes.
// Samples arrive in any order; each is kept in fixed-size vectors (no copy of the message), and
// the storage of consumed entries is recycled (no allocation once warm).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"

namespace bpe::detail {

template <int D>
class SensingBuffer {
 public:
  using VecDd = VecD<D>;
  struct Bearing {
    int neighbor;
    std::int64_t tick;  ///< measurement tick
    VecDd g;
  };
  /// One SensingMsg: the bearings and the leader's fix handed over at `tick`.
  struct Sensed {
    std::int64_t tick = 0;
    std::vector<Bearing> bearings;
    bool has_fix = false;
    std::int64_t fix_tick = 0;
    VecDd fix;
  };

  explicit SensingBuffer(int d = D) : d_(d) {}

  /// Keeps what a tick needs of m (a second sample of the same tick replaces the first).
  void insert(const SensingMsg& m) {
    auto it = std::find_if(pending_.begin(), pending_.end(),
                           [&](const Sensed& x) { return x.tick >= m.tick; });
    if (it == pending_.end() || it->tick != m.tick) {
      Sensed fresh;
      if (!spare_.empty()) {
        fresh = std::move(spare_.back());
        spare_.pop_back();
      }
      it = pending_.insert(it, std::move(fresh));
    }
    Sensed& x = *it;
    x.tick = m.tick;
    x.bearings.clear();
    for (const BearingSample& b : m.bearings) {
      x.bearings.push_back({b.neighbor, b.tick, Eigen::Map<const Vec>(b.g.data(), d_)});
    }
    x.has_fix = m.has_fix;
    x.fix_tick = m.fix_tick;
    if (m.has_fix) x.fix = Eigen::Map<const Vec>(m.fix_p.data(), d_);
  }

  bool has(std::int64_t k) const {
    return std::any_of(pending_.begin(), pending_.end(),
                       [&](const Sensed& x) { return x.tick == k; });
  }

  /// Calls f(sensed) for every sample handed over at a tick <= k, ascending, and drops them.
  template <class F>
  void consume(std::int64_t k, F&& f) {
    std::size_t used = 0;
    for (; used < pending_.size() && pending_[used].tick <= k; ++used) f(pending_[used]);
    for (std::size_t q = 0; q < used; ++q) spare_.push_back(std::move(pending_[q]));
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
  }

 private:
  int d_;
  std::vector<Sensed> pending_, spare_;  ///< pending_: ascending tick
};

}  // namespace bpe::detail

#include "link_stats.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

namespace bpe::detail {

void LatencyHistogram::add(double latency) {
  if (!std::isfinite(latency)) return;
  if (latency != last_latency_ || bins_.empty()) {
    int bin = 0;
    if (latency > kFloor) {
      bin = 1 + static_cast<int>(std::log(latency / kFloor) / std::log(kRatio));
      bin = std::clamp(bin, 1, kBins - 1);
    }
    auto it = std::lower_bound(bins_.begin(), bins_.end(), bin,
                               [](const Bin& b, int index) { return b.index < index; });
    if (it == bins_.end() || it->index != bin) it = bins_.insert(it, Bin{bin, 0, latency});
    last_ = static_cast<std::size_t>(it - bins_.begin());
    last_latency_ = latency;
  }
  Bin& b = bins_[last_];
  b.max = std::max(b.max, latency);
  ++b.count;
  ++count_;
  sum_ += latency;
}

double LatencyHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = std::clamp<std::uint64_t>(
      static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))), 1, count_);
  std::uint64_t seen = 0;
  for (const Bin& b : bins_) {
    seen += b.count;
    if (seen >= rank) return b.max;
  }
  return bins_.back().max;
}

LinkStats LinkCounter::stats(std::uint64_t rejected) const {
  LinkStats s;
  s.sender = sender_;
  s.received = received_;
  s.delivered = delivered_;
  s.dropped = dropped_;
  s.rejected = rejected;
  if (latencies_.count() > 0) {
    s.latency_p50 = latencies_.quantile(0.50);
    s.latency_p90 = latencies_.quantile(0.90);
    s.latency_p99 = latencies_.quantile(0.99);
    s.latency_mean = latencies_.mean();
  }
  if (aoi_count_ > 0) s.aoi_mean = aoi_sum_ / static_cast<double>(aoi_count_);
  s.duplicates = duplicates_;
  s.superseded = superseded_;
  s.windows.resize(windows_.size());
  for (std::size_t f = 0; f < windows_.size(); ++f) {
    // Sent: the stamps of the window up to the receiver's last tick at which the sender was up.
    std::uint64_t sent = 0;
    const std::int64_t from = std::max(first_tick_, emu_->tick_at(emu_->faults()[f].from));
    for (std::int64_t k = from; k <= last_tick_ && emu_->active(f, k); ++k) {
      if (sender_agent_ < 0 || !emu_->down(sender_agent_, k)) sent += per_tick_;
    }
    s.windows[f] = {sent, windows_[f]};
  }
  return s;
}

bool Inbox::queued(std::int64_t stamp) const {
  for (const std::uint32_t q : queue_) {
    if (at(q).msg.tick == stamp) return true;
  }
  return false;
}

void Inbox::receive(const EstimateMsg& m) {
  newest_received_ = std::max(newest_received_, m.tick);
  if (m.tick < start_) return;  // sent to an earlier incarnation of this node
  counter_.received();
  const LinkDecision dec = decide_(m.tick);
  if (dec.dropped) {
    counter_.dropped();
    return;
  }
  if (m.tick <= checked_ || queued(m.tick)) return;  // already handled (the bus repeated it)
  if (queue_.size() >= kMaxQueued) {
    // More samples of one sender in flight than any emulated lag allows (validated ticks are
    // within the receiver's window at the DDS boundary): refuse rather than grow.
    counter_.dropped();
    return;
  }
  enqueue(m, dec, false);
  if (dec.duplicate) {
    // The emulated network delivers a second copy one tick later.
    LinkDecision again = dec;
    again.delivery_tick += 1;
    again.arrival_time += h_;
    enqueue(m, again, true);
  }
}

void Inbox::enqueue(const EstimateMsg& m, const LinkDecision& dec, bool copy) {
  if (free_.empty()) {
    free_.push_back(static_cast<std::uint32_t>(slots_.size()));
    slots_.emplace_back();
  }
  const std::uint32_t q = free_.back();
  free_.pop_back();
  Entry& e = at(q);
  e.msg = m;  // copy-assignment reuses the vectors' capacity
  e.dec = dec;
  e.copy = copy;
  // Keep ascending stamps; samples of one sender normally arrive in order (append).
  auto it = queue_.end();
  while (it != queue_.begin() && at(*std::prev(it)).msg.tick > m.tick) --it;
  queue_.insert(it, q);
}

bool Inbox::taken(std::int64_t stamp) const {
  return std::find(taken_.begin(), taken_.end(), stamp) != taken_.end();
}

bool Inbox::ready(std::int64_t k) const { return missing(k) < 0; }

std::int64_t Inbox::missing(std::int64_t k) const {
  for (std::int64_t s = checked_ + 1; s < k; ++s) {
    if (queued(s) || taken(s)) continue;
    const LinkDecision dec = decide_(s);
    if (!dec.dropped && dec.delivery_tick <= k) return s;
  }
  return -1;
}

void Inbox::accept(EstimateMsg& m, double latency, bool copy) {
  if (copy) {  // the second copy of a sample already used: nothing new
    counter_.duplicate();
    return;
  }
  counter_.delivered(latency);
  counter_.delivered_stamp(m.tick);
  if (keep_arrived_) {
    if (arrived_.size() <= num_arrived_) arrived_.emplace_back();
    arrived_[num_arrived_++] = m;  // copy-assignment reuses the storage
  }
  if (!has_ || m.tick > newest_.tick) {
    std::swap(newest_, m);  // keeps the storage of both for reuse
    has_ = true;
  } else {
    counter_.superseded();  // overtaken by a newer sample (reorder): stale, not used
  }
}

bool Inbox::take_due(std::int64_t k) {
  const std::int64_t before = has_ ? newest_.tick : -1;
  num_arrived_ = 0;
  std::size_t kept = 0;
  for (const std::uint32_t q : queue_) {
    Entry& e = at(q);
    if (e.dec.delivery_tick <= k) {
      const double latency = static_cast<double>(e.dec.delivery_tick - e.msg.tick) * h_;
      if (!e.copy && e.msg.tick > checked_ + 1) taken_.push_back(e.msg.tick);
      accept(e.msg, latency, e.copy);
      free_.push_back(q);
    } else {
      queue_[kept++] = q;
    }
  }
  queue_.resize(kept);
  while (checked_ + 1 < k) {
    const std::int64_t s = checked_ + 1;
    if (queued(s)) break;
    if (const auto t = std::find(taken_.begin(), taken_.end(), s); t != taken_.end()) {
      taken_.erase(t);  // handed over out of order earlier
      checked_ = s;
      continue;
    }
    const LinkDecision dec = decide_(s);
    if (!dec.dropped && dec.delivery_tick > k) break;
    checked_ = s;
  }
  return has_ && newest_.tick != before;
}

bool Inbox::take_arrived(double now) {
  const std::int64_t before = has_ ? newest_.tick : -1;
  num_arrived_ = 0;
  std::size_t kept = 0;
  for (const std::uint32_t q : queue_) {
    Entry& e = at(q);
    if (e.dec.arrival_time <= now) {
      const std::int64_t stamp = e.msg.tick;
      accept(e.msg, now - static_cast<double>(stamp) * h_, e.copy);
      free_.push_back(q);
      checked_ = std::max(checked_, stamp);
    } else {
      queue_[kept++] = q;
    }
  }
  queue_.resize(kept);
  return has_ && newest_.tick != before;
}

void Inbox::record_age(double t) {
  if (has_) counter_.age(t - newest_.t);
}

}  // namespace bpe::detail

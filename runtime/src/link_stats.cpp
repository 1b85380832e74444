#include "link_stats.hpp"

#include <algorithm>
#include <cmath>

namespace bpe::detail {

namespace {

// Nearest-rank percentile of sorted values.
double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace

LinkStats LinkCounter::stats(std::uint64_t rejected) const {
  LinkStats s;
  s.sender = sender_;
  s.received = received_;
  s.delivered = delivered_;
  s.dropped = dropped_;
  s.rejected = rejected;
  if (!latencies_.empty()) {
    std::vector<double> sorted = latencies_;
    std::sort(sorted.begin(), sorted.end());
    s.latency_p50 = percentile(sorted, 0.50);
    s.latency_p90 = percentile(sorted, 0.90);
    s.latency_p99 = percentile(sorted, 0.99);
    double sum = 0.0;
    for (double x : sorted) sum += x;
    s.latency_mean = sum / static_cast<double>(sorted.size());
  }
  if (aoi_count_ > 0) s.aoi_mean = aoi_sum_ / static_cast<double>(aoi_count_);
  return s;
}

void Inbox::receive(const EstimateMsg& m) {
  counter_.received();
  const LinkDecision dec = decide_(m.tick);
  if (dec.dropped) {
    counter_.dropped();
    return;
  }
  if (m.tick <= checked_ || queue_.count(m.tick) > 0) return;  // already handled (duplicate)
  queue_.emplace(m.tick, Entry{m, dec});
}

bool Inbox::ready(std::int64_t k) const {
  for (std::int64_t s = checked_ + 1; s < k; ++s) {
    if (queue_.count(s) > 0) continue;
    const LinkDecision dec = decide_(s);
    if (!dec.dropped && dec.delivery_tick <= k) return false;
  }
  return true;
}

void Inbox::accept(EstimateMsg&& m, double latency) {
  counter_.delivered(latency);
  if (!has_ || m.tick > newest_.tick) {  // an older sample overtaken by a newer one is stale
    newest_ = std::move(m);
    has_ = true;
  }
}

bool Inbox::take_due(std::int64_t k) {
  const std::int64_t before = has_ ? newest_.tick : -1;
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (it->second.dec.delivery_tick <= k) {
      const double latency = static_cast<double>(it->second.dec.delivery_tick - it->first) * h_;
      accept(std::move(it->second.msg), latency);
      it = queue_.erase(it);
    } else {
      ++it;
    }
  }
  while (checked_ + 1 < k) {
    const std::int64_t s = checked_ + 1;
    if (queue_.count(s) > 0) break;
    const LinkDecision dec = decide_(s);
    if (!dec.dropped && dec.delivery_tick > k) break;
    checked_ = s;
  }
  return has_ && newest_.tick != before;
}

bool Inbox::take_arrived(double now) {
  const std::int64_t before = has_ ? newest_.tick : -1;
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (it->second.dec.arrival_time <= now) {
      accept(std::move(it->second.msg), now - static_cast<double>(it->first) * h_);
      checked_ = std::max(checked_, it->first);
      it = queue_.erase(it);
    } else {
      ++it;
    }
  }
  return has_ && newest_.tick != before;
}

void Inbox::record_age(double t) {
  if (has_) counter_.age(t - newest_.t);
}

}  // namespace bpe::detail

#include "bpe/runtime/network_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bpe/core/random.hpp"

namespace bpe {

namespace {

// Key of an ordered pair of ids for the counter RNG (ids are small and non-negative).
std::uint64_t pair_index(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

constexpr auto kLoss = static_cast<std::uint64_t>(RandomStream::kLinkLoss);
constexpr auto kDelay = static_cast<std::uint64_t>(RandomStream::kLinkDelay);
constexpr auto kSLoss = static_cast<std::uint64_t>(RandomStream::kSensingLoss);
constexpr auto kSDelay = static_cast<std::uint64_t>(RandomStream::kSensingDelay);

// Sub-streams of a fault (RandomStream::kFault + 8 f + q).
enum Sub : std::uint64_t {
  kSubLoss = 0,
  kSubDelay = 1,
  kSubDuplicate = 2,
  kSubReorder = 3,
  kSubBurstMove = 4,
  kSubBurstLoss = 5,
};

std::uint64_t fault_stream(std::size_t f, Sub q) {
  return static_cast<std::uint64_t>(RandomStream::kFault) + 8 * static_cast<std::uint64_t>(f) + q;
}

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

bool in_group(const std::vector<int>& g, int a) {
  return std::find(g.begin(), g.end(), a) != g.end();
}

// The group of agent a in a partition (-1: in none, which validation does not allow).
int group_of(const FaultSpec& f, int a) {
  for (std::size_t q = 0; q < f.groups.size(); ++q) {
    if (in_group(f.groups[q], a)) return static_cast<int>(q);
  }
  return -1;
}

}  // namespace

std::int64_t delay_ticks(double delay, double h) {
  return static_cast<std::int64_t>(std::ceil(delay / h - 1e-9));
}

NetworkEmulator::NetworkEmulator(const Scenario& s)
    : NetworkEmulator(s.network, 1.0 / s.rate_hz, s.seed, s.faults) {}

NetworkEmulator::NetworkEmulator(const NetworkSpec& spec, double h, std::uint64_t seed)
    : NetworkEmulator(spec, h, seed, {}) {}

NetworkEmulator::NetworkEmulator(const NetworkSpec& spec, double h, std::uint64_t seed,
                                 std::vector<FaultSpec> faults)
    : spec_(spec), h_(h), seed_(seed), faults_(std::move(faults)) {
  BPE_DEMAND(h > 0.0);
  init();
}

void NetworkEmulator::init() {
  auto worst = [&](const LinkImpairment& l) { return l.latency + l.jitter; };
  double base = worst(spec_.neighbor);
  for (const auto& [key, l] : spec_.links) base = std::max(base, worst(l));
  // Fault delays add up when windows overlap; a reordered sample is held on top of them.
  double extra = 0.0, held = 0.0;
  for (const FaultSpec& f : faults_) {
    if (!f.emulated) continue;
    if (f.kind == FaultKind::kDelay) extra += f.latency + f.jitter;
    if (f.kind == FaultKind::kReorder) held = std::max(held, f.extra);
  }
  max_neighbor_lag_ = std::max<std::int64_t>(1, delay_ticks(base + extra + held, h_));
  max_sensing_lag_ = std::max<std::int64_t>(0, delay_ticks(worst(spec_.sensing), h_));
  from_tick_.clear();
  until_tick_.clear();
  for (const FaultSpec& f : faults_) {
    from_tick_.push_back(tick_at(f.from));
    until_tick_.push_back(std::isfinite(f.until) ? tick_at(f.until) : kNever);
  }
}

std::int64_t NetworkEmulator::tick_at(double t) const {
  if (!std::isfinite(t)) return kNever;
  return std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(t / h_ - 1e-9)));
}

bool NetworkEmulator::active(std::size_t f, std::int64_t s) const {
  return s >= from_tick_[f] && s < until_tick_[f];
}

LinkDecision NetworkEmulator::decide(const LinkImpairment& imp, std::uint64_t loss_stream,
                                     std::uint64_t delay_stream, std::uint64_t index,
                                     std::int64_t stamp, bool at_least_one) const {
  const auto counter = static_cast<std::uint64_t>(stamp);
  LinkDecision out;
  out.dropped = imp.loss > 0.0 && uniform01(seed_, loss_stream, counter, index) < imp.loss;
  if (out.dropped) out.cause = DropCause::kLoss;
  out.delay = imp.latency;
  if (imp.jitter > 0.0) out.delay += imp.jitter * uniform01(seed_, delay_stream, counter, index);
  std::int64_t lag = delay_ticks(out.delay, h_);
  if (at_least_one) lag = std::max<std::int64_t>(1, lag);
  lag = std::max<std::int64_t>(0, lag);
  out.delivery_tick = stamp + lag;
  out.arrival_time = static_cast<double>(stamp) * h_ + out.delay;
  return out;
}

bool NetworkEmulator::burst_lost(std::size_t f, int from, int to, std::int64_t stamp) const {
  const FaultSpec& spec = faults_[f];
  auto it = std::find_if(chains_.begin(), chains_.end(), [&](const Chain& c) {
    return c.fault == f && c.from == from && c.to == to;
  });
  if (it == chains_.end()) {
    chains_.push_back({f, from, to, {}});
    it = std::prev(chains_.end());
  }
  const std::uint64_t index = pair_index(from, to);
  const auto move = fault_stream(f, kSubBurstMove);
  // The chain starts Good before the window's first tick; one transition per tick.
  const auto need = static_cast<std::size_t>(stamp - from_tick_[f] + 1);
  std::vector<std::uint8_t>& bad = it->bad;
  while (bad.size() < need) {
    const bool was_bad = !bad.empty() && bad.back() != 0;
    const auto s =
        static_cast<std::uint64_t>(from_tick_[f] + static_cast<std::int64_t>(bad.size()));
    const double u = uniform01(seed_, move, s, index);
    bad.push_back(was_bad ? (u < spec.p_leave ? 0 : 1) : (u < spec.p_enter ? 1 : 0));
  }
  const double p = bad[need - 1] != 0 ? spec.p_bad : spec.p_good;
  return p > 0.0 && uniform01(seed_, fault_stream(f, kSubBurstLoss),
                              static_cast<std::uint64_t>(stamp), index) < p;
}

LinkDecision NetworkEmulator::neighbor(int from, int to, std::int64_t stamp) const {
  const std::uint64_t index = pair_index(from, to);
  LinkDecision out = decide(spec_.link(from, to), kLoss, kDelay, index, stamp, true);
  if (faults_.empty()) return out;
  if (down(from, stamp)) {
    out.dropped = true;
    out.cause = DropCause::kSenderDown;
    return out;
  }
  const auto counter = static_cast<std::uint64_t>(stamp);
  auto drop = [&](DropCause c) {
    if (!out.dropped) out.cause = c;
    out.dropped = true;
  };
  double extra = 0.0;
  for (std::size_t f = 0; f < faults_.size(); ++f) {
    const FaultSpec& spec = faults_[f];
    if (!spec.emulated || !active(f, stamp)) continue;
    switch (spec.kind) {
      case FaultKind::kLoss:
        if (spec.on_link(from, to) &&
            uniform01(seed_, fault_stream(f, kSubLoss), counter, index) < spec.p) {
          drop(DropCause::kFaultLoss);
        }
        break;
      case FaultKind::kBurstLoss:
        if (spec.on_link(from, to) && burst_lost(f, from, to, stamp)) drop(DropCause::kFaultLoss);
        break;
      case FaultKind::kDelay:
        if (spec.on_link(from, to)) {
          extra += spec.latency;
          if (spec.jitter > 0.0) {
            extra += spec.jitter * uniform01(seed_, fault_stream(f, kSubDelay), counter, index);
          }
        }
        break;
      case FaultKind::kDuplicate:
        if (spec.on_link(from, to) &&
            uniform01(seed_, fault_stream(f, kSubDuplicate), counter, index) < spec.p) {
          out.duplicate = true;
        }
        break;
      case FaultKind::kReorder:
        if (spec.on_link(from, to) &&
            uniform01(seed_, fault_stream(f, kSubReorder), counter, index) < spec.p) {
          extra += spec.extra;
          out.held = true;
        }
        break;
      case FaultKind::kBandwidth:
        // The link carries the first sample of every 1/rate slot (counted from the window's
        // start) and drops the others: no queue, so what passes is never late.
        if (spec.on_link(from, to) && stamp > from_tick_[f]) {
          const double rel = static_cast<double>(stamp - from_tick_[f]) * h_ * spec.rate;
          const double prev = static_cast<double>(stamp - 1 - from_tick_[f]) * h_ * spec.rate;
          if (std::floor(rel + 1e-9) == std::floor(prev + 1e-9)) drop(DropCause::kBandwidth);
        }
        break;
      case FaultKind::kPartition:
        if (group_of(spec, from) != group_of(spec, to)) drop(DropCause::kPartition);
        break;
      default:
        break;  // sensing and process faults: elsewhere
    }
  }
  if (extra > 0.0) {
    out.delay += extra;
    out.delivery_tick = stamp + std::max<std::int64_t>(1, delay_ticks(out.delay, h_));
    out.arrival_time = static_cast<double>(stamp) * h_ + out.delay;
  }
  return out;
}

LinkDecision NetworkEmulator::sensing(int agent, int neighbor, std::int64_t stamp) const {
  LinkDecision out =
      decide(spec_.sensing, kSLoss, kSDelay, pair_index(agent, neighbor), stamp, false);
  const bool fix = agent == neighbor;
  for (std::size_t f = 0; f < faults_.size(); ++f) {
    const FaultSpec& spec = faults_[f];
    if (!spec.emulated || !active(f, stamp)) continue;
    const bool hit = fix ? spec.kind == FaultKind::kFixOutage
                         : spec.kind == FaultKind::kSensingOutage && in_group(spec.agents, agent);
    if (hit) {
      if (!out.dropped) out.cause = DropCause::kOutage;
      out.dropped = true;
    }
  }
  return out;
}

bool NetworkEmulator::down(int agent, std::int64_t k) const {
  for (std::size_t f = 0; f < faults_.size(); ++f) {
    const FaultSpec& spec = faults_[f];
    if (spec.process_fault() && spec.agent == agent && active(f, k)) return true;
  }
  return false;
}

std::int64_t NetworkEmulator::incarnation_start(int agent, std::int64_t k) const {
  std::int64_t start = 0;
  for (std::size_t f = 0; f < faults_.size(); ++f) {
    const FaultSpec& spec = faults_[f];
    if (spec.kind == FaultKind::kCrash && spec.restart && spec.agent == agent &&
        until_tick_[f] <= k) {
      start = std::max(start, until_tick_[f]);
    }
  }
  return start;
}

std::vector<std::int64_t> NetworkEmulator::restarts(int agent) const {
  std::vector<std::int64_t> out;
  for (std::size_t f = 0; f < faults_.size(); ++f) {
    const FaultSpec& spec = faults_[f];
    if (spec.kind == FaultKind::kCrash && spec.restart && spec.agent == agent) {
      out.push_back(until_tick_[f]);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool NetworkEmulator::has_process_faults() const {
  return std::any_of(faults_.begin(), faults_.end(),
                     [](const FaultSpec& f) { return f.process_fault(); });
}

}  // namespace bpe

#include "bpe/runtime/validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bpe/runtime/network_emulator.hpp"

namespace bpe {

namespace {

enum Topic : int {
  kSensing = 0,
  kEstimate = 1,
  kCommand = 2,
  kTruth = 3,
  kClock = 4,
  kStatus = 5,
  kTopics = 6
};

/// The processes with a fixed id, in slot order after the agents.
constexpr std::int32_t kProcessIds[] = {kWorldId, kMonitorId, kEstimatorId, kLauncherId};
constexpr int kProcesses = 4;

static_assert(kMaxAgents <= kMaxAgentsInProcess && kMaxAgentsInProcess <= kWorldId &&
                  kMaxAgentsInProcess <= kMonitorId && kMaxAgentsInProcess <= kEstimatorId &&
                  kMaxAgentsInProcess <= kLauncherId,
              "agent ids 0..kMaxAgentsInProcess-1 must not collide with the processes' ids");

double max_abs(const Vec& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

}  // namespace

double scenario_scale(const Scenario& s) {
  double scale = 1.0;
  for (const AgentSpec& a : s.agents) {
    scale = std::max({scale, max_abs(a.p0), max_abs(a.v0), max_abs(a.p_hat0), max_abs(a.v_hat0)});
    if (a.trajectory.dim() != s.d) continue;
    Vec x(s.d);
    constexpr int kSamples = 64;
    for (int q = 0; q <= kSamples; ++q) {
      const double t = s.duration * static_cast<double>(q) / kSamples;
      for (int order = 0; order <= 2; ++order) {
        a.trajectory.evaluate(t, order, x);
        scale = std::max(scale, max_abs(x));
      }
    }
  }
  for (const EdgeSpec& e : s.edges) {
    scale = std::max({scale, max_abs(e.pbar_hat0), max_abs(e.vbar_hat0)});
  }
  return scale;
}

namespace {

bool finite(std::span<const double> v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

double norm(std::span<const double> v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

}  // namespace

const char* to_string(RejectKind kind) {
  switch (kind) {
    case RejectKind::kUnknownSender:
      return "unknown sender";
    case RejectKind::kWrongRole:
      return "sender may not publish this topic";
    case RejectKind::kNonFinite:
      return "non-finite number";
    case RejectKind::kWrongLength:
      return "vector of wrong length";
    case RejectKind::kNotUnitBearing:
      return "bearing not a unit vector";
    case RejectKind::kNotNeighbor:
      return "not a neighbour / edge not owned by the sender";
    case RejectKind::kBadIndex:
      return "agent or edge index out of range";
    case RejectKind::kStaleSequence:
      return "sequence number not increasing";
    case RejectKind::kBadTick:
      return "tick out of range";
    case RejectKind::kBadTime:
      return "time does not match the tick";
    case RejectKind::kTooLarge:
      return "magnitude above the scenario's limit";
    case RejectKind::kSequenceJump:
      return "sequence number jumps too far ahead";
    case RejectKind::kBadState:
      return "state out of range";
    case RejectKind::kOutOfWindow:
      return "tick too far ahead of the receiver's own";
    case RejectKind::kIncarnation:
      return "incarnation change refused";
    case RejectKind::kForeignOrigin:
      return "not from the claimed sender's writer (DDS Security)";
  }
  return "?";
}

Validator::Validator(const Scenario& scenario, std::int32_t self)
    : Validator(scenario, self, scenario_scale(scenario)) {}

Validator::Validator(const Scenario& scenario, std::int32_t self, double scale)
    : scenario_(&scenario),
      self_(self),
      n_(scenario.n()),
      d_(static_cast<std::size_t>(scenario.d)),
      // As num_intervals (simulator.hpp), which the run has already checked to be >= 1.
      K_(std::max<std::int64_t>(1, std::llround(scenario.duration * scenario.rate_hz))),
      h_(1.0 / scenario.rate_hz),
      by_sender_(static_cast<std::size_t>(scenario.n() + kProcesses + 1), 0),
      seq_entries_(static_cast<std::size_t>((scenario.n() + kProcesses) * kTopics)) {
  if (is_agent(self)) {
    near_ = scenario.graph.neighbors(self);  // ascending
    near_.insert(std::upper_bound(near_.begin(), near_.end(), self), self);
    near_seq_.resize((near_.size() + kProcesses) * kTopics);
  }
  const double limit = kMagnitudeFactor * scale;
  max_abs_ = std::isfinite(limit) ? limit : std::numeric_limits<double>::max();
  max_seq_jump_ = std::max(kMinSeqJump,
                           static_cast<std::uint64_t>(n_ + 1) * static_cast<std::uint64_t>(K_ + 2));
}

void Validator::set_boundary(std::int64_t history) {
  boundary_ = true;
  future_ = std::max(static_cast<std::int64_t>(std::ceil(kLookaheadSeconds / h_ - 1e-9)),
                     kMinLookaheadTicks) +
            2;
  past_ = std::max<std::int64_t>(history, 0) + future_;
  // Scheduled restarts: a start the receiver can tell apart from a replay, even while the
  // restarted process's previous incarnation is neither lost nor silent (a restart emulated
  // inside a lockstep process keeps its participant).
  const NetworkEmulator net(*scenario_);
  const auto slots = static_cast<std::size_t>(n_ + kProcesses);
  if (window_seq_.empty()) {  // the sequences checked so far carry over
    window_seq_.assign(slots * kTopics, Seq{});
    for (std::size_t q = 0; q < slots * kTopics; ++q) {
      if (const Last* l = last(q / kTopics, static_cast<int>(q % kTopics), false)) {
        window_seq_[q].seen = l->seen;
        window_seq_[q].incarnation = l->incarnation;
        window_seq_[q].seq = l->seq;
      }
    }
    near_.clear();
    near_seq_ = {};
    last_seq_ = {};
    life_.assign(slots, Life{});
  }
  restarts_.assign(slots, {});
  restarts_used_.assign(slots * kTopics, 0);
  for (int i = 0; i < n_; ++i) restarts_[slot(i)] = net.restarts(i);
  if (scenario_->observer == ObserverKind::kCentralized && known(kEstimatorId)) {
    restarts_[slot(kEstimatorId)] = net.restarts(scenario_->leader);
  }
}

void Validator::note_lost(std::int32_t sender) {
  if (boundary_ && known(sender)) life_[slot(sender)].lost = (1U << kTopics) - 1;  // every topic
}

Verdict Validator::window(std::int64_t tick, bool past_applies) const {
  if (!boundary_ || own_ < 0) return Verdict::kAccept;
  if (tick > own_ + future_) return Verdict::kReject;
  if (past_applies && tick < own_ - past_) return Verdict::kIgnore;
  return Verdict::kAccept;
}

std::uint64_t Validator::per_tick(std::int32_t sender, int topic) const {
  const auto n = static_cast<std::uint64_t>(n_);
  switch (topic) {
    case kSensing:
      return n;  // the world, one per agent
    case kEstimate:
      return sender == kEstimatorId ? n : 1;
    default:
      return 1;  // commands, truth, clock (statuses have no seq ceiling)
  }
}

bool Validator::known(std::int32_t id) const {
  return is_agent(id) || id == kWorldId || id == kMonitorId || id == kEstimatorId ||
         id == kLauncherId;
}

std::size_t Validator::slot(std::int32_t id) const {
  if (is_agent(id)) return static_cast<std::size_t>(id);
  for (int q = 0; q < kProcesses; ++q) {
    if (id == kProcessIds[q]) return static_cast<std::size_t>(n_ + q);
  }
  return static_cast<std::size_t>(n_ + kProcesses);  // every unknown sender
}

std::uint64_t Validator::rejected_from(std::int32_t sender) const {
  return by_sender_[slot(sender)];
}

bool Validator::time_ok(std::int64_t tick, double t) const {
  const double expected = static_cast<double>(tick) * h_;
  return std::abs(t - expected) <= kTimeTolerance * (1.0 + std::abs(expected));
}

CheckResult Validator::reject(RejectKind kind, std::int32_t sender) {
  const int i = static_cast<int>(kind);
  CheckResult r;
  r.verdict = Verdict::kReject;
  r.kind = kind;
  r.first_of_kind = by_kind_[i] == 0;
  ++by_kind_[i];
  ++total_;
  ++by_sender_[slot(sender)];
  return r;
}

bool Validator::boundary_sequence_ok(std::int32_t sender, int topic, const Header& h,
                                     std::int64_t tick, RejectKind& kind) {
  Seq& s = window_seq_[slot(sender) * kTopics + static_cast<std::size_t>(topic)];
  Life& life = life_[slot(sender)];
  auto start = [&] {
    s = Seq{};
    s.seen = true;
    s.incarnation = h.incarnation;
    s.seq = s.base_seq = h.seq;
    // The base of the ceiling below: the sample's own tick when the receiver is already past it
    // (the monitor takes the truth before the estimates of the same poll, so its own tick can
    // be far ahead of a backlog's first sample).
    s.base_own = tick >= 0 && own_ >= 0 ? std::min(own_, tick) : own_;
    s.bits[0] = 1;
    s.last_tick = tick;
    s.last_time = now_;
  };
  if (!s.seen) {
    start();
    return true;
  }
  if (h.incarnation != s.incarnation) {
    // The incarnation rule (docs/architecture.md, "Validation").
    const bool retired = std::find(life.retired.begin(), life.retired.begin() + life.count,
                                   h.incarnation) != life.retired.begin() + life.count;
    // Statuses are heartbeats (1 s): silent means past their deadline (2 s).
    const double silence = topic == kStatus ? kStatusSilenceSeconds : kSilenceSeconds;
    const unsigned bit = 1U << static_cast<unsigned>(topic);
    bool gone = (life.lost & bit) != 0 || now_ - s.last_time > silence;
    // Or a scheduled restart not used yet on this topic, due by the sample's tick (statuses carry
    // none: by the receiver's own tick and lookahead). Each restart lets one new incarnation in.
    std::size_t* used = nullptr;
    if (!gone && !restarts_.empty()) {
      const auto& rs = restarts_[slot(sender)];
      std::size_t& u = restarts_used_[slot(sender) * kTopics + static_cast<std::size_t>(topic)];
      const std::int64_t at = tick >= 0 ? tick : own_ + future_;
      if (u < rs.size() && rs[u] <= at) {
        gone = true;
        used = &u;
      }
    }
    const bool older = tick >= 0 && s.last_tick >= 0 && tick < s.last_tick;
    if (retired || !gone || older) {
      kind = RejectKind::kIncarnation;
      return false;
    }
    if (used != nullptr) ++*used;
    const auto end = life.retired.begin() + life.count;
    if (std::find(life.retired.begin(), end, s.incarnation) == end) {  // once for every topic
      if (life.count == kRetired) {
        std::rotate(life.retired.begin(), life.retired.begin() + 1, life.retired.end());
        --life.count;
      }
      life.retired[static_cast<std::size_t>(life.count++)] = s.incarnation;
    }
    // The sender's other topics keep their state: each changes incarnation on its own sample.
    life.lost &= ~bit;
    const std::int64_t last_tick = s.last_tick;
    start();
    s.last_tick = std::max(last_tick, tick);
    return true;
  }
  if (h.seq <= s.seq) {
    const std::uint64_t back = s.seq - h.seq;
    const std::uint64_t bit = std::uint64_t{1} << (back % 64);
    if (back >= kSeqWindow || (s.bits[back / 64] & bit) != 0) {
      kind = RejectKind::kStaleSequence;
      return false;
    }
    s.bits[back / 64] |= bit;
  } else {
    const std::uint64_t jump = h.seq - s.seq;
    if (jump > max_seq_jump_) {
      kind = RejectKind::kSequenceJump;
      return false;
    }
    if (s.base_own < 0 && own_ >= 0) {  // the receiver's own tick is known from now on
      s.base_own = s.last_tick >= 0 ? std::min(own_, s.last_tick) : own_;
      s.base_seq = s.seq;
    }
    if (s.base_own >= 0 && topic != kStatus) {
      // What the sender can have published by now, with the lookahead and kSeqSlack: a forged
      // jump stays within reach of the genuine samples that follow.
      const std::uint64_t elapsed = static_cast<std::uint64_t>(own_ - s.base_own + future_ + 2);
      const std::uint64_t ceiling = s.base_seq + per_tick(sender, topic) * elapsed + kSeqSlack;
      if (h.seq > ceiling) {
        kind = RejectKind::kSequenceJump;
        return false;
      }
    }
    // Shift the window by `jump`.
    std::array<std::uint64_t, kSeqWindow / 64> bits{};
    if (jump < kSeqWindow) {
      const std::size_t words = static_cast<std::size_t>(jump / 64);
      const unsigned shift = static_cast<unsigned>(jump % 64);
      for (std::size_t w = bits.size(); w-- > words;) {
        const std::size_t from = w - words;
        std::uint64_t v = s.bits[from] << shift;
        if (shift != 0 && from > 0) v |= s.bits[from - 1] >> (64 - shift);
        bits[w] = v;
      }
    }
    bits[0] |= 1;
    s.bits = bits;
    s.seq = h.seq;
  }
  s.last_tick = std::max(s.last_tick, tick);
  s.last_time = now_;
  return true;
}

Validator::Last* Validator::last(std::size_t slot, int topic, bool create) {
  const auto n = static_cast<std::size_t>(n_);
  const auto tp = static_cast<std::size_t>(topic);
  if (!near_seq_.empty()) {
    if (slot >= n) return &near_seq_[(near_.size() + slot - n) * kTopics + tp];
    const auto it = std::lower_bound(near_.begin(), near_.end(), static_cast<std::int32_t>(slot));
    if (it != near_.end() && *it == static_cast<std::int32_t>(slot)) {
      return &near_seq_[static_cast<std::size_t>(it - near_.begin()) * kTopics + tp];
    }
  }
  if (last_seq_.empty()) {
    if (!create) return nullptr;
    last_seq_.resize(seq_entries_);
  }
  return &last_seq_[slot * kTopics + tp];
}

bool Validator::sequence_ok(std::int32_t sender, int topic, const Header& h, std::int64_t tick,
                            RejectKind& kind) {
  if (boundary_) return boundary_sequence_ok(sender, topic, h, tick, kind);
  // Only known senders get here: agents 0..n-1, then the processes.
  Last& s = *last(slot(sender), topic, true);
  if (!s.seen || s.incarnation != h.incarnation) {  // a restarted sender starts afresh
    s = {true, h.incarnation, h.seq};
    return true;
  }
  if (h.seq <= s.seq) {
    kind = RejectKind::kStaleSequence;
    return false;
  }
  if (h.seq - s.seq > max_seq_jump_) {
    kind = RejectKind::kSequenceJump;
    return false;
  }
  s.seq = h.seq;
  return true;
}

bool Validator::vec_ok(std::span<const double> v, std::size_t len, RejectKind& kind) const {
  if (v.size() != len) {
    kind = RejectKind::kWrongLength;
    return false;
  }
  if (!finite(v)) {
    kind = RejectKind::kNonFinite;
    return false;
  }
  return true;
}

bool Validator::state_ok(std::span<const double> v, std::size_t len, RejectKind& kind) const {
  if (!vec_ok(v, len, kind)) return false;
  for (double x : v) {
    if (std::abs(x) > max_abs_) {
      kind = RejectKind::kTooLarge;
      return false;
    }
  }
  return true;
}

CheckResult Validator::check(const SensingMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (s != kWorldId) return reject(RejectKind::kWrongRole, s);
  if (!is_agent(m.agent)) return reject(RejectKind::kBadIndex, s);
  // Another agent's sensing: not this receiver's to check (every reader gets every sample).
  if (is_agent(self_) && m.agent != self_) return {Verdict::kIgnore};
  if (!std::isfinite(m.t)) return reject(RejectKind::kNonFinite, s);
  if (!tick_ok(m.tick)) return reject(RejectKind::kBadTick, s);
  if (!time_ok(m.tick, m.t)) return reject(RejectKind::kBadTime, s);
  RejectKind kind{};
  for (const auto& b : m.bearings) {
    if (!is_agent(b.neighbor)) return reject(RejectKind::kBadIndex, s);
    if (scenario_->graph.find_edge(m.agent, b.neighbor) < 0) {
      return reject(RejectKind::kNotNeighbor, s);
    }
    if (!vec_ok(b.g, d_, kind) || !std::isfinite(b.t)) {
      return reject(std::isfinite(b.t) ? kind : RejectKind::kNonFinite, s);
    }
    if (std::abs(norm(b.g) - 1.0) > kUnitTolerance) return reject(RejectKind::kNotUnitBearing, s);
    if (b.tick > m.tick) return reject(RejectKind::kBadIndex, s);
    if (b.tick < 0) return reject(RejectKind::kBadTick, s);
    if (!time_ok(b.tick, b.t)) return reject(RejectKind::kBadTime, s);
  }
  if (m.has_fix) {
    if (m.agent != scenario_->leader) return reject(RejectKind::kBadIndex, s);
    if (!state_ok(m.fix_p, d_, kind)) return reject(kind, s);
    if (m.fix_tick > m.tick) return reject(RejectKind::kBadIndex, s);
    if (m.fix_tick < 0) return reject(RejectKind::kBadTick, s);
  }
  if (const Verdict w = window(m.tick, true); w != Verdict::kAccept) {
    if (w == Verdict::kReject) return reject(RejectKind::kOutOfWindow, s);
    ++too_old_;
    return {Verdict::kIgnore};
  }
  if (!sequence_ok(s, kSensing, m.header, m.tick, kind)) return reject(kind, s);
  return {};
}

CheckResult Validator::check(const EstimateMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (!is_agent(s) && s != kEstimatorId) return reject(RejectKind::kWrongRole, s);
  if (!is_agent(m.agent) || (is_agent(s) && m.agent != s)) {
    return reject(RejectKind::kBadIndex, s);
  }
  // Relevance for the receiver first: samples for others are not this receiver's to check.
  if (is_agent(self_)) {
    if (s == self_) return {Verdict::kIgnore};  // own sample looped back by the bus
    const bool centralized = scenario_->observer == ObserverKind::kCentralized;
    if (centralized) {
      if (s != kEstimatorId || m.agent != self_) return {Verdict::kIgnore};
    } else if (s == kEstimatorId || scenario_->graph.find_edge(self_, s) < 0) {
      return {Verdict::kIgnore};
    }
  } else if (self_ == kEstimatorId) {
    if (s == kEstimatorId) return {Verdict::kIgnore};
  }
  RejectKind kind{};
  if (!std::isfinite(m.t)) return reject(RejectKind::kNonFinite, s);
  if (!tick_ok(m.tick)) return reject(RejectKind::kBadTick, s);
  if (!time_ok(m.tick, m.t)) return reject(RejectKind::kBadTime, s);
  if (!state_ok(m.p_hat, d_, kind) || !state_ok(m.v_hat, d_, kind)) return reject(kind, s);
  // The estimator's messages carry no input (the agents hold their own); agents' carry theirs.
  if (is_agent(s) || !m.u.empty()) {
    if (!state_ok(m.u, d_, kind)) return reject(kind, s);
  }
  for (const auto& e : m.edges) {
    if (e.edge < 0 || e.edge >= scenario_->graph.num_edges()) {
      return reject(RejectKind::kBadIndex, s);
    }
    if (scenario_->graph.edge(e.edge).i != m.agent || !scenario_->edges[e.edge].pe) {
      return reject(RejectKind::kNotNeighbor, s);
    }
    if (!state_ok(e.pbar, d_, kind) || !state_ok(e.vbar, d_, kind)) return reject(kind, s);
  }
  if (m.revised.size() > kMaxRevised) return reject(RejectKind::kBadIndex, s);
  for (const auto& r : m.revised) {  // replay: revised estimates of earlier ticks
    if (r.tick < 0 || r.tick >= m.tick) return reject(RejectKind::kBadTick, s);
    if (!state_ok(r.p_hat, d_, kind) || !state_ok(r.v_hat, d_, kind) || !state_ok(r.u, d_, kind)) {
      return reject(kind, s);
    }
  }
  // Real time: the sender's incoming links when it ran the tick (only the replay of a recording
  // reads them): bounded, ascending known senders, ticks in [-1, K+1], a finite clock.
  if (m.heard.size() > kMaxHeard) return reject(RejectKind::kBadIndex, s);
  for (std::size_t q = 0; q < m.heard.size(); ++q) {
    const Heard& e = m.heard[q];
    if (!(is_agent(e.sender) || e.sender == kWorldId || e.sender == kEstimatorId) ||
        (q > 0 && e.sender <= m.heard[q - 1].sender)) {
      return reject(RejectKind::kBadIndex, s);
    }
    if (e.tick < -1 || e.tick > K_ + 1) return reject(RejectKind::kBadTick, s);
  }
  if (!std::isfinite(m.ran_at)) return reject(RejectKind::kNonFinite, s);
  if (const Verdict w = window(m.tick, true); w != Verdict::kAccept) {
    if (w == Verdict::kReject) return reject(RejectKind::kOutOfWindow, s);
    ++too_old_;
    return {Verdict::kIgnore};
  }
  // One sequence per sender and topic; the estimator's per-agent messages share its sequence.
  if (!sequence_ok(s, kEstimate, m.header, m.tick, kind)) return reject(kind, s);
  return {};
}

CheckResult Validator::check(const CommandMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (!is_agent(s)) return reject(RejectKind::kWrongRole, s);
  if (m.agent != s) return reject(RejectKind::kBadIndex, s);
  if (!tick_ok(m.tick)) return reject(RejectKind::kBadTick, s);
  RejectKind kind{};
  if (!state_ok(m.u, d_, kind)) return reject(kind, s);
  if (const Verdict w = window(m.tick, true); w != Verdict::kAccept) {
    if (w == Verdict::kReject) return reject(RejectKind::kOutOfWindow, s);
    ++too_old_;
    return {Verdict::kIgnore};
  }
  if (!sequence_ok(s, kCommand, m.header, m.tick, kind)) return reject(kind, s);
  return {};
}

CheckResult Validator::check(const TruthMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (s != kWorldId) return reject(RejectKind::kWrongRole, s);
  const std::size_t dn = d_ * static_cast<std::size_t>(n_);
  RejectKind kind{};
  if (!std::isfinite(m.t)) return reject(RejectKind::kNonFinite, s);
  if (!tick_ok(m.tick)) return reject(RejectKind::kBadTick, s);
  if (!time_ok(m.tick, m.t)) return reject(RejectKind::kBadTime, s);
  if (!state_ok(m.p, dn, kind) || !state_ok(m.v, dn, kind) || !state_ok(m.p_star, dn, kind) ||
      !state_ok(m.v_star, dn, kind)) {
    return reject(kind, s);
  }
  if (const Verdict w = window(m.tick, false); w != Verdict::kAccept) {
    if (w == Verdict::kReject) return reject(RejectKind::kOutOfWindow, s);
    ++too_old_;
    return {Verdict::kIgnore};
  }
  if (!sequence_ok(s, kTruth, m.header, m.tick, kind)) return reject(kind, s);
  return {};
}

CheckResult Validator::check(const ClockMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (s != kWorldId) return reject(RejectKind::kWrongRole, s);
  if (m.state != kClockRunning && m.state != kClockFinished) {
    return reject(RejectKind::kBadState, s);
  }
  if (!std::isfinite(m.t)) return reject(RejectKind::kNonFinite, s);
  // The world's clock runs over 0..K; the finish clock is at K+1 (world/main.cpp, simulator).
  if (!tick_ok(m.tick) || (m.state == kClockFinished ? m.tick != K_ + 1 : m.tick > K_)) {
    return reject(RejectKind::kBadTick, s);
  }
  if (!time_ok(m.tick, m.t)) return reject(RejectKind::kBadTime, s);
  if (window(m.tick, false) != Verdict::kAccept) return reject(RejectKind::kOutOfWindow, s);
  // A finish only at the end of the receiver's own run (a forged one ends nothing early), so
  // never before the receiver has a tick of its own: a forged finish sent before the run starts
  // would otherwise end it at tick 0.
  if (boundary_ && m.state == kClockFinished && (own_ < 0 || m.tick - own_ > kFinishSlack)) {
    return reject(RejectKind::kOutOfWindow, s);
  }
  RejectKind kind{};
  if (!sequence_ok(s, kClock, m.header, m.tick, kind)) return reject(kind, s);
  return {};
}

CheckResult Validator::check(const StatusMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  std::int32_t role = -1;  // the role the sender must have
  if (is_agent(s)) {
    role = s == scenario_->leader ? kRoleLeader : kRoleAgent;
  } else if (s == kWorldId) {
    role = kRoleWorld;
  } else if (s == kMonitorId) {
    role = kRoleMonitor;
  } else if (s == kEstimatorId) {
    role = kRoleEstimator;
  }
  if (m.role != role) return reject(RejectKind::kWrongRole, s);  // the launcher sends none
  if (m.state < kStateStarting || m.state > kStateFailed) return reject(RejectKind::kBadState, s);
  if (m.tick < -1 || m.tick > K_ + 1) return reject(RejectKind::kBadTick, s);
  if (m.rejected_by_kind.size() != static_cast<std::size_t>(kRejectKinds) ||
      m.links.size() > static_cast<std::size_t>(n_ + 2)) {
    return reject(RejectKind::kWrongLength, s);
  }
  for (const LinkStats& l : m.links) {
    if (!is_agent(l.sender) && l.sender != kWorldId && l.sender != kEstimatorId) {
      return reject(RejectKind::kBadIndex, s);
    }
    if (!std::isfinite(l.latency_p50) || !std::isfinite(l.latency_p90) ||
        !std::isfinite(l.latency_p99) || !std::isfinite(l.latency_mean) ||
        !std::isfinite(l.aoi_mean)) {
      return reject(RejectKind::kNonFinite, s);
    }
    if (l.windows.size() > scenario_->faults.size()) return reject(RejectKind::kWrongLength, s);
  }
  // Excitation: only a vehicle's, of edges it owns, each once.
  const auto pi_entries = static_cast<std::size_t>(scenario_->d * (scenario_->d + 1) / 2);
  if (!m.excitation.empty() && !is_agent(s)) return reject(RejectKind::kWrongLength, s);
  std::int32_t previous_edge = -1;
  for (const EdgeExcitation& e : m.excitation) {
    if (e.edge <= previous_edge || e.edge >= scenario_->graph.num_edges() ||
        scenario_->graph.edge(e.edge).i != s) {
      return reject(RejectKind::kBadIndex, s);
    }
    previous_edge = e.edge;
    if (e.mean_pi.size() != pi_entries) return reject(RejectKind::kWrongLength, s);
    if (!std::isfinite(e.level)) return reject(RejectKind::kNonFinite, s);
    for (double x : e.mean_pi) {
      if (!std::isfinite(x)) return reject(RejectKind::kNonFinite, s);
    }
  }
  RejectKind kind{};
  if (!sequence_ok(s, kStatus, m.header, m.tick, kind)) return reject(kind, s);
  return {};
}

}  // namespace bpe

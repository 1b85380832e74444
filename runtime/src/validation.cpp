#include "bpe/runtime/validation.hpp"

#include <cmath>

namespace bpe {

namespace {

enum Topic : int { kSensing = 0, kEstimate = 1, kCommand = 2, kTruth = 3, kTopics = 4 };

bool finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

double norm(const std::vector<double>& v) {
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
  }
  return "?";
}

Validator::Validator(const Scenario& scenario, std::int32_t self)
    : scenario_(&scenario),
      self_(self),
      n_(scenario.n()),
      d_(static_cast<std::size_t>(scenario.d)),
      last_seq_(static_cast<std::size_t>((scenario.n() + 4) * kTopics)) {}

bool Validator::known(std::int32_t id) const {
  return is_agent(id) || id == kWorldId || id == kMonitorId || id == kEstimatorId ||
         id == kLauncherId;
}

std::uint64_t Validator::rejected_from(std::int32_t sender) const {
  const auto it = by_sender_.find(sender);
  return it == by_sender_.end() ? 0 : it->second;
}

CheckResult Validator::reject(RejectKind kind, std::int32_t sender) {
  const int i = static_cast<int>(kind);
  CheckResult r;
  r.verdict = Verdict::kReject;
  r.kind = kind;
  r.first_of_kind = by_kind_[i] == 0;
  ++by_kind_[i];
  ++total_;
  ++by_sender_[sender];
  return r;
}

bool Validator::sequence_ok(std::int32_t sender, int topic, const Header& h) {
  // Only known senders get here: agents 0..n-1, then kWorldId .. kLauncherId.
  const int slot = is_agent(sender) ? sender : n_ + (sender - kWorldId);
  Seq& s = last_seq_[static_cast<std::size_t>(slot * kTopics + topic)];
  if (!s.seen || s.incarnation != h.incarnation) {  // a restarted sender starts afresh
    s = {true, h.incarnation, h.seq};
    return true;
  }
  if (h.seq <= s.seq) return false;
  s.seq = h.seq;
  return true;
}

bool Validator::vec_ok(const std::vector<double>& v, std::size_t len, RejectKind& kind) const {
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

CheckResult Validator::check(const SensingMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (s != kWorldId) return reject(RejectKind::kWrongRole, s);
  if (!is_agent(m.agent)) return reject(RejectKind::kBadIndex, s);
  // Another agent's sensing: not this receiver's to check (every reader gets every sample).
  if (is_agent(self_) && m.agent != self_) return {Verdict::kIgnore};
  if (!std::isfinite(m.t)) return reject(RejectKind::kNonFinite, s);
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
  }
  if (m.has_fix) {
    if (m.agent != scenario_->leader) return reject(RejectKind::kBadIndex, s);
    if (!vec_ok(m.fix_p, d_, kind)) return reject(kind, s);
    if (m.fix_tick > m.tick) return reject(RejectKind::kBadIndex, s);
  }
  if (!sequence_ok(s, kSensing, m.header)) {
    return reject(RejectKind::kStaleSequence, s);
  }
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
  if (!vec_ok(m.p_hat, d_, kind) || !vec_ok(m.v_hat, d_, kind)) return reject(kind, s);
  // The estimator's messages carry no input (the agents hold their own); agents' carry theirs.
  if (is_agent(s) || !m.u.empty()) {
    if (!vec_ok(m.u, d_, kind)) return reject(kind, s);
  }
  for (const auto& e : m.edges) {
    if (e.edge < 0 || e.edge >= scenario_->graph.num_edges()) {
      return reject(RejectKind::kBadIndex, s);
    }
    if (scenario_->graph.edge(e.edge).i != m.agent || !scenario_->edges[e.edge].pe) {
      return reject(RejectKind::kNotNeighbor, s);
    }
    if (!vec_ok(e.pbar, d_, kind) || !vec_ok(e.vbar, d_, kind)) return reject(kind, s);
  }
  // One sequence per sender and topic; the estimator's per-agent messages share its sequence.
  if (!sequence_ok(s, kEstimate, m.header)) {
    return reject(RejectKind::kStaleSequence, s);
  }
  return {};
}

CheckResult Validator::check(const CommandMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (!is_agent(s)) return reject(RejectKind::kWrongRole, s);
  if (m.agent != s) return reject(RejectKind::kBadIndex, s);
  RejectKind kind{};
  if (!vec_ok(m.u, d_, kind)) return reject(kind, s);
  if (!sequence_ok(s, kCommand, m.header)) return reject(RejectKind::kStaleSequence, s);
  return {};
}

CheckResult Validator::check(const TruthMsg& m) {
  const auto s = m.header.sender;
  if (!known(s)) return reject(RejectKind::kUnknownSender, s);
  if (s != kWorldId) return reject(RejectKind::kWrongRole, s);
  const std::size_t dn = d_ * static_cast<std::size_t>(n_);
  RejectKind kind{};
  if (!std::isfinite(m.t)) return reject(RejectKind::kNonFinite, s);
  if (!vec_ok(m.p, dn, kind) || !vec_ok(m.v, dn, kind) || !vec_ok(m.p_star, dn, kind) ||
      !vec_ok(m.v_star, dn, kind)) {
    return reject(kind, s);
  }
  if (!sequence_ok(s, kTruth, m.header)) return reject(RejectKind::kStaleSequence, s);
  return {};
}

}  // namespace bpe

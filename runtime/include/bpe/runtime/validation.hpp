#pragma once
// Checks every received sample before a node uses it. A sample that fails is counted per kind and
// dropped; nothing a peer sends can crash a node. Samples that are valid but not for this receiver
// (another agent's sensing, a non-neighbour's estimate) are "ignored", not rejected: every topic
// reaches every reader.

#include <array>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "bpe/runtime/messages.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

enum class RejectKind : int {
  kUnknownSender = 0,  ///< header.sender is no agent and no known process
  kWrongRole,       ///< known sender, but it may not publish this topic (e.g. sensing not from the
                    ///< world)
  kNonFinite,       ///< a NaN or infinity anywhere
  kWrongLength,     ///< a vector without d (or dn) entries
  kNotUnitBearing,  ///< | |g| - 1 | > kUnitTolerance
  kNotNeighbor,     ///< bearing to a non-neighbour, or an edge estimate not owned by the sender
  kBadIndex,        ///< agent or edge index out of range, or agent != sender
  kStaleSequence,   ///< seq not increasing within the sender's incarnation (duplicate, replay)
};
inline constexpr int kRejectKinds = 8;
const char* to_string(RejectKind kind);

/// Outcome of a check: accepted, ignored (valid but not addressed to this receiver), or rejected.
enum class Verdict { kAccept, kIgnore, kReject };

struct CheckResult {
  Verdict verdict = Verdict::kAccept;
  RejectKind kind = RejectKind::kUnknownSender;  ///< meaningful when rejected
  bool first_of_kind = false;  ///< first rejection of this kind: the caller may log it once
};

/// One per receiving node. `self` is the receiver: an agent id (0-based), kWorldId, kMonitorId or
/// kEstimatorId. The sequence check is per (sender, topic); a new incarnation of a sender starts
/// its sequence afresh.
class Validator {
 public:
  static constexpr double kUnitTolerance = 1e-6;

  Validator(const Scenario& scenario, std::int32_t self);

  /// SensingMsg: from the world; for an agent receiver, msg.agent == self else ignored.
  CheckResult check(const SensingMsg& m);
  /// EstimateMsg: from an agent about itself (decentralized: agents accept neighbours, the
  /// estimator accepts all) or from kEstimatorId about any agent (centralized: an agent accepts
  /// the one about itself). Owned edges must be PE edges whose tail is the sender.
  CheckResult check(const EstimateMsg& m);
  /// CommandMsg: from an agent about itself; only the world and the monitor use them.
  CheckResult check(const CommandMsg& m);
  /// TruthMsg: from the world, dn entries per vector.
  CheckResult check(const TruthMsg& m);

  std::uint64_t rejected() const { return total_; }
  std::uint64_t rejected(RejectKind kind) const { return by_kind_[static_cast<int>(kind)]; }
  /// Rejections attributed to a sender id (header.sender as received).
  std::uint64_t rejected_from(std::int32_t sender) const;
  const std::array<std::uint64_t, kRejectKinds>& by_kind() const { return by_kind_; }

 private:
  CheckResult reject(RejectKind kind, std::int32_t sender);
  bool sequence_ok(std::int32_t sender, int topic, const Header& h);
  bool is_agent(std::int32_t id) const { return id >= 0 && id < n_; }
  bool known(std::int32_t id) const;
  bool vec_ok(const std::vector<double>& v, std::size_t len, RejectKind& kind) const;

  const Scenario* scenario_;
  std::int32_t self_;
  int n_;
  std::size_t d_;
  std::array<std::uint64_t, kRejectKinds> by_kind_{};
  std::uint64_t total_ = 0;
  std::map<std::int32_t, std::uint64_t> by_sender_;
  /// Per (sender slot, topic): incarnation and last seq; slots: agents, then the processes.
  struct Seq {
    bool seen = false;
    std::uint32_t incarnation = 0;
    std::uint64_t seq = 0;
  };
  std::vector<Seq> last_seq_;
};

}  // namespace bpe

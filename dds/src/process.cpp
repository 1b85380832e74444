#include "bpe/dds/process.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/program.hpp"

namespace bpe::dds {

std::string process_name(std::int32_t id) {
  if (id == kMonitorId) return "monitor";
  if (id == kEstimatorId) return "estimator";
  if (id == kWorldId) return "world";
  return "agent " + std::to_string(id + 1);
}

ProcessCore::ProcessCore(Options o)
    : options_(std::move(o)),
      stop_(install_stop_signals()),
      watched_(options_.peers.begin(), options_.peers.end()) {
  watched_.erase(options_.self);
}

bool ProcessCore::heartbeat_due() {
  const double now = wall_seconds();
  if (now < next_heartbeat_) return false;
  next_heartbeat_ = now + options_.heartbeat_period;
  return true;
}

bool ProcessCore::note(const CheckResult& r, const char* topic, std::int32_t sender) {
  if (r.verdict == Verdict::kReject && r.first_of_kind) {
    spdlog::warn("rejected a {} sample from sender {}: {} (further ones are counted only)", topic,
                 sender, to_string(r.kind));
  }
  return r.verdict == Verdict::kAccept;
}

bool ProcessCore::admit_fingerprint(const StatusMsg& m) {
  if (m.fingerprint == options_.fingerprint) return true;
  const std::int32_t id = m.header.sender;
  // A status of an incarnation whose statuses of this run were accepted: a forgery (the header
  // is sent in clear), dropped, not a reason to refuse the genuine process.
  if (const auto it = table_.find(id);
      it != table_.end() && it->second.incarnation == m.header.incarnation) {
    ++forged_count_;
    return false;
  }
  // Judged before the content: a process of another run may well send a valid status.
  ++refused_count_;
  if (!refused(id, m.header.incarnation) && refusals_.size() <= kMaxRefusals) {
    if (refusals_.size() == kMaxRefusals) {
      spdlog::error("refused {} statuses of other run fingerprints; further ones are counted only",
                    kMaxRefusals);
      refusals_.push_back({-1, 0, 0});  // the marker: the table is full
      return false;
    }
    refusals_.push_back({id, m.header.incarnation, m.fingerprint});
    spdlog::error(
        "refused {} (sender {}, incarnation {:08x}): its run fingerprint {} is not this run's "
        "{} (another scenario, seed, rate, duration, noise, mode or time model); its samples "
        "are ignored",
        process_name(id), id, m.header.incarnation, fingerprint_hex(m.fingerprint),
        fingerprint_hex(options_.fingerprint));
  }
  return false;
}

void ProcessCore::guard(DdsBus& bus, std::function<void(const StatusMsg&)> on_foreign) {
  bus.set_membership(
      [this, on_foreign = std::move(on_foreign)](const StatusMsg& m) {
        if (admit_fingerprint(m)) return true;
        if (on_foreign) on_foreign(m);
        return false;
      },
      [this](std::int32_t sender, std::uint32_t incarnation) {
        return refused(sender, incarnation);
      });
}

bool ProcessCore::on_status(const StatusMsg& m, const std::function<CheckResult()>& validate) {
  if (!admit_fingerprint(m)) return false;
  const std::int32_t id = m.header.sender;
  if (!note(validate(), "status", id)) return false;
  if (!watched_.count(id)) return true;  // valid, but not a peer this process keeps
  PeerInfo& p = table_[id];
  const bool back = p.lost;
  p.state = m.state;
  p.incarnation = m.header.incarnation;
  p.tick = m.tick;
  p.last_seen = wall_seconds();
  if (back && m.state < kStateDone) {
    p.lost = false;
    spdlog::warn("{} back (incarnation {:08x}, tick {})", process_name(id), m.header.incarnation,
                 m.tick);
    if (options_.on_back) options_.on_back(id);
  }
  return true;
}

void ProcessCore::lose(std::int32_t id, const char* how) {
  auto it = table_.find(id);
  if (it == table_.end() || it->second.done() || it->second.lost) return;
  it->second.lost = true;
  ++it->second.losses;
  if (options_.expected_losses.count(id)) {
    spdlog::warn("{} lost ({}), as the fault schedule has it", process_name(id), how);
  } else {
    spdlog::error("{} lost ({})", process_name(id), how);
  }
  if (options_.on_lost) options_.on_lost(id);
}

void ProcessCore::on_bus_lost(const std::vector<std::int32_t>& ids) {
  const double now = wall_seconds();
  for (std::int32_t id : ids) {
    // The bus names the sender, not the writer: when a refused process of the same id leaves,
    // the loss may be its own. Then the peer is lost only if it stays silent.
    const bool ambiguous = std::any_of(refusals_.begin(), refusals_.end(),
                                       [&](const Refusal& r) { return r.sender == id; });
    if (ambiguous && known(id)) {
      suspects_.emplace(id, now);
    } else {
      lose(id, "liveliness");
    }
  }
  for (auto it = suspects_.begin(); it != suspects_.end();) {
    const PeerInfo* p = peer(it->first);
    if (p == nullptr || p->last_seen > it->second) {
      it = suspects_.erase(it);  // heard again: it was the other one
    } else if (now - it->second > kSuspectWindow) {
      lose(it->first, "liveliness, then silence");
      it = suspects_.erase(it);
    } else {
      ++it;
    }
  }
}

void ProcessCore::check_silence(const std::vector<std::int32_t>& ids, double now, double since,
                                double timeout) {
  for (std::int32_t id : ids) {
    if (!watched_.count(id)) continue;
    auto it = table_.find(id);
    if (it == table_.end()) {
      if (now - since <= timeout) continue;
      // Never heard of while the run went on: as lost as a process can be.
      it = table_.emplace(id, PeerInfo{}).first;
    } else if (now - it->second.last_seen <= timeout) {
      continue;
    }
    lose(id, "no heartbeat");
  }
}

const PeerInfo* ProcessCore::peer(std::int32_t id) const {
  const auto it = table_.find(id);
  return it == table_.end() || it->second.state < 0 ? nullptr : &it->second;
}

bool ProcessCore::done(std::int32_t id) const {
  const PeerInfo* p = peer(id);
  return p != nullptr && p->done();
}

bool ProcessCore::lost(std::int32_t id) const {
  const auto it = table_.find(id);
  return it != table_.end() && it->second.lost;
}

std::vector<std::int32_t> ProcessCore::unexpected_losses() const {
  std::vector<std::int32_t> v;
  for (const auto& [id, p] : table_) {
    if (p.losses > 0 && !options_.expected_losses.count(id)) v.push_back(id);
  }
  return v;
}

bool ProcessCore::refused(std::int32_t sender, std::uint32_t incarnation) const {
  if (refusals_.empty()) return false;
  return std::any_of(refusals_.begin(), refusals_.end(), [&](const Refusal& r) {
    return r.sender == sender && r.incarnation == incarnation;
  });
}

}  // namespace bpe::dds

#include "monitor_report.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "bpe/dds/fingerprint.hpp"
#include "bpe/report/report.hpp"

namespace bpe::monitor {
namespace {

std::string role_name(std::int32_t role) {
  switch (role) {
    case kRoleWorld:
      return "world";
    case kRoleAgent:
      return "agent";
    case kRoleLeader:
      return "leader";
    case kRoleMonitor:
      return "monitor";
    case kRoleEstimator:
      return "estimator";
    default:
      return "unknown";
  }
}

std::string state_name(std::int32_t state) {
  switch (state) {
    case kStateStarting:
      return "starting";
    case kStateRunning:
      return "running";
    case kStateDone:
      return "done";
    case kStateFailed:
      return "failed";
    default:
      return "unknown";
  }
}

/// Files number agents from 1; other processes by name.
nlohmann::json process_id(std::int32_t id) {
  if (id >= 0 && id < kWorldId) return id + 1;
  switch (id) {
    case kWorldId:
      return "world";
    case kMonitorId:
      return "monitor";
    case kEstimatorId:
      return "estimator";
    case kLauncherId:
      return "launcher";
    default:
      return id;
  }
}

nlohmann::json by_kind(const std::vector<std::uint64_t>& counts) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < counts.size() && k < static_cast<std::size_t>(kRejectKinds); ++k) {
    if (counts[k] > 0) j[to_string(static_cast<RejectKind>(k))] = counts[k];
  }
  return j;
}

}  // namespace

std::string rejected_text(const RunVerdict& v) {
  std::string out = std::to_string(v.rejected);
  std::string kinds;
  for (std::size_t k = 0;
       k < v.rejected_by_kind.size() && k < static_cast<std::size_t>(kRejectKinds); ++k) {
    if (v.rejected_by_kind[k] == 0) continue;
    if (!kinds.empty()) kinds += ", ";
    kinds += std::string(to_string(static_cast<RejectKind>(k))) + " " +
             std::to_string(v.rejected_by_kind[k]);
  }
  return kinds.empty() ? out : out + " (" + kinds + ")";
}

void write_outputs(const std::filesystem::path& out, const Scenario& s,
                   const dds::ProcessOptions& o, const std::vector<Row>& rows,
                   const RunSummary& summary, const PathRecord& trajectory,
                   const std::string& page_head) {
  report::ReportOptions ro;
  ro.producer = "bpe-monitor";
  report::RunInfo info;
  info.trajectory = &trajectory;
  info.mode = o.mode == dds::RunMode::kLockstep ? "lockstep" : "realtime";
  info.page_head = page_head;
  const report::ReportResult r = report::write_report(out.string(), s, rows, summary, info, ro);
  for (const std::string& w : r.warnings) spdlog::warn("{}", w);
}

void write_network_json(const std::filesystem::path& file, const Scenario& s,
                        const std::map<std::int32_t, StatusMsg>& last_status,
                        const std::set<std::int32_t>& lost, const Validator& monitor_validator,
                        const Validator* monitor_boundary, bool lockstep, const RunSummary& summary,
                        const RunVerdict& verdict) {
  nlohmann::json j;
  j["mode"] = lockstep ? "lockstep" : "realtime";
  j["rate_hz"] = s.rate_hz;
  std::uint64_t received = 0, delivered = 0, dropped = 0, rejected = 0, overruns = 0;
  nlohmann::json processes = nlohmann::json::array();
  for (const auto& [id, st] : last_status) {
    nlohmann::json p;
    p["id"] = process_id(id);
    p["role"] = role_name(st.role);
    p["state"] = state_name(st.state);
    p["lost"] = lost.count(id) > 0;
    p["tick"] = st.tick;
    p["overruns"] = st.overruns;
    p["rejected"] = st.rejected;
    p["rejected_by_kind"] = by_kind(st.rejected_by_kind);
    p["received"] = st.received;
    p["delivered"] = st.delivered;
    p["dropped"] = st.dropped;
    nlohmann::json links = nlohmann::json::array();
    for (const LinkStats& l : st.links) {
      nlohmann::json e;
      e["from"] = process_id(l.sender);
      e["to"] = process_id(id);
      e["received"] = l.received;
      e["delivered"] = l.delivered;
      e["dropped"] = l.dropped;
      e["rejected"] = l.rejected;
      e["delivery_ratio"] =
          l.received > 0 ? static_cast<double>(l.delivered) / static_cast<double>(l.received) : 0.0;
      const bool from_world = l.sender == kWorldId;
      const bool agents = l.sender >= 0 && l.sender < s.n() && id >= 0 && id < s.n();
      const LinkImpairment imp = from_world
                                     ? s.network.sensing
                                     : (agents ? s.network.link(l.sender, id) : s.network.neighbor);
      e["configured"] = {{"latency", imp.latency}, {"jitter", imp.jitter}, {"loss", imp.loss}};
      e["latency_s"] = {{"p50", l.latency_p50},
                        {"p90", l.latency_p90},
                        {"p99", l.latency_p99},
                        {"mean", l.latency_mean}};
      e["aoi_mean_s"] = l.aoi_mean;
      e["duplicates"] = l.duplicates;
      e["superseded"] = l.superseded;
      // Per fault window: the samples stamped inside it that the sender sent and that were
      // delivered (a partition shows 0 delivered across the cut).
      nlohmann::json windows = nlohmann::json::array();
      for (std::size_t f = 0; f < l.windows.size() && f < s.faults.size(); ++f) {
        const FaultSpec& fs = s.faults[f];
        windows.push_back({{"fault", f},
                           {"kind", to_string(fs.kind)},
                           {"from", fs.from},
                           {"until", std::min(fs.until, s.duration)},
                           {"sent", l.windows[f].sent},
                           {"delivered", l.windows[f].delivered}});
      }
      e["windows"] = std::move(windows);
      links.push_back(std::move(e));
    }
    p["links"] = std::move(links);
    processes.push_back(std::move(p));
    if (id != kMonitorId) {
      received += st.received;
      delivered += st.delivered;
      dropped += st.dropped;
      rejected += st.rejected;
      overruns += st.overruns;
    }
  }
  j["processes"] = std::move(processes);
  nlohmann::json faults = nlohmann::json::array();
  for (const FaultSpec& f : s.faults) {
    faults.push_back({{"kind", to_string(f.kind)},
                      {"label", f.label()},
                      {"from", f.from},
                      {"until", std::min(f.until, s.duration)},
                      {"emulated", f.emulated}});
  }
  j["faults"] = std::move(faults);
  nlohmann::json events = nlohmann::json::array();
  for (const ProcessEvent& e : summary.events) {
    events.push_back({{"agent", e.agent + 1}, {"event", e.lost ? "lost" : "back"}, {"t", e.t}});
  }
  j["process_events"] = std::move(events);
  nlohmann::json lost_list = nlohmann::json::array();
  for (std::int32_t id : lost) lost_list.push_back(process_id(id));
  j["lost"] = std::move(lost_list);
  std::vector<std::uint64_t> mk(monitor_validator.by_kind().begin(),
                                monitor_validator.by_kind().end());
  std::uint64_t monitor_rejected = monitor_validator.rejected();
  if (monitor_boundary != nullptr) {
    for (std::size_t k = 0; k < mk.size(); ++k) mk[k] += monitor_boundary->by_kind()[k];
    monitor_rejected += monitor_boundary->rejected();
  }
  j["monitor_rejected"] = monitor_rejected;
  j["monitor_rejected_by_kind"] = by_kind(mk);
  j["totals"] = {
      {"received", received},
      {"delivered", delivered},
      {"dropped", dropped},
      {"delivery_ratio",
       received > 0 ? static_cast<double>(delivered) / static_cast<double>(received) : 0.0},
      {"rejected", rejected + monitor_rejected},
      {"overruns", overruns}};
  // The verdict bpe-launch reads back (launcher/main.cpp).
  nlohmann::json refused = nlohmann::json::array();
  for (const dds::Refusal& r : verdict.refused) {
    char inc[16];
    std::snprintf(inc, sizeof inc, "%08x", r.incarnation);
    refused.push_back({{"id", process_id(r.sender)},
                       {"incarnation", inc},
                       {"fingerprint", dds::fingerprint_hex(r.fingerprint)}});
  }
  // The rows: how many the run has, how many were completed late with the newest estimates,
  // and the ticks without a row (and why).
  nlohmann::json missing = nlohmann::json::array();
  for (const MissingTicks& m : summary.missing) {
    missing.push_back({{"from", m.from}, {"to", m.to}, {"why", m.why}});
  }
  j["rows"] = {{"expected", verdict.expected_rows},
               {"recorded", verdict.rows},
               {"completed_late", summary.incomplete_rows},
               {"missing", summary.missing_rows},
               {"missing_ticks", std::move(missing)}};
  j["verdict"] = {{"complete", verdict.incomplete.empty()},
                  {"incomplete", verdict.incomplete},
                  {"fingerprint", dds::fingerprint_hex(verdict.fingerprint)},
                  {"refused", std::move(refused)},
                  {"refused_statuses", verdict.refused_count},
                  {"rejected", verdict.rejected},
                  {"rejected_by_kind", by_kind(verdict.rejected_by_kind)},
                  {"rejected_text", rejected_text(verdict)}};
  std::ofstream f(file);
  if (!f) throw std::runtime_error("cannot write " + file.string());
  f << j.dump(2) << "\n";
}

}  // namespace bpe::monitor

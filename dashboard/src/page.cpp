#include "bpe/dashboard/page.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace bpe::dashboard {

namespace {

/// A value of the page's curves and positions, to kPageDigits significant digits (null if not
/// finite): what a curve or a vehicle on screen can show. The JSON of a run's page is then about
/// half as long as with a double's 17 digits; the run's CSV files keep every digit.
nlohmann::json number(double x) {
  if (!std::isfinite(x)) return nullptr;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", kPageDigits, x);
  return std::strtod(buf, nullptr);
}

std::string_view asset_bytes(std::string_view path) {
  for (const Asset& a : assets()) {
    if (a.path == path) return a.bytes;
  }
  throw std::logic_error("no built-in asset " + std::string(path));
}

// "</script" inside an inlined script or JSON would end its <script> element.
std::string script_safe(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '<' && k + 1 < text.size() && text[k + 1] == '/') {
      out += "<\\/";
      ++k;
    } else {
      out += text[k];
    }
  }
  return out;
}

std::string replace_marker(std::string page, const std::string& marker, const std::string& with) {
  const std::size_t at = page.find(marker);
  if (at == std::string::npos) throw std::logic_error("page template without " + marker);
  page.replace(at, marker.size(), with);
  return page;
}

const char* const kScriptsMarker = "<!--BPE:SCRIPTS-->";

/// A script's file name (/assets/three.min.js: three.min.js).
std::string script_name(const Asset& a) {
  return std::string(a.path.substr(a.path.rfind('/') + 1));
}

}  // namespace

RunStore::RunStore(const Scenario& s, nlohmann::json settings) : n_(s.n()), d_(s.d) {
  nlohmann::json st = {
      {"scenario", s.name},
      {"seed", s.seed},
      {"rate_hz", s.rate_hz},
      {"duration", s.duration},
      {"noise", s.noise_on},
      {"observer", s.observer == ObserverKind::kCentralized ? "centralized" : "decentralized"},
      {"motion", s.motion == MotionKind::kControlled ? "controlled" : "prescribed"},
      {"time_model", s.time_model == TimeModel::kContinuous ? "continuous" : "sampled"}};
  if (settings.is_object()) st.update(settings);
  nlohmann::json edges = nlohmann::json::array(), pe = nlohmann::json::array(),
                 level = nlohmann::json::array();
  const std::vector<bool> flags = s.pe_flags();
  for (int k = 0; k < s.graph.num_edges(); ++k) {
    edges.push_back(nlohmann::json::array({s.graph.edge(k).i, s.graph.edge(k).j}));
    pe.push_back(static_cast<bool>(flags[static_cast<std::size_t>(k)]));
    level.push_back(static_cast<std::size_t>(k) < s.analysis.pe_level.size()
                        ? number(s.analysis.pe_level[static_cast<std::size_t>(k)])
                        : nlohmann::json(nullptr));
  }
  nlohmann::json faults = nlohmann::json::array();
  for (const FaultSpec& f : s.faults) {
    faults.push_back({{"kind", to_string(f.kind)},
                      {"label", f.label()},
                      {"from", f.from},
                      {"until", std::min(f.until, s.duration)}});
  }
  static_ = {{"settings", st},
             {"n", n_},
             {"d", d_},
             {"leader", s.leader},
             {"edges", edges},
             {"pe", pe},
             {"pe_level_load", level},
             {"bpe_level_load", number(s.analysis.bpe_level)},
             {"pe_threshold", kDefaultPeThreshold},
             {"faults", faults}};
}

void RunStore::add_row(const Row& r) {
  std::lock_guard lock(mu_);
  t_.push_back(r.t);
  err_p_.push_back(r.err_p);
  err_v_.push_back(r.err_v);
  track_p_.push_back(r.track_p);
  track_v_.push_back(r.track_v);
  if (n_ <= kMaxAgentCurves) agent_err_p_.push_back(r.err_p_i);
  ++version_;
}

void RunStore::add_positions(double t, const Vec& p, const Vec& p_hat, const Vec& p_star) {
  std::lock_guard lock(mu_);
  pos_t_.push_back(t);
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(3 * p.size()));
  for (const Vec* x : {&p, &p_hat, &p_star}) v.insert(v.end(), x->data(), x->data() + x->size());
  pos_.push_back(std::move(v));
  ++version_;
}

void RunStore::set_head(nlohmann::json head) {
  std::lock_guard lock(mu_);
  nlohmann::json progress = head_.value("progress", nlohmann::json::object());
  head_ = std::move(head);
  if (!head_.contains("progress")) head_["progress"] = progress;
  ++version_;
}

void RunStore::set_progress(double t, bool finished, const std::string& outputs) {
  std::lock_guard lock(mu_);
  head_["progress"] = {{"t", t}, {"finished", finished}, {"outputs", outputs}};
  ++version_;
}

std::uint64_t RunStore::version() const {
  std::lock_guard lock(mu_);
  return version_;
}

nlohmann::json RunStore::since(Cursor& c) const {
  std::lock_guard lock(mu_);
  nlohmann::json j = static_;
  const std::size_t r0 = std::min(c.rows, t_.size());
  auto tail = [&](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t k = r0; k < v.size(); ++k) a.push_back(number(v[k]));
    return a;
  };
  nlohmann::json agents = nlohmann::json::array();
  for (std::size_t k = r0; k < agent_err_p_.size(); ++k) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : agent_err_p_[k]) a.push_back(number(x));
    agents.push_back(std::move(a));
  }
  j["series"] = {{"from", r0},
                 {"t", tail(t_)},
                 {"err_p", tail(err_p_)},
                 {"err_v", tail(err_v_)},
                 {"track_p", tail(track_p_)},
                 {"track_v", tail(track_v_)},
                 {"agents", agents}};
  c.rows = t_.size();
  const std::size_t p0 = std::min(c.positions, pos_t_.size());
  nlohmann::json pt = nlohmann::json::array(), ps = nlohmann::json::array();
  for (std::size_t k = p0; k < pos_t_.size(); ++k) {
    pt.push_back(number(pos_t_[k]));
    nlohmann::json a = nlohmann::json::array();
    for (double x : pos_[k]) a.push_back(number(x));
    ps.push_back(std::move(a));
  }
  j["positions"] = {{"from", p0}, {"t", pt}, {"s", ps}};
  c.positions = pos_t_.size();
  j["head"] = head_;
  return j;
}

nlohmann::json head_json(const std::map<std::int32_t, StatusMsg>& last_status,
                         const std::set<std::int32_t>& lost_now,
                         const std::map<std::int32_t, int>& losses,
                         const std::vector<std::uint64_t>& rejected_by_kind) {
  auto name = [](std::int32_t id) -> nlohmann::json {
    if (id >= 0 && id < kWorldId) return id + 1;
    if (id == kWorldId) return "world";
    if (id == kMonitorId) return "monitor";
    if (id == kEstimatorId) return "estimator";
    return id;
  };
  static const char* const roles[] = {"world", "agent", "leader", "monitor", "estimator"};
  static const char* const states[] = {"starting", "running", "done", "failed"};
  nlohmann::json links = nlohmann::json::array(), procs = nlohmann::json::array();
  std::vector<std::uint64_t> kinds = rejected_by_kind;
  for (const auto& [id, st] : last_status) {
    for (const LinkStats& l : st.links) {
      links.push_back({{"to", name(id)},
                       {"from", name(l.sender)},
                       {"to_id", id},
                       {"from_id", l.sender},
                       {"received", l.received},
                       {"delivered", l.delivered},
                       {"dropped", l.dropped},
                       {"rejected", l.rejected},
                       {"latency_p50", number(l.latency_p50)},
                       {"latency_p99", number(l.latency_p99)},
                       {"aoi_mean", number(l.aoi_mean)}});
    }
    for (std::size_t k = 0; k < st.rejected_by_kind.size(); ++k) {
      if (k >= kinds.size()) kinds.resize(k + 1, 0);
      kinds[k] += st.rejected_by_kind[k];
    }
    const auto l = losses.find(id);
    procs.push_back({{"id", name(id)},
                     {"role", st.role >= 0 && st.role < 5 ? roles[st.role] : "unknown"},
                     {"state", st.state >= 0 && st.state < 4 ? states[st.state] : "unknown"},
                     {"tick", st.tick},
                     {"overruns", st.overruns},
                     {"lost", lost_now.count(id) > 0},
                     {"losses", l == losses.end() ? 0 : l->second},
                     {"incarnation", st.header.incarnation}});
  }
  nlohmann::json rejects = nlohmann::json::object();
  for (std::size_t k = 0; k < kinds.size() && k < static_cast<std::size_t>(kRejectKinds); ++k) {
    if (kinds[k] > 0) rejects[to_string(static_cast<RejectKind>(k))] = kinds[k];
  }
  return {{"links", links}, {"processes", procs}, {"rejects", rejects}};
}

std::string live_page() {
  std::string scripts;
  for (const Asset& a : assets()) {
    if (a.path.ends_with(".js"))
      scripts += "<script src=\"" + std::string(a.path) + "\"></script>\n";
  }
  return replace_marker(std::string(asset_bytes("/")), kScriptsMarker, scripts);
}

std::string static_page(const nlohmann::json& data, const std::string& scripts_url) {
  std::string scripts = "<script>window.BPE_DATA = " + script_safe(data.dump()) + ";</script>\n";
  for (const Asset& a : assets()) {
    if (!a.path.ends_with(".js")) continue;
    if (scripts_url.empty()) {
      scripts += "<script>\n" + script_safe(a.bytes) + "\n</script>\n";
    } else {
      scripts += "<script src=\"" + scripts_url + "/" + script_name(a) + "\"></script>\n";
    }
  }
  return replace_marker(std::string(asset_bytes("/")), kScriptsMarker, scripts);
}

void write_page_scripts(const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const Asset& a : assets()) {
    if (!a.path.ends_with(".js")) continue;
    const std::string path = dir + "/" + script_name(a);
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(a.bytes.data(), static_cast<std::streamsize>(a.bytes.size()));
    if (!f.flush()) throw std::runtime_error("cannot write " + path);
  }
}

void write_formation_html(const std::string& path, const Scenario& s, const std::vector<Row>& rows,
                          const PathRecord& trajectory, const RunSummary& summary,
                          nlohmann::json settings, const nlohmann::json& head,
                          const std::string& scripts_url) {
  RunStore store(s, std::move(settings));
  const std::size_t stride =
      std::max<std::size_t>(1, (rows.size() + kSeriesPoints - 1) / kSeriesPoints);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (k % stride == 0 || k + 1 == rows.size()) store.add_row(rows[k]);
  }
  // Every q-th sampled instant and the last, q the smallest that keeps at most about
  // kPagePositions positions.
  const std::size_t instants = trajectory.t.size();
  const std::size_t per = static_cast<std::size_t>(std::max(s.n(), 1));
  const std::size_t q =
      std::max<std::size_t>(1, (instants * per + kPagePositions - 1) / kPagePositions);
  for (std::size_t k = 0; k < instants; ++k) {
    if (k % q != 0 && k + 1 != instants) continue;
    store.add_positions(trajectory.t[k], trajectory.p[k], trajectory.p_hat[k],
                        trajectory.p_star[k]);
  }
  nlohmann::json h = head.is_object() ? head : nlohmann::json::object();
  nlohmann::json events = nlohmann::json::array();
  for (const ProcessEvent& e : summary.events) {
    events.push_back({{"agent", e.agent + 1}, {"event", e.lost ? "lost" : "back"}, {"t", e.t}});
  }
  h["events"] = events;
  h["warnings"] = summary.warnings;
  store.set_head(std::move(h));
  store.set_progress(rows.empty() ? 0.0 : rows.back().t, true, ".");
  const std::string text = static_page(store.full(), scripts_url);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

}  // namespace bpe::dashboard

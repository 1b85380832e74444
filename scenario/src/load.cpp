// YAML scenario files -> validated, resolved Scenario. Every problem found in a file is reported as
// a ScenarioError at the line of the offending node (yaml-cpp marks are 0-based; we report
// 1-based).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "bpe/core/excitation.hpp"
#include "bpe/scenario/analysis_cache.hpp"
#include "bpe/scenario/scenario.hpp"
#include "bpe/scenario/yaml_reader.hpp"

namespace bpe {

namespace {

using yaml::Entry;
using yaml::join;
using yaml::line_of;
using yaml::MapView;
using yaml::Reader;
using yaml::shown;

[[noreturn]] void throw_scenario_error(const std::string& file, int line, const std::string& what) {
  throw ScenarioError(file, line, what);
}

std::string edge_name(int i, int j) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "(" + std::string.
  std::string out = "(";
  out += std::to_string(i + 1);
  out += ", ";
  out += std::to_string(j + 1);
  out += ")";
  return out;
}

// ---------------------------------------------------------------------------------------------

/// Agent ids are 1..n in files; returns the 0-based index.
int agent_index(const Reader& r, const YAML::Node& node, const std::string& path, int fallback,
                int n) {
  const long long id = r.integer(node, path, fallback);
  if (id < 1 || id > n) {
    r.fail(line_of(node) > 0 ? line_of(node) : fallback,
           path + " names agent " + std::to_string(id) + ", but the agents are 1.." +
               std::to_string(n));
  }
  return static_cast<int>(id - 1);
}

/// [i, j] with i, j agent ids; returns 0-based.
Edge agent_pair(const Reader& r, const YAML::Node& node, const std::string& path, int fallback,
                int n) {
  const int line = line_of(node) > 0 ? line_of(node) : fallback;
  if (!node.IsSequence() || node.size() != 2) {
    r.fail(line, path + " must be a pair of agent ids [i, j], got " + shown(node));
  }
  return {agent_index(r, node[0], path + "[0]", line, n),
          agent_index(r, node[1], path + "[1]", line, n)};
}

Vec unit_axis(int d, int c) {
  Vec e = Vec::Zero(d);
  e(c) = 1.0;
  return e;
}

TrajectoryTerm parse_term(const Reader& r, const YAML::Node& node, const std::string& path,
                          int fallback, int d) {
  const int line = line_of(node) > 0 ? line_of(node) : fallback;
  if (!node.IsMap() || node.size() != 1) {
    r.fail(line, path + " must be a map with one key: constant, sinusoid, circle or polynomial");
  }
  const MapView term(r, node, path, {"constant", "sinusoid", "circle", "polynomial"});
  TrajectoryTerm t;
  if (const Entry* e = term.find("constant")) {
    t.kind = TrajectoryTerm::Kind::kConstant;
    t.value = r.vector(*e, d);
  } else if (const Entry* e = term.find("sinusoid")) {
    const MapView m = r.map(*e, {"amplitude", "omega", "phase"});
    t.kind = TrajectoryTerm::Kind::kSinusoid;
    t.amplitude = r.vector(m.require("amplitude"), d);
    t.omega = r.number(m.require("omega"));
    if (const Entry* ph = m.find("phase")) t.phase = r.number(*ph);
  } else if (const Entry* e = term.find("circle")) {
    const MapView m = r.map(*e, {"center", "radius", "omega", "phase", "axis1", "axis2"});
    t.kind = TrajectoryTerm::Kind::kCircle;
    t.center = r.vector(m.require("center"), d);
    t.radius = r.positive(m.require("radius"));
    t.omega = r.number(m.require("omega"));
    if (const Entry* ph = m.find("phase")) t.phase = r.number(*ph);
    t.axis1 = unit_axis(d, 0);
    t.axis2 = unit_axis(d, 1);
    const Entry* a1 = m.find("axis1");
    const Entry* a2 = m.find("axis2");
    if (a1 != nullptr) t.axis1 = r.vector(*a1, d);
    if (a2 != nullptr) t.axis2 = r.vector(*a2, d);
    constexpr double kOrthonormalTolerance = 1e-9;
    const bool orthonormal = std::abs(t.axis1.norm() - 1.0) < kOrthonormalTolerance &&
                             std::abs(t.axis2.norm() - 1.0) < kOrthonormalTolerance &&
                             std::abs(t.axis1.dot(t.axis2)) < kOrthonormalTolerance;
    if (!orthonormal) {
      r.fail(a2 != nullptr ? a2->line() : (a1 != nullptr ? a1->line() : e->line()),
             e->path + ": axis1 and axis2 must be orthonormal (unit length, perpendicular)");
    }
  } else {
    const Entry& poly = term.require("polynomial");
    const YAML::Node& coeffs = r.sequence(poly);
    if (coeffs.size() == 0) r.fail(poly, poly.path + " needs at least one coefficient vector");
    t.kind = TrajectoryTerm::Kind::kPolynomial;
    for (std::size_t k = 0; k < coeffs.size(); ++k) {
      t.coeffs.push_back(
          r.vector(coeffs[k], poly.path + "[" + std::to_string(k) + "]", poly.line(), d));
    }
  }
  return t;
}

Trajectory parse_trajectory(const Reader& r, const Entry& e, int d) {
  const YAML::Node& seq = r.sequence(e);
  if (seq.size() == 0) r.fail(e, e.path + " needs at least one term");
  std::vector<TrajectoryTerm> terms;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    terms.push_back(parse_term(r, seq[k], e.path + "[" + std::to_string(k) + "]", e.line(), d));
  }
  return Trajectory(d, std::move(terms));
}

/// Reads {p, v} into (p, v), each defaulting to zero unless `p_required`.
void parse_state(const Reader& r, const Entry& e, int d, bool p_required, Vec& p, Vec& v) {
  const MapView m = r.map(e, {"p", "v"});
  p = Vec::Zero(d);
  v = Vec::Zero(d);
  if (p_required) {
    p = r.vector(m.require("p"), d);
  } else if (const Entry* pe = m.find("p")) {
    p = r.vector(*pe, d);
  }
  if (const Entry* ve = m.find("v")) v = r.vector(*ve, d);
}

RiccatiGains parse_riccati(const Reader& r, const Entry& e, RiccatiGains g) {
  const MapView m = r.map(e, {"kappa", "M0", "Q", "S"});
  if (const Entry* k = m.find("kappa")) {
    g.kappa = r.number(*k);
    // thm:centralize and lem:estimator_ij ask for kappa >= 1/2.
    if (g.kappa < 0.5) {
      r.fail(*k, k->path + " must be >= 0.5 (kappa >= 1/2 in thm:centralize), got " +
                     k->value.Scalar());
    }
  }
  if (const Entry* x = m.find("M0")) g.m0 = r.positive(*x);
  if (const Entry* x = m.find("Q")) g.q = r.positive(*x);
  if (const Entry* x = m.find("S")) g.s = r.positive(*x);
  return g;
}

LinkImpairment parse_impairment(const Reader& r, const MapView& m, LinkImpairment li) {
  if (const Entry* x = m.find("latency")) li.latency = r.non_negative(*x);
  if (const Entry* x = m.find("jitter")) li.jitter = r.non_negative(*x);
  if (const Entry* x = m.find("loss")) li.loss = r.probability(*x);
  return li;
}

/// Agents (as 1-based ids) not reachable from agent 0 over the edges.
std::vector<std::string> unreachable_agents(int n, const std::vector<Edge>& edges) {
  std::vector<int> parent(n);
  for (int a = 0; a < n; ++a) parent[a] = a;
  const auto root = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const Edge& e : edges) parent[root(e.i)] = root(e.j);
  std::vector<std::string> out;
  for (int a = 1; a < n; ++a) {
    if (root(a) != root(0)) out.push_back(std::to_string(a + 1));
  }
  return out;
}

// --- faults: --------------------------------------------------------------------------------

constexpr FaultKind kFaultKinds[] = {
    FaultKind::kLoss,      FaultKind::kBurstLoss, FaultKind::kDelay,     FaultKind::kDuplicate,
    FaultKind::kReorder,   FaultKind::kBandwidth, FaultKind::kPartition, FaultKind::kSensingOutage,
    FaultKind::kFixOutage, FaultKind::kCrash,     FaultKind::kPause,     FaultKind::kClock};

std::string fault_kind_names() {
  std::vector<std::string> names;
  for (const FaultKind k : kFaultKinds) names.emplace_back(to_string(k));
  return join(names, ", ");
}

std::string seconds(double x) {
  std::ostringstream os;
  os << x << " s";
  return os.str();
}

/// The keys an entry of the given kind may have (kind, its window unless a crash, its fields).
MapView fault_map(const Reader& r, const YAML::Node& node, const std::string& path,
                  const std::string& where, FaultKind kind) {
  switch (kind) {
    case FaultKind::kLoss:
    case FaultKind::kDuplicate:
      return MapView(r, node, path, {"kind", "from", "until", "links", "p"}, where);
    case FaultKind::kBurstLoss:
      return MapView(r, node, path,
                     {"kind", "from", "until", "links", "p_enter", "p_leave", "p_bad", "p_good"},
                     where);
    case FaultKind::kDelay:
      return MapView(r, node, path, {"kind", "from", "until", "links", "latency", "jitter"}, where);
    case FaultKind::kReorder:
      return MapView(r, node, path, {"kind", "from", "until", "links", "p", "extra"}, where);
    case FaultKind::kBandwidth:
      return MapView(r, node, path, {"kind", "from", "until", "links", "rate"}, where);
    case FaultKind::kPartition:
      return MapView(r, node, path, {"kind", "from", "until", "groups"}, where);
    case FaultKind::kSensingOutage:
      return MapView(r, node, path, {"kind", "from", "until", "agents"}, where);
    case FaultKind::kFixOutage:
      return MapView(r, node, path, {"kind", "from", "until"}, where);
    case FaultKind::kCrash:
      return MapView(r, node, path, {"kind", "agent", "at", "restart"}, where);
    case FaultKind::kPause:
      return MapView(r, node, path, {"kind", "from", "until", "agent"}, where);
    case FaultKind::kClock:
      return MapView(r, node, path, {"kind", "from", "until", "agent", "offset", "drift_ppm"},
                     where);
  }
  r.fail(node, path + ": unhandled fault kind");
}

/// from (default 0) and until (default +inf) inside the run [0, duration].
void parse_window(const Reader& r, const MapView& m, double duration, FaultSpec& f) {
  f.from = 0.0;
  f.until = std::numeric_limits<double>::infinity();
  if (const Entry* e = m.find("from")) {
    f.from = r.non_negative(*e);
    if (f.from >= duration) {
      r.fail(*e, e->path + " must be before the end of the run (duration " + seconds(duration) +
                     "), got " + e->value.Scalar());
    }
  }
  if (const Entry* e = m.find("until")) {
    f.until = r.number(*e);
    if (!(f.until > f.from)) {
      r.fail(*e,
             e->path + " must be after from (" + seconds(f.from) + "), got " + e->value.Scalar());
    }
    if (f.until > duration) {
      r.fail(*e, e->path + " must not be after the end of the run (duration " + seconds(duration) +
                     "), got " + e->value.Scalar());
    }
  }
}

/// links: all (the default) or a list of directed [from, to] pairs, each along an edge.
void parse_links(const Reader& r, const MapView& m, const Graph& graph, FaultSpec& f) {
  f.all_links = true;
  const Entry* e = m.find("links");
  if (e == nullptr || (e->value.IsScalar() && e->value.Scalar() == "all")) return;
  if (!e->value.IsSequence()) {
    r.fail(*e,
           e->path + " must be 'all' or a list of links [[from, to], ...], got " + shown(e->value));
  }
  if (e->value.size() == 0) {
    r.fail(*e, e->path + " must list at least one link [from, to] (or be 'all')");
  }
  f.all_links = false;
  for (std::size_t q = 0; q < e->value.size(); ++q) {
    const YAML::Node& item = e->value[q];
    const std::string where = e->path + "[" + std::to_string(q) + "]";
    const Edge link = agent_pair(r, item, where, e->line(), graph.num_agents());
    const int line = line_of(item) > 0 ? line_of(item) : e->line();
    if (graph.find_edge(link.i, link.j) < 0) {
      r.fail(line, where + ": agents " + std::to_string(link.i + 1) + " and " +
                       std::to_string(link.j + 1) + " are not neighbours (no edge joins them)");
    }
    const std::pair<int, int> directed{link.i, link.j};
    if (std::find(f.links.begin(), f.links.end(), directed) != f.links.end()) {
      r.fail(line, where + ": the link " + std::to_string(link.i + 1) + " -> " +
                       std::to_string(link.j + 1) + " is listed twice");
    }
    f.links.push_back(directed);
  }
}

/// A non-empty list of distinct agent ids (0-based out).
std::vector<int> parse_agent_list(const Reader& r, const Entry& e, int n) {
  const YAML::Node& seq = r.sequence(e);
  if (seq.size() == 0) r.fail(e, e.path + " must list at least one agent");
  std::vector<int> out;
  for (std::size_t q = 0; q < seq.size(); ++q) {
    const std::string where = e.path + "[" + std::to_string(q) + "]";
    const int a = agent_index(r, seq[q], where, e.line(), n);
    if (std::find(out.begin(), out.end(), a) != out.end()) {
      r.fail(line_of(seq[q]) > 0 ? line_of(seq[q]) : e.line(),
             where + ": agent " + std::to_string(a + 1) + " is listed twice");
    }
    out.push_back(a);
  }
  return out;
}

/// groups: at least 2 non-empty lists of agent ids; every agent in exactly one.
std::vector<std::vector<int>> parse_groups(const Reader& r, const Entry& e, int n) {
  const YAML::Node& seq = r.sequence(e);
  if (seq.size() < 2) {
    r.fail(e, e.path + " must list at least 2 groups, got " + std::to_string(seq.size()));
  }
  std::vector<std::vector<int>> groups;
  std::vector<int> group_of(n, -1);
  for (std::size_t g = 0; g < seq.size(); ++g) {
    const YAML::Node& item = seq[g];
    const std::string where = e.path + "[" + std::to_string(g) + "]";
    const int line = line_of(item) > 0 ? line_of(item) : e.line();
    if (!item.IsSequence()) {
      r.fail(line, where + " must be a list of agent ids, got " + shown(item));
    }
    if (item.size() == 0) r.fail(line, where + " is an empty group");
    std::vector<int> group;
    for (std::size_t q = 0; q < item.size(); ++q) {
      const std::string at = where + "[" + std::to_string(q) + "]";
      const int a = agent_index(r, item[q], at, line, n);
      const int item_line = line_of(item[q]) > 0 ? line_of(item[q]) : line;
      if (group_of[a] == static_cast<int>(g)) {
        r.fail(item_line, at + ": agent " + std::to_string(a + 1) + " is listed twice in " + where);
      }
      if (group_of[a] >= 0) {
        r.fail(item_line, at + ": agent " + std::to_string(a + 1) + " is already in " + e.path +
                              "[" + std::to_string(group_of[a]) +
                              "] (every agent must be in exactly one group)");
      }
      group_of[a] = static_cast<int>(g);
      group.push_back(a);
    }
    groups.push_back(std::move(group));
  }
  std::vector<std::string> missing;
  for (int a = 0; a < n; ++a) {
    if (group_of[a] < 0) missing.push_back(std::to_string(a + 1));
  }
  if (!missing.empty()) {
    r.fail(e, e.path + " leaves out agent(s) " + join(missing, ", ") +
                  " (every agent must be in exactly one group)");
  }
  return groups;
}

FaultSpec parse_fault(const Reader& r, const YAML::Node& item, const std::string& path,
                      int fallback_line, const Scenario& s) {
  const int n = s.n();
  const int line = line_of(item) > 0 ? line_of(item) : fallback_line;
  if (!item.IsMap()) r.fail(line, path + " must be a map with a 'kind', got " + shown(item));
  // The kind decides which keys the entry may have.
  auto kind_it = item.begin();
  while (kind_it != item.end() &&
         !(kind_it->first.IsScalar() && kind_it->first.Scalar() == "kind")) {
    ++kind_it;
  }
  if (kind_it == item.end()) {
    r.fail(line,
           "missing required key 'kind' in " + path + "; allowed kinds: " + fault_kind_names());
  }
  const Entry kind_e{"kind", kind_it->first, kind_it->second, path + ".kind"};
  const YAML::Node& kind_value = kind_e.value;
  const FaultKind* const kind = std::find_if(
      std::begin(kFaultKinds), std::end(kFaultKinds),
      [&](FaultKind k) { return kind_value.IsScalar() && kind_value.Scalar() == to_string(k); });
  if (kind == std::end(kFaultKinds)) {
    r.fail(kind_e,
           kind_e.path + " must be one of " + fault_kind_names() + "; got " + shown(kind_value));
  }
  FaultSpec f;
  f.kind = *kind;
  f.line = line;
  const MapView m =
      fault_map(r, item, path, path + " (kind " + std::string(to_string(f.kind)) + ")", f.kind);
  const double duration = s.duration;
  if (f.kind != FaultKind::kCrash) parse_window(r, m, duration, f);
  switch (f.kind) {
    case FaultKind::kLoss:
    case FaultKind::kDuplicate:
      parse_links(r, m, s.graph, f);
      f.p = r.probability(m.require("p"));
      break;
    case FaultKind::kBurstLoss: {
      parse_links(r, m, s.graph, f);
      f.p_enter = r.probability(m.require("p_enter"));
      const Entry& leave = m.require("p_leave");
      f.p_leave = r.probability(leave);
      if (!(f.p_leave > 0.0)) {
        r.fail(leave, leave.path + " must be > 0 (a burst lasts 1/p_leave samples on average), " +
                          "got " + leave.value.Scalar());
      }
      f.p_bad = r.probability(m.require("p_bad"));
      f.p_good = 0.0;
      if (const Entry* x = m.find("p_good")) f.p_good = r.probability(*x);
      break;
    }
    case FaultKind::kDelay:
      parse_links(r, m, s.graph, f);
      f.latency = r.non_negative(m.require("latency"));
      if (const Entry* x = m.find("jitter")) f.jitter = r.non_negative(*x);
      break;
    case FaultKind::kReorder:
      parse_links(r, m, s.graph, f);
      f.p = r.probability(m.require("p"));
      f.extra = r.positive(m.require("extra"));
      break;
    case FaultKind::kBandwidth:
      parse_links(r, m, s.graph, f);
      f.rate = r.positive(m.require("rate"));
      break;
    case FaultKind::kPartition:
      f.groups = parse_groups(r, m.require("groups"), n);
      break;
    case FaultKind::kSensingOutage:
      f.agents = parse_agent_list(r, m.require("agents"), n);
      break;
    case FaultKind::kFixOutage:
      break;
    case FaultKind::kCrash: {
      const Entry& agent = m.require("agent");
      f.agent = agent_index(r, agent.value, agent.path, agent.line(), n);
      const Entry& at = m.require("at");
      f.from = r.non_negative(at);
      if (f.from >= duration) {
        r.fail(at, at.path + " must be before the end of the run (duration " + seconds(duration) +
                       "), got " + at.value.Scalar());
      }
      f.until = std::numeric_limits<double>::infinity();
      if (const Entry* x = m.find("restart")) {
        f.restart = true;
        f.until = r.number(*x);
        if (!(f.until > f.from)) {
          r.fail(*x,
                 x->path + " must be after at (" + seconds(f.from) + "), got " + x->value.Scalar());
        }
        if (f.until >= duration) {
          r.fail(*x, x->path + " must be before the end of the run (duration " + seconds(duration) +
                         "), got " + x->value.Scalar());
        }
      }
      break;
    }
    case FaultKind::kPause:
    case FaultKind::kClock: {
      const Entry& agent = m.require("agent");
      f.agent = agent_index(r, agent.value, agent.path, agent.line(), n);
      if (f.kind == FaultKind::kPause) break;
      if (const Entry* x = m.find("offset")) f.offset = r.number(*x);
      if (const Entry* x = m.find("drift_ppm")) {
        f.drift_ppm = r.number(*x);
        constexpr double kStoppedClockPpm = -1e6;  // the clock would stand still
        if (!(f.drift_ppm > kStoppedClockPpm)) {
          r.fail(*x, x->path + " must be > -1000000 (the clock would stop or run backwards), got " +
                         x->value.Scalar());
        }
      }
      break;
    }
  }
  return f;
}

std::string window_text(const FaultSpec& f) {
  std::ostringstream os;
  os << "[" << f.from << ", ";
  if (std::isinf(f.until)) {
    os << "end";
  } else {
    os << f.until;
  }
  os << ")";
  return os.str();
}

/// The `faults:` list; needs the graph and the duration of `s`.
std::vector<FaultSpec> parse_faults(const Reader& r, const Entry& e, const Scenario& s) {
  const YAML::Node& seq = r.sequence(e);
  if (seq.size() > static_cast<std::size_t>(kMaxFaults)) {
    r.fail(e, e.path + " lists " + std::to_string(seq.size()) + " faults; at most " +
                  std::to_string(kMaxFaults) + " are supported");
  }
  std::vector<FaultSpec> faults;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const std::string where = e.path + "[" + std::to_string(k) + "]";
    FaultSpec f = parse_fault(r, seq[k], where, e.line(), s);
    // One agent's process cannot be crashed or paused twice at once.
    if (f.process_fault()) {
      for (const FaultSpec& g : faults) {
        if (!g.process_fault() || g.agent != f.agent) continue;
        if (f.from < g.until && g.from < f.until) {
          r.fail(f.line, where + ": the " + to_string(f.kind) + " of agent " +
                             std::to_string(f.agent + 1) + " over " + window_text(f) +
                             " overlaps the " + to_string(g.kind) + " of agent " +
                             std::to_string(g.agent + 1) + " over " + window_text(g) + " at line " +
                             std::to_string(g.line));
        }
      }
    }
    faults.push_back(std::move(f));
  }
  return faults;
}

Scenario parse_root(const Reader& r, const YAML::Node& root, const std::string& path,
                    const LoadOptions& options) {
  Scenario s;
  s.source_path = path;
  if (!root.IsMap()) r.fail(root, "a scenario must be a map of keys, got " + shown(root));
  const MapView top(
      r, root, "",
      {"name", "description", "dimension", "agents", "edges", "leader", "pe_edges", "motion",
       "observer", "controller", "sensing", "network", "faults", "time_model", "duration", "seed"});

  // name defaults to the file's stem.
  if (const Entry* e = top.find("name")) {
    s.name = r.string(*e);
  } else {
    const std::size_t slash = path.find_last_of('/');
    std::string stem = slash == std::string::npos ? path : path.substr(slash + 1);
    const std::size_t dot = stem.rfind('.');
    if (dot != std::string::npos && dot > 0) stem.resize(dot);
    s.name = stem;
  }
  if (const Entry* e = top.find("description")) s.description = r.string(*e);
  if (const Entry* e = top.find("dimension")) {
    const long long d = r.integer(*e);
    if (d != 2 && d != 3) r.fail(*e, "dimension must be 2 or 3, got " + e->value.Scalar());
    s.d = static_cast<int>(d);
  }
  const int d = s.d;
  if (const Entry* e = top.find("motion")) {
    s.motion = r.choice(*e, {"controlled", "prescribed"}) == "controlled" ? MotionKind::kControlled
                                                                          : MotionKind::kPrescribed;
  }
  const bool controlled = s.motion == MotionKind::kControlled;

  // agents
  const Entry& agents_e = top.require("agents");
  const YAML::Node& agents = r.sequence(agents_e);
  const int n = static_cast<int>(agents.size());
  if (n < 2) r.fail(agents_e, "agents must list at least 2 agents, got " + std::to_string(n));
  if (n > options.max_agents) {
    r.fail(agents_e, "agents lists " + std::to_string(n) + " agents; at most " +
                         std::to_string(options.max_agents) + " are supported" +
                         (options.max_agents < kMaxAgentsInProcess
                              ? " in a run over DDS (the topics' bounds); bpe-sim runs up to " +
                                    std::to_string(kMaxAgentsInProcess) + " in one process"
                              : ""));
  }
  s.agents.resize(n);
  std::vector<int> id_line(n, 0);
  for (int k = 0; k < n; ++k) {
    const std::string where = "agents[" + std::to_string(k) + "]";
    const Entry item{where, YAML::Node(), agents[k], where};
    const MapView m = r.map(item, {"id", "initial", "estimate", "trajectory"});
    const Entry& id_e = m.require("id");
    const long long id = r.integer(id_e);
    if (id < 1 || id > n) {
      r.fail(id_e, "agent id " + std::to_string(id) + " is not in 1.." + std::to_string(n) +
                       " (the " + std::to_string(n) + " agents are numbered from 1)");
    }
    const int a = static_cast<int>(id - 1);
    if (id_line[a] != 0) {
      r.fail(id_e, "agent id " + std::to_string(id) + " repeated (first at line " +
                       std::to_string(id_line[a]) + ")");
    }
    id_line[a] = id_e.line();
    AgentSpec& agent = s.agents[a];
    const std::string prefix = "agent " + std::to_string(id) + " ";
    Entry traj = m.require("trajectory");
    traj.path = prefix + traj.path;
    agent.trajectory = parse_trajectory(r, traj, d);
    if (const Entry* e = m.find("initial")) {
      if (!controlled) {
        r.fail(*e, prefix +
                       "initial: not allowed with motion: prescribed (the initial state is "
                       "the trajectory at t = 0)");
      }
      Entry ie = *e;
      ie.path = prefix + ie.path;
      parse_state(r, ie, d, true, agent.p0, agent.v0);
    } else if (controlled) {
      r.fail(m.line(), "missing required key 'initial' in agent " + std::to_string(id) +
                           " (motion: controlled needs the initial true state)");
    } else {
      agent.p0 = agent.trajectory.position(0.0);
      agent.v0 = agent.trajectory.velocity(0.0);
    }
    if (const Entry* e = m.find("estimate")) {
      Entry ee = *e;
      ee.path = prefix + ee.path;
      parse_state(r, ee, d, false, agent.p_hat0, agent.v_hat0);
    } else {
      agent.p_hat0 = Vec::Zero(d);
      agent.v_hat0 = Vec::Zero(d);
    }
  }

  // edges
  const Entry& edges_e = top.require("edges");
  const YAML::Node& edges = r.sequence(edges_e);
  if (edges.size() == 0) r.fail(edges_e, "edges must list at least one edge");
  std::vector<Edge> graph_edges;
  std::vector<int> edge_line;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const YAML::Node& item = edges[k];
    const std::string where = "edges[" + std::to_string(k) + "]";
    const int line = line_of(item) > 0 ? line_of(item) : edges_e.line();
    EdgeSpec spec;
    spec.pbar_hat0 = Vec::Zero(d);
    spec.vbar_hat0 = Vec::Zero(d);
    if (item.IsMap()) {
      const Entry entry{where, YAML::Node(), item, where};
      const MapView m = r.map(entry, {"edge", "estimate"});
      const Entry& pair = m.require("edge");
      spec.edge = agent_pair(r, pair.value, pair.path, pair.line(), n);
      if (const Entry* est = m.find("estimate")) {
        const MapView em = r.map(*est, {"pbar", "vbar"});
        if (const Entry* x = em.find("pbar")) spec.pbar_hat0 = r.vector(*x, d);
        if (const Entry* x = em.find("vbar")) spec.vbar_hat0 = r.vector(*x, d);
      }
    } else {
      spec.edge = agent_pair(r, item, where, line, n);
    }
    const Edge e = spec.edge;
    if (e.i == e.j) {
      r.fail(line, where + " " + edge_name(e.i, e.j) +
                       " is a self loop (an agent has no bearing "
                       "to itself)");
    }
    for (std::size_t q = 0; q < graph_edges.size(); ++q) {
      const Edge& o = graph_edges[q];
      if ((o.i == e.i && o.j == e.j) || (o.i == e.j && o.j == e.i)) {
        r.fail(line, where + " " + edge_name(e.i, e.j) + " repeats the edge at line " +
                         std::to_string(edge_line[q]));
      }
    }
    graph_edges.push_back(e);
    edge_line.push_back(line);
    s.edges.push_back(spec);
  }
  if (const std::vector<std::string> lost = unreachable_agents(n, graph_edges); !lost.empty()) {
    r.fail(line_of(edges_e.key_node), "the graph is disconnected: agent(s) " + join(lost, ", ") +
                                          " cannot be reached from agent 1 over the edges");
  }
  s.graph = Graph(n, graph_edges);

  // leader
  {
    const Entry& e = top.require("leader");
    s.leader = agent_index(r, e.value, "leader", e.line(), n);
  }

  // pe_edges (default auto)
  const Entry* pe_e = top.find("pe_edges");
  s.pe_edges_auto = pe_e == nullptr || (pe_e->value.IsScalar() && pe_e->value.Scalar() == "auto");
  if (!s.pe_edges_auto) {
    if (!pe_e->value.IsSequence()) {
      r.fail(*pe_e,
             "pe_edges must be 'auto' or a list of edges [[i, j], ...], got " + shown(pe_e->value));
    }
    for (std::size_t q = 0; q < pe_e->value.size(); ++q) {
      const YAML::Node& item = pe_e->value[q];
      const std::string where = "pe_edges[" + std::to_string(q) + "]";
      const Edge e = agent_pair(r, item, where, pe_e->line(), n);
      const int line = line_of(item) > 0 ? line_of(item) : pe_e->line();
      const int k = s.graph.find_edge(e.i, e.j);
      if (k < 0) {
        r.fail(line, where + " " + edge_name(e.i, e.j) + " is not an edge of the graph");
      }
      if (s.edges[k].pe) r.fail(line, where + " " + edge_name(e.i, e.j) + " is listed twice");
      s.edges[k].pe = true;
    }
  }

  // observer
  if (const Entry* e = top.find("observer")) {
    const MapView m =
        r.map(*e, {"kind", "centralized", "edge", "kappa_o1", "kappa_o2", "delay_compensation"});
    if (const Entry* k = m.find("kind")) {
      s.observer = r.choice(*k, {"decentralized", "centralized"}) == "centralized"
                       ? ObserverKind::kCentralized
                       : ObserverKind::kDecentralized;
    }
    if (const Entry* k = m.find("delay_compensation")) {
      const std::string c = r.choice(*k, {"replay", "predict", "none"});
      s.delay_compensation = c == "replay"    ? DelayCompensation::kReplay
                             : c == "predict" ? DelayCompensation::kPredict
                                              : DelayCompensation::kNone;
    }
    if (const Entry* x = m.find("centralized")) {
      s.centralized_gains = parse_riccati(r, *x, s.centralized_gains);
    }
    if (const Entry* x = m.find("edge")) s.edge_gains = parse_riccati(r, *x, s.edge_gains);
    if (const Entry* x = m.find("kappa_o1")) s.kappa_o1 = r.positive(*x);
    if (const Entry* x = m.find("kappa_o2")) s.kappa_o2 = r.positive(*x);
  }
  if (const Entry* e = top.find("controller")) {
    const MapView m = r.map(*e, {"kp", "kv"});
    if (const Entry* x = m.find("kp")) s.controller.kp = r.positive(*x);
    if (const Entry* x = m.find("kv")) s.controller.kv = r.positive(*x);
  }
  if (const Entry* e = top.find("sensing")) {
    const MapView m = r.map(*e, {"rate", "noise"});
    if (const Entry* x = m.find("rate")) s.rate_hz = r.positive(*x);
    if (const Entry* x = m.find("noise")) {
      const MapView nm = r.map(*x, {"sigma", "enabled"});
      if (const Entry* y = nm.find("sigma")) s.noise_sigma = r.non_negative(*y);
      if (const Entry* y = nm.find("enabled")) s.noise_on = r.boolean(*y);
    }
  }
  if (const Entry* e = top.find("network")) {
    const MapView m = r.map(*e, {"sensing", "neighbor", "links"});
    if (const Entry* x = m.find("sensing")) {
      s.network.sensing = parse_impairment(r, r.map(*x, {"latency", "jitter", "loss"}), {});
    }
    if (const Entry* x = m.find("neighbor")) {
      s.network.neighbor = parse_impairment(r, r.map(*x, {"latency", "jitter", "loss"}), {});
    }
    if (const Entry* x = m.find("links")) {
      const YAML::Node& links = r.sequence(*x);
      std::map<std::pair<int, int>, int> seen;
      for (std::size_t q = 0; q < links.size(); ++q) {
        const std::string where = x->path + "[" + std::to_string(q) + "]";
        const Entry item{where, YAML::Node(), links[q], where};
        const MapView lm = r.map(item, {"from", "to", "latency", "jitter", "loss"});
        const Entry& from_e = lm.require("from");
        const Entry& to_e = lm.require("to");
        const int from = agent_index(r, from_e.value, from_e.path, from_e.line(), n);
        const int to = agent_index(r, to_e.value, to_e.path, to_e.line(), n);
        const int line = item.line();
        if (s.graph.find_edge(from, to) < 0) {
          r.fail(line, where + ": agents " + std::to_string(from + 1) + " and " +
                           std::to_string(to + 1) + " are not neighbours (no edge joins them)");
        }
        if (const auto it = seen.find({from, to}); it != seen.end()) {
          r.fail(line, where + ": the link " + std::to_string(from + 1) + " -> " +
                           std::to_string(to + 1) + " is already given at line " +
                           std::to_string(it->second));
        }
        seen[{from, to}] = line;
        // Unspecified fields keep the network.neighbor value.
        s.network.links[{from, to}] = parse_impairment(r, lm, s.network.neighbor);
      }
    }
  }
  if (const Entry* e = top.find("time_model")) {
    s.time_model = r.choice(*e, {"sampled", "continuous"}) == "continuous" ? TimeModel::kContinuous
                                                                           : TimeModel::kSampled;
  }
  if (const Entry* e = top.find("duration")) s.duration = r.positive(*e);
  if (const Entry* e = top.find("seed")) s.seed = r.seed(e->value, "seed", e->line());
  // faults: read last, once the graph and the duration (given anywhere in the file) are known.
  if (const Entry* e = top.find("faults")) s.faults = parse_faults(r, *e, s);

  // BPE analysis of the desired / prescribed motion; resolves pe_edges: auto.
  try {
    const bool cached = s.n() >= options.analysis_cache_min_agents;
    const std::filesystem::path dir =
        !cached ? std::filesystem::path()
                : options.analysis_cache.value_or(default_analysis_cache_dir());
    s.analysis = analyze_motion_cached(s, options.formation_analysis, dir, s.warnings);
  } catch (const std::domain_error& ex) {
    r.fail(line_of(edges_e.key_node),
           std::string("the desired motion is degenerate (two neighbours coincide, so a bearing "
                       "is undefined): ") +
               ex.what());
  }
  const int m = s.graph.num_edges();
  const std::string motion_name = controlled ? "desired" : "prescribed";
  for (int k = 0; k < m; ++k) {
    const Edge& e = s.graph.edge(k);
    const double level = s.analysis.pe_level[k];
    if (s.pe_edges_auto) {
      s.edges[k].pe = level >= kDefaultPeThreshold;
    } else if (s.edges[k].pe && level < kDefaultPeThreshold) {
      std::ostringstream os;
      os << "edge " << edge_name(e.i, e.j) << " is listed in pe_edges but its bearing is not PE on "
         << "the " << motion_name << " motion (pe_level " << level << " < " << kDefaultPeThreshold
         << " over " << s.analysis.window << " s windows)";
      s.warnings.push_back(os.str());
    }
  }
  const std::vector<bool> flags = s.pe_flags();
  const int chosen = static_cast<int>(std::count(flags.begin(), flags.end(), true));
  if (chosen < s.analysis.lemma3_min_pe_edges) {
    std::ostringstream os;
    os << "the " << motion_name << " formation cannot be BPE with " << chosen
       << " PE edge(s): Lemma 3 (lem:necessary) needs at least " << s.analysis.lemma3_min_pe_edges
       << " for n = " << n << ", m = " << m << ", d = " << d;
    s.warnings.push_back(os.str());
  }
  if (options.formation_analysis && s.analysis.bpe_level < kBpeWarningLevel) {
    std::ostringstream os;
    os << "the " << motion_name << " formation is not BPE: bpe_level " << s.analysis.bpe_level
       << " over " << s.analysis.window << " s windows (eq:pe_LB); the observers need a BPE "
       << "formation to converge";
    s.warnings.push_back(os.str());
  }
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& path,
                        const LoadOptions& options) {
  const Reader r(path, throw_scenario_error, "the scenario");
  const YAML::Node root = r.parse(yaml_text, "the scenario file is empty");
  try {
    return parse_root(r, root, path, options);
  } catch (const YAML::Exception& ex) {
    r.fail(ex.mark.is_null() ? 0 : ex.mark.line + 1,
           std::string("malformed scenario: ") + ex.what());
  }
}

Scenario load_scenario(const std::string& path, const LoadOptions& options) {
  return parse_scenario(
      yaml::read_text(path, throw_scenario_error, "cannot open the scenario file"), path, options);
}

}  // namespace bpe

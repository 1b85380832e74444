// Scenario -> YAML in the format of scenarios/README.md. Numbers are written in the shortest form
// that reads back to the same double, so that to_yaml's output loads to the same Scenario.

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "bpe/scenario/scenario.hpp"

namespace bpe {

namespace {

std::string num(double x) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), x);
  BPE_DEMAND(ec == std::errc());
  return std::string(buf, end);
}

std::string vec(const Vec& v) {
  std::string out = "[";
  for (Eigen::Index c = 0; c < v.size(); ++c) {
    if (c > 0) out += ", ";
    out += num(v(c));
  }
  return out + "]";
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char esc[8];
          std::snprintf(esc, sizeof(esc), "\\x%02x", static_cast<unsigned>(ch));
          out += esc;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string riccati(const RiccatiGains& g) {
  return "{kappa: " + num(g.kappa) + ", M0: " + num(g.m0) + ", Q: " + num(g.q) +
         ", S: " + num(g.s) + "}";
}

std::string impairment(const LinkImpairment& li) {
  return "latency: " + num(li.latency) + ", jitter: " + num(li.jitter) + ", loss: " + num(li.loss);
}

std::string id(int index) { return std::to_string(index + 1); }

void write_term(std::ostringstream& os, const TrajectoryTerm& t) {
  os << "      - ";
  switch (t.kind) {
    case TrajectoryTerm::Kind::kConstant:
      os << "constant: " << vec(t.value);
      break;
    case TrajectoryTerm::Kind::kSinusoid:
      os << "sinusoid: {amplitude: " << vec(t.amplitude) << ", omega: " << num(t.omega)
         << ", phase: " << num(t.phase) << "}";
      break;
    case TrajectoryTerm::Kind::kCircle:
      os << "circle: {center: " << vec(t.center) << ", radius: " << num(t.radius)
         << ", omega: " << num(t.omega) << ", phase: " << num(t.phase)
         << ", axis1: " << vec(t.axis1) << ", axis2: " << vec(t.axis2) << "}";
      break;
    case TrajectoryTerm::Kind::kPolynomial: {
      os << "polynomial: [";
      for (std::size_t k = 0; k < t.coeffs.size(); ++k)
        os << (k > 0 ? ", " : "") << vec(t.coeffs[k]);
      os << "]";
      break;
    }
  }
  os << "\n";
}

std::string agent_list(const std::vector<int>& agents) {
  std::string out = "[";
  for (std::size_t k = 0; k < agents.size(); ++k) out += (k > 0 ? ", " : "") + id(agents[k]);
  return out + "]";
}

std::string links(const FaultSpec& f) {
  if (f.all_links) return "all";
  std::string out = "[";
  for (std::size_t k = 0; k < f.links.size(); ++k) {
    out += (k > 0 ? ", [" : "[") + id(f.links[k].first) + ", " + id(f.links[k].second) + "]";
  }
  return out + "]";
}

/// One entry of `faults:` with every field of its kind (defaults written out): the agent first,
/// then the window (until omitted when infinite; a crash as at / restart), then the fields.
void write_fault(std::ostringstream& os, const FaultSpec& f) {
  os << "  - {kind: " << to_string(f.kind);
  const bool one_agent =
      f.kind == FaultKind::kCrash || f.kind == FaultKind::kPause || f.kind == FaultKind::kClock;
  if (one_agent) os << ", agent: " << id(f.agent);
  if (f.kind == FaultKind::kCrash) {
    os << ", at: " << num(f.from);
    if (f.restart) os << ", restart: " << num(f.until);
    os << "}\n";
    return;
  }
  os << ", from: " << num(f.from);
  if (!std::isinf(f.until)) os << ", until: " << num(f.until);
  switch (f.kind) {
    case FaultKind::kLoss:
    case FaultKind::kDuplicate:
      os << ", links: " << links(f) << ", p: " << num(f.p);
      break;
    case FaultKind::kBurstLoss:
      os << ", links: " << links(f) << ", p_enter: " << num(f.p_enter)
         << ", p_leave: " << num(f.p_leave) << ", p_bad: " << num(f.p_bad)
         << ", p_good: " << num(f.p_good);
      break;
    case FaultKind::kDelay:
      os << ", links: " << links(f) << ", latency: " << num(f.latency)
         << ", jitter: " << num(f.jitter);
      break;
    case FaultKind::kReorder:
      os << ", links: " << links(f) << ", p: " << num(f.p) << ", extra: " << num(f.extra);
      break;
    case FaultKind::kBandwidth:
      os << ", links: " << links(f) << ", rate: " << num(f.rate);
      break;
    case FaultKind::kPartition: {
      os << ", groups: [";
      for (std::size_t g = 0; g < f.groups.size(); ++g) {
        os << (g > 0 ? ", " : "") << agent_list(f.groups[g]);
      }
      os << "]";
      break;
    }
    case FaultKind::kSensingOutage:
      os << ", agents: " << agent_list(f.agents);
      break;
    case FaultKind::kClock:
      os << ", offset: " << num(f.offset) << ", drift_ppm: " << num(f.drift_ppm);
      break;
    case FaultKind::kFixOutage:
    case FaultKind::kCrash:
    case FaultKind::kPause:
      break;
  }
  os << "}\n";
}

}  // namespace

std::string to_yaml(const Scenario& s) {
  const bool controlled = s.motion == MotionKind::kControlled;
  std::ostringstream os;
  os << "# Resolved scenario";
  if (!s.source_path.empty()) os << " (from " << s.source_path << ")";
  os << "\n";
  os << "name: " << quoted(s.name) << "\n";
  os << "description: " << quoted(s.description) << "\n";
  os << "dimension: " << s.d << "\n";
  os << "motion: " << (controlled ? "controlled" : "prescribed") << "\n";
  os << "agents:\n";
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    const AgentSpec& agent = s.agents[a];
    os << "  - id: " << id(static_cast<int>(a)) << "\n";
    if (controlled) {
      os << "    initial: {p: " << vec(agent.p0) << ", v: " << vec(agent.v0) << "}\n";
    }
    os << "    estimate: {p: " << vec(agent.p_hat0) << ", v: " << vec(agent.v_hat0) << "}\n";
    os << "    trajectory:\n";
    for (const TrajectoryTerm& t : agent.trajectory.terms()) write_term(os, t);
  }
  os << "edges:\n";
  for (const EdgeSpec& e : s.edges) {
    os << "  - {edge: [" << id(e.edge.i) << ", " << id(e.edge.j)
       << "], estimate: {pbar: " << vec(e.pbar_hat0) << ", vbar: " << vec(e.vbar_hat0) << "}}\n";
  }
  os << "leader: " << id(s.leader) << "\n";
  if (s.pe_edges_auto) os << "# resolved by the BPE analysis of the motion (pe_edges: auto)\n";
  os << "pe_edges: [";
  bool first = true;
  for (const EdgeSpec& e : s.edges) {
    if (!e.pe) continue;
    os << (first ? "" : ", ") << "[" << id(e.edge.i) << ", " << id(e.edge.j) << "]";
    first = false;
  }
  os << "]\n";
  os << "observer:\n";
  os << "  kind: " << (s.observer == ObserverKind::kCentralized ? "centralized" : "decentralized")
     << "\n";
  os << "  centralized: " << riccati(s.centralized_gains) << "\n";
  os << "  edge: " << riccati(s.edge_gains) << "\n";
  os << "  kappa_o1: " << num(s.kappa_o1) << "\n";
  os << "  kappa_o2: " << num(s.kappa_o2) << "\n";
  os << "  delay_compensation: "
     << (s.delay_compensation == DelayCompensation::kReplay    ? "replay"
         : s.delay_compensation == DelayCompensation::kPredict ? "predict"
                                                               : "none")
     << "\n";
  os << "controller: {kp: " << num(s.controller.kp) << ", kv: " << num(s.controller.kv) << "}\n";
  os << "sensing:\n";
  os << "  rate: " << num(s.rate_hz) << "\n";
  os << "  noise: {sigma: " << num(s.noise_sigma)
     << ", enabled: " << (s.noise_on ? "true" : "false") << "}\n";
  os << "network:\n";
  os << "  sensing: {" << impairment(s.network.sensing) << "}\n";
  os << "  neighbor: {" << impairment(s.network.neighbor) << "}\n";
  os << "  links:" << (s.network.links.empty() ? " []" : "") << "\n";
  for (const auto& [key, li] : s.network.links) {
    os << "    - {from: " << id(key.first) << ", to: " << id(key.second) << ", " << impairment(li)
       << "}\n";
  }
  os << "faults:" << (s.faults.empty() ? " []" : "") << "\n";
  for (const FaultSpec& f : s.faults) write_fault(os, f);
  os << "time_model: " << (s.time_model == TimeModel::kContinuous ? "continuous" : "sampled")
     << "\n";
  os << "duration: " << num(s.duration) << "\n";
  os << "seed: " << s.seed << "\n";
  return os.str();
}

}  // namespace bpe

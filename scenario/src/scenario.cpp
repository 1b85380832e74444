#include "bpe/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "bpe/core/excitation.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/scenario/yaml_reader.hpp"

namespace bpe {

ScenarioError::ScenarioError(std::string file, int line, const std::string& what)
    : std::runtime_error(yaml::location(file, line) + ": " + what),
      file_(std::move(file)),
      line_(line),
      reason_(what) {}

const LinkImpairment& NetworkSpec::link(int from, int to) const {
  const auto it = links.find({from, to});
  return it == links.end() ? neighbor : it->second;
}

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kLoss:
      return "loss";
    case FaultKind::kBurstLoss:
      return "burst_loss";
    case FaultKind::kDelay:
      return "delay";
    case FaultKind::kDuplicate:
      return "duplicate";
    case FaultKind::kReorder:
      return "reorder";
    case FaultKind::kBandwidth:
      return "bandwidth";
    case FaultKind::kPartition:
      return "partition";
    case FaultKind::kSensingOutage:
      return "sensing_outage";
    case FaultKind::kFixOutage:
      return "fix_outage";
    case FaultKind::kCrash:
      return "crash";
    case FaultKind::kPause:
      return "pause";
    case FaultKind::kClock:
      return "clock";
  }
  return "unknown";
}

bool FaultSpec::on_link(int from_agent, int to_agent) const {
  return all_links ||
         std::find(links.begin(), links.end(), std::pair{from_agent, to_agent}) != links.end();
}

namespace {

/// A number for labels: at most 6 significant digits, no trailing zeros (0.3, 4, 1e-05).
std::string short_num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  return buf;
}

std::string agent_ids(const std::vector<int>& agents, const char* sep) {
  std::string out;
  for (std::size_t k = 0; k < agents.size(); ++k) {
    if (k > 0) out += sep;
    out += std::to_string(agents[k] + 1);
  }
  return out;
}

}  // namespace

std::string FaultSpec::label() const {
  std::string out = to_string(kind);
  const auto field = [&out](const char* name, double x) {
    out += ' ';
    out += name;
    out += '=';
    out += short_num(x);
  };
  const auto agent_text = [&out](int a) { out += " agent " + std::to_string(a + 1); };
  switch (kind) {
    case FaultKind::kLoss:
    case FaultKind::kDuplicate:
      field("p", p);
      break;
    case FaultKind::kBurstLoss:
      field("p_enter", p_enter);
      field("p_leave", p_leave);
      field("p_bad", p_bad);
      if (p_good != 0.0) field("p_good", p_good);
      break;
    case FaultKind::kDelay:
      field("latency", latency);
      if (jitter != 0.0) field("jitter", jitter);
      break;
    case FaultKind::kReorder:
      field("p", p);
      field("extra", extra);
      break;
    case FaultKind::kBandwidth:
      field("rate", rate);
      break;
    case FaultKind::kPartition: {
      out += " [";
      for (std::size_t g = 0; g < groups.size(); ++g) {
        if (g > 0) out += '|';
        out += agent_ids(groups[g], ",");
      }
      out += ']';
      break;
    }
    case FaultKind::kSensingOutage:
      out += agents.size() == 1 ? " agent " : " agents ";
      out += agent_ids(agents, ",");
      break;
    case FaultKind::kFixOutage:
      break;
    case FaultKind::kCrash:
      agent_text(agent);
      out += " at " + short_num(from) + " s";
      if (restart) out += ", restart " + short_num(until) + " s";
      return out;
    case FaultKind::kPause:
      agent_text(agent);
      break;
    case FaultKind::kClock:
      agent_text(agent);
      field("offset", offset);
      field("drift_ppm", drift_ppm);
      break;
  }
  const bool has_links = kind == FaultKind::kLoss || kind == FaultKind::kBurstLoss ||
                         kind == FaultKind::kDelay || kind == FaultKind::kDuplicate ||
                         kind == FaultKind::kReorder || kind == FaultKind::kBandwidth;
  if (has_links && !all_links) {
    out += " on ";
    for (std::size_t k = 0; k < links.size(); ++k) {
      if (k > 0) out += ',';
      out += std::to_string(links[k].first + 1) + "->" + std::to_string(links[k].second + 1);
    }
  }
  if (std::isinf(until)) {
    out += " from " + short_num(from) + " s";
  } else {
    out += ' ' + short_num(from) + '-' + short_num(until) + " s";
  }
  return out;
}

std::vector<bool> Scenario::pe_flags() const {
  std::vector<bool> flags(edges.size());
  std::transform(edges.begin(), edges.end(), flags.begin(), [](const EdgeSpec& e) { return e.pe; });
  return flags;
}

std::vector<Vec> sample_desired_positions(const Scenario& s, double dt, int num_samples) {
  const int n = static_cast<int>(s.agents.size());
  std::vector<Vec> samples(static_cast<std::size_t>(std::max(num_samples, 0)));
  for (int k = 0; k < num_samples; ++k) {
    Vec p(s.d * n);
    for (int a = 0; a < n; ++a) p.segment(s.d * a, s.d) = s.agents[a].trajectory.position(k * dt);
    samples[k] = std::move(p);
  }
  return samples;
}

namespace {

// Shortest and longest period among the periodic terms of all trajectories (0 if none).
std::pair<double, double> period_range(const Scenario& s) {
  double shortest = 0.0, longest = 0.0;
  for (const AgentSpec& a : s.agents) {
    for (const TrajectoryTerm& t : a.trajectory.terms()) {
      const bool periodic =
          t.kind == TrajectoryTerm::Kind::kSinusoid || t.kind == TrajectoryTerm::Kind::kCircle;
      if (!periodic || t.omega == 0.0) continue;
      const double period = 2.0 * std::numbers::pi / std::abs(t.omega);
      shortest = shortest == 0.0 ? period : std::min(shortest, period);
      longest = std::max(longest, period);
    }
  }
  return {shortest, longest};
}

}  // namespace

MotionSamples sample_motion(const Scenario& s) {
  // Sampling step: the scenario's sample interval, but at least 0.05 s (the windowed means converge
  // long before the sample rate of a run), and at most 1/20 of the shortest period of the motion.
  constexpr double kCoarsestStep = 0.05;
  constexpr double kSamplesPerPeriod = 20.0;
  constexpr double kMinWindow = 2.0;
  const auto [shortest, longest] = period_range(s);
  double dt_target = std::max(1.0 / s.rate_hz, kCoarsestStep);
  if (shortest > 0.0) dt_target = std::min(dt_target, shortest / kSamplesPerPeriod);
  const int intervals = std::max(1, static_cast<int>(std::ceil(s.duration / dt_target - 1e-9)));

  MotionSamples out;
  out.dt = s.duration / intervals;
  // Window: the largest period (a full turn of every periodic term), at least 2 s, at most the run.
  const double window = std::min(s.duration, std::max(kMinWindow, longest));
  const int window_intervals =
      std::clamp(static_cast<int>(std::ceil(window / out.dt - 1e-9)), 1, intervals);
  out.window = window_intervals * out.dt;
  out.p = sample_desired_positions(s, out.dt, intervals + 1);
  return out;
}

MotionAnalysis analyze_samples(const Scenario& s, const MotionSamples& motion, bool formation) {
  MotionAnalysis out;
  out.dt = motion.dt;
  out.window = motion.window;
  const std::vector<Vec>& p = motion.p;
  const int m = s.graph.num_edges();
  std::vector<std::vector<Vec>> bearings(m);
  for (const Vec& p_k : p) {
    const Vec gbar = edge_bearings(s.graph, p_k, s.d);
    for (int k = 0; k < m; ++k) bearings[k].push_back(gbar.segment(s.d * k, s.d));
  }
  out.pe_level.resize(m);
  for (int k = 0; k < m; ++k) out.pe_level[k] = pe_level(bearings[k], out.dt, out.window);
  out.bpe_level = formation ? bpe_level(s.graph, p, s.d, out.dt, out.window)
                            : std::numeric_limits<double>::quiet_NaN();
  out.lemma3_min_pe_edges = lemma3_min_pe_edges(s.n(), m, s.d);
  return out;
}

MotionAnalysis analyze_motion(const Scenario& s, bool formation) {
  return analyze_samples(s, sample_motion(s), formation);
}

}  // namespace bpe

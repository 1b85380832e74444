// Scenario files: the shipped scenarios load and say what they claim (Section VI of the paper, a
// BPE but not IBR 3-D ring, a 2-D formation), to_yaml round-trips, every kind of bad input is
// rejected with its reason at its line, and the BPE warnings appear when they should.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "bpe/core/excitation.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/scenario/scenario.hpp"
#include "compare.hpp"

namespace bpe {
namespace {

using test::CompareMatrices;
using test::kLooseTolerance;

std::filesystem::path source_dir() {
  if (const char* env = std::getenv("BPE_SOURCE_DIR")) return env;
  return BPE_SOURCE_DIR_DEFAULT;
}

std::filesystem::path scenario_path(const std::string& name) {
  return source_dir() / "scenarios" / name;
}

std::vector<std::filesystem::path> shipped_scenarios() {
  std::vector<std::filesystem::path> out;
  for (const auto& entry : std::filesystem::directory_iterator(source_dir() / "scenarios")) {
    if (entry.path().extension() == ".yaml") out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string join_warnings(const Scenario& s) {
  std::string out;
  for (const std::string& w : s.warnings) out += "\n  " + w;
  return out;
}

// --- field-by-field comparison ---------------------------------------------------------------

#define BPE_SAME(field) \
  if (!(a.field == b.field)) return ::testing::AssertionFailure() << #field " differs"

::testing::AssertionResult SameVec(const Vec& a, const Vec& b, const std::string& what) {
  if (a.size() != b.size() || !(a == b)) {
    return ::testing::AssertionFailure()
           << what << " differs: [" << a.transpose() << "] vs [" << b.transpose() << "]";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameGains(const RiccatiGains& a, const RiccatiGains& b) {
  BPE_SAME(kappa);
  BPE_SAME(m0);
  BPE_SAME(q);
  BPE_SAME(s);
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameLink(const LinkImpairment& a, const LinkImpairment& b) {
  BPE_SAME(latency);
  BPE_SAME(jitter);
  BPE_SAME(loss);
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameTerm(const TrajectoryTerm& a, const TrajectoryTerm& b) {
  BPE_SAME(kind);
  BPE_SAME(omega);
  BPE_SAME(phase);
  BPE_SAME(radius);
  for (const auto& [x, y, what] :
       {std::tuple{&a.value, &b.value, "value"},
        std::tuple{&a.amplitude, &b.amplitude, "amplitude"},
        std::tuple{&a.center, &b.center, "center"}, std::tuple{&a.axis1, &b.axis1, "axis1"},
        std::tuple{&a.axis2, &b.axis2, "axis2"}}) {
    if (auto r = SameVec(*x, *y, what); !r) return r;
  }
  BPE_SAME(coeffs.size());
  for (std::size_t k = 0; k < a.coeffs.size(); ++k) {
    if (auto r = SameVec(a.coeffs[k], b.coeffs[k], "coeffs"); !r) return r;
  }
  return ::testing::AssertionSuccess();
}

/// Every field of a fault (not line, which is provenance).
::testing::AssertionResult SameFault(const FaultSpec& a, const FaultSpec& b) {
  BPE_SAME(kind);
  BPE_SAME(from);
  BPE_SAME(until);
  BPE_SAME(all_links);
  BPE_SAME(links);
  BPE_SAME(p);
  BPE_SAME(p_enter);
  BPE_SAME(p_leave);
  BPE_SAME(p_bad);
  BPE_SAME(p_good);
  BPE_SAME(latency);
  BPE_SAME(jitter);
  BPE_SAME(extra);
  BPE_SAME(rate);
  BPE_SAME(groups);
  BPE_SAME(agents);
  BPE_SAME(agent);
  BPE_SAME(restart);
  BPE_SAME(offset);
  BPE_SAME(drift_ppm);
  BPE_SAME(emulated);
  return ::testing::AssertionSuccess();
}

/// Everything that defines a run (not source_path or pe_edges_auto, which are provenance).
::testing::AssertionResult SameScenario(const Scenario& a, const Scenario& b) {
  BPE_SAME(name);
  BPE_SAME(description);
  BPE_SAME(d);
  BPE_SAME(n());
  BPE_SAME(graph.num_edges());
  BPE_SAME(leader);
  BPE_SAME(motion);
  BPE_SAME(observer);
  BPE_SAME(delay_compensation);
  BPE_SAME(kappa_o1);
  BPE_SAME(kappa_o2);
  BPE_SAME(controller.kp);
  BPE_SAME(controller.kv);
  BPE_SAME(rate_hz);
  BPE_SAME(noise_on);
  BPE_SAME(noise_sigma);
  BPE_SAME(duration);
  BPE_SAME(seed);
  BPE_SAME(time_model);
  BPE_SAME(pe_flags());
  BPE_SAME(warnings);
  BPE_SAME(faults.size());
  for (std::size_t k = 0; k < a.faults.size(); ++k) {
    if (auto r = SameFault(a.faults[k], b.faults[k]); !r) return r << " (faults[" << k << "])";
  }
  if (auto r = SameGains(a.centralized_gains, b.centralized_gains); !r)
    return r << " (centralized)";
  if (auto r = SameGains(a.edge_gains, b.edge_gains); !r) return r << " (edge)";
  if (auto r = SameLink(a.network.sensing, b.network.sensing); !r) return r << " (sensing)";
  if (auto r = SameLink(a.network.neighbor, b.network.neighbor); !r) return r << " (neighbor)";
  BPE_SAME(network.links.size());
  for (const auto& [key, link] : a.network.links) {
    const auto it = b.network.links.find(key);
    if (it == b.network.links.end()) return ::testing::AssertionFailure() << "link missing";
    if (auto r = SameLink(link, it->second); !r) return r << " (link)";
  }
  for (int k = 0; k < a.graph.num_edges(); ++k) {
    BPE_SAME(graph.edge(k).i);
    BPE_SAME(graph.edge(k).j);
    BPE_SAME(edges[k].edge.i);
    BPE_SAME(edges[k].edge.j);
    if (auto r = SameVec(a.edges[k].pbar_hat0, b.edges[k].pbar_hat0, "pbar_hat0"); !r) return r;
    if (auto r = SameVec(a.edges[k].vbar_hat0, b.edges[k].vbar_hat0, "vbar_hat0"); !r) return r;
  }
  for (int i = 0; i < a.n(); ++i) {
    const AgentSpec& x = a.agents[i];
    const AgentSpec& y = b.agents[i];
    for (const auto& [u, w, what] :
         {std::tuple{&x.p0, &y.p0, "p0"}, std::tuple{&x.v0, &y.v0, "v0"},
          std::tuple{&x.p_hat0, &y.p_hat0, "p_hat0"}, std::tuple{&x.v_hat0, &y.v_hat0, "v_hat0"}}) {
      if (auto r = SameVec(*u, *w, what); !r) return r << " (agent " << i + 1 << ")";
    }
    if (x.trajectory.terms().size() != y.trajectory.terms().size()) {
      return ::testing::AssertionFailure() << "trajectory of agent " << i + 1 << " differs";
    }
    for (std::size_t t = 0; t < x.trajectory.terms().size(); ++t) {
      if (auto r = SameTerm(x.trajectory.terms()[t], y.trajectory.terms()[t]); !r) {
        return r << " (agent " << i + 1 << ", term " << t << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

#undef BPE_SAME

// --- shipped scenarios -----------------------------------------------------------------------

TEST(ShippedScenarios, EveryFileLoadsWithoutErrorOrWarning) {
  const auto files = shipped_scenarios();
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario(f.string()));
    EXPECT_TRUE(s.warnings.empty()) << join_warnings(s);
    EXPECT_EQ(s.name, f.stem().string()) << "a scenario is named after its file";
  }
}

TEST(ShippedScenarios, ToYamlLoadsBackToTheSameScenario) {
  for (const auto& f : shipped_scenarios()) {
    SCOPED_TRACE(f.string());
    const Scenario s = load_scenario(f.string());
    const std::string text = to_yaml(s);
    const Scenario back = parse_scenario(text, "round-trip.yaml");
    EXPECT_TRUE(SameScenario(s, back)) << text;
    Scenario same_provenance = back;
    same_provenance.source_path = s.source_path;
    same_provenance.pe_edges_auto = s.pe_edges_auto;
    EXPECT_EQ(to_yaml(same_provenance), text) << "to_yaml is a fixed point after one round";
  }
}

// sec:sim: p_1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0], p_2 = [0, r, 0], p_3 = 0, p_4 = [r, 0,
// 0], r = 2 sqrt(2), f = 1/(2 pi).
void ExpectPaperMotion(const Scenario& s) {
  const double r = 2.0 * std::sqrt(2.0);
  const double f = 1.0 / (2.0 * std::numbers::pi);
  ASSERT_EQ(s.d, 3);
  ASSERT_EQ(s.n(), 4);
  constexpr int kNumTimes = 7;
  for (int k = 0; k < kNumTimes; ++k) {
    const double t = 0.37 * k;
    const double w = r + r / 2 * std::sin(t / f);
    EXPECT_TRUE(CompareMatrices(s.agents[0].trajectory.position(t), Eigen::Vector3d(w, w, 0),
                                kLooseTolerance));
    EXPECT_TRUE(CompareMatrices(s.agents[1].trajectory.position(t), Eigen::Vector3d(0, r, 0),
                                kLooseTolerance));
    EXPECT_TRUE(CompareMatrices(s.agents[2].trajectory.position(t), Eigen::Vector3d(0, 0, 0),
                                kLooseTolerance));
    EXPECT_TRUE(CompareMatrices(s.agents[3].trajectory.position(t), Eigen::Vector3d(r, 0, 0),
                                kLooseTolerance));
  }
  // H of sec:sim, row by row.
  const std::vector<std::pair<int, int>> rows = {{0, 1}, {1, 2}, {2, 3}, {0, 3}};
  ASSERT_EQ(s.graph.num_edges(), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(s.graph.edge(k).i, rows[k].first);
    EXPECT_EQ(s.graph.edge(k).j, rows[k].second);
  }
  EXPECT_EQ(s.leader, 0);
  // Initial estimates of sec:sim.
  const std::vector<Eigen::Vector3d> p_hat0 = {{0, 1, 0}, {2, 0, 1}, {0, -1, 1}, {0, 0, 0}};
  const std::vector<Eigen::Vector3d> v_hat0 = {{0, 0, 0}, {1, 0, 0}, {1, -1, 0}, {0, 1, 0}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(CompareMatrices(s.agents[i].p_hat0, p_hat0[i], 0.0));
    EXPECT_TRUE(CompareMatrices(s.agents[i].v_hat0, v_hat0[i], 0.0));
  }
  EXPECT_TRUE(s.noise_on);
  EXPECT_EQ(s.noise_sigma, 0.02);
  EXPECT_EQ(s.rate_hz, 100.0);
  EXPECT_EQ(s.duration, 10.0);
  EXPECT_EQ(s.seed, 1u);
  // "the bearings g14 and g12 are PE and g34 and g23 are constant"
  EXPECT_EQ(s.pe_flags(), (std::vector<bool>{true, false, false, true}));
}

TEST(ShippedScenarios, PaperCentralizedIsSectionVIWithFig2Gains) {
  const Scenario s = load_scenario(scenario_path("paper-centralized.yaml").string());
  ExpectPaperMotion(s);
  EXPECT_EQ(s.motion, MotionKind::kPrescribed);
  EXPECT_EQ(s.observer, ObserverKind::kCentralized);
  EXPECT_TRUE(SameGains(s.centralized_gains, RiccatiGains{10.0, 1.0, 10.0, 0.01}));
  // Prescribed: the true initial state is the motion at t = 0.
  const double r = 2.0 * std::sqrt(2.0);
  EXPECT_TRUE(CompareMatrices(s.agents[0].p0, Eigen::Vector3d(r, r, 0), kLooseTolerance));
  EXPECT_TRUE(CompareMatrices(s.agents[0].v0,
                              Eigen::Vector3d(r * std::numbers::pi, r * std::numbers::pi, 0),
                              kLooseTolerance));
}

TEST(ShippedScenarios, PaperDecentralizedIsSectionVIWithFig3Gains) {
  const Scenario s = load_scenario(scenario_path("paper-decentralized.yaml").string());
  ExpectPaperMotion(s);
  EXPECT_EQ(s.motion, MotionKind::kPrescribed);
  EXPECT_EQ(s.observer, ObserverKind::kDecentralized);
  EXPECT_FALSE(s.pe_edges_auto);
  EXPECT_TRUE(SameGains(s.edge_gains, RiccatiGains{10.0, 100.0, 10.0, 0.01}));
  EXPECT_EQ(s.kappa_o1, 10.0);
  EXPECT_EQ(s.kappa_o2, 5.0);
}

TEST(ShippedScenarios, PaperClosedLoopStartsFromSectionVIInitialStates) {
  const Scenario s = load_scenario(scenario_path("paper-closed-loop.yaml").string());
  ExpectPaperMotion(s);
  EXPECT_EQ(s.motion, MotionKind::kControlled);
  EXPECT_EQ(s.observer, ObserverKind::kDecentralized);
  EXPECT_TRUE(SameGains(s.edge_gains, RiccatiGains{10.0, 100.0, 10.0, 0.01}));
  EXPECT_EQ(s.controller.kp, 5.0);
  EXPECT_EQ(s.controller.kv, 2.0);
  const std::vector<Eigen::Vector3d> p0 = {{1, 0, 0}, {-1, 1, 1}, {0, 1, 0}, {0, 0, 0}};
  const std::vector<Eigen::Vector3d> v0 = {{0, 0, 1}, {1, -1, -1}, {1, 0, 1}, {0, 0, 0}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(CompareMatrices(s.agents[i].p0, p0[i], 0.0));
    EXPECT_TRUE(CompareMatrices(s.agents[i].v0, v0[i], 0.0));
  }
}

TEST(ShippedScenarios, LossyClosedLoopDiffersFromPaperOnlyInItsNetwork) {
  const Scenario paper = load_scenario(scenario_path("paper-closed-loop.yaml").string());
  Scenario lossy = load_scenario(scenario_path("paper-closed-loop-lossy.yaml").string());
  EXPECT_GE(lossy.network.neighbor.latency, 0.05);
  EXPECT_GE(lossy.network.neighbor.loss, 0.2);
  lossy.name = paper.name;
  lossy.description = paper.description;
  lossy.network = paper.network;
  EXPECT_TRUE(SameScenario(paper, lossy));
}

/// Shortest edge length of the desired motion, sampled every dt over the run.
double shortest_edge(const Scenario& s, double dt) {
  const int samples = static_cast<int>(std::floor(s.duration / dt)) + 1;
  double shortest = INFINITY;
  for (const Vec& p : sample_desired_positions(s, dt, samples)) {
    const Vec pbar = edge_vectors(s.graph, p, s.d);
    for (int k = 0; k < s.graph.num_edges(); ++k) {
      shortest = std::min(shortest, pbar.segment(s.d * k, s.d).norm());
    }
  }
  return shortest;
}

constexpr double kRunSampleStep = 0.01;
constexpr double kClearance = 0.5;  // neighbours never come closer than this on the desired motion

TEST(ShippedScenarios, Ring10IsBpeButNotIbr) {
  const Scenario s = load_scenario(scenario_path("ring10-bpe.yaml").string());
  ASSERT_EQ(s.d, 3);
  ASSERT_GE(s.n(), 10);
  EXPECT_EQ(s.motion, MotionKind::kControlled);
  EXPECT_EQ(s.observer, ObserverKind::kDecentralized);
  const int n = s.n(), d = s.d;
  const Vec p0 = sample_desired_positions(s, 0.0, 1)[0];
  // Not IBR at t = 0 (text after eq:p_k).
  EXPECT_LT(numerical_rank(bearing_laplacian(s.graph, p0, d)), d * n - d - 1);
  EXPECT_FALSE(is_infinitesimally_bearing_rigid(s.graph, p0, d));
  // BPE over the run (eq:pe_LB), checked at the run's own sample rate.
  const int samples = static_cast<int>(std::lround(s.duration * s.rate_hz)) + 1;
  const double dt = 1.0 / s.rate_hz;
  EXPECT_GT(bpe_level(s.graph, sample_desired_positions(s, dt, samples), d, dt, s.analysis.window),
            kBpeWarningLevel);
  // The PE edges satisfy Lemma 3 and are PE; some edges are not PE.
  const std::vector<bool> pe = s.pe_flags();
  const int chosen = static_cast<int>(std::count(pe.begin(), pe.end(), true));
  EXPECT_GE(chosen, lemma3_min_pe_edges(n, s.graph.num_edges(), d));
  EXPECT_LT(chosen, s.graph.num_edges());
  for (int k = 0; k < s.graph.num_edges(); ++k) {
    EXPECT_EQ(pe[k], s.analysis.pe_level[k] >= kDefaultPeThreshold) << "edge " << k;
  }
  EXPECT_GT(shortest_edge(s, kRunSampleStep), kClearance);
}

TEST(ShippedScenarios, Hexagon2dIsAControlledPlanarFormationWithSomePeEdges) {
  const Scenario s = load_scenario(scenario_path("hexagon2d.yaml").string());
  EXPECT_EQ(s.d, 2);
  EXPECT_GE(s.n(), 5);
  EXPECT_LE(s.n(), 6);
  EXPECT_EQ(s.motion, MotionKind::kControlled);
  EXPECT_EQ(s.observer, ObserverKind::kDecentralized);
  const std::vector<bool> pe = s.pe_flags();
  const int chosen = static_cast<int>(std::count(pe.begin(), pe.end(), true));
  EXPECT_GE(chosen, lemma3_min_pe_edges(s.n(), s.graph.num_edges(), s.d));
  EXPECT_LT(chosen, s.graph.num_edges());
  EXPECT_GT(s.analysis.bpe_level, kBpeWarningLevel);
  const Vec p0 = sample_desired_positions(s, 0.0, 1)[0];
  EXPECT_FALSE(is_infinitesimally_bearing_rigid(s.graph, p0, s.d));
  EXPECT_GT(shortest_edge(s, kRunSampleStep), kClearance);
}

// --- a base scenario and its mutations --------------------------------------------------------

const std::string kBase = R"(name: base
dimension: 3
motion: controlled
agents:
  - id: 1
    initial: {p: [1, 0, 0], v: [0, 0, 1]}
    trajectory:
      - constant: [2.8, 2.8, 0]
      - sinusoid: {amplitude: [1.4, 1.4, 0], omega: 6.28, phase: 0}
  - id: 2
    initial: {p: [-1, 1, 1]}
    trajectory:
      - constant: [0, 2.8, 0]
  - id: 3
    initial: {p: [0, 1, 0]}
    estimate: {p: [0, -1, 1], v: [1, -1, 0]}
    trajectory:
      - polynomial: [[0, 0, 0], [0, 0, 0.1]]
  - id: 4
    initial: {p: [0, 0, 0]}
    trajectory:
      - circle: {center: [2.8, 0, 0], radius: 0.5, omega: 1, axis1: [1, 0, 0], axis2: [0, 0, 1]}
edges:
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - {edge: [1, 4], estimate: {pbar: [0, 0, 0], vbar: [0, 0, 0]}}
leader: 1
pe_edges: auto
observer:
  kind: decentralized
  centralized: {kappa: 10, M0: 1, Q: 10, S: 0.01}
  edge: {kappa: 10, M0: 100, Q: 10, S: 0.01}
  kappa_o1: 10
  kappa_o2: 5
controller: {kp: 5, kv: 2}
sensing:
  rate: 100
  noise: {sigma: 0.02, enabled: true}
network:
  sensing: {latency: 0.0, loss: 0.0}
  neighbor: {latency: 0.01, jitter: 0.0, loss: 0.1}
  links:
    - {from: 2, to: 1, latency: 0.05, jitter: 0.01}
time_model: sampled
duration: 4
seed: 1
)";

/// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
int line_in(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

std::string base_line(const std::string& needle) { return std::to_string(line_in(kBase, needle)); }

std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  std::string out = text;
  const std::size_t at = out.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) out.replace(at, from.size(), to);
  return out;
}

TEST(ScenarioFile, BaseScenarioLoadsWithItsValues) {
  const Scenario s = parse_scenario(kBase, "base.yaml");
  EXPECT_EQ(s.n(), 4);
  EXPECT_TRUE(s.pe_edges_auto);
  EXPECT_TRUE(CompareMatrices(s.agents[2].p_hat0, Eigen::Vector3d(0, -1, 1), 0.0));
  EXPECT_TRUE(CompareMatrices(s.agents[1].p_hat0, Eigen::Vector3d::Zero(), 0.0))
      << "estimate defaults to zero";
  EXPECT_TRUE(CompareMatrices(s.agents[1].v0, Eigen::Vector3d::Zero(), 0.0))
      << "initial v defaults to zero";
  EXPECT_TRUE(CompareMatrices(s.agents[2].trajectory.position(2.0), Eigen::Vector3d(0, 0, 0.2),
                              kLooseTolerance));
}

TEST(ScenarioFile, PerLinkOverridesInheritTheNeighbourDefaults) {
  const Scenario s = parse_scenario(kBase, "base.yaml");
  const LinkImpairment& over = s.network.link(1, 0);
  EXPECT_EQ(over.latency, 0.05);
  EXPECT_EQ(over.jitter, 0.01);
  EXPECT_EQ(over.loss, s.network.neighbor.loss) << "loss not given: the neighbor value";
  EXPECT_EQ(&s.network.link(0, 1), &s.network.neighbor) << "the other direction is not overridden";
}

TEST(ScenarioFile, MissingOptionalKeysTakeTheScenarioDefaults) {
  std::string text = kBase;
  for (const char* key :
       {"observer:", "  kind:", "  centralized:", "  edge:", "  kappa_o1:", "  kappa_o2:",
        "controller:", "sensing:", "  rate:", "  noise:", "network:", "  sensing:", "  neighbor:",
        "  links:", "    - {from:", "time_model:", "duration:", "seed:"}) {
    const std::size_t at = text.find(std::string("\n") + key);
    ASSERT_NE(at, std::string::npos) << key;
    text.erase(at + 1, text.find('\n', at + 1) - at);
  }
  const Scenario s = parse_scenario(text, "defaults.yaml");
  const Scenario defaults;
  EXPECT_TRUE(SameGains(s.centralized_gains, defaults.centralized_gains));
  EXPECT_TRUE(SameGains(s.edge_gains, defaults.edge_gains));
  EXPECT_EQ(s.observer, defaults.observer);
  EXPECT_EQ(s.delay_compensation, DelayCompensation::kReplay);
  EXPECT_EQ(s.kappa_o1, defaults.kappa_o1);
  EXPECT_EQ(s.kappa_o2, defaults.kappa_o2);
  EXPECT_EQ(s.controller.kp, defaults.controller.kp);
  EXPECT_EQ(s.controller.kv, defaults.controller.kv);
  EXPECT_EQ(s.rate_hz, defaults.rate_hz);
  EXPECT_EQ(s.noise_on, defaults.noise_on);
  EXPECT_EQ(s.noise_sigma, defaults.noise_sigma);
  EXPECT_EQ(s.duration, defaults.duration);
  EXPECT_EQ(s.seed, defaults.seed);
  EXPECT_EQ(s.time_model, defaults.time_model);
  EXPECT_TRUE(SameLink(s.network.neighbor, defaults.network.neighbor));
  EXPECT_TRUE(s.network.links.empty());
}

TEST(ScenarioFile, ErrorMessageIsFileColonLineColonReason) {
  try {
    parse_scenario(replaced(kBase, "duration: 4", "duration: 0"), "some/dir/run.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "some/dir/run.yaml");
    EXPECT_EQ(e.line(), line_in(kBase, "duration: 4"));
    EXPECT_EQ(std::string(e.what()),
              "some/dir/run.yaml:" + std::to_string(e.line()) + ": " + e.reason());
  }
}

TEST(ScenarioFile, MissingFileIsReportedWithoutALine) {
  try {
    load_scenario("/nonexistent/dir/none.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/none.yaml: cannot open"),
              std::string::npos)
        << e.what();
  }
}

TEST(ScenarioFile, BaseScenarioWithLinksPolynomialAndCircleRoundTrips) {
  const Scenario s = parse_scenario(kBase, "base.yaml");
  const Scenario back = parse_scenario(to_yaml(s), "round-trip.yaml");
  EXPECT_TRUE(SameScenario(s, back)) << to_yaml(s);
}

TEST(ScenarioFile, DelayCompensationParsesAndRoundTrips) {
  for (const auto& [word, mode] : {std::pair{"replay", DelayCompensation::kReplay},
                                   std::pair{"predict", DelayCompensation::kPredict},
                                   std::pair{"none", DelayCompensation::kNone}}) {
    std::string text = kBase;
    const std::string at = "  kappa_o2: 5\n";
    text.replace(text.find(at), at.size(), at + "  delay_compensation: " + word + "\n");
    const Scenario s = parse_scenario(text, "compensation.yaml");
    EXPECT_EQ(s.delay_compensation, mode) << word;
    EXPECT_EQ(parse_scenario(to_yaml(s), "round-trip.yaml").delay_compensation, mode) << word;
  }
}

TEST(ScenarioFile, FileOnDiskIsReportedWithItsPathAndLine) {
  const std::string path = (source_dir() / "tests/data/scenarios/unknown-key.yaml").string();
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), path);
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    EXPECT_EQ(e.line(), line_in(text.str(), "kapa: 10")) << e.what();
    EXPECT_NE(e.reason().find("unknown key 'kapa' in observer.edge; allowed keys: kappa, M0, Q, S"),
              std::string::npos)
        << e.what();
  }
}

struct BadInput {
  const char* name;
  std::string from, to;  ///< the mutation of kBase
  std::string at;        ///< text of kBase whose line the error must name ...
  std::string reason;    ///< part of the message
  int lines_below = 0;   ///< ... or the line this many below it (a line the mutation added)
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class RejectsBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(RejectsBadInput, WithItsReasonAtItsLine) {
  const BadInput& c = GetParam();
  ASSERT_GT(line_in(kBase, c.at), 0) << c.at;
  const std::string text = replaced(kBase, c.from, c.to);
  try {
    const Scenario s = parse_scenario(text, "bad.yaml");
    FAIL() << "accepted: " << c.name;
  } catch (const ScenarioError& e) {
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), line_in(kBase, c.at) + c.lines_below) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    ScenarioFile, RejectsBadInput,
    ::testing::Values(
        BadInput{"SyntaxError", "duration: 4", "duration: 4: 5", "duration: 4",
                 "YAML syntax error"},
        BadInput{"UnknownTopLevelKey", "duration: 4", "durration: 4", "duration: 4",
                 "unknown key 'durration' in the scenario; allowed keys: name, description"},
        BadInput{"UnknownNestedKey", "  kappa_o1: 10", "  kappa_o3: 10", "  kappa_o1: 10",
                 "unknown key 'kappa_o3' in observer; allowed keys: kind, centralized, edge, "
                 "kappa_o1, kappa_o2, delay_compensation"},
        BadInput{"UnknownKeyInTrajectoryTerm", "omega: 6.28, phase: 0}", "omega: 6.28, phse: 0}",
                 "omega: 6.28, phase: 0}", "unknown key 'phse'"},
        BadInput{"RepeatedKey", "seed: 1", "seed: 1\nseed: 2", "seed: 1",
                 "key 'seed' repeated in the scenario (first at line " + base_line("seed: 1"), 1},
        BadInput{"WrongVectorLength", "initial: {p: [-1, 1, 1]}", "initial: {p: [-1, 1]}",
                 "initial: {p: [-1, 1, 1]}", "has 2 components, expected 3 (dimension 3)"},
        BadInput{"WrongVectorLengthInTrajectory", "constant: [0, 2.8, 0]", "constant: [0, 2.8]",
                 "constant: [0, 2.8, 0]", "trajectory[0].constant has 2 components"},
        BadInput{"WrongTypeNumber", "  rate: 100", "  rate: fast", "  rate: 100",
                 "sensing.rate must be a number, got 'fast'"},
        BadInput{"WrongTypeVector", "initial: {p: [0, 0, 0]}", "initial: {p: 0}",
                 "initial: {p: [0, 0, 0]}", "must be a list of 3 numbers"},
        BadInput{"WrongTypeMap", "controller: {kp: 5, kv: 2}", "controller: [5, 2]",
                 "controller: {kp: 5, kv: 2}", "controller must be a map"},
        BadInput{"WrongTypeBool", "enabled: true", "enabled: maybe", "enabled: true",
                 "must be true or false"},
        BadInput{"WrongChoice", "time_model: sampled", "time_model: discrete",
                 "time_model: sampled", "must be one of sampled, continuous"},
        BadInput{"WrongDelayCompensation", "  kappa_o2: 5\n",
                 "  kappa_o2: 5\n  delay_compensation: interpolate\n", "  kappa_o2: 5",
                 "observer.delay_compensation must be one of replay, predict, none; got "
                 "'interpolate'",
                 1},
        BadInput{"DelayCompensationNotAWord", "  kappa_o2: 5\n",
                 "  kappa_o2: 5\n  delay_compensation: [replay]\n", "  kappa_o2: 5",
                 "observer.delay_compensation must be one of replay, predict, none", 1},
        BadInput{"MissingLeader", "leader: 1\n", "", "name: base",
                 "missing required key 'leader' in the scenario"},
        BadInput{"MissingInitialInControlledMotion", "    initial: {p: [-1, 1, 1]}\n", "", "id: 2",
                 "missing required key 'initial' in agent 2"},
        BadInput{"MissingTrajectory", "    trajectory:\n      - constant: [0, 2.8, 0]\n", "",
                 "id: 2", "missing required key 'trajectory'"},
        BadInput{"InitialInPrescribedMotion", "motion: controlled", "motion: prescribed",
                 "initial: {p: [1, 0, 0], v: [0, 0, 1]}", "not allowed with motion: prescribed"},
        BadInput{"AgentIdOutOfRange", "  - id: 3", "  - id: 5", "  - id: 3",
                 "agent id 5 is not in 1..4"},
        BadInput{"AgentIdRepeated", "  - id: 3", "  - id: 2", "  - id: 3",
                 "agent id 2 repeated (first at line " + base_line("  - id: 2") + ")"},
        BadInput{"EdgeNamesUnknownAgent", "  - [3, 4]", "  - [3, 9]", "  - [3, 4]",
                 "names agent 9, but the agents are 1..4"},
        BadInput{"SelfLoop", "  - [2, 3]", "  - [2, 2]", "  - [2, 3]", "self loop"},
        BadInput{"RepeatedEdge", "  - [2, 3]", "  - [2, 1]", "  - [2, 3]",
                 "(2, 1) repeats the edge at line " + base_line("  - [1, 2]")},
        BadInput{"DisconnectedGraph",
                 "  - [2, 3]\n  - [3, 4]\n  - {edge: [1, 4], estimate: {pbar: [0, 0, 0], vbar: [0, "
                 "0, 0]}}\n",
                 "  - [3, 4]\n",
                 "edges:", "disconnected: agent(s) 3, 4 cannot be reached from agent 1"},
        BadInput{"LeaderUnknown", "leader: 1", "leader: 7", "leader: 1",
                 "leader names agent 7, but the agents are 1..4"},
        BadInput{"NonPositiveControllerGain", "{kp: 5, kv: 2}", "{kp: 0, kv: 2}", "{kp: 5, kv: 2}",
                 "controller.kp must be positive, got 0"},
        BadInput{"NonPositiveObserverGain", "  kappa_o2: 5", "  kappa_o2: -5", "  kappa_o2: 5",
                 "observer.kappa_o2 must be positive"},
        BadInput{"NonPositiveRiccatiGain", "M0: 100,", "M0: 0,", "M0: 100,",
                 "observer.edge.M0 must be positive"},
        BadInput{"KappaBelowOneHalf", "{kappa: 10, M0: 1,", "{kappa: 0.4, M0: 1,",
                 "{kappa: 10, M0: 1,", "observer.centralized.kappa must be >= 0.5"},
        BadInput{"NonPositiveRate", "  rate: 100", "  rate: 0", "  rate: 100",
                 "sensing.rate must be positive"},
        BadInput{"NonPositiveDuration", "duration: 4", "duration: -1", "duration: 4",
                 "duration must be positive"},
        BadInput{"NegativeSigma", "sigma: 0.02", "sigma: -0.1", "sigma: 0.02",
                 "sensing.noise.sigma must be >= 0"},
        BadInput{"LossAboveOne", "jitter: 0.0, loss: 0.1}", "jitter: 0.0, loss: 1.5}",
                 "jitter: 0.0, loss: 0.1}", "network.neighbor.loss must be in [0, 1], got 1.5"},
        BadInput{"LossBelowZero", "{latency: 0.0, loss: 0.0}", "{latency: 0.0, loss: -0.1}",
                 "{latency: 0.0, loss: 0.0}", "network.sensing.loss must be in [0, 1]"},
        BadInput{"NegativeLatency", "latency: 0.05", "latency: -0.05", "latency: 0.05",
                 "latency must be >= 0"},
        BadInput{"LinkBetweenNonNeighbours", "{from: 2, to: 1,", "{from: 2, to: 4,",
                 "{from: 2, to: 1,", "agents 2 and 4 are not neighbours"},
        BadInput{"PeEdgeNotAnEdge", "pe_edges: auto", "pe_edges: [[1, 2], [1, 3]]",
                 "pe_edges: auto", "(1, 3) is not an edge of the graph"},
        BadInput{"CircleAxesNotOrthonormal", "axis2: [0, 0, 1]", "axis2: [1, 0, 1]",
                 "axis2: [0, 0, 1]", "axis1 and axis2 must be orthonormal"},
        BadInput{"DimensionNotTwoOrThree", "dimension: 3", "dimension: 4", "dimension: 3",
                 "dimension must be 2 or 3"},
        BadInput{"DegenerateDesiredMotion", "constant: [0, 2.8, 0]", "constant: [2.8, 2.8, 0]",
                 "edges:", "degenerate"}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

// --- fault schedules -------------------------------------------------------------------------

constexpr double kInf = std::numeric_limits<double>::infinity();

// One fault of every kind (kBase: agents 1..4, edges 1-2, 2-3, 3-4, 1-4, duration 4), placed
// before `duration:` in the file; block and flow maps.
const std::string kEveryFault = R"(faults:
  - {kind: loss, from: 1, until: 3, p: 0.3}
  - kind: burst_loss
    links: [[1, 2], [2, 1]]
    p_enter: 0.05
    p_leave: 0.25
    p_bad: 0.9
  - {kind: delay, from: 0.5, links: [[4, 1]], latency: 0.2}
  - {kind: duplicate, until: 2, links: all, p: 0.1}
  - {kind: reorder, links: [[3, 2]], p: 0.2, extra: 0.05}
  - {kind: bandwidth, from: 2, rate: 20}
  - {kind: partition, from: 3, until: 3.5, groups: [[1, 2], [4, 3]]}
  - {kind: sensing_outage, from: 1, until: 2, agents: [2, 3]}
  - {kind: fix_outage, from: 2.5, until: 3}
  - {kind: crash, agent: 2, at: 1.5, restart: 2.5}
  - {kind: crash, agent: 1, at: 3}
  - {kind: pause, agent: 2, from: 2.5, until: 3}
  - {kind: clock, agent: 4, offset: 0.02, drift_ppm: 50}
)";

std::string with_every_fault() {
  return replaced(kBase, "time_model:", kEveryFault + "time_model:");
}

TEST(FaultSchedule, NoFaultsListMeansNoFaults) {
  EXPECT_TRUE(parse_scenario(kBase, "base.yaml").faults.empty());
  const Scenario s = parse_scenario(kBase + "faults: []\n", "empty.yaml");
  EXPECT_TRUE(s.faults.empty());
  EXPECT_NE(to_yaml(s).find("\nfaults: []\n"), std::string::npos) << to_yaml(s);
}

TEST(FaultSchedule, EveryKindParsesToItsFields) {
  const std::string text = with_every_fault();
  const Scenario s = parse_scenario(text, "faults.yaml");
  ASSERT_EQ(s.faults.size(), 13u);
  const auto& f = s.faults;
  for (std::size_t k = 0; k < f.size(); ++k) {
    EXPECT_EQ(f[k].line, line_in(text, "faults:") + 1 + static_cast<int>(k) + (k > 1 ? 4 : 0))
        << "faults[" << k << "] is at the line of its map";
  }

  EXPECT_EQ(f[0].kind, FaultKind::kLoss);
  EXPECT_EQ(f[0].from, 1.0);
  EXPECT_EQ(f[0].until, 3.0);
  EXPECT_TRUE(f[0].all_links) << "links default to all";
  EXPECT_EQ(f[0].p, 0.3);

  EXPECT_EQ(f[1].kind, FaultKind::kBurstLoss);
  EXPECT_EQ(f[1].from, 0.0) << "from defaults to 0";
  EXPECT_EQ(f[1].until, kInf) << "until defaults to the end";
  EXPECT_FALSE(f[1].all_links);
  EXPECT_EQ(f[1].links, (std::vector<std::pair<int, int>>{{0, 1}, {1, 0}}));
  EXPECT_EQ(f[1].p_enter, 0.05);
  EXPECT_EQ(f[1].p_leave, 0.25);
  EXPECT_EQ(f[1].p_bad, 0.9);
  EXPECT_EQ(f[1].p_good, 0.0) << "p_good defaults to 0";

  EXPECT_EQ(f[2].kind, FaultKind::kDelay);
  EXPECT_EQ(f[2].from, 0.5);
  EXPECT_EQ(f[2].links, (std::vector<std::pair<int, int>>{{3, 0}}))
      << "a link along the edge (1, 4) in the other orientation";
  EXPECT_EQ(f[2].latency, 0.2);
  EXPECT_EQ(f[2].jitter, 0.0) << "jitter defaults to 0";

  EXPECT_EQ(f[3].kind, FaultKind::kDuplicate);
  EXPECT_EQ(f[3].from, 0.0);
  EXPECT_EQ(f[3].until, 2.0);
  EXPECT_TRUE(f[3].all_links);
  EXPECT_EQ(f[3].p, 0.1);

  EXPECT_EQ(f[4].kind, FaultKind::kReorder);
  EXPECT_EQ(f[4].links, (std::vector<std::pair<int, int>>{{2, 1}}));
  EXPECT_EQ(f[4].p, 0.2);
  EXPECT_EQ(f[4].extra, 0.05);

  EXPECT_EQ(f[5].kind, FaultKind::kBandwidth);
  EXPECT_EQ(f[5].rate, 20.0);
  EXPECT_TRUE(f[5].all_links);

  EXPECT_EQ(f[6].kind, FaultKind::kPartition);
  EXPECT_EQ(f[6].groups, (std::vector<std::vector<int>>{{0, 1}, {3, 2}}));

  EXPECT_EQ(f[7].kind, FaultKind::kSensingOutage);
  EXPECT_EQ(f[7].agents, (std::vector<int>{1, 2}));

  EXPECT_EQ(f[8].kind, FaultKind::kFixOutage);
  EXPECT_EQ(f[8].from, 2.5);
  EXPECT_EQ(f[8].until, 3.0);

  EXPECT_EQ(f[9].kind, FaultKind::kCrash);
  EXPECT_EQ(f[9].agent, 1);
  EXPECT_EQ(f[9].from, 1.5) << "crash: from = at";
  EXPECT_EQ(f[9].until, 2.5) << "crash: until = restart";
  EXPECT_TRUE(f[9].restart);

  EXPECT_EQ(f[10].kind, FaultKind::kCrash);
  EXPECT_EQ(f[10].agent, 0) << "the leader may crash";
  EXPECT_EQ(f[10].from, 3.0);
  EXPECT_EQ(f[10].until, kInf) << "no restart: dead to the end";
  EXPECT_FALSE(f[10].restart);

  EXPECT_EQ(f[11].kind, FaultKind::kPause);
  EXPECT_EQ(f[11].agent, 1);
  EXPECT_EQ(f[11].from, 2.5) << "a pause may start where a crash of the same agent ends";
  EXPECT_EQ(f[11].until, 3.0);

  EXPECT_EQ(f[12].kind, FaultKind::kClock);
  EXPECT_EQ(f[12].agent, 3);
  EXPECT_EQ(f[12].offset, 0.02);
  EXPECT_EQ(f[12].drift_ppm, 50.0);
  EXPECT_EQ(f[12].until, kInf);

  for (const FaultSpec& x : f) {
    EXPECT_EQ(x.process_fault(), x.kind == FaultKind::kCrash || x.kind == FaultKind::kPause);
  }
}

TEST(FaultSchedule, OptionalFieldsTakeTheirDefaults) {
  const Scenario s = parse_scenario(kBase + R"(faults:
  - {kind: clock, agent: 2}
  - {kind: pause, agent: 3, from: 1}
)",
                                    "defaults.yaml");
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].offset, 0.0);
  EXPECT_EQ(s.faults[0].drift_ppm, 0.0);
  EXPECT_EQ(s.faults[0].from, 0.0);
  EXPECT_EQ(s.faults[0].until, kInf);
  EXPECT_EQ(s.faults[1].from, 1.0);
  EXPECT_EQ(s.faults[1].until, kInf) << "a pause without until lasts to the end";
}

TEST(FaultSchedule, ActiveOverFromUntilExclusive) {
  const Scenario s = parse_scenario(with_every_fault(), "faults.yaml");
  const FaultSpec& loss = s.faults[0];  // [1, 3)
  EXPECT_FALSE(loss.active(0.999));
  EXPECT_TRUE(loss.active(1.0));
  EXPECT_TRUE(loss.active(2.999));
  EXPECT_FALSE(loss.active(3.0));
  EXPECT_TRUE(s.faults[10].active(1e9)) << "a crash without restart lasts forever";
}

TEST(FaultSchedule, OnLinkIsDirected) {
  const Scenario s = parse_scenario(with_every_fault(), "faults.yaml");
  EXPECT_TRUE(s.faults[0].on_link(0, 1)) << "links: all";
  EXPECT_TRUE(s.faults[0].on_link(3, 2));
  const FaultSpec& delay = s.faults[2];  // [[4, 1]]
  EXPECT_TRUE(delay.on_link(3, 0));
  EXPECT_FALSE(delay.on_link(0, 3)) << "the other direction of the edge";
  EXPECT_FALSE(delay.on_link(0, 1));
  const FaultSpec& burst = s.faults[1];  // [[1, 2], [2, 1]]
  EXPECT_TRUE(burst.on_link(0, 1));
  EXPECT_TRUE(burst.on_link(1, 0));
  EXPECT_FALSE(burst.on_link(1, 2));
}

TEST(FaultSchedule, LabelsAreShortAndNumberAgentsFromOne) {
  const Scenario s = parse_scenario(with_every_fault(), "faults.yaml");
  const std::vector<std::string> expected = {
      "loss p=0.3 1-3 s",
      "burst_loss p_enter=0.05 p_leave=0.25 p_bad=0.9 on 1->2,2->1 from 0 s",
      "delay latency=0.2 on 4->1 from 0.5 s",
      "duplicate p=0.1 0-2 s",
      "reorder p=0.2 extra=0.05 on 3->2 from 0 s",
      "bandwidth rate=20 from 2 s",
      "partition [1,2|4,3] 3-3.5 s",
      "sensing_outage agents 2,3 1-2 s",
      "fix_outage 2.5-3 s",
      "crash agent 2 at 1.5 s, restart 2.5 s",
      "crash agent 1 at 3 s",
      "pause agent 2 2.5-3 s",
      "clock agent 4 offset=0.02 drift_ppm=50 from 0 s",
  };
  ASSERT_EQ(s.faults.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(s.faults[k].label(), expected[k]);
}

TEST(FaultSchedule, KindNamesAreTheFileNames) {
  EXPECT_STREQ(to_string(FaultKind::kLoss), "loss");
  EXPECT_STREQ(to_string(FaultKind::kBurstLoss), "burst_loss");
  EXPECT_STREQ(to_string(FaultKind::kSensingOutage), "sensing_outage");
  EXPECT_STREQ(to_string(FaultKind::kFixOutage), "fix_outage");
  EXPECT_STREQ(to_string(FaultKind::kClock), "clock");
}

TEST(FaultSchedule, OneFaultOfEveryKindRoundTrips) {
  const Scenario s = parse_scenario(with_every_fault(), "faults.yaml");
  const std::string text = to_yaml(s);
  const Scenario back = parse_scenario(text, "round-trip.yaml");
  EXPECT_TRUE(SameScenario(s, back)) << text;
  Scenario same_provenance = back;
  same_provenance.source_path = s.source_path;
  same_provenance.pe_edges_auto = s.pe_edges_auto;
  EXPECT_EQ(to_yaml(same_provenance), text) << "to_yaml is a fixed point after one round";
  EXPECT_NE(text.find("{kind: pause, agent: 2, from: 2.5, until: 3}"), std::string::npos) << text;
  EXPECT_NE(text.find("{kind: crash, agent: 2, at: 1.5, restart: 2.5}"), std::string::npos) << text;
  EXPECT_NE(text.find("{kind: crash, agent: 1, at: 3}"), std::string::npos) << text;
  EXPECT_EQ(text.find("until: inf"), std::string::npos) << "an infinite until is omitted";
}

TEST(FaultSchedule, WindowsAreCheckedAgainstTheDurationGivenLaterOrByDefault) {
  const std::string fault = "faults:\n  - {kind: loss, from: 1, until: 8, p: 0.5}\n";
  // kBase's duration (4) comes after the faults: until 8 is past the end.
  const std::string text = replaced(kBase, "time_model:", fault + "time_model:");
  try {
    parse_scenario(text, "late-duration.yaml");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), line_in(text, "until: 8")) << e.what();
    EXPECT_NE(e.reason().find("after the end of the run (duration 4 s)"), std::string::npos)
        << e.what();
  }
  // Without duration the run lasts 10 s.
  const std::string no_duration = replaced(text, "duration: 4\n", "");
  Scenario s;
  ASSERT_NO_THROW(s = parse_scenario(no_duration, "default-duration.yaml"));
  EXPECT_EQ(s.duration, 10.0);
  EXPECT_EQ(s.faults.at(0).until, 8.0);
}

struct BadFault {
  const char* name;
  std::string list;    ///< text after "faults:" appended to kBase (duration 4)
  std::string at;      ///< text of `list` whose line the error must name
  std::string reason;  ///< part of the message
};

void PrintTo(const BadFault& c, std::ostream* os) { *os << c.name; }

class RejectsBadFault : public ::testing::TestWithParam<BadFault> {};

TEST_P(RejectsBadFault, WithItsReasonAtItsLine) {
  const BadFault& c = GetParam();
  const std::string faults = "faults:" + c.list;
  ASSERT_GT(line_in(faults, c.at), 0) << c.at;
  const int line = line_in(kBase + "faults:", "faults:") - 1 + line_in(faults, c.at);
  try {
    const Scenario s = parse_scenario(kBase + faults, "bad.yaml");
    FAIL() << "accepted: " << c.name;
  } catch (const ScenarioError& e) {
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    FaultSchedule, RejectsBadFault,
    ::testing::Values(
        // shape
        BadFault{"NotAList", " {kind: loss, p: 0.1}\n", "faults:", "faults must be a list"},
        BadFault{"EntryNotAMap", "\n  - {kind: loss, p: 0.1}\n  - loss\n", "- loss",
                 "faults[1] must be a map with a 'kind', got 'loss'"},
        BadFault{"MissingKind", "\n  - {kind: loss, p: 0.1}\n  - p: 0.3\n    from: 1\n", "p: 0.3",
                 "missing required key 'kind' in faults[1]; allowed kinds: loss, burst_loss, "
                 "delay, duplicate, reorder, bandwidth, partition, sensing_outage, fix_outage, "
                 "crash, pause, clock"},
        BadFault{"UnknownKind", "\n  - kind: jam\n", "kind: jam",
                 "faults[0].kind must be one of loss, burst_loss, delay, duplicate, reorder, "
                 "bandwidth, partition, sensing_outage, fix_outage, crash, pause, clock; got "
                 "'jam'"},
        BadFault{"UnknownFieldForTheKind", "\n  - kind: loss\n    p: 0.3\n    latency: 0.1\n",
                 "latency: 0.1",
                 "unknown key 'latency' in faults[0] (kind loss); allowed keys: kind, from, until, "
                 "links, p"},
        BadFault{"WindowOnACrash", "\n  - kind: crash\n    agent: 2\n    at: 1\n    until: 2\n",
                 "until: 2",
                 "unknown key 'until' in faults[0] (kind crash); allowed keys: kind, agent, at, "
                 "restart"},
        BadFault{"OwnFieldOfFixOutage", "\n  - {kind: fix_outage, agents: [1]}\n", "kind:",
                 "unknown key 'agents' in faults[0] (kind fix_outage); allowed keys: kind, from, "
                 "until"},
        BadFault{"RepeatedField", "\n  - kind: loss\n    p: 0.3\n    p: 0.4\n", "p: 0.4",
                 "key 'p' repeated in faults[0] (kind loss)"},
        // required fields (reported at the entry)
        BadFault{"LossWithoutP", "\n  - {kind: loss, p: 0.1}\n  - kind: loss\n    from: 1\n",
                 "kind: loss\n    from", "missing required key 'p' in faults[1] (kind loss)"},
        BadFault{"DuplicateWithoutP", "\n  - {kind: duplicate}\n",
                 "kind:", "missing required key 'p' in faults[0] (kind duplicate)"},
        BadFault{"ReorderWithoutP", "\n  - {kind: reorder, extra: 0.1}\n",
                 "kind:", "missing required key 'p' in faults[0] (kind reorder)"},
        BadFault{"ReorderWithoutExtra", "\n  - {kind: reorder, p: 0.1}\n",
                 "kind:", "missing required key 'extra' in faults[0] (kind reorder)"},
        BadFault{"BurstLossWithoutPEnter", "\n  - {kind: burst_loss, p_leave: 0.5, p_bad: 1}\n",
                 "kind:", "missing required key 'p_enter' in faults[0] (kind burst_loss)"},
        BadFault{"BurstLossWithoutPLeave", "\n  - {kind: burst_loss, p_enter: 0.5, p_bad: 1}\n",
                 "kind:", "missing required key 'p_leave'"},
        BadFault{"BurstLossWithoutPBad", "\n  - {kind: burst_loss, p_enter: 0.5, p_leave: 1}\n",
                 "kind:", "missing required key 'p_bad'"},
        BadFault{"DelayWithoutLatency", "\n  - {kind: delay, jitter: 0.1}\n",
                 "kind:", "missing required key 'latency' in faults[0] (kind delay)"},
        BadFault{"BandwidthWithoutRate", "\n  - {kind: bandwidth}\n",
                 "kind:", "missing required key 'rate' in faults[0] (kind bandwidth)"},
        BadFault{"PartitionWithoutGroups", "\n  - {kind: partition, from: 1}\n",
                 "kind:", "missing required key 'groups' in faults[0] (kind partition)"},
        BadFault{"SensingOutageWithoutAgents", "\n  - {kind: sensing_outage}\n",
                 "kind:", "missing required key 'agents' in faults[0] (kind sensing_outage)"},
        BadFault{"CrashWithoutAgent", "\n  - {kind: crash, at: 1}\n",
                 "kind:", "missing required key 'agent' in faults[0] (kind crash)"},
        BadFault{"CrashWithoutAt", "\n  - {kind: crash, agent: 2}\n",
                 "kind:", "missing required key 'at' in faults[0] (kind crash)"},
        BadFault{"PauseWithoutAgent", "\n  - {kind: pause, from: 1, until: 2}\n",
                 "kind:", "missing required key 'agent' in faults[0] (kind pause)"},
        BadFault{"ClockWithoutAgent", "\n  - {kind: clock, offset: 0.1}\n",
                 "kind:", "missing required key 'agent' in faults[0] (kind clock)"},
        // windows (duration 4)
        BadFault{"FromNegative", "\n  - kind: loss\n    p: 0.1\n    from: -1\n", "from: -1",
                 "faults[0].from must be >= 0, got -1"},
        BadFault{"FromAtTheEnd", "\n  - kind: loss\n    p: 0.1\n    from: 4\n", "from: 4",
                 "faults[0].from must be before the end of the run (duration 4 s), got 4"},
        BadFault{"UntilNotAfterFrom", "\n  - kind: loss\n    p: 0.1\n    from: 2\n    until: 2\n",
                 "until: 2", "faults[0].until must be after from (2 s), got 2"},
        BadFault{"UntilBeforeDefaultFrom", "\n  - kind: fix_outage\n    until: -1\n", "until: -1",
                 "faults[0].until must be after from (0 s), got -1"},
        BadFault{"UntilAfterTheEnd", "\n  - kind: pause\n    agent: 1\n    until: 4.5\n",
                 "until: 4.5",
                 "faults[0].until must not be after the end of the run (duration 4 s), got 4.5"},
        BadFault{"UntilNotANumber", "\n  - kind: fix_outage\n    until: never\n", "until: never",
                 "faults[0].until must be a number, got 'never'"},
        BadFault{"CrashAtNegative", "\n  - kind: crash\n    agent: 2\n    at: -0.5\n", "at: -0.5",
                 "faults[0].at must be >= 0, got -0.5"},
        BadFault{"CrashAtTheEnd", "\n  - kind: crash\n    agent: 2\n    at: 4\n", "at: 4",
                 "faults[0].at must be before the end of the run (duration 4 s), got 4"},
        BadFault{"RestartNotAfterAt",
                 "\n  - kind: crash\n    agent: 2\n    at: 2\n    restart: 1\n", "restart: 1",
                 "faults[0].restart must be after at (2 s), got 1"},
        BadFault{"RestartAtTheEnd", "\n  - kind: crash\n    agent: 2\n    at: 2\n    restart: 4\n",
                 "restart: 4",
                 "faults[0].restart must be before the end of the run (duration 4 s), got 4"},
        // values
        BadFault{"LossPAboveOne", "\n  - kind: loss\n    p: 1.5\n", "p: 1.5",
                 "faults[0].p must be in [0, 1], got 1.5"},
        BadFault{"DuplicatePBelowZero", "\n  - kind: duplicate\n    p: -0.1\n", "p: -0.1",
                 "faults[0].p must be in [0, 1], got -0.1"},
        BadFault{"BurstPBadAboveOne",
                 "\n  - kind: burst_loss\n    p_enter: 0.1\n    p_leave: 0.5\n    p_bad: 2\n",
                 "p_bad: 2", "faults[0].p_bad must be in [0, 1], got 2"},
        BadFault{"BurstPGoodBelowZero",
                 "\n  - kind: burst_loss\n    p_enter: 0.1\n    p_leave: 0.5\n    p_bad: 1\n"
                 "    p_good: -1\n",
                 "p_good: -1", "faults[0].p_good must be in [0, 1], got -1"},
        BadFault{"BurstPLeaveZero",
                 "\n  - kind: burst_loss\n    p_enter: 0.1\n    p_leave: 0\n    p_bad: 1\n",
                 "p_leave: 0", "faults[0].p_leave must be > 0 (a burst lasts 1/p_leave samples"},
        BadFault{"NegativeLatency", "\n  - kind: delay\n    latency: -0.1\n", "latency: -0.1",
                 "faults[0].latency must be >= 0, got -0.1"},
        BadFault{"NegativeJitter", "\n  - kind: delay\n    latency: 0.1\n    jitter: -0.1\n",
                 "jitter: -0.1", "faults[0].jitter must be >= 0, got -0.1"},
        BadFault{"ReorderExtraZero", "\n  - kind: reorder\n    p: 0.1\n    extra: 0\n", "extra: 0",
                 "faults[0].extra must be positive, got 0"},
        BadFault{"BandwidthRateZero", "\n  - kind: bandwidth\n    rate: 0\n", "rate: 0",
                 "faults[0].rate must be positive, got 0"},
        BadFault{"ClockThatStops", "\n  - kind: clock\n    agent: 1\n    drift_ppm: -1000000\n",
                 "drift_ppm:", "faults[0].drift_ppm must be > -1000000"},
        // agents and links
        BadFault{"CrashOfAnUnknownAgent", "\n  - kind: crash\n    agent: 5\n    at: 1\n",
                 "agent: 5", "faults[0].agent names agent 5, but the agents are 1..4"},
        BadFault{"PauseOfAgentZero", "\n  - kind: pause\n    agent: 0\n", "agent: 0",
                 "faults[0].agent names agent 0, but the agents are 1..4"},
        BadFault{"ClockOfAnUnknownAgent", "\n  - kind: clock\n    agent: 9\n", "agent: 9",
                 "names agent 9"},
        BadFault{"SensingOutageOfAnUnknownAgent",
                 "\n  - kind: sensing_outage\n    agents: [2, 7]\n",
                 "agents:", "faults[0].agents[1] names agent 7, but the agents are 1..4"},
        BadFault{"SensingOutageWithNoAgents", "\n  - kind: sensing_outage\n    agents: []\n",
                 "agents:", "faults[0].agents must list at least one agent"},
        BadFault{"SensingOutageAgentTwice", "\n  - kind: sensing_outage\n    agents: [2, 2]\n",
                 "agents:", "faults[0].agents[1]: agent 2 is listed twice"},
        BadFault{"LinkBetweenNonNeighbours",
                 "\n  - kind: loss\n    p: 0.1\n    links:\n      - [1, 2]\n      - [1, 3]\n",
                 "[1, 3]", "faults[0].links[1]: agents 1 and 3 are not neighbours"},
        BadFault{"LinkOfAnUnknownAgent", "\n  - kind: loss\n    p: 0.1\n    links: [[1, 5]]\n",
                 "links:", "faults[0].links[0][1] names agent 5, but the agents are 1..4"},
        BadFault{"LinkNotAPair", "\n  - kind: loss\n    p: 0.1\n    links: [[1, 2, 3]]\n",
                 "links:", "faults[0].links[0] must be a pair of agent ids [i, j]"},
        BadFault{"LinkListedTwice",
                 "\n  - kind: delay\n    latency: 0.1\n    links: [[2, 3], [2, 3]]\n",
                 "links:", "faults[0].links[1]: the link 2 -> 3 is listed twice"},
        BadFault{"LinksEmpty", "\n  - kind: loss\n    p: 0.1\n    links: []\n",
                 "links:", "faults[0].links must list at least one link [from, to] (or be 'all')"},
        BadFault{"LinksNeitherAllNorAList", "\n  - kind: loss\n    p: 0.1\n    links: some\n",
                 "links: some",
                 "faults[0].links must be 'all' or a list of links [[from, to], ...], got 'some'"},
        // partitions
        BadFault{"PartitionGroupsOverlap",
                 "\n  - kind: partition\n    groups:\n      - [1, 2]\n      - [2, 3, 4]\n",
                 "[2, 3, 4]",
                 "faults[0].groups[1][0]: agent 2 is already in faults[0].groups[0] (every agent "
                 "must be in exactly one group)"},
        BadFault{"PartitionAgentTwiceInAGroup",
                 "\n  - kind: partition\n    groups: [[1, 1, 2], [3, 4]]\n",
                 "groups:", "agent 1 is listed twice in faults[0].groups[0]"},
        BadFault{"PartitionMissesAnAgent", "\n  - kind: partition\n    groups: [[1, 2], [3]]\n",
                 "groups:",
                 "faults[0].groups leaves out agent(s) 4 (every agent must be in exactly one "
                 "group)"},
        BadFault{"PartitionOfOneGroup", "\n  - kind: partition\n    groups: [[1, 2, 3, 4]]\n",
                 "groups:", "faults[0].groups must list at least 2 groups, got 1"},
        BadFault{"PartitionWithAnEmptyGroup",
                 "\n  - kind: partition\n    groups:\n      - [1, 2, 3, 4]\n      - []\n", "- []",
                 "faults[0].groups[1] is an empty group"},
        BadFault{"PartitionGroupNotAList", "\n  - kind: partition\n    groups: [[1, 2], 3]\n",
                 "groups:", "faults[0].groups[1] must be a list of agent ids, got '3'"},
        BadFault{"PartitionOfAnUnknownAgent",
                 "\n  - kind: partition\n    groups: [[1, 2], [3, 4, 9]]\n",
                 "groups:", "faults[0].groups[1][2] names agent 9"},
        // process faults of one agent
        BadFault{"CrashOverlapsCrash",
                 "\n  - {kind: crash, agent: 2, at: 1, restart: 3}\n"
                 "  - {kind: crash, agent: 3, at: 2}\n  - {kind: crash, agent: 2, at: 2.5}\n",
                 "agent: 2, at: 2.5",
                 "faults[2]: the crash of agent 2 over [2.5, end) overlaps the crash of agent 2 "
                 "over [1, 3) at line"},
        BadFault{"PauseOverlapsCrash",
                 "\n  - {kind: crash, agent: 2, at: 1}\n  - {kind: pause, agent: 2, from: 3, "
                 "until: 3.5}\n",
                 "kind: pause",
                 "faults[1]: the pause of agent 2 over [3, 3.5) overlaps the crash of agent 2 "
                 "over [1, end)"},
        BadFault{"PauseOverlapsPause",
                 "\n  - {kind: pause, agent: 4, from: 1, until: 2}\n  - {kind: pause, agent: 4, "
                 "from: 0.5, until: 1.5}\n",
                 "from: 0.5", "overlaps the pause of agent 4 over [1, 2)"}),
    [](const ::testing::TestParamInfo<BadFault>& info) { return info.param.name; });

// --- warnings ---------------------------------------------------------------------------------

bool has_warning(const Scenario& s, const std::string& part) {
  return std::any_of(s.warnings.begin(), s.warnings.end(),
                     [&](const std::string& w) { return w.find(part) != std::string::npos; });
}

std::string paper_text(const std::string& file) {
  std::ifstream in(scenario_path(file));
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// lem:necessary: for the paper's formation (n = 4, m = 4, d = 3) at least 1 bearing must be PE.
TEST(ScenarioWarnings, TooFewPeEdgesForLemma3) {
  const std::string text = replaced(paper_text("paper-decentralized.yaml"),
                                    "pe_edges: [[1, 2], [1, 4]]", "pe_edges: []");
  const Scenario s = parse_scenario(text, "few.yaml");
  ASSERT_GT(lemma3_min_pe_edges(4, 4, 3), 0);
  EXPECT_TRUE(has_warning(s, "Lemma 3")) << join_warnings(s);
  EXPECT_FALSE(has_warning(s, "not BPE")) << "the motion itself is BPE" << join_warnings(s);
}

TEST(ScenarioWarnings, ListedPeEdgeThatIsNotPeOnTheMotion) {
  const std::string text = replaced(paper_text("paper-decentralized.yaml"),
                                    "pe_edges: [[1, 2], [1, 4]]", "pe_edges: [[1, 2], [2, 3]]");
  const Scenario s = parse_scenario(text, "notpe.yaml");
  EXPECT_TRUE(has_warning(s, "edge (2, 3) is listed in pe_edges but its bearing is not PE"))
      << join_warnings(s);
  EXPECT_FALSE(has_warning(s, "edge (1, 2)")) << join_warnings(s);
  EXPECT_EQ(s.pe_flags(), (std::vector<bool>{true, true, false, false}))
      << "an explicit list is kept as written";
}

TEST(ScenarioWarnings, StaticFormationIsNotBpe) {
  // Without the sinusoid the paper's formation is a fixed square: no bearing is PE.
  std::string text = paper_text("paper-decentralized.yaml");
  const std::size_t at = text.find("      - sinusoid:");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) - at + 1);
  text = replaced(text, "pe_edges: [[1, 2], [1, 4]]", "pe_edges: auto");
  const Scenario s = parse_scenario(text, "static.yaml");
  EXPECT_LT(s.analysis.bpe_level, kBpeWarningLevel);
  EXPECT_TRUE(has_warning(s, "is not BPE")) << join_warnings(s);
  EXPECT_TRUE(has_warning(s, "Lemma 3")) << join_warnings(s);
  EXPECT_EQ(s.pe_flags(), std::vector<bool>(4, false));
}

TEST(AutoPeEdges, PaperScenarioPicksEdges12And14) {
  const Scenario s = load_scenario(scenario_path("paper-centralized.yaml").string());
  ASSERT_TRUE(s.pe_edges_auto);
  ASSERT_EQ(s.analysis.pe_level.size(), 4u);
  EXPECT_EQ(s.pe_flags(), (std::vector<bool>{true, false, false, true}));
  // The constant bearings g23, g34 are far below the threshold, g12, g14 far above it.
  EXPECT_LT(s.analysis.pe_level[1], kDefaultPeThreshold / 10);
  EXPECT_LT(s.analysis.pe_level[2], kDefaultPeThreshold / 10);
  EXPECT_GT(s.analysis.pe_level[0], 10 * kDefaultPeThreshold);
  EXPECT_GT(s.analysis.pe_level[3], 10 * kDefaultPeThreshold);
  EXPECT_NE(to_yaml(s).find("pe_edges: [[1, 2], [1, 4]]"), std::string::npos)
      << "to_yaml writes the resolved list";
}

/// n agents on a path graph.
std::string path_scenario(int n) {
  std::string text = "name: big\ndimension: 2\nmotion: controlled\nagents:\n";
  for (int i = 1; i <= n; ++i) {
    std::string p = "[";  // appended: GCC 12 warns (-Wrestrict) on "[" + std::to_string(i)
    p += std::to_string(i) + ", " + std::to_string(i % 2) + "]";
    text += "  - {id: " + std::to_string(i) + ", initial: {p: " + p +
            "}, trajectory: [{constant: " + p + "}]}\n";
  }
  text += "edges:\n";
  for (int i = 1; i < n; ++i) {
    text += "  - [" + std::to_string(i) + ", " + std::to_string(i + 1) + "]\n";
  }
  return text + "leader: 1\nduration: 1\n";
}

TEST(ScenarioFile, MoreAgentsThanSupportedIsAnErrorAtTheAgentsList) {
  // One more than supported: refused before anything else is read about them; in one process
  // kMaxAgentsInProcess, in a run over DDS kMaxAgents (the topics' bounds).
  for (const auto& [n, options] :
       {std::pair{kMaxAgentsInProcess + 1, LoadOptions{.formation_analysis = false}},
        std::pair{kMaxAgents + 1,
                  LoadOptions{.formation_analysis = false, .max_agents = kMaxAgents}}}) {
    const std::string text = path_scenario(n);
    try {
      parse_scenario(text, "big.yaml", options);
      ADD_FAILURE() << "no error for " << n << " agents";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.line(), line_in(text, "agents:") + 1);  // the list, from its first entry
      EXPECT_NE(e.reason().find("at most " + std::to_string(n - 1) + " are supported"),
                std::string::npos)
          << e.what();
    }
  }
  // A run over DDS's limit is not one process's.
  EXPECT_EQ(parse_scenario(path_scenario(kMaxAgents + 1), "big.yaml",
                           LoadOptions{.formation_analysis = false})
                .n(),
            kMaxAgents + 1);
}

TEST(ScenarioFile, MoreFaultsThanSupportedIsAnError) {
  std::string text = kBase + "faults:\n";
  for (int q = 0; q <= kMaxFaults; ++q) {
    text += "  - {kind: sensing_outage, from: 1, until: 2, agents: [2]}\n";
  }
  try {
    parse_scenario(text, "faults.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), line_in(text, "faults:") + 1);  // the list, from its first entry
    EXPECT_NE(e.reason().find("at most " + std::to_string(kMaxFaults)), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bpe

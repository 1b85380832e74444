// Scenario files: the shipped scenarios load and say what they claim (Section VI of the paper, a
// BPE but not IBR 3-D ring, a 2-D formation), to_yaml round-trips, every kind of bad input is
// rejected with its reason at its line, and the BPE warnings appear when they should.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
                 "kappa_o1, kappa_o2"},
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

}  // namespace
}  // namespace bpe

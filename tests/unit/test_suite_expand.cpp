// From suites to runs: dotted keys, the words leader / last / halves / leader_alone, sweeps x
// seeds, per_scenario, modes, and the errors of a case whose scenario does not load.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "bpe/suite/runs.hpp"
#include "bpe/suite/suite.hpp"

namespace {

using namespace bpe::suite;

std::string scenarios_dir() {
  const char* env = std::getenv("BPE_SOURCE_DIR");
  return std::string(env != nullptr ? env : BPE_TEST_SOURCE_DIR) + "/scenarios/";
}

/// A suite over the paper's closed loop (n = 4, leader 1) and the ring (n = 10, leader 1).
SuiteSpec suite_of(const std::string& cases, const std::string& extra = "") {
  const std::string text = "name: t\nscenarios: [" + scenarios_dir() + "paper-closed-loop.yaml, " +
                           scenarios_dir() + "ring10-bpe.yaml]\nseeds: [1, 7]\nduration: 2\n" +
                           extra + "cases:\n" + cases;
  return parse_suite(text, "/tmp/t.yaml");
}

TEST(SuiteSetDotted, CreatesMapsAndReplacesValues) {
  YAML::Node root = YAML::Load("a: 1\nnetwork: {neighbor: {loss: 0.1, latency: 0.02}}\n");
  set_dotted(root, "network.neighbor.loss", YAML::Load("0.3"));
  set_dotted(root, "network.sensing.latency", YAML::Load("0.05"));
  set_dotted(root, "b", YAML::Load("[1, 2]"));
  EXPECT_EQ(root["network"]["neighbor"]["loss"].Scalar(), "0.3");
  EXPECT_EQ(root["network"]["neighbor"]["latency"].Scalar(), "0.02");  // untouched
  EXPECT_EQ(root["network"]["sensing"]["latency"].Scalar(), "0.05");    // created
  EXPECT_EQ(root["b"].size(), 2u);
  EXPECT_EQ(root["a"].Scalar(), "1");
}

TEST(SuiteSetDotted, RefusesToDescendIntoAValue) {
  YAML::Node root = YAML::Load("a: 1\n");
  try {
    set_dotted(root, "a.b", YAML::Load("2"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'a' is not a map"), std::string::npos) << e.what();
  }
}

std::vector<std::vector<int>> groups_of(const YAML::Node& f) {
  return f["groups"].as<std::vector<std::vector<int>>>();
}

TEST(SuiteWords, LeaderAndLast) {
  const YAML::Node f = YAML::Load(
      "{kind: crash, agent: last, agents: [leader, 2, last], links: [[leader, last], [2, 3]], "
      "note: leader}");
  const YAML::Node g = substitute_words(f, 10, 2);
  EXPECT_EQ(g["agent"].as<int>(), 10);
  EXPECT_EQ(g["agents"].as<std::vector<int>>(), (std::vector<int>{3, 2, 10}));
  EXPECT_EQ(g["links"][0].as<std::vector<int>>(), (std::vector<int>{3, 10}));
  EXPECT_EQ(g["kind"].Scalar(), "crash");
  EXPECT_EQ(g["note"].Scalar(), "leader");  // only keys that name agents
  EXPECT_EQ(f["agent"].Scalar(), "last");   // the suite's node is left as written
}

TEST(SuiteWords, NamedGroups) {
  const YAML::Node halves = YAML::Load("{kind: partition, groups: halves}");
  EXPECT_EQ(groups_of(substitute_words(halves, 4, 0)),
            (std::vector<std::vector<int>>{{1, 2}, {3, 4}}));
  EXPECT_EQ(groups_of(substitute_words(halves, 5, 0)),
            (std::vector<std::vector<int>>{{1, 2}, {3, 4, 5}}));
  const YAML::Node alone = YAML::Load("{kind: partition, groups: leader_alone}");
  EXPECT_EQ(groups_of(substitute_words(alone, 4, 2)),
            (std::vector<std::vector<int>>{{3}, {1, 2, 4}}));
  const YAML::Node listed = YAML::Load("{kind: partition, groups: [[leader], [2, last]]}");
  EXPECT_EQ(groups_of(substitute_words(listed, 6, 0)),
            (std::vector<std::vector<int>>{{1}, {2, 6}}));
}

TEST(SuiteExpand, SweepTimesSeedsTimesScenarios) {
  const SuiteSpec s = suite_of(
      "  - name: base\n"
      "  - name: loss\n"
      "    sweep: {key: network.neighbor.loss, values: [0, 0.25, 0.5]}\n"
      "  - name: late\n"
      "    set: {network.neighbor.latency: 0.05}\n"
      "  - name: rt-only\n"
      "    modes: [realtime]\n");
  const auto bases = load_scenarios(s);
  ASSERT_EQ(bases.size(), 2u);
  EXPECT_EQ(bases[0].name, "paper-closed-loop");
  EXPECT_DOUBLE_EQ(bases[1].parsed.duration, 2.0);  // the suite's duration
  const auto runs = expand(s, bases, Mode::kSim);
  // base 2x2, loss 3x2x2, late 2x2, rt-only 2x2
  ASSERT_EQ(runs.size(), 4u + 12u + 4u + 4u);

  EXPECT_TRUE(runs[0].is_reference);
  EXPECT_EQ(runs[0].dir, "base/paper-closed-loop/seed-1");
  EXPECT_EQ(runs[1].seed, 7u);
  EXPECT_EQ(runs[1].scenario.seed, 7u);
  EXPECT_DOUBLE_EQ(runs[1].scenario.duration, 2.0);
  EXPECT_NE(runs[1].yaml.find("seed: 7"), std::string::npos);

  // The loss sweep, in order: scenario, value, seed.
  const RunSpec& l = runs[4 + 3];  // paper, value 0.25, seed 7
  EXPECT_EQ(l.sweep_key, "network.neighbor.loss");
  EXPECT_EQ(l.sweep_value, "0.25");
  EXPECT_EQ(l.sweep_index, 1);
  EXPECT_EQ(l.seed, 7u);
  EXPECT_FALSE(l.is_reference);
  EXPECT_DOUBLE_EQ(l.scenario.network.neighbor.loss, 0.25);
  EXPECT_EQ(l.dir, "loss/paper-closed-loop/seed-7-network.neighbor.loss=0.25");
  const RunSpec& ring = runs[4 + 6 + 5];  // ring, value 0.5, seed 7
  EXPECT_EQ(ring.scenario.n(), 10);
  EXPECT_DOUBLE_EQ(ring.scenario.network.neighbor.loss, 0.5);

  const RunSpec& late = runs[16];
  EXPECT_DOUBLE_EQ(late.scenario.network.neighbor.latency, 0.05);
  EXPECT_DOUBLE_EQ(late.scenario.network.neighbor.loss, 0.0);

  for (std::size_t k = 20; k < 24; ++k) {
    EXPECT_TRUE(runs[k].skipped);
    EXPECT_TRUE(runs[k].yaml.empty());
  }
  EXPECT_FALSE(expand(s, bases, Mode::kRealtime)[20].skipped);
}

TEST(SuiteExpand, RunTextLoadsToTheSameScenario) {
  const SuiteSpec s = suite_of("  - name: late\n    set: {network.neighbor.latency: 0.03}\n");
  const auto bases = load_scenarios(s);
  const auto runs = expand(s, bases, Mode::kSim);
  const bpe::Scenario again = bpe::parse_scenario(runs[1].yaml, runs[1].scenario.source_path);
  EXPECT_EQ(bpe::to_yaml(again), bpe::to_yaml(runs[1].scenario));
}

TEST(SuiteExpand, PerScenarioReplacesOnlyTheKeysGiven) {
  const SuiteSpec s = suite_of(
      "  - name: c\n"
      "    set: {network.neighbor.latency: 0.03, network.neighbor.jitter: 0.01}\n"
      "    per_scenario:\n"
      "      ring10-bpe: {set: {network.neighbor.loss: 0.2}}\n");
  const auto bases = load_scenarios(s);
  const auto runs = expand(s, bases, Mode::kSim);
  EXPECT_DOUBLE_EQ(runs[0].scenario.network.neighbor.latency, 0.03);
  EXPECT_DOUBLE_EQ(runs[0].scenario.network.neighbor.loss, 0.0);
  EXPECT_DOUBLE_EQ(runs[2].scenario.network.neighbor.latency, 0.0);  // set replaced
  EXPECT_DOUBLE_EQ(runs[2].scenario.network.neighbor.loss, 0.2);
}

TEST(SuiteExpand, PerScenarioExpectations) {
  const SuiteSpec s = suite_of(
      "  - name: c\n"
      "    expect: {final_err_p_max: 0.5}\n"
      "    per_scenario:\n"
      "      ring10-bpe: {expect: {final_err_p_max: 9, peak_err_p_max: 20}, expect_fail: true}\n"
      "  - name: d\n"
      "    per_scenario:\n"
      "      paper-closed-loop: {expect_fail: true}\n");
  const auto bases = load_scenarios(s);
  try {
    expand(s, bases, Mode::kSim);
    FAIL() << "expect_fail without any bound accepted";
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.line(), 10) << e.what();
    EXPECT_NE(e.reason().find("expect_fail: true needs an expect"), std::string::npos) << e.what();
  }
  SuiteSpec ok = s;
  ok.cases.pop_back();
  const auto runs = expand(ok, bases, Mode::kSim);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_DOUBLE_EQ(*runs[0].expect.final_err_p_max, 0.5);
  EXPECT_FALSE(runs[0].expect.peak_err_p_max);
  EXPECT_FALSE(runs[0].expect_fail);
  EXPECT_DOUBLE_EQ(*runs[2].expect.final_err_p_max, 9.0);
  EXPECT_DOUBLE_EQ(*runs[2].expect.peak_err_p_max, 20.0);
  EXPECT_TRUE(runs[2].expect_fail);
}

TEST(SuiteExpand, PerScenarioMustNameAScenario) {
  const SuiteSpec s = suite_of(
      "  - name: c\n"
      "    per_scenario:\n"
      "      hexagon: {set: {network.neighbor.loss: 0.2}}\n");
  const auto bases = load_scenarios(s);
  try {
    expand(s, bases, Mode::kSim);
    FAIL();
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.line(), 8);
    EXPECT_NE(e.reason().find("'hexagon'"), std::string::npos) << e.what();
  }
}

TEST(SuiteExpand, BadValueIsASuiteErrorWithTheScenariosMessage) {
  const SuiteSpec s = suite_of("  - name: fine\n  - name: too-lossy\n    set: {network.neighbor.loss: 2}\n");
  const auto bases = load_scenarios(s);
  try {
    expand(s, bases, Mode::kSim);
    FAIL();
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.file(), "/tmp/t.yaml");
    EXPECT_EQ(e.line(), 7);  // the case
    EXPECT_NE(e.reason().find("case 'too-lossy'"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("paper-closed-loop"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("must be in [0, 1]"), std::string::npos) << e.what();
  }
}

TEST(SuiteExpand, KeyIntoAValueIsASuiteError) {
  const SuiteSpec s = suite_of("  - name: c\n    set: {duration_s.x: 1, leader.id: 2}\n");
  const auto bases = load_scenarios(s);
  try {
    expand(s, bases, Mode::kSim);
    FAIL();
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.line(), 6);
    EXPECT_NE(e.reason().find("'leader' is not a map"), std::string::npos) << e.what();
  }
}

TEST(SuiteExpand, ExpectationsNeedWhatTheyMeasure) {
  const std::string cases[] = {
      "  - name: c\n    expect: {reconverge_s_max: 1}\n",
      "  - name: c\n    faults: [{kind: crash, agent: last, at: 1}]\n    expect: "
      "{reconverge_s_max: 1}\n",
      "  - name: c\n    faults: [{kind: loss, p: 0.1, from: 0.5, until: 1}]\n    expect: "
      "{detect_s_max: 1}\n",
      "  - name: c\n    faults: [{kind: partition, from: 0.5, until: 1, groups: halves}]\n    "
      "expect: {delivery_ratio_tol: 0.1}\n",
  };
  const char* says[] = {"reconverge_s_max needs a fault window",
                        "every fault of the run lasts to the end", "detect_s_max needs a crash",
                        "loss faults only"};
  for (int k = 0; k < 4; ++k) {
    const SuiteSpec s = suite_of(cases[k]);
    const auto bases = load_scenarios(s);
    try {
      expand(s, bases, Mode::kSim);
      FAIL() << cases[k];
    } catch (const SuiteError& e) {
      EXPECT_NE(e.reason().find(says[k]), std::string::npos) << e.what();
      EXPECT_GE(e.line(), 7) << e.what();
    }
  }
}

TEST(SuiteExpand, FaultsAppendedWithTheWordsReplaced) {
  const SuiteSpec s = suite_of(
      "  - name: cut\n"
      "    faults: [{kind: partition, from: 0.5, until: 1.5, groups: halves},\n"
      "             {kind: pause, agent: last, from: 1, until: 1.2}]\n");
  const auto bases = load_scenarios(s);
  const auto runs = expand(s, bases, Mode::kSim);
  const bpe::Scenario& paper = runs[0].scenario;
  ASSERT_EQ(paper.faults.size(), 2u);
  EXPECT_EQ(paper.faults[0].kind, bpe::FaultKind::kPartition);
  EXPECT_EQ(paper.faults[0].groups, (std::vector<std::vector<int>>{{0, 1}, {2, 3}}));  // 0-based
  EXPECT_EQ(paper.faults[1].agent, 3);
  const bpe::Scenario& ring = runs[2].scenario;
  EXPECT_EQ(ring.faults[0].groups,
            (std::vector<std::vector<int>>{{0, 1, 2, 3, 4}, {5, 6, 7, 8, 9}}));
  EXPECT_EQ(ring.faults[1].agent, 9);
}

TEST(SuiteExpand, BadFaultReportedAtItsSuiteLine) {
  const SuiteSpec s = suite_of(
      "  - name: cut\n"
      "    faults:\n"
      "      - {kind: loss, p: 0.1, from: 0.5, until: 1}\n"
      "      - {kind: pause, agent: 11, from: 1, until: 1.2}\n");
  const auto bases = load_scenarios(s);
  try {
    expand(s, bases, Mode::kSim);
    FAIL();
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.line(), 9) << e.what();
    EXPECT_NE(e.reason().find("fault 2"), std::string::npos) << e.what();
  }
}

TEST(SuiteExpand, ScenarioFileErrorsCarryTheirOwnLine) {
  const SuiteSpec s = parse_suite("scenarios: [/nonexistent/x.yaml]\ncases: [{name: c}]\n",
                                  "/tmp/t.yaml");
  try {
    load_scenarios(s);
    FAIL();
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(e.reason().find("/nonexistent/x.yaml"), std::string::npos) << e.what();
  }
}

TEST(SuiteExpand, RunDirs) {
  EXPECT_EQ(run_dir("c", "s", 3, "", ""), "c/s/seed-3");
  EXPECT_EQ(run_dir("c", "s", 3, "a.b", "0.5"), "c/s/seed-3-a.b=0.5");
}

}  // namespace

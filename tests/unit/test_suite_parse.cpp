// Suite files: what a good file gives, and bad files refused at the right line with the problem.
#include <gtest/gtest.h>

#include <string>

#include "bpe/suite/suite.hpp"

namespace {

using bpe::suite::Mode;
using bpe::suite::parse_suite;
using bpe::suite::SuiteError;

const char* kGood = R"(name: robust
description: two cases
scenarios: [../scenarios/a.yaml, /abs/b.yaml]
seeds: [3, 1]
mode: lockstep
duration: 4
reconverge_factor: 2
cases:
  - name: baseline
    expect: {final_err_p_max: 0.2, rms_err_p_max: 0.1}
  - name: cut
    description: a partition
    faults: [{kind: partition, from: 1, until: 2, groups: halves}]
    set: {network.neighbor.latency: 0.05}
    expect: {reconverge_s_max: 3, peak_err_p_max: 9}
    expect_fail: true
    modes: [realtime, lockstep]
    per_scenario:
      b: {faults: []}
  - name: sweep
    sweep: {key: network.neighbor.loss, values: [0, 0.5]}
)";

TEST(SuiteParse, GoodFileGivesEveryField) {
  const auto s = parse_suite(kGood, "/x/suites/robust.yaml");
  EXPECT_EQ(s.name, "robust");
  EXPECT_EQ(s.description, "two cases");
  ASSERT_EQ(s.scenarios.size(), 2u);
  EXPECT_EQ(s.scenarios[0].path, "/x/scenarios/a.yaml");  // relative to the suite file
  EXPECT_EQ(s.scenarios[0].line, 3);
  EXPECT_EQ(s.scenarios[1].path, "/abs/b.yaml");
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{3, 1}));
  ASSERT_TRUE(s.mode);
  EXPECT_EQ(*s.mode, Mode::kLockstep);
  ASSERT_TRUE(s.duration);
  EXPECT_DOUBLE_EQ(*s.duration, 4.0);
  EXPECT_DOUBLE_EQ(s.reconverge_factor, 2.0);
  ASSERT_EQ(s.cases.size(), 3u);

  const auto& base = s.cases[0];
  EXPECT_EQ(base.name, "baseline");
  EXPECT_EQ(base.line, 9);
  EXPECT_DOUBLE_EQ(*base.expect.final_err_p_max, 0.2);
  EXPECT_DOUBLE_EQ(*base.expect.rms_err_p_max, 0.1);
  EXPECT_FALSE(base.expect.reconverge_s_max);
  EXPECT_FALSE(base.expect_fail);
  EXPECT_TRUE(base.modes.empty());

  const auto& cut = s.cases[1];
  EXPECT_EQ(cut.change.faults.size(), 1u);
  ASSERT_EQ(cut.change.set.size(), 1u);
  EXPECT_EQ(cut.change.set[0].key, "network.neighbor.latency");
  EXPECT_EQ(cut.change.set[0].value.Scalar(), "0.05");
  EXPECT_TRUE(cut.expect_fail);
  EXPECT_EQ(cut.modes, (std::vector<Mode>{Mode::kRealtime, Mode::kLockstep}));
  ASSERT_EQ(cut.per_scenario.size(), 1u);
  EXPECT_EQ(cut.per_scenario[0].scenario, "b");
  ASSERT_TRUE(cut.per_scenario[0].faults);
  EXPECT_EQ(cut.per_scenario[0].faults->size(), 0u);
  EXPECT_FALSE(cut.per_scenario[0].set);  // not given: the case's set is kept

  const auto& sw = s.cases[2];
  ASSERT_TRUE(sw.sweep);
  EXPECT_EQ(sw.sweep->key, "network.neighbor.loss");
  ASSERT_EQ(sw.sweep->values.size(), 2u);
  EXPECT_EQ(sw.sweep->values[1].Scalar(), "0.5");
}

TEST(SuiteParse, Defaults) {
  const auto s = parse_suite("scenarios: [a.yaml]\ncases: [{name: only}]\n", "dir/my-suite.yaml");
  EXPECT_EQ(s.name, "my-suite");  // the file's stem
  EXPECT_EQ(s.scenarios[0].path, "dir/a.yaml");
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{1}));
  EXPECT_FALSE(s.mode);
  EXPECT_FALSE(s.duration);
  EXPECT_DOUBLE_EQ(s.reconverge_factor, 1.5);
}

TEST(SuiteParse, ModeWords) {
  EXPECT_EQ(bpe::suite::parse_mode("sim"), Mode::kSim);
  EXPECT_EQ(bpe::suite::parse_mode("realtime"), Mode::kRealtime);
  EXPECT_FALSE(bpe::suite::parse_mode("Sim"));
  EXPECT_STREQ(bpe::suite::to_string(Mode::kLockstep), "lockstep");
}

struct BadFile {
  const char* what;
  const char* text;
  int line;
  const char* says;  ///< a part of the reason
};

class SuiteParseBad : public ::testing::TestWithParam<BadFile> {};

TEST_P(SuiteParseBad, RefusedAtTheLine) {
  const BadFile& b = GetParam();
  try {
    parse_suite(b.text, "s.yaml");
    FAIL() << b.what << ": accepted";
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.file(), "s.yaml") << b.what;
    EXPECT_EQ(e.line(), b.line) << b.what << ": " << e.what();
    EXPECT_NE(e.reason().find(b.says), std::string::npos) << b.what << ": " << e.what();
    const std::string prefix = "s.yaml:" + std::to_string(b.line) + ": ";
    if (b.line > 0) {
      EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    }
  }
}

const BadFile kBad[] = {
    {"unknown top key", "scenarios: [a.yaml]\ncases: [{name: x}]\nsedes: [1]\n", 3,
     "unknown key 'sedes'"},
    {"missing cases", "name: x\nscenarios: [a.yaml]\n", 1, "missing required key 'cases'"},
    {"missing scenarios", "cases: [{name: x}]\n", 1, "missing required key 'scenarios'"},
    {"unknown case key", "scenarios: [a.yaml]\ncases:\n  - name: x\n    fautls: []\n", 4,
     "unknown key 'fautls'"},
    {"unknown expect key",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect:\n      final_err_max: 1\n", 5,
     "unknown key 'final_err_max'"},
    {"missing case name", "scenarios: [a.yaml]\ncases:\n  - expect: {final_err_p_max: 1}\n", 3,
     "missing required key 'name'"},
    {"repeated case name", "scenarios: [a.yaml]\ncases:\n  - name: x\n  - name: y\n  - name: x\n",
     5, "repeated"},
    {"bad mode", "scenarios: [a.yaml]\nmode: fast\ncases: [{name: x}]\n", 2,
     "must be one of sim, lockstep, realtime"},
    {"bad case mode", "scenarios: [a.yaml]\ncases:\n  - name: x\n    modes: [sim, live]\n", 4,
     "must be one of"},
    {"seed not an integer", "scenarios: [a.yaml]\nseeds: [1,\n  2.5]\ncases: [{name: x}]\n", 3,
     "must be an integer"},
    {"negative seed", "scenarios: [a.yaml]\nseeds: [-1]\ncases: [{name: x}]\n", 2,
     "must be an integer"},
    {"repeated seed", "scenarios: [a.yaml]\nseeds: [1, 1]\ncases: [{name: x}]\n", 2,
     "listed twice"},
    {"negative bound",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect: {final_err_p_max: -1}\n", 4,
     "must be >= 0"},
    {"bound not a number",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect: {rms_err_p_max: low}\n", 4,
     "must be a number, got 'low'"},
    {"bound infinite",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect: {rms_err_p_max: .inf}\n", 4,
     "must be a finite number, got '.inf'"},
    {"empty expect", "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect: {}\n", 4,
     "is empty"},
    {"sweep without values",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    sweep: {key: network.neighbor.loss}\n", 4,
     "missing required key 'values'"},
    {"sweep value repeated",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    sweep:\n      key: a.b\n      values: [0, "
     "0.1,\n        0.1]\n",
     7, "repeats the value 0.1"},
    {"sweep value a list",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    sweep: {key: a.b, values: [[1, 2]]}\n", 4,
     "must be a number or a word"},
    {"set of the seed", "scenarios: [a.yaml]\ncases:\n  - name: x\n    set:\n      seed: 3\n", 5,
     "set by the suite"},
    {"set of faults", "scenarios: [a.yaml]\ncases:\n  - name: x\n    set: {faults: []}\n", 4,
     "faults: list"},
    {"bad dotted key", "scenarios: [a.yaml]\ncases:\n  - name: x\n    set:\n      network..loss: 1\n",
     5, "not a dotted key"},
    {"set and sweep of one key",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    set:\n      a.b: 1\n    sweep: {key: a.b, "
     "values: [1]}\n",
     5, "both set and swept"},
    {"fault without kind",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    faults:\n      - {from: 1, until: 2}\n", 5,
     "missing required key 'kind'"},
    {"faults not a list", "scenarios: [a.yaml]\ncases:\n  - name: x\n    faults: {kind: loss}\n", 4,
     "must be a list"},
    {"case name with a slash", "scenarios: [a.yaml]\ncases:\n  - name: a/b\n", 3,
     "names a folder"},
    {"expect_fail without expect", "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect_fail: true\n",
     4, "needs the expect"},
    {"expect_fail not a boolean",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    expect: {final_err_p_max: 1}\n    expect_fail: "
     "maybe\n",
     5, "must be true or false"},
    {"repeated key", "scenarios: [a.yaml]\ncases: [{name: x}]\nscenarios: [b.yaml]\n", 3,
     "repeated"},
    {"scenario listed twice", "scenarios:\n  - a.yaml\n  - ./a.yaml\ncases: [{name: x}]\n", 3,
     "listed twice"},
    {"no scenarios", "scenarios: []\ncases: [{name: x}]\n", 1, "at least one scenario"},
    {"no cases", "scenarios: [a.yaml]\ncases: []\n", 2, "at least one case"},
    {"duration zero", "scenarios: [a.yaml]\nduration: 0\ncases: [{name: x}]\n", 2,
     "must be positive"},
    {"reconverge factor below 1", "scenarios: [a.yaml]\nreconverge_factor: 0.5\ncases: [{name: x}]\n",
     2, "must be >= 1"},
    {"per_scenario with an unknown key",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    per_scenario:\n      a: {faults: [], modes: "
     "[sim]}\n",
     5, "unknown key 'modes'"},
    {"per_scenario expect_fail without any expect",
     "scenarios: [a.yaml]\ncases:\n  - name: x\n    per_scenario:\n      a:\n        "
     "expect_fail: yes\n        expect: {final_err_p_max: x}\n",
     7, "must be a number, got 'x'"},
    {"YAML syntax error", "scenarios: [a.yaml\ncases: [{name: x}]\n", 2, "YAML syntax error"},
    {"not a map", "- a\n- b\n", 1, "must be a map"},
    {"empty file", "", 0, "empty"},
};

INSTANTIATE_TEST_SUITE_P(All, SuiteParseBad, ::testing::ValuesIn(kBad),
                         [](const ::testing::TestParamInfo<BadFile>& info) {
                           std::string name;
                           for (const char* c = info.param.what; *c != '\0'; ++c) {
                             name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
                           }
                           return name;
                         });

TEST(SuiteParse, MissingFileNamed) {
  try {
    bpe::suite::load_suite("/nonexistent/suite.yaml");
    FAIL();
  } catch (const SuiteError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/suite.yaml");
    EXPECT_NE(e.reason().find("cannot open"), std::string::npos);
  }
}

}  // namespace

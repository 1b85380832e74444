// Building the runs of a suite: the scenario file's YAML tree is edited (yaml-cpp), written back
// as text and loaded by the scenario loader, which checks everything a case adds. The faults go
// last, one per line, so that a loader error about one of them is reported at its suite line.

#include "bpe/suite/runs.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "bpe/suite/expect.hpp"

namespace bpe::suite {

namespace fs = std::filesystem;

namespace {

/// Keys of a fault whose values are agent ids (or lists, pairs, groups of them).
bool names_agents(const std::string& key) {
  return key == "agent" || key == "agents" || key == "links" || key == "groups";
}

/// Replaces the words leader and last anywhere inside node (in place: node shares its referent).
void replace_ids(YAML::Node node, int n, int leader) {
  if (node.IsScalar()) {
    if (node.Scalar() == "leader") node = std::to_string(leader + 1);
    if (node.Scalar() == "last") node = std::to_string(n);
  } else if (node.IsSequence()) {
    for (std::size_t k = 0; k < node.size(); ++k) replace_ids(node[k], n, leader);
  } else if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) replace_ids(it->second, n, leader);
  }
}

YAML::Node flow_sequence() {
  YAML::Node seq(YAML::NodeType::Sequence);
  seq.SetStyle(YAML::EmitterStyle::Flow);
  return seq;
}

/// groups: halves | leader_alone as the two groups of agent ids (1-based).
YAML::Node named_groups(const std::string& word, int n, int leader) {
  YAML::Node a = flow_sequence(), b = flow_sequence();
  for (int i = 0; i < n; ++i) {
    const bool first = word == "halves" ? i < n / 2 : i == leader;
    (first ? a : b).push_back(i + 1);
  }
  YAML::Node groups = flow_sequence();
  groups.push_back(a);
  groups.push_back(b);
  return groups;
}

/// One node on one line (flow style).
std::string one_line(const YAML::Node& node) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << node;
  return e.c_str();
}

std::string format_number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// "case 'x' on ring10-bpe" for messages.
std::string run_label(const CaseSpec& c, const BaseScenario& b) {
  return "case '" + c.name + "' on scenario " + b.name + " (" + b.ref.as_written + ")";
}

bool has_bounds(const Expectations& x) {
  return x.final_err_p_max || x.rms_err_p_max || x.peak_err_p_max || x.reconverge_s_max ||
         x.delivery_ratio_tol || x.detect_s_max || x.track_p_final_max;
}

/// The expectations of the case on this scenario must be measurable on s; else a SuiteError at
/// the expect: line.
void check_expectations_apply(const SuiteSpec& suite, const CaseSpec& c, const CaseChange& ch,
                              const BaseScenario& b, const Scenario& s) {
  const int line = ch.expect_line > 0 ? ch.expect_line : c.line;
  const auto fail = [&](const std::string& what) {
    throw SuiteError(suite.path, line, run_label(c, b) + ": " + what);
  };
  const Expectations& x = ch.expect;
  if (ch.expect_fail && !has_bounds(x)) {
    fail("expect_fail: true needs an expect: that the runs are expected to violate");
  }
  if (x.reconverge_s_max) {
    bool closed = false;
    for (const FaultSpec& f : s.faults) closed = closed || ends_inside(f, s);
    if (!closed) {
      fail(s.faults.empty() ? "reconverge_s_max needs a fault window, and the run has no faults"
                            : "reconverge_s_max needs a fault window that ends before the run "
                              "does, and every fault of the run lasts to the end");
    }
  }
  if (x.detect_s_max) {
    bool process = false;
    for (const FaultSpec& f : s.faults) process = process || f.process_fault();
    if (!process) fail("detect_s_max needs a crash or pause fault, and the run has none");
  }
  if (x.delivery_ratio_tol) {
    for (const FaultSpec& f : s.faults) {
      if (f.kind != FaultKind::kLoss) {
        fail(
            "delivery_ratio_tol compares delivery with the configured loss: the run may have "
            "loss faults only (fault at line " +
            std::to_string(f.line) + " is not a loss)");
      }
    }
  }
}

}  // namespace

std::vector<BaseScenario> load_scenarios(const SuiteSpec& suite) {
  std::vector<BaseScenario> out;
  for (const ScenarioRef& ref : suite.scenarios) {
    BaseScenario b;
    b.ref = ref;
    b.stem = fs::path(ref.path).stem().string();
    try {
      // First as written (its own errors at its own lines), then with the suite's duration,
      // which changes the BPE analysis window.
      b.parsed = load_scenario(ref.path);
      b.root = YAML::Load(read_file(ref.path));
      if (suite.duration) {
        YAML::Node root = YAML::Clone(b.root);
        root["duration"] = format_number(*suite.duration);
        YAML::Emitter e;
        e << root;
        b.parsed = parse_scenario(e.c_str(), ref.path);
      }
    } catch (const ScenarioError& e) {
      throw SuiteError(suite.path, ref.line, "scenario " + ref.as_written + ": " + e.what());
    } catch (const std::exception& e) {
      throw SuiteError(suite.path, ref.line, "scenario " + ref.as_written + ": " + e.what());
    }
    b.name = b.parsed.name;
    for (const BaseScenario& prev : out) {
      if (prev.name == b.name) {
        throw SuiteError(suite.path, ref.line,
                         "scenario " + ref.as_written + " has the name '" + b.name + "' of " +
                             prev.ref.as_written + " (run folders are named after scenarios)");
      }
    }
    out.push_back(std::move(b));
  }
  return out;
}

YAML::Node substitute_words(const YAML::Node& fault, int n, int leader) {
  YAML::Node out = YAML::Clone(fault);
  if (!out.IsMap()) return out;
  const YAML::Node& view = out;
  const YAML::Node groups = view["groups"];
  if (groups && groups.IsScalar() &&
      (groups.Scalar() == "halves" || groups.Scalar() == "leader_alone")) {
    out["groups"] = named_groups(groups.Scalar(), n, leader);
  }
  for (auto it = out.begin(); it != out.end(); ++it) {
    if (it->first.IsScalar() && names_agents(it->first.Scalar()))
      replace_ids(it->second, n, leader);
  }
  return out;
}

CaseChange change_for(const CaseSpec& c, const BaseScenario& base) {
  CaseChange ch;
  ch.faults = c.change.faults ? c.change.faults : YAML::Node(YAML::NodeType::Sequence);
  ch.faults_line = c.change.faults_line;
  ch.set = c.change.set;
  ch.expect = c.expect;
  ch.expect_line = c.expect_line;
  ch.expect_fail = c.expect_fail;
  for (const ScenarioOverride& o : c.per_scenario) {
    if (o.scenario != base.name && o.scenario != base.stem) continue;
    if (o.faults) {
      ch.faults = *o.faults;
      ch.faults_line = o.faults_line;
    }
    if (o.set) ch.set = *o.set;
    if (o.expect) {
      ch.expect = *o.expect;
      ch.expect_line = o.expect_line;
    }
    if (o.expect_fail) ch.expect_fail = *o.expect_fail;
  }
  return ch;
}

std::string run_yaml(const BaseScenario& base, const CaseChange& change, const Setting* sweep,
                     std::uint64_t seed, std::optional<double> duration, FaultLines* lines) {
  YAML::Node root = YAML::Clone(base.root);
  for (const Setting& s : change.set) set_dotted(root, s.key, s.value);
  if (sweep != nullptr) set_dotted(root, sweep->key, sweep->value);
  root["seed"] = std::to_string(seed);
  if (duration) root["duration"] = format_number(*duration);
  const YAML::Node& view = root;
  const YAML::Node own = view["faults"] ? YAML::Clone(view["faults"]) : YAML::Node();
  root.remove("faults");

  YAML::Emitter e;
  e << root;
  std::string text = e.c_str();
  text += "\n";
  const std::size_t total = (own.IsSequence() ? own.size() : 0) + change.faults.size();
  if (total == 0) return text;
  text += "faults:\n";
  int line = 1;
  for (char c : text) line += c == '\n' ? 1 : 0;
  if (own.IsSequence()) {
    for (std::size_t k = 0; k < own.size(); ++k, ++line) text += "  - " + one_line(own[k]) + "\n";
  }
  for (std::size_t k = 0; k < change.faults.size(); ++k, ++line) {
    const YAML::Node f = substitute_words(change.faults[k], base.parsed.n(), base.parsed.leader);
    text += "  - " + one_line(f) + "\n";
    if (lines != nullptr) {
      lines->text_line.push_back(line);
      const int at = line_of(change.faults[k]);
      lines->suite_line.push_back(at > 0 ? at : change.faults_line);
    }
  }
  return text;
}

std::string run_dir(const std::string& case_name, const std::string& scenario, std::uint64_t seed,
                    const std::string& sweep_key, const std::string& sweep_value) {
  std::string leaf = "seed-" + std::to_string(seed);
  if (!sweep_key.empty()) leaf += "-" + sweep_key + "=" + sweep_value;
  return case_name + "/" + scenario + "/" + leaf;
}

std::vector<RunSpec> expand(const SuiteSpec& suite, const std::vector<BaseScenario>& bases,
                            Mode mode) {
  // A per_scenario entry must name a scenario of the suite.
  for (const CaseSpec& c : suite.cases) {
    for (const ScenarioOverride& o : c.per_scenario) {
      bool found = false;
      for (const BaseScenario& b : bases)
        found = found || o.scenario == b.name || o.scenario == b.stem;
      if (!found) {
        std::string names;
        for (const BaseScenario& b : bases) names += (names.empty() ? "" : ", ") + b.name;
        throw SuiteError(suite.path, o.line,
                         "case '" + c.name + "': per_scenario names '" + o.scenario +
                             "', which is not a scenario of the suite (" + names + ")");
      }
    }
  }

  std::vector<RunSpec> runs;
  for (std::size_t ci = 0; ci < suite.cases.size(); ++ci) {
    const CaseSpec& c = suite.cases[ci];
    const bool skipped =
        !c.modes.empty() && std::find(c.modes.begin(), c.modes.end(), mode) == c.modes.end();
    for (std::size_t si = 0; si < bases.size(); ++si) {
      const BaseScenario& b = bases[si];
      const CaseChange change = change_for(c, b);
      const std::size_t values = c.sweep ? c.sweep->values.size() : 1;
      for (std::size_t v = 0; v < values; ++v) {
        Setting sweep;
        if (c.sweep) sweep = {c.sweep->key, c.sweep->values[v], line_of(c.sweep->values[v])};
        RunSpec proto;
        proto.case_index = ci;
        proto.scenario_index = si;
        proto.mode = mode;
        proto.skipped = skipped;
        if (c.sweep) {
          proto.sweep_index = static_cast<int>(v);
          proto.sweep_key = c.sweep->key;
          proto.sweep_value = c.sweep->values[v].Scalar();
        }
        proto.is_reference = change.empty() && !c.sweep && b.parsed.faults.empty();
        proto.expect = change.expect;
        proto.expect_fail = change.expect_fail;
        // The seed changes no check of the loader: load once, then set each seed.
        Scenario loaded;
        if (!skipped) {
          FaultLines lines;
          std::string text;
          try {
            text = run_yaml(b, change, c.sweep ? &sweep : nullptr, suite.seeds.front(),
                            suite.duration, &lines);
          } catch (const std::invalid_argument& e) {
            throw SuiteError(suite.path, c.line, run_label(c, b) + ": " + e.what());
          }
          try {
            loaded = parse_scenario(text, b.ref.path);
          } catch (const ScenarioError& e) {
            int line = c.line;
            std::string what = run_label(c, b) + ": " + e.reason();
            for (std::size_t k = 0; k < lines.text_line.size(); ++k) {
              if (lines.text_line[k] == e.line()) {
                line = lines.suite_line[k];
                what = run_label(c, b) + ", fault " + std::to_string(k + 1) + ": " + e.reason();
              }
            }
            throw SuiteError(suite.path, line, what);
          } catch (const std::exception& e) {
            throw SuiteError(suite.path, c.line, run_label(c, b) + ": " + e.what());
          }
          check_expectations_apply(suite, c, change, b, loaded);
        }
        for (std::uint64_t seed : suite.seeds) {
          RunSpec r = proto;
          r.seed = seed;
          r.dir = run_dir(c.name, b.name, seed, r.sweep_key, r.sweep_value);
          if (!skipped) {
            r.yaml = run_yaml(b, change, c.sweep ? &sweep : nullptr, seed, suite.duration);
            r.scenario = loaded;
            r.scenario.seed = seed;
          }
          runs.push_back(std::move(r));
        }
      }
    }
  }
  return runs;
}

}  // namespace bpe::suite

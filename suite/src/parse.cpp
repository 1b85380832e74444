// Suite files -> SuiteSpec. Like the scenario loader, every problem is a SuiteError at the line of
// the offending key or value (yaml-cpp marks are 0-based; messages are 1-based), unknown and
// repeated keys included. What a case's faults and settings do to a scenario is left to the
// scenario loader when the run is built (runs.cpp): only the suite's own structure is checked here.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "bpe/scenario/yaml_reader.hpp"
#include "bpe/suite/suite.hpp"

namespace bpe::suite {

namespace fs = std::filesystem;

int line_of(const YAML::Node& node) { return yaml::line_of(node); }

SuiteError::SuiteError(std::string file, int line, const std::string& reason)
    : std::runtime_error(yaml::location(file, line) + ": " + reason),
      file_(std::move(file)),
      line_(line),
      reason_(reason) {}

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kSim:
      return "sim";
    case Mode::kLockstep:
      return "lockstep";
    case Mode::kRealtime:
      return "realtime";
  }
  return "sim";
}

std::optional<Mode> parse_mode(const std::string& word) {
  for (Mode m : {Mode::kSim, Mode::kLockstep, Mode::kRealtime}) {
    if (word == to_string(m)) return m;
  }
  return std::nullopt;
}

namespace {

using yaml::Entry;
using yaml::join;
using yaml::MapView;
using yaml::Reader;
using yaml::shown;

[[noreturn]] void throw_suite_error(const std::string& file, int line, const std::string& what) {
  throw SuiteError(file, line, what);
}

Mode read_mode(const Reader& r, const YAML::Node& node, const std::string& path, int line) {
  if (node.IsScalar()) {
    if (const auto m = parse_mode(node.Scalar())) return *m;
  }
  r.fail(Reader::line_or(node, line),
         path + " must be one of sim, lockstep, realtime; got " + shown(node));
}

/// Names become folder names: letters, digits, '.', '_' and '-' only.
bool folder_safe(const std::string& s) {
  return !s.empty() && s != "." && s != ".." && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

/// A dotted key: words separated by dots (network.neighbor.loss).
void check_dotted_key(const Reader& r, const std::string& key, const std::string& path, int line) {
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) {
      r.fail(line, path + ": '" + key +
                       "' is not a dotted key (words separated by dots, e.g. "
                       "network.neighbor.loss)");
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (key == "seed" || key == "duration") {
    r.fail(line, path + ": '" + key + "' is set by the suite (seeds:, duration:), not by a case");
  }
  if (key == "faults" || key.rfind("faults.", 0) == 0) {
    r.fail(line, path + ": faults are added with the case's faults: list, not with set:");
  }
}

/// `faults:` of a case: a list of maps, each with a `kind` (the scenario loader checks the rest).
YAML::Node parse_faults(const Reader& r, const Entry& e) {
  const YAML::Node& seq = r.sequence(e);
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const YAML::Node item = seq[k];
    const std::string where = e.path + "[" + std::to_string(k) + "]";
    const int line = Reader::line_or(item, e.line());
    if (!item.IsMap()) r.fail(line, where + " must be a map (a fault), got " + shown(item));
    const YAML::Node kind = item["kind"];
    if (!kind.IsDefined() || !kind.IsScalar()) {
      r.fail(line, where + ": missing required key 'kind' (the fault's kind, e.g. partition)");
    }
  }
  return seq;
}

std::vector<Setting> parse_set(const Reader& r, const Entry& e) {
  if (!e.value.IsMap()) {
    r.fail(e, e.path + " must be a map of dotted scenario keys to values, got " + shown(e.value));
  }
  std::vector<Setting> out;
  for (auto it = e.value.begin(); it != e.value.end(); ++it) {
    const int line = line_of(it->first);
    if (!it->first.IsScalar()) r.fail(line, "keys of " + e.path + " must be dotted keys");
    const std::string key = it->first.Scalar();
    check_dotted_key(r, key, e.path, line);
    for (const Setting& s : out) {
      if (s.key == key) {
        r.fail(line, "key '" + key + "' repeated in " + e.path + " (first at line " +
                         std::to_string(s.line) + ")");
      }
    }
    out.push_back({key, it->second, line});
  }
  return out;
}

Sweep parse_sweep(const Reader& r, const Entry& e) {
  const MapView m = r.map(e, {"key", "values"});
  Sweep sw;
  sw.line = e.line();
  const Entry& key = m.require("key");
  sw.key = r.string(key);
  check_dotted_key(r, sw.key, key.path, key.line());
  const Entry& values = m.require("values");
  const YAML::Node& seq = r.sequence(values);
  if (seq.size() == 0) r.fail(values, values.path + " must list at least one value");
  std::set<std::string> seen;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const YAML::Node v = seq[k];
    const int line = Reader::line_or(v, values.line());
    const std::string where = values.path + "[" + std::to_string(k) + "]";
    // A value names the run's folder (seed-1-KEY=VALUE): a plain word or number.
    if (!v.IsScalar() || !folder_safe(v.Scalar())) {
      r.fail(line, where + " must be a number or a word (letters, digits, '.', '_', '-'), got " +
                       shown(v));
    }
    if (!seen.insert(v.Scalar()).second) r.fail(line, where + " repeats the value " + v.Scalar());
    sw.values.push_back(v);
  }
  return sw;
}

std::vector<Mode> parse_modes(const Reader& r, const Entry& e) {
  const YAML::Node& seq = r.sequence(e);
  if (seq.size() == 0) r.fail(e, e.path + " must list at least one mode");
  std::vector<Mode> out;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const Mode m = read_mode(r, seq[k], e.path + "[" + std::to_string(k) + "]", e.line());
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
  }
  return out;
}

Expectations parse_expect(const Reader& r, const Entry& e) {
  const MapView m =
      r.map(e, std::vector<std::string>(std::begin(kExpectKeys), std::end(kExpectKeys)));
  Expectations x;
  const auto bound = [&](const char* key, std::optional<double>& out) {
    if (const Entry* b = m.find(key)) out = r.non_negative(*b);
  };
  bound("final_err_p_max", x.final_err_p_max);
  bound("rms_err_p_max", x.rms_err_p_max);
  bound("peak_err_p_max", x.peak_err_p_max);
  bound("reconverge_s_max", x.reconverge_s_max);
  bound("delivery_ratio_tol", x.delivery_ratio_tol);
  bound("detect_s_max", x.detect_s_max);
  bound("track_p_final_max", x.track_p_final_max);
  if (m.entries().empty()) r.fail(e, e.path + " is empty: give at least one bound or leave it out");
  return x;
}

std::vector<ScenarioOverride> parse_per_scenario(const Reader& r, const Entry& e) {
  if (!e.value.IsMap()) {
    r.fail(e, e.path +
                  " must be a map from scenario names to {faults, set, expect, expect_fail}, got " +
                  shown(e.value));
  }
  std::vector<ScenarioOverride> out;
  for (auto it = e.value.begin(); it != e.value.end(); ++it) {
    const int line = line_of(it->first);
    if (!it->first.IsScalar()) r.fail(line, "keys of " + e.path + " must be scenario names");
    ScenarioOverride o;
    o.scenario = it->first.Scalar();
    o.line = line;
    for (const ScenarioOverride& prev : out) {
      if (prev.scenario == o.scenario) {
        r.fail(line, "scenario '" + o.scenario + "' repeated in " + e.path + " (first at line " +
                         std::to_string(prev.line) + ")");
      }
    }
    const Entry item{o.scenario, it->first, it->second, e.path + "." + o.scenario};
    const MapView m = r.map(item, {"faults", "set", "expect", "expect_fail"});
    if (const Entry* f = m.find("faults")) {
      o.faults = parse_faults(r, *f);
      o.faults_line = f->line();
    }
    if (const Entry* s = m.find("set")) o.set = parse_set(r, *s);
    if (const Entry* x = m.find("expect")) {
      o.expect = parse_expect(r, *x);
      o.expect_line = x->line();
    }
    if (const Entry* x = m.find("expect_fail")) o.expect_fail = r.boolean(*x);
    out.push_back(std::move(o));
  }
  return out;
}

CaseSpec parse_case(const Reader& r, const YAML::Node& node, std::size_t k, int fallback) {
  const std::string where = "cases[" + std::to_string(k) + "]";
  const Entry item{where, YAML::Node(), node, where};
  if (!node.IsMap())
    r.fail(Reader::line_or(node, fallback), where + " must be a map, got " + shown(node));
  const MapView m = r.map(item, {"name", "description", "faults", "set", "sweep", "expect",
                                 "expect_fail", "modes", "per_scenario"});
  CaseSpec c;
  c.line = Reader::line_or(node, fallback);
  const Entry& name = m.require("name");
  c.name = r.string(name);
  if (!folder_safe(c.name)) {
    r.fail(name,
           "case name '" + c.name + "' names a folder: use letters, digits, '.', '_' and '-' only");
  }
  const std::string label = "case '" + c.name + "'";
  if (const Entry* d = m.find("description")) c.description = r.string(*d);
  c.change.line = c.line;
  if (const Entry* f = m.find("faults")) {
    c.change.faults = parse_faults(r, *f);
    c.change.faults_line = f->line();
  }
  if (const Entry* s = m.find("set")) c.change.set = parse_set(r, *s);
  if (const Entry* s = m.find("sweep")) {
    c.sweep = parse_sweep(r, *s);
    for (const Setting& st : c.change.set) {
      if (st.key == c.sweep->key) {
        r.fail(st.line, label + ": '" + st.key + "' is both set and swept");
      }
    }
  }
  if (const Entry* x = m.find("expect")) {
    c.expect = parse_expect(r, *x);
    c.expect_line = x->line();
  }
  if (const Entry* x = m.find("expect_fail")) {
    c.expect_fail = r.boolean(*x);
    if (c.expect_fail && m.find("expect") == nullptr) {
      r.fail(*x, label + ": expect_fail: true needs the expect: it is expected to violate");
    }
  }
  if (const Entry* x = m.find("modes")) c.modes = parse_modes(r, *x);
  if (const Entry* x = m.find("per_scenario")) c.per_scenario = parse_per_scenario(r, *x);
  return c;
}

std::string stem_of(const std::string& path) { return fs::path(path).stem().string(); }

SuiteSpec parse_root(const Reader& r, const YAML::Node& root, const std::string& path) {
  if (!root.IsMap()) r.fail(line_of(root), "a suite must be a map of keys, got " + shown(root));
  const MapView top(r, root, "",
                    {"name", "description", "scenarios", "seeds", "mode", "duration",
                     "reconverge_factor", "cases"});
  SuiteSpec s;
  s.path = path;
  s.name = top.find("name") ? r.string(*top.find("name")) : stem_of(path);
  if (!folder_safe(s.name)) {
    r.fail(top.find("name") ? top.find("name")->line() : 0,
           "suite name '" + s.name + "' names a folder: use letters, digits, '.', '_', '-'");
  }
  if (const Entry* d = top.find("description")) s.description = r.string(*d);

  // Scenario paths are relative to the suite file's folder.
  const fs::path base = fs::path(path).parent_path();
  const Entry& sc = top.require("scenarios");
  const YAML::Node& list = r.sequence(sc);
  if (list.size() == 0) r.fail(sc, "scenarios must list at least one scenario file");
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YAML::Node item = list[k];
    const int line = Reader::line_or(item, sc.line());
    if (!item.IsScalar()) {
      r.fail(line, "scenarios[" + std::to_string(k) + "] must be a file path, got " + shown(item));
    }
    ScenarioRef ref;
    ref.as_written = item.Scalar();
    ref.path =
        (fs::path(ref.as_written).is_absolute() ? fs::path(ref.as_written) : base / ref.as_written)
            .lexically_normal()
            .string();
    ref.line = line;
    for (const ScenarioRef& prev : s.scenarios) {
      if (prev.path == ref.path) {
        r.fail(line, "scenario " + ref.as_written + " listed twice (first at line " +
                         std::to_string(prev.line) + ")");
      }
    }
    s.scenarios.push_back(std::move(ref));
  }

  if (const Entry* e = top.find("seeds")) {
    const YAML::Node& seeds = r.sequence(*e);
    if (seeds.size() == 0) r.fail(*e, "seeds must list at least one seed");
    s.line_of_seeds = e->line();
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      const std::uint64_t x = r.seed(seeds[k], "seeds[" + std::to_string(k) + "]", e->line());
      if (std::find(s.seeds.begin(), s.seeds.end(), x) != s.seeds.end()) {
        r.fail(Reader::line_or(seeds[k], e->line()), "seed " + std::to_string(x) + " listed twice");
      }
      s.seeds.push_back(x);
    }
  } else {
    s.seeds = {1};
  }
  if (const Entry* e = top.find("mode")) s.mode = read_mode(r, e->value, "mode", e->line());
  if (const Entry* e = top.find("duration")) {
    s.duration = r.positive(*e);
    s.line_of_duration = e->line();
  }
  if (const Entry* e = top.find("reconverge_factor")) {
    s.reconverge_factor = r.positive(*e);
    if (s.reconverge_factor < 1.0) {
      r.fail(*e,
             "reconverge_factor must be >= 1 (err_p below factor x the fault-free run's), got " +
                 e->value.Scalar());
    }
  }

  const Entry& ce = top.require("cases");
  const YAML::Node& cases = r.sequence(ce);
  if (cases.size() == 0) r.fail(ce, "cases must list at least one case");
  for (std::size_t k = 0; k < cases.size(); ++k) {
    CaseSpec c = parse_case(r, cases[k], k, ce.line());
    for (const CaseSpec& prev : s.cases) {
      if (prev.name == c.name) {
        r.fail(c.line, "case name '" + c.name + "' repeated (first at line " +
                           std::to_string(prev.line) + ")");
      }
    }
    s.cases.push_back(std::move(c));
  }
  return s;
}

}  // namespace

SuiteSpec parse_suite(const std::string& yaml_text, const std::string& path) {
  const Reader r(path, throw_suite_error, "the suite");
  const YAML::Node root = r.parse(yaml_text, "the suite file is empty");
  try {
    return parse_root(r, root, path);
  } catch (const YAML::Exception& ex) {
    r.fail(ex.mark.is_null() ? 0 : ex.mark.line + 1, ex.msg);
  }
}

SuiteSpec load_suite(const std::string& path) {
  return parse_suite(yaml::read_text(path, throw_suite_error, "cannot open the suite file"), path);
}

}  // namespace bpe::suite

#pragma once
// Shared helpers of the runtime / simulator / report tests: the shipped scenarios and error
// statistics over simulated rows.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bpe/runtime/recorder.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::test {

inline std::string source_dir() {
  const char* dir = std::getenv("BPE_SOURCE_DIR");
  return dir != nullptr ? dir : BPE_TEST_SOURCE_DIR;
}

/// One of scenarios/<name>.yaml.
inline Scenario shipped_scenario(const std::string& name) {
  return load_scenario(source_dir() + "/scenarios/" + name + ".yaml");
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in.good()) throw std::runtime_error("cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// scenarios/<name>.yaml with `extra` (top-level YAML: a `faults:` block, `network:`) appended,
/// parsed as a file would be (the schedule is validated against the file's duration, 10 s).
inline Scenario scenario_with(const std::string& name, const std::string& extra) {
  const std::string path = source_dir() + "/scenarios/" + name + ".yaml";
  return parse_scenario(read_text(path) + "\n" + extra, name + "+faults.yaml");
}

/// A scenario name as a GoogleTest parameter name ('-' is not allowed there).
inline std::string test_name(std::string scenario) {
  for (char& c : scenario) {
    if (c == '-') c = '_';
  }
  return scenario;
}

inline const std::vector<std::string>& paper_scenarios() {
  static const std::vector<std::string> names = {"paper-centralized", "paper-decentralized",
                                                 "paper-closed-loop"};
  return names;
}

/// RMS of a row field over the rows with t >= t0.
inline double rms_from(const std::vector<Row>& rows, double Row::*field, double t0) {
  double sum = 0.0;
  int count = 0;
  for (const Row& r : rows) {
    if (r.t >= t0 - 1e-9) {
      sum += (r.*field) * (r.*field);
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sum / count) : NAN;
}

}  // namespace bpe::test

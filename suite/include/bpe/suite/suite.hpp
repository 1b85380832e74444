#pragma once
// A suite file: scenarios x seeds x cases, each case adding faults or network settings to every
// scenario and stating what it expects of the runs (suites/README.md). parse_suite checks the
// file's structure the way the scenario loader checks scenarios (FILE:LINE: problem); what a
// case adds to a scenario is checked when the run's scenario is built (runs.hpp).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bpe::suite {

/// How a run is executed: in process (bpe::simulate) or one process per vehicle (bpe-launch).
enum class Mode { kSim, kLockstep, kRealtime };

/// "sim", "lockstep", "realtime".
const char* to_string(Mode m);
/// The mode named by a word; nullopt if it names none.
std::optional<Mode> parse_mode(const std::string& word);

/// Bounds a case puts on its runs' figures (expect.hpp says what each figure is). Unset: not
/// checked.
struct Expectations {
  std::optional<double> final_err_p_max;
  std::optional<double> rms_err_p_max;
  std::optional<double> peak_err_p_max;
  std::optional<double> reconverge_s_max;
  std::optional<double> delivery_ratio_tol;
  std::optional<double> detect_s_max;
  std::optional<double> track_p_final_max;
};

/// The keys of `expect:`, in the order reports list them.
inline constexpr const char* kExpectKeys[] = {
    "final_err_p_max",    "rms_err_p_max", "peak_err_p_max",   "reconverge_s_max",
    "delivery_ratio_tol", "detect_s_max",  "track_p_final_max"};

/// One dotted scenario key and the value a case gives it (`set:`).
struct Setting {
  std::string key;   ///< e.g. network.neighbor.latency
  YAML::Node value;  ///< as written in the suite file
  int line = 0;
};

/// What a case adds to a scenario: faults appended to the scenario's own, keys set.
struct Change {
  YAML::Node faults;  ///< a sequence of fault maps (scenario `faults:` format), or null
  std::vector<Setting> set;
  int faults_line = 0;
  int line = 0;
};

/// `sweep: {key, values}`: one run per value, the key set like a `set:` entry.
struct Sweep {
  std::string key;
  std::vector<YAML::Node> values;  ///< scalars
  int line = 0;
};

/// A `per_scenario:` entry: for the scenario `scenario` (its name or file stem), the keys given
/// replace the case's `faults:`, `set:`, `expect:` and `expect_fail:`; a key not given keeps the
/// case's. (One case then covers scenarios on which the same fault has different outcomes.)
struct ScenarioOverride {
  std::string scenario;
  std::optional<YAML::Node> faults;
  int faults_line = 0;
  std::optional<std::vector<Setting>> set;
  std::optional<Expectations> expect;
  int expect_line = 0;
  std::optional<bool> expect_fail;
  int line = 0;
};

struct CaseSpec {
  std::string name;
  std::string description;
  Change change;
  std::optional<Sweep> sweep;
  Expectations expect;
  bool expect_fail = false;  ///< the case is expected to violate its expectations
  std::vector<Mode> modes;   ///< modes it runs in; empty: every mode
  std::vector<ScenarioOverride> per_scenario;
  int line = 0;
  int expect_line = 0;
};

struct ScenarioRef {
  std::string path;  ///< resolved against the suite file's folder
  std::string as_written;
  int line = 0;
};

struct SuiteSpec {
  std::string name;
  std::string description;
  std::string path;  ///< the suite file
  std::vector<ScenarioRef> scenarios;
  std::vector<std::uint64_t> seeds;
  std::optional<Mode> mode;        ///< `mode:`; the runner defaults to sim
  std::optional<double> duration;  ///< overrides every scenario's duration
  double reconverge_factor = 1.5;  ///< fault_window_metrics' factor
  std::vector<CaseSpec> cases;
  int line_of_seeds = 0;
  int line_of_duration = 0;
};

/// A problem in a suite file (or in a scenario a case builds): file, line (1-based, 0 if
/// unknown), what is wrong. what() is "FILE:LINE: reason".
class SuiteError : public std::runtime_error {
 public:
  SuiteError(std::string file, int line, const std::string& reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string reason_;
};

/// Parses and checks a suite (path names it in messages and resolves the scenario paths).
/// @throws SuiteError at the line of the offending key or value.
SuiteSpec parse_suite(const std::string& yaml_text, const std::string& path);
/// The same from a file.
SuiteSpec load_suite(const std::string& path);

/// 1-based line of a node (0 if it has no mark).
int line_of(const YAML::Node& node);

}  // namespace bpe::suite

#pragma once
// From a suite to its runs: every case x scenario x sweep value x seed, each with the scenario
// text it runs (the scenario file's YAML tree with the case's keys set, its faults appended and
// the seed and duration set) and that text loaded by bpe::parse_scenario.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bpe/scenario/scenario.hpp"
#include "bpe/scenario/yaml_reader.hpp"
#include "bpe/suite/suite.hpp"

namespace bpe::suite {

/// A scenario file of the suite, loaded once.
struct BaseScenario {
  ScenarioRef ref;
  std::string name;  ///< Scenario::name
  std::string stem;  ///< file name without extension
  YAML::Node root;   ///< the file's tree (never modified: runs edit clones)
  Scenario parsed;   ///< the file with the suite's duration (n, leader, its own faults)
};

/// What a case does to one scenario, and expects of it, once `per_scenario` is applied.
struct CaseChange {
  YAML::Node faults;  ///< sequence (possibly empty) of the case's faults, words not yet replaced
  int faults_line = 0;
  std::vector<Setting> set;
  Expectations expect;
  int expect_line = 0;  ///< 0: the case has no expect:
  bool expect_fail = false;
  /// No faults and no settings: the run is the scenario as it is.
  bool empty() const { return faults.size() == 0 && set.empty(); }
};

struct RunSpec {
  std::size_t case_index = 0;
  std::size_t scenario_index = 0;
  std::uint64_t seed = 0;
  int sweep_index = -1;  ///< index in the case's sweep values; -1 without a sweep
  std::string sweep_key, sweep_value;
  Mode mode = Mode::kSim;
  bool skipped = false;       ///< the case does not run in this mode
  bool is_reference = false;  ///< the run is the fault-free reference run itself (no change)
  std::string yaml;           ///< the run's scenario file (empty when skipped)
  Scenario scenario;          ///< yaml loaded (default when skipped)
  std::string dir;            ///< case/scenario/seed-S[-KEY=VALUE], relative to the output folder
  Expectations expect;        ///< the case's, or its per_scenario entry's for this scenario
  bool expect_fail = false;
};

/// Loads every scenario of the suite (with the suite's duration).
/// @throws SuiteError at the scenario's line in the suite, with the scenario's own message.
std::vector<BaseScenario> load_scenarios(const SuiteSpec& suite);

/// A copy of one fault map with the words replaced: `leader` and `last` (as an agent id, in the
/// keys agent, agents, links and groups) become the scenario's leader id and n; `groups: halves`
/// becomes [[1..floor(n/2)], [floor(n/2)+1..n]] and `groups: leader_alone` [[leader], [others]].
/// leader is 0-based; files number agents from 1.
YAML::Node substitute_words(const YAML::Node& fault, int n, int leader);

/// Sets the dotted key a.b.c of root (scenario/yaml_reader.hpp).
using bpe::yaml::set_dotted;

/// The case's faults, settings and expectations for one scenario (its per_scenario entry
/// applied).
CaseChange change_for(const CaseSpec& c, const BaseScenario& base);

/// Where fault k of a run's text came from: the case's fault k lies on `text_line` of the text.
struct FaultLines {
  std::vector<int> text_line;   ///< line in the run's text of each appended fault
  std::vector<int> suite_line;  ///< its line in the suite file
};

/// The run's scenario text: the base tree with the settings (then the sweep's key) set, seed and
/// duration set, and its faults (the scenario's own, then the case's with the words replaced)
/// written one per line at the end, so that a loader error can be traced to the suite's line.
std::string run_yaml(const BaseScenario& base, const CaseChange& change, const Setting* sweep,
                     std::uint64_t seed, std::optional<double> duration,
                     FaultLines* lines = nullptr);

/// Every run of the suite in `mode`: cases in file order, then scenarios, sweep values, seeds.
/// Each run's scenario is loaded; a case whose scenario does not load, a per_scenario naming no
/// scenario of the suite, and an expectation the case cannot be held to (reconverge_s_max
/// without faults, detect_s_max without a crash or pause, delivery_ratio_tol with a fault other
/// than loss) are errors.
/// @throws SuiteError naming the suite file, the line, the case and the scenario.
std::vector<RunSpec> expand(const SuiteSpec& suite, const std::vector<BaseScenario>& bases,
                            Mode mode);

/// The folder of a run: case/scenario/seed-S or case/scenario/seed-S-KEY=VALUE.
std::string run_dir(const std::string& case_name, const std::string& scenario, std::uint64_t seed,
                    const std::string& sweep_key, const std::string& sweep_value);

}  // namespace bpe::suite

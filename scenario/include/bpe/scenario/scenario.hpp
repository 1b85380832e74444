#pragma once
// A scenario: everything one run needs, resolved and validated. Loaded from YAML by load_scenario.
// Agent indices are 0-based here; files number agents from 1 as the paper does.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bpe/core/controller.hpp"
#include "bpe/core/graph.hpp"
#include "bpe/core/observers.hpp"
#include "bpe/core/trajectory.hpp"

namespace bpe {

enum class MotionKind { kPrescribed, kControlled };
enum class ObserverKind { kCentralized, kDecentralized };

/// How an observer uses neighbour data that arrives late (docs/math.md, "Late neighbour data").
/// kReplay: applied at its stamp tick and the ticks since recomputed; kPredict: the newest
/// sample predicted to now with the double-integrator model; kNone: the newest sample as it is.
enum class DelayCompensation { kReplay, kPredict, kNone };

struct AgentSpec {
  Vec p0, v0;             ///< initial true state (prescribed: trajectory at t = 0)
  Vec p_hat0, v_hat0;     ///< initial estimate
  Trajectory trajectory;  ///< prescribed motion: the true motion; controlled: the desired p*(t)
};

struct EdgeSpec {
  Edge edge;                 ///< 0-based (i, j)
  bool pe = false;           ///< runs an edge Riccati observer (owned by agent i)
  Vec pbar_hat0, vbar_hat0;  ///< initial relative estimate (zero unless given)
};

/// Emulated impairment of one direction of one link (seconds, probability in [0, 1]).
struct LinkImpairment {
  double latency = 0.0;
  double jitter = 0.0;  ///< uniform in [0, jitter] added to latency
  double loss = 0.0;
};

struct NetworkSpec {
  LinkImpairment sensing;   ///< world -> agent bearings and fixes
  LinkImpairment neighbor;  ///< agent -> agent estimates (applied by the receiver)
  /// Per-link overrides of `neighbor`, keyed by (from, to), 0-based.
  std::map<std::pair<int, int>, LinkImpairment> links;
  const LinkImpairment& link(int from, int to) const;
};

/// One entry of the scenario's `faults:` list (scenarios/README.md, "Fault schedules"). Agent
/// ids are 0-based here. A fault is active for stamps t with from <= t < until (scenario seconds;
/// until = +inf when omitted). crash: from = at, until = restart (or +inf).
enum class FaultKind {
  kLoss,           ///< Bernoulli loss on neighbour links: p
  kBurstLoss,      ///< Gilbert-Elliott loss per directed link: p_enter, p_leave, p_bad, p_good
  kDelay,          ///< extra latency + U[0, jitter] on neighbour links
  kDuplicate,      ///< a sample delivered twice: p
  kReorder,        ///< a sample held back `extra` seconds with probability p
  kBandwidth,      ///< at most `rate` samples per second per link
  kPartition,      ///< no neighbour data between `groups`
  kSensingOutage,  ///< no bearings for `agents`
  kFixOutage,      ///< the leader gets no position fix
  kCrash,          ///< `agent` dies at `from`; restarts at `until` if `restart`
  kPause,          ///< `agent` frozen over the window
  kClock,          ///< `agent`'s clock offset by `offset` s and drifting `drift_ppm` (real time)
};

/// The name of a kind as in files ("loss", "burst_loss", ...).
const char* to_string(FaultKind k);

struct FaultSpec {
  FaultKind kind = FaultKind::kLoss;
  double from = 0.0;
  double until = std::numeric_limits<double>::infinity();  ///< +inf: to the end of the run
  bool all_links = true;                                   ///< links: all
  std::vector<std::pair<int, int>> links;  ///< directed (from, to), 0-based, when !all_links
  double p = 0.0;                          ///< loss, duplicate, reorder
  double p_enter = 0.0, p_leave = 1.0, p_bad = 1.0, p_good = 0.0;  ///< burst_loss
  double latency = 0.0, jitter = 0.0;                              ///< delay
  double extra = 0.0;                                              ///< reorder, seconds
  double rate = 0.0;                                               ///< bandwidth, samples/s
  std::vector<std::vector<int>> groups;                            ///< partition
  std::vector<int> agents;                                         ///< sensing_outage
  int agent = -1;                                                  ///< crash, pause, clock
  bool restart = false;                                            ///< crash: until is the restart
  double offset = 0.0, drift_ppm = 0.0;                            ///< clock
  int line = 0;  ///< line in the scenario file (0 if built in code)
  /// false: applied outside the processes (the netns substrate's nftables rules), so the link
  /// model leaves it out; its window is still measured and reported.
  bool emulated = true;

  /// Active at scenario time t (from <= t < until).
  bool active(double t) const { return t >= from && t < until; }
  /// Applies to the directed neighbour link (from, to) (kinds with `links`).
  bool on_link(int from_agent, int to_agent) const;
  /// A process fault (crash, pause): the agent's process neither computes nor sends.
  bool process_fault() const { return kind == FaultKind::kCrash || kind == FaultKind::kPause; }
  /// A short label for reports: "partition [1,2|3,4] 3-5 s", "crash agent 2 at 4 s".
  std::string label() const;
};

/// What the BPE analysis of the desired (controlled) or prescribed motion found at load time.
/// The motion is sampled every `dt` over [0, duration]; windows are `window` long (see
/// scenarios/README.md for how both are chosen).
struct MotionAnalysis {
  double dt = 0.0;
  double window = 0.0;
  std::vector<double> pe_level;  ///< per edge, pe_level of its bearing (def:pe)
  /// bpe_level of the formation (eq:pe_LB); NaN when the load skipped it
  /// (LoadOptions::formation_analysis false).
  double bpe_level = 0.0;
  int lemma3_min_pe_edges = 0;  ///< lem:necessary bound for (n, m, d)
};

/// A formation whose bpe_level is below this is reported as not BPE.
inline constexpr double kBpeWarningLevel = 1e-6;

/// The largest number of agents of a run over DDS (checked at load time by every process of such
/// a run, LoadOptions::max_agents): the DDS topics' sequences are bounded by it (idl/bpe.idl:
/// bearings and edge estimates by kMaxAgents - 1, truth vectors by 3 kMaxAgents, links by
/// kMaxAgents + 2).
inline constexpr int kMaxAgents = 256;
/// The largest number of agents of a scenario run in one process (bpe-sim, the default of
/// LoadOptions::max_agents): agent ids stay below the ids of the world, the monitor and the
/// estimator (1000 and up, runtime/messages.hpp).
inline constexpr int kMaxAgentsInProcess = 1000;
/// The largest number of entries of `faults:` (a status carries one window count per fault).
inline constexpr int kMaxFaults = 64;

struct Scenario {
  std::string name;
  std::string description;
  std::string source_path;  ///< file it was loaded from
  int d = 3;
  Graph graph{2, {{0, 1}}};
  int leader = 0;
  std::vector<AgentSpec> agents;
  std::vector<EdgeSpec> edges;  ///< same order as graph.edges()
  bool pe_edges_auto = false;   ///< pe flags came from a BPE analysis of the desired motion
  MotionKind motion = MotionKind::kPrescribed;
  ObserverKind observer = ObserverKind::kDecentralized;
  DelayCompensation delay_compensation = DelayCompensation::kReplay;
  RiccatiGains centralized_gains{10.0, 1.0, 10.0, 0.01};
  RiccatiGains edge_gains{10.0, 100.0, 10.0, 0.01};
  double kappa_o1 = 10.0;
  double kappa_o2 = 5.0;
  ControllerGains controller;
  double rate_hz = 100.0;  ///< sample rate (sampled model), integration/output step (continuous)
  bool noise_on = true;
  double noise_sigma = 0.02;  ///< sec:sim bearing-noise model
  double duration = 10.0;
  std::uint64_t seed = 1;
  TimeModel time_model = TimeModel::kSampled;
  NetworkSpec network;
  std::vector<FaultSpec> faults;      ///< fault schedule, in file order
  std::vector<std::string> warnings;  ///< BPE warnings found at load time
  MotionAnalysis analysis;            ///< BPE analysis of the desired/prescribed motion

  int n() const { return graph.num_agents(); }
  std::vector<bool> pe_flags() const;
};

/// A problem in a scenario file: file, line (1-based, 0 if unknown) and what is wrong.
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  /// What is wrong, without the "FILE:LINE: " prefix.
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string reason_;
};

/// What a load computes beyond parsing and validating.
struct LoadOptions {
  /// The formation's bpe_level (and its "not BPE" warning). The per-edge PE levels, which
  /// resolve `pe_edges: auto`, are always computed. A process that only runs the vehicles (the
  /// agents, the leader) does not need it: it is the costly part of a load for large n.
  bool formation_analysis = true;
  /// A scenario with more agents is refused at its `agents:` list: kMaxAgentsInProcess, or
  /// kMaxAgents for the processes of a run over DDS.
  int max_agents = kMaxAgentsInProcess;
  /// Directory of the cache of motion analyses (bpe/scenario/analysis_cache.hpp): unset, the
  /// default (default_analysis_cache_dir()); an empty path, no cache.
  std::optional<std::filesystem::path> analysis_cache = std::nullopt;
  /// Formations with fewer agents are analysed without the cache (a few milliseconds).
  int analysis_cache_min_agents = 64;
};

/// Loads, resolves (`pe_edges: auto`) and validates a scenario. Warnings go to Scenario::warnings.
/// @throws ScenarioError naming the file, the line and the problem.
Scenario load_scenario(const std::string& path, const LoadOptions& options = {});
/// The same from text (path is used in messages only).
Scenario parse_scenario(const std::string& yaml_text, const std::string& path,
                        const LoadOptions& options = {});
/// Samples the desired (controlled) or prescribed positions, stacked (dn), at k dt for
/// k = 0..num_samples-1.
std::vector<Vec> sample_desired_positions(const Scenario& s, double dt, int num_samples);
/// BPE analysis of the desired/prescribed motion of `s` (the one load_scenario stores, without
/// its cache: the oracle of the cached one); without `formation`, bpe_level is left NaN (only the
/// per-edge levels are computed).
/// @throws std::domain_error if an edge has zero length at a sample.
MotionAnalysis analyze_motion(const Scenario& s, bool formation = true);

/// The samples of the motion that analyze_motion analyses: its step, its window and the stacked
/// desired/prescribed positions at k dt over [0, duration].
struct MotionSamples {
  double dt = 0.0;
  double window = 0.0;
  std::vector<Vec> p;
};
MotionSamples sample_motion(const Scenario& s);
/// analyze_motion on given samples (analyze_motion(s, f) = analyze_samples(s, sample_motion(s),
/// f)).
MotionAnalysis analyze_samples(const Scenario& s, const MotionSamples& motion, bool formation);

/// The resolved scenario back as YAML (for summary.json and reproducibility); loads to the same.
std::string to_yaml(const Scenario& s);

}  // namespace bpe

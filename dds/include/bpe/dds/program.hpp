#pragma once
// What every bpe process of the distributed runtime shares: its command line, the network
// configuration check, the incarnation, logging, and signal handling.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/runtime/simulator.hpp"  // num_intervals
#include "bpe/scenario/scenario.hpp"

namespace bpe::dds {

enum class RunMode { kLockstep, kRealtime };

/// What carries the run's traffic. kEmulated: any network (loopback, a LAN); every fault of the
/// schedule is emulated by the processes. kNetns: bpe-launch's network namespaces, whose switch
/// applies the loss, burst_loss and partition faults of a real-time run itself (nftables), so the
/// processes must not emulate those too.
enum class Substrate { kEmulated, kNetns };

/// Command line shared by bpe-world, bpe-agent, bpe-leader and bpe-monitor.
struct ProcessOptions {
  std::string scenario;  ///< scenario file (positional)
  int id = 0;            ///< agent id as in files, 1-based (agents only)
  RunMode mode = RunMode::kLockstep;
  std::optional<double> rate;        ///< Hz, overrides the scenario's
  std::optional<std::string> noise;  ///< "on" | "off"
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;  ///< seconds
  int domain = 0;
  std::string partition = "bpe";
  std::string out;  ///< output directory (monitor)
  bool quiet = false;
  bool allow_default_network = false;
  double dead_timeout = 5.0;    ///< lockstep: seconds without an answer before an agent is dead
  double start_timeout = 30.0;  ///< seconds to wait for every process at start
  Substrate substrate = Substrate::kEmulated;
  /// A bpe-record records the run: the start-up waits (waits_for_matches) count its readers too.
  bool recorder = false;
  bool secure = false;       ///< DDS Security (security.hpp) with the credentials of security_dir
  std::string security_dir;  ///< make-credentials.sh's output directory
};

/// Adds the shared options to `app`; `with_id` adds --id (required), `with_out` adds --out.
void add_process_options(CLI::App& app, ProcessOptions& o, bool with_id, bool with_out);

/// Loads the scenario and applies --rate, --noise, --seed and --duration the way bpe-sim does.
/// On the netns substrate in real time, the loss, burst_loss and partition faults are marked
/// emulated = false (the switch applies them; the link model leaves them out, the reports still
/// show their windows).
/// `load` says what the load computes (a vehicle process skips the formation's bpe_level); at
/// most kMaxAgents agents whatever it says (the DDS topics' bounds).
/// @throws ScenarioError (bad file) or std::invalid_argument (bad override).
Scenario load_scenario_with_overrides(const ProcessOptions& o, LoadOptions load = {});

/// The run fingerprint of a process (fingerprint.hpp): of `resolved` (the scenario after the
/// overrides, with the time model the process runs) and o.mode.
std::uint64_t fingerprint_of(const Scenario& resolved, const ProcessOptions& o);

/// The status ids that the scenario's fault schedule takes down (crash and pause faults of an
/// agent; in a centralized scenario the estimator with the leader's process): their loss is
/// expected.
std::set<std::int32_t> scheduled_down(const Scenario& s);

/// Lockstep: what only the monitor reads (estimate copies, truth) travels batched in the
/// "P.record.<i>" partitions (DdsBusOptions::batch_records, read_estimate_records). With --secure
/// only when the process's permissions grant those partitions (credentials made by
/// deploy/security/make-credentials.sh since it grants them; credentials made before run
/// unbatched, every process of a run alike since one script run makes all of them).
bool batched_records(const ProcessOptions& o);

/// Whether a process waits, before it announces itself (its first status, which the world waits
/// for before tick 0), until its writers (a vehicle) or readers (the monitor) have matched their
/// counterparts, and the world until its writers have matched every reader of the run: in real
/// time (volatile topics: a sample written before the match never arrives), and with --secure
/// (each pair of participants authenticates on its own after discovery, so hearing a process's
/// status says nothing of the other pairs). Bounded by match_wait().
inline bool waits_for_matches(const ProcessOptions& o) {
  return o.mode == RunMode::kRealtime || o.secure;
}

/// The bound on that wait: kMatchTimeout, and at most half --start-timeout (the world must still
/// hear the process in time).
inline double match_wait(const ProcessOptions& o) {
  return std::min(kMatchTimeout, 0.5 * o.start_timeout);
}

/// Refuses to start on the default (all interfaces, multicast) network: CYCLONEDDS_URI must be
/// set unless --allow-default-network. @throws std::runtime_error with what to do.
void require_network_config(const ProcessOptions& o);

/// A per-process-start incarnation: random and pid-based, never 0.
std::uint32_t new_incarnation();

/// spdlog: "[name] message" on stderr; --quiet keeps warnings and errors only.
void setup_logging(const std::string& name, bool quiet);

/// --secure: the secure DDS domain for this process (security.hpp). `log_name` "world" and
/// "monitor" are their own identities; any other is the vehicle agent-<--id> (the scenario's
/// leader when --id is 0). @throws std::runtime_error (no --security-dir, missing files, ...).
void enable_process_security(const ProcessOptions& o, const std::string& log_name);

/// The common part of every process's main: parses the command line into the options `app` was
/// given, sets up logging as `log_name()` (called after parsing, so it may use the options),
/// refuses to start without a network configuration, with --secure creates the secure DDS domain
/// (security.hpp; identity "world", "monitor" or "agent-N" from the log name and --id), then runs
/// `run`. A bad command line exits as
/// CLI11 says; an exception is logged and gives exit code 1.
int run_process(CLI::App& app, int argc, char** argv, const ProcessOptions& o,
                const std::function<std::string()>& log_name, const std::function<int()>& run);

/// Ends the process with `code` at the latest `seconds` from now, whatever the rest of its exit
/// does (a final flush, the DDS participant's deletion under a peer's traffic, a stdout nobody
/// reads, a server's shutdown, the static destructors). Call it once everything the run leaves
/// is out (output files written and closed; it flushes the logs and stdio itself): what _exit
/// then skips loses nothing, and peers see the participant's end as a lease expiry after its
/// final status. The note "PROGRAM: the exit took longer than S s; ended with exit code C" goes
/// to stderr, only if that cannot block.
void bound_exit(const char* program, int code, double seconds);

/// SIGINT / SIGTERM set the returned flag (installed once); the loops check it.
const std::atomic<bool>& install_stop_signals();

/// The bus QoS profile for a run mode.
inline QosProfile profile_for(RunMode m) {
  return m == RunMode::kLockstep ? QosProfile::kLockstep : QosProfile::kRealtime;
}

/// Wall-clock seconds since an arbitrary fixed origin (steady clock).
double wall_seconds();

/// True once every `period` seconds of wall clock (first call: true).
class Periodic {
 public:
  explicit Periodic(double period) : period_(period) {}
  bool due() {
    const double now = wall_seconds();
    if (now < next_) return false;
    next_ = now + period_;
    return true;
  }

 private:
  double period_;
  double next_ = 0.0;
};

/// A `clock` fault of the scenario, for the process of its agent (real time): inside the window
/// [from, until) of scenario time the process reads its wall clock as
///   local = wall + offset + drift_ppm 1e-6 (wall - wall at the window's start).
/// The window is judged on the run time the process would have without the fault (the same
/// origin rule applied to the true wall clock). What the process then sees: deploy/README.md,
/// "Clock faults".
struct ClockFault {
  double from = 0.0;
  double until = std::numeric_limits<double>::infinity();
  double offset = 0.0;     ///< seconds
  double drift_ppm = 0.0;  ///< parts per million
};

/// The clock faults of agent `agent` (0-based) in the schedule of `s`, in file order.
std::vector<ClockFault> clock_faults_of(const Scenario& s, int agent);

/// Real-time clock of a run: scenario seconds since the common start, from the world's ClockMsg
/// samples (their t at their reception). Every sample arrives after it was sent, so each gives
/// an upper bound on the local time origin; the clock keeps the least of them: a first sample
/// that came late (a lost packet repaired, a slow discovery) no longer shifts this process's
/// ticks for the whole run, the next prompt sample corrects it. Needs no synchronized clocks
/// between machines. Without clock faults time only moves forward; with them the readings of
/// the wall clock are the faulted ones (ClockFault), and the origin rule works on those.
class RunClock {
 public:
  using WallClock = double (*)();
  RunClock() = default;
  /// `wall`: the wall clock read (wall_seconds; tests pass their own).
  explicit RunClock(std::vector<ClockFault> faults, WallClock wall = &wall_seconds)
      : faults_(std::move(faults)), wall_(wall) {}

  bool started() const { return started_; }
  /// A ClockMsg with scenario time t has just been received.
  void observe(double t_of_clock_msg) {
    const bool first = !started_;
    const double w = wall_();
    const double true_origin = w - t_of_clock_msg;
    if (first || true_origin < true_origin_) true_origin_ = true_origin;
    started_ = true;  // local() needs the true origin
    const double origin = local(w) - t_of_clock_msg;
    if (first || origin < origin_) origin_ = origin;
  }
  /// Scenario seconds as this process sees them.
  double now() const { return local(wall_()) - origin_; }
  /// What now() would be without the clock faults.
  double true_now() const { return wall_() - true_origin_; }
  /// Clock faults active now (judged on true_now()).
  int active_faults() const {
    int k = 0;
    const double t = true_now();
    for (const ClockFault& f : faults_) k += (t >= f.from && t < f.until) ? 1 : 0;
    return k;
  }
  const std::vector<ClockFault>& faults() const { return faults_; }

 private:
  /// The wall clock as the process reads it: `w` plus the active faults' offset and drift.
  double local(double w) const {
    if (faults_.empty() || !started_) return w;
    const double t = w - true_origin_;
    double shift = 0.0;
    for (const ClockFault& f : faults_) {
      if (t >= f.from && t < f.until) shift += f.offset + f.drift_ppm * 1e-6 * (t - f.from);
    }
    return w + shift;
  }

  std::vector<ClockFault> faults_;
  WallClock wall_ = &wall_seconds;
  bool started_ = false;
  double origin_ = 0.0;       ///< earliest origin of the (faulted) readings
  double true_origin_ = 0.0;  ///< the same from the true wall clock
};

}  // namespace bpe::dds

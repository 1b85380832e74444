#pragma once
// What every bpe process of the distributed runtime shares: its command line, the network
// configuration check, the incarnation, logging, and signal handling.

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/runtime/simulator.hpp"  // num_intervals
#include "bpe/scenario/scenario.hpp"

namespace bpe::dds {

enum class RunMode { kLockstep, kRealtime };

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
};

/// Adds the shared options to `app`; `with_id` adds --id (required), `with_out` adds --out.
void add_process_options(CLI::App& app, ProcessOptions& o, bool with_id, bool with_out);

/// Loads the scenario and applies --rate, --noise, --seed and --duration the way bpe-sim does.
/// @throws ScenarioError (bad file) or std::invalid_argument (bad override).
Scenario load_scenario_with_overrides(const ProcessOptions& o);

/// Refuses to start on the default (all interfaces, multicast) network: CYCLONEDDS_URI must be
/// set unless --allow-default-network. @throws std::runtime_error with what to do.
void require_network_config(const ProcessOptions& o);

/// A per-process-start incarnation: random and pid-based, never 0.
std::uint32_t new_incarnation();

/// spdlog: "[name] message" on stderr; --quiet keeps warnings and errors only.
void setup_logging(const std::string& name, bool quiet);

/// The common part of every process's main: parses the command line into the options `app` was
/// given, sets up logging as `log_name()` (called after parsing, so it may use the options),
/// refuses to start without a network configuration, then runs `run`. A bad command line exits as
/// CLI11 says; an exception is logged and gives exit code 1.
int run_process(CLI::App& app, int argc, char** argv, const ProcessOptions& o,
                const std::function<std::string()>& log_name, const std::function<int()>& run);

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

/// Real-time clock of a run: scenario seconds since the common start, from the world's ClockMsg
/// samples (their t at their reception). Every sample arrives after it was sent, so each gives
/// an upper bound on the local time origin; the clock keeps the least of them: a first sample
/// that came late (a lost packet repaired, a slow discovery) no longer shifts this process's
/// ticks for the whole run, the next prompt sample corrects it. Needs no synchronized clocks
/// between machines; time only moves forward.
class RunClock {
 public:
  bool started() const { return started_; }
  /// A ClockMsg with scenario time t has just been received.
  void observe(double t_of_clock_msg) {
    const double origin = wall_seconds() - t_of_clock_msg;
    if (!started_ || origin < origin_) origin_ = origin;
    started_ = true;
  }
  double now() const { return wall_seconds() - origin_; }

 private:
  bool started_ = false;
  double origin_ = 0.0;
};

}  // namespace bpe::dds

#include "bpe/dds/program.hpp"

#include <poll.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <stdexcept>
#include <thread>

#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/security.hpp"
#include "bpe/scenario/command_line.hpp"

namespace bpe::dds {
namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

/// --secure: the process's permissions grant the run's "P.record.*" partitions (batched_records).
bool g_record_partitions = false;

}  // namespace

void add_process_options(CLI::App& app, ProcessOptions& o, bool with_id, bool with_out) {
  app.add_option("scenario", o.scenario, "scenario file (YAML)")->required();
  if (with_id) app.add_option("--id", o.id, "agent id, 1-based as in scenario files")->required();
  const std::map<std::string, RunMode> modes{{"lockstep", RunMode::kLockstep},
                                             {"realtime", RunMode::kRealtime}};
  app.add_option("--mode", o.mode, "lockstep | realtime")
      ->transform(CLI::CheckedTransformer(modes, CLI::ignore_case));
  app.add_option("--rate", o.rate, "sample rate in Hz (overrides the scenario)")
      ->check(bpe::cli::positive());
  app.add_option("--noise", o.noise, "bearing noise on | off (overrides the scenario)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--seed", o.seed, "random seed (overrides the scenario)");
  app.add_option("--duration", o.duration, "seconds (overrides the scenario)")
      ->check(bpe::cli::positive());
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 230));
  app.add_option("--partition", o.partition, "DDS partition of the run");
  if (with_out) app.add_option("--out", o.out, "output directory");
  app.add_flag("--quiet", o.quiet, "warnings and errors only");
  app.add_flag("--allow-default-network", o.allow_default_network,
               "run without CYCLONEDDS_URI (Cyclone's default: every interface, multicast)");
  app.add_option("--dead-timeout", o.dead_timeout,
                 "lockstep: seconds without an answer before an agent is declared dead")
      ->check(bpe::cli::positive());
  app.add_option("--start-timeout", o.start_timeout,
                 "seconds to wait for every process of the run at start")
      ->check(bpe::cli::positive());
  const std::map<std::string, Substrate> substrates{{"emulated", Substrate::kEmulated},
                                                    {"netns", Substrate::kNetns}};
  app.add_option("--substrate", o.substrate,
                 "emulated | netns (network namespaces apply loss, burst_loss and partition in "
                 "real time: bpe-launch's switch, or ./bpe compose --faults in each container; "
                 "the process then does not emulate them)")
      ->transform(CLI::CheckedTransformer(substrates, CLI::ignore_case));
  app.add_flag("--recorder", o.recorder,
               "a bpe-record records the run: before the run starts, this process's writers wait "
               "(bounded) for its readers too, in real time and with --secure (bpe-launch passes "
               "it when it starts bpe-record)");
  app.add_flag("--secure", o.secure,
               "DDS Security: authenticate, access control and encrypt (needs --security-dir)");
  app.add_option("--security-dir", o.security_dir,
                 "credentials of deploy/security/make-credentials.sh (with --secure)");
}

Scenario load_scenario_with_overrides(const ProcessOptions& o, LoadOptions load) {
  load.max_agents = std::min(load.max_agents, kMaxAgents);  // the DDS topics' bounds
  Scenario s = load_scenario(o.scenario, load);
  if (o.rate) s.rate_hz = *o.rate;
  if (o.noise) s.noise_on = (*o.noise == "on");
  if (o.seed) s.seed = *o.seed;
  if (o.duration) s.duration = *o.duration;
  if (o.substrate == Substrate::kNetns && o.mode == RunMode::kRealtime) {
    for (FaultSpec& f : s.faults) {
      if (f.kind == FaultKind::kLoss || f.kind == FaultKind::kBurstLoss ||
          f.kind == FaultKind::kPartition) {
        f.emulated = false;
      }
    }
  }
  return s;
}

std::uint64_t fingerprint_of(const Scenario& resolved, const ProcessOptions& o) {
  return run_fingerprint(resolved, o.mode == RunMode::kLockstep ? "lockstep" : "realtime");
}

std::set<std::int32_t> scheduled_down(const Scenario& s) {
  std::set<std::int32_t> ids;
  for (const FaultSpec& f : s.faults) {
    if (!f.process_fault() || f.agent < 0) continue;
    ids.insert(f.agent);
    if (f.agent == s.leader && s.observer == ObserverKind::kCentralized) ids.insert(kEstimatorId);
  }
  return ids;
}

std::vector<ClockFault> clock_faults_of(const Scenario& s, int agent) {
  std::vector<ClockFault> v;
  for (const FaultSpec& f : s.faults) {
    if (f.kind == FaultKind::kClock && f.agent == agent) {
      v.push_back({f.from, f.until, f.offset, f.drift_ppm});
    }
  }
  return v;
}

void require_network_config(const ProcessOptions& o) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if ((uri == nullptr || *uri == '\0') && !o.allow_default_network) {
    throw std::runtime_error(
        "CYCLONEDDS_URI is not set: refusing to use Cyclone DDS's default network (every "
        "interface, multicast). Set CYCLONEDDS_URI=file://<repo>/deploy/cyclonedds/loopback.xml "
        "(one machine) or a LAN configuration (deploy/README.md), start the run with bpe-launch, "
        "or pass --allow-default-network.");
  }
}

std::uint32_t new_incarnation() {
  std::random_device rd;
  const auto now = static_cast<std::uint64_t>(
      std::chrono::high_resolution_clock::now().time_since_epoch().count());
  std::uint32_t inc = rd() ^ static_cast<std::uint32_t>(getpid() * 2654435761U) ^
                      static_cast<std::uint32_t>(now ^ (now >> 32));
  return inc == 0 ? 1 : inc;
}

void setup_logging(const std::string& name, bool quiet) {
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->set_level(quiet ? spdlog::level::warn : spdlog::level::info);
  spdlog::set_default_logger(logger);
}

void bound_exit(const char* program, int code, double seconds) {
  spdlog::default_logger()->flush();
  std::fflush(stdout);
  std::fflush(stderr);
  char note[200];
  const int len = std::snprintf(note, sizeof note,
                                "%s: the exit took longer than %.1f s; ended with exit code %d\n",
                                program, seconds, code);
  std::thread([code, seconds, note, len] {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    pollfd p{STDERR_FILENO, POLLOUT, 0};
    if (len > 0 && ::poll(&p, 1, 0) == 1 && (p.revents & POLLOUT) != 0) {
      [[maybe_unused]] const ssize_t w =
          ::write(STDERR_FILENO, note, std::min(static_cast<std::size_t>(len), sizeof note - 1));
    }
    ::_exit(code);
  }).detach();
}

const std::atomic<bool>& install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void enable_process_security(const ProcessOptions& o, const std::string& log_name) {
  if (o.security_dir.empty()) throw std::runtime_error("--secure needs --security-dir DIR");
  std::string identity = log_name;
  if (log_name != "world" && log_name != "monitor" && log_name != "record") {
    // A vehicle: agent-N, N from --id (the leader process without --id: the scenario's leader).
    identity = "agent-" + std::to_string(o.id > 0 ? o.id : load_scenario(o.scenario).leader + 1);
  }
  const SecurityFiles files = security_files(o.security_dir, identity);
  enable_security(o.domain, files);
  // The signed permissions hold the XML in clear (S/MIME, make-credentials.sh's sign()).
  std::ifstream in(files.permissions, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // (The world's batched writer, the truth's, is in P, and the recorder leaves the copies out:
  // neither needs a record partition.)
  g_record_partitions = identity == "world" || identity == "record" ||
                        text.find("<partition>" + o.partition + ".record.") != std::string::npos;
  spdlog::info("DDS Security on: identity {} ({}){}", identity, o.security_dir,
               o.mode == RunMode::kLockstep && !g_record_partitions
                   ? "; its permissions name no record partitions (credentials made before "
                     "make-credentials.sh granted them): the monitor's copies travel unbatched"
                   : "");
}

bool batched_records(const ProcessOptions& o) {
  return o.mode == RunMode::kLockstep && (!o.secure || g_record_partitions);
}

int run_process(CLI::App& app, int argc, char** argv, const ProcessOptions& o,
                const std::function<std::string()>& log_name, const std::function<int()>& run) {
  cli::add_version(app, argc > 0 ? std::filesystem::path(argv[0]).filename().string() : "bpe");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    setup_logging(log_name(), o.quiet);
    require_network_config(o);
    if (o.secure) enable_process_security(o, log_name());
    return run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

}  // namespace bpe::dds

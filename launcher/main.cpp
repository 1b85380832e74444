// bpe-launch: starts every process of a distributed run on this machine (world, monitor, leader,
// one bpe-agent per other vehicle), each in its own process group, over the loopback DDS
// configuration or in network namespaces of its own (--substrate netns); supervises them,
// applies the real-time part of the scenario's fault schedule (crash, pause; on netns also loss,
// burst_loss and partition in the switch), forwards SIGINT/SIGTERM, stops stragglers after a
// timeout and reports each exit code. Exit status 0 only if every process exited 0 (a process
// killed by the schedule counts as its schedule says, its restarted incarnation must exit 0).
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bpe/dds/fingerprint.hpp"
#include "bpe/scenario/command_line.hpp"
#include "bpe/scenario/scenario.hpp"
#include "fault_timeline.hpp"
#include "netns.hpp"
#include "process.hpp"

namespace fs = std::filesystem;
using namespace bpe::launch;

namespace {

/// The default start timeout (s) of the processes, for runs of up to kStartTimeoutProcesses
/// processes; one second more per process beyond.
constexpr double kStartTimeout = 30.0;
constexpr int kStartTimeoutProcesses = 30;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal.store(sig); }

/// A usage problem found after parsing (exit code 2, as for a bad scenario).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Child {
  std::string name;  ///< "world", "monitor", "leader", "agent-3"
  int agent = -1;    ///< 0-based vehicle, -1 for world and monitor
  std::vector<std::string> argv;
  fs::path log;
  bool stdout_to_terminal = false;
  pid_t pid = -1;
  bool running = false;
  int status = 0;  ///< waitpid status of the latest incarnation once exited
  bool stopped_by_us = false;
  bool paused = false;              ///< SIGSTOP sent by the schedule, no SIGCONT yet
  double paused_from = 0.0;         ///< scenario time the pause was due
  bool killed_by_schedule = false;  ///< the latest incarnation was crashed by the schedule
  int incarnations = 0;
  std::vector<std::string> history;  ///< "crashed by schedule at 3.00 s (restarted at 5.00 s)"
  // Resources of its incarnations so far (wait4).
  double cpu_user = 0.0, cpu_sys = 0.0;  ///< s
  long wakeups = 0;                      ///< voluntary context switches (waits that blocked)
  long preempted = 0;                    ///< involuntary context switches
};

/// "cpu 0.41 + 0.30 s (user + system), 12345 wake-ups, 67 preempted"
std::string resources(const Child& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "cpu %.2f + %.2f s (user + system), %ld wake-ups, %ld preempted",
                c.cpu_user, c.cpu_sys, c.wakeups, c.preempted);
  return buf;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double realtime_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

/// deploy/cyclonedds/loopback.xml: from BPE_SOURCE_DIR, next to an installed tree, up from the
/// executable (build/<name>/bin -> source tree), or the source tree this was built from.
std::optional<fs::path> find_loopback_config() {
  std::vector<fs::path> candidates;
  if (const char* src = std::getenv("BPE_SOURCE_DIR")) {
    candidates.push_back(fs::path(src) / "deploy/cyclonedds/loopback.xml");
  }
  const fs::path dir = self_dir();
  candidates.push_back(dir / "../share/bpe/cyclonedds/loopback.xml");
  for (fs::path p = dir; !p.empty() && p != p.root_path(); p = p.parent_path()) {
    candidates.push_back(p / "deploy/cyclonedds/loopback.xml");
  }
#ifdef BPE_SOURCE_DIR_DEFAULT
  candidates.push_back(fs::path(BPE_SOURCE_DIR_DEFAULT) / "deploy/cyclonedds/loopback.xml");
#endif
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c);
  }
  return std::nullopt;
}

/// deploy/security/make-credentials.sh, looked for where find_loopback_config looks.
std::optional<fs::path> find_credentials_script() {
  std::vector<fs::path> candidates;
  if (const char* src = std::getenv("BPE_SOURCE_DIR")) {
    candidates.push_back(fs::path(src) / "deploy/security/make-credentials.sh");
  }
  const fs::path dir = self_dir();
  candidates.push_back(dir / "../share/bpe/security/make-credentials.sh");
  for (fs::path p = dir; !p.empty() && p != p.root_path(); p = p.parent_path()) {
    candidates.push_back(p / "deploy/security/make-credentials.sh");
  }
#ifdef BPE_SOURCE_DIR_DEFAULT
  candidates.push_back(fs::path(BPE_SOURCE_DIR_DEFAULT) / "deploy/security/make-credentials.sh");
#endif
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c);
  }
  return std::nullopt;
}

/// make-credentials.sh's credentials.txt ("key value" lines), empty if there is none.
std::map<std::string, std::string> read_credentials_manifest(const fs::path& p) {
  std::map<std::string, std::string> m;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    const auto sp = line.find(' ');
    if (sp != std::string::npos) m[line.substr(0, sp)] = line.substr(sp + 1);
  }
  return m;
}

fs::path find_program(const fs::path& bin_dir, const std::string& name) {
  const fs::path p = bin_dir / name;
  if (access(p.c_str(), X_OK) != 0) {
    throw std::runtime_error("cannot run " + p.string() + " (build it, or pass --bin-dir)");
  }
  return p;
}

/// What bpe-monitor's network.json says of the run ("verdict"), if it wrote one.
struct MonitorVerdict {
  bool found = false;
  bool complete = true;
  std::vector<std::string> incomplete;
  std::string rejected = "?";
  std::vector<std::string> refused;  ///< "agent 2 (fingerprint 0123...)"
};

MonitorVerdict read_verdict(const fs::path& network_json) {
  MonitorVerdict v;
  std::ifstream in(network_json);
  if (!in) return v;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& d = j.at("verdict");
    v.found = true;
    v.complete = d.at("complete").get<bool>();
    v.incomplete = d.at("incomplete").get<std::vector<std::string>>();
    v.rejected = d.at("rejected_text").get<std::string>();
    for (const nlohmann::json& r : d.at("refused")) {
      const nlohmann::json& id = r.at("id");
      if (id.is_number() && id.get<int>() < 1) {
        v.refused.push_back("more");  // the monitor kept the first ones only
        continue;
      }
      const std::string who =
          id.is_number() ? "agent " + std::to_string(id.get<int>()) : id.get<std::string>();
      v.refused.push_back(who + " (fingerprint " + r.at("fingerprint").get<std::string>() + ")");
    }
  } catch (const std::exception& e) {
    v.found = false;
    v.incomplete = {network_json.string() + ": unreadable verdict (" + e.what() + ")"};
  }
  return v;
}

bool exited_ok(const Child& c) { return WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0; }

/// The latest incarnation ended as it should: exit 0, or killed by the schedule (not restarted).
bool ok(const Child& c) { return exited_ok(c) || c.killed_by_schedule; }

std::string describe(const Child& c) {
  std::string s;
  for (const std::string& h : c.history) s += h + "; ";
  if (c.killed_by_schedule) return s.substr(0, s.size() - 2) + " (not restarted)";
  if (WIFEXITED(c.status)) {
    const int code = WEXITSTATUS(c.status);
    // bpe-agent / bpe-leader: the world runs with another run fingerprint.
    return s + "exit code " + std::to_string(code) +
           (code == 3 && c.agent >= 0 ? " (not part of the world's run: another fingerprint)" : "");
  }
  if (WIFSIGNALED(c.status)) {
    const int sig = WTERMSIG(c.status);
    return s + "killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")" +
           (c.stopped_by_us ? ", stopped by bpe-launch" : "");
  }
  return s + "unknown status";
}

void tail_log(const Child& c, int lines) {
  std::ifstream in(c.log);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  const std::size_t from = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0;
  for (std::size_t k = from; k < all.size(); ++k) std::cerr << "    | " << all[k] << "\n";
}

/// Lines for stdout (or stderr) and logs/launcher.log.
class LaunchLog {
 public:
  void open(const fs::path& p) { file_.open(p, std::ios::out | std::ios::trunc); }
  void out(const std::string& line) {
    std::cout << line << std::endl;
    file(line);
  }
  void err(const std::string& line) {
    std::cerr << line << std::endl;
    file(line);
  }
  void file(const std::string& line) {
    if (file_) file_ << line << std::endl;
  }

 private:
  std::ofstream file_;
};

/// Kills and reaps whatever is still running when main leaves early (an exception), before the
/// namespaces the processes run in are deleted.
struct ChildrenGuard {
  std::vector<Child>* children;
  ~ChildrenGuard() {
    for (Child& c : *children) {
      if (!c.running) continue;
      kill(-c.pid, SIGKILL);
      kill(-c.pid, SIGCONT);
      int st = 0;
      waitpid(c.pid, &st, 0);
      c.running = false;
    }
  }
};

/// The time origin bpe-world wrote (CLOCK_REALTIME seconds of t = 0), if it has.
std::optional<double> read_time_origin(const fs::path& p) {
  std::ifstream in(p);
  double t0 = 0.0;
  if (in >> t0 && std::isfinite(t0) && t0 > 0.0) return t0;
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-launch: run a scenario as one process per vehicle over Cyclone DDS"};
  bpe::cli::add_version(app, "bpe-launch");
  std::string scenario_path, out, mode = "lockstep", config, partition, bin_dir,
                                  substrate_name = "emulated";
  std::optional<double> rate, duration, timeout, dead_timeout, start_timeout;
  std::optional<std::string> noise;
  std::optional<std::uint64_t> seed;
  std::optional<int> domain;
  bool quiet = false;
  bool secure = false;
  bool no_record = false;
  std::string security_dir;
  std::string dashboard, dashboard_bind = "127.0.0.1";
  double dashboard_linger = 0.0;
  app.add_option("--dashboard", dashboard,
                 "bpe-monitor serves the live dashboard on this port (default 8765; 0: a free "
                 "one), printed at start")
      ->expected(0, 1);
  app.add_option("--bind", dashboard_bind,
                 "the dashboard's address (default 127.0.0.1; any other address shows the run to "
                 "every host that reaches it, without authentication or encryption)");
  app.add_option("--dashboard-linger", dashboard_linger,
                 "seconds the dashboard keeps serving the final state after the run")
      ->check(CLI::NonNegativeNumber);
  app.add_option("scenario", scenario_path, "scenario file (YAML)")->required();
  app.add_option("--mode", mode, "lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--substrate", substrate_name,
                 "emulated (loopback; every fault emulated by the processes) | netns (one network "
                 "namespace per vehicle on a bridge; root; real time: loss, burst_loss and "
                 "partition applied by nftables in the switch)")
      ->check(CLI::IsMember({"emulated", "netns"}));
  app.add_option("--out", out, "output directory (default out/<scenario name>)");
  app.add_option("--rate", rate, "sample rate in Hz (overrides the scenario)")
      ->check(bpe::cli::positive());
  app.add_option("--noise", noise, "on | off (overrides the scenario)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--seed", seed, "random seed (overrides the scenario)");
  app.add_option("--duration", duration, "seconds (overrides the scenario)")
      ->check(bpe::cli::positive());
  app.add_flag("--quiet", quiet, "only the result");
  app.add_option("--domain", domain, "DDS domain id (default: picked per run)")
      ->check(CLI::Range(0, 230));
  app.add_option("--partition", partition, "DDS partition (default: unique per run)");
  app.add_option("--config", config,
                 "Cyclone DDS XML configuration (default deploy/cyclonedds/loopback.xml)");
  app.add_option("--timeout", timeout, "seconds before the processes still running are stopped");
  app.add_option("--start-timeout", start_timeout,
                 "seconds every process waits for the others at start (default 30, and 1 more "
                 "per process beyond 30: discovery grows with the square of the processes)")
      ->check(bpe::cli::positive());
  app.add_option("--dead-timeout", dead_timeout,
                 "lockstep: seconds without an answer before an agent is declared dead");
  app.add_option("--bin-dir", bin_dir, "where bpe-world, bpe-agent, ... are (default: here)");
  app.add_flag("--secure", secure,
               "DDS Security: every process authenticates (its own certificate), may publish only "
               "its own topics, and encrypts (deploy/README.md, DDS Security)");
  app.add_option("--security-dir", security_dir,
                 "with --secure: credentials of deploy/security/make-credentials.sh (made there if "
                 "it has none; default: made afresh in <out>/security)");
  app.add_flag("--no-record", no_record,
               "do not start bpe-record (by default every sample of the run goes into "
               "<out>/run.db3; never with --secure)");
  CLI11_PARSE(app, argc, argv);
  signal(SIGPIPE, SIG_IGN);
  // From here on SIGINT/SIGTERM/SIGHUP only set a flag: the loop stops every process and the
  // namespaces (netns) are deleted on the way out.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);

  std::vector<Child> children;
  LaunchLog lg;
  try {
    const bpe::Scenario s =
        bpe::load_scenario(scenario_path, bpe::LoadOptions{.max_agents = bpe::kMaxAgents});
    const int n = s.n();
    const double dur = duration.value_or(s.duration);
    const double h = 1.0 / rate.value_or(s.rate_hz);
    const bool realtime = mode == "realtime";
    const Substrate substrate =
        substrate_name == "netns" ? Substrate::kNetns : Substrate::kEmulated;
    const Timeline timeline = fault_timeline(s.faults, n, dur, realtime, substrate);
    // The run fingerprint every process computes (dds/src/program.cpp): the scenario with the
    // same overrides, as the processes receive them, in the sampled time model.
    bpe::Scenario resolved = s;
    if (rate) resolved.rate_hz = std::stod(std::to_string(*rate));
    if (noise) resolved.noise_on = *noise == "on";
    if (seed) resolved.seed = *seed;
    if (duration) resolved.duration = *duration;
    resolved.time_model = bpe::TimeModel::kSampled;
    const std::string fingerprint =
        bpe::dds::fingerprint_hex(bpe::dds::run_fingerprint(resolved, mode));

    // ---- The netns substrate needs root and iproute2 (and nftables for network faults).
    std::vector<NetFault> net_faults;
    std::vector<std::string> net_notes;
    std::string ip, nft;
    if (substrate == Substrate::kNetns) {
      if (!config.empty()) {
        throw UsageError(
            "--config cannot be used with --substrate netns: the launcher writes the "
            "Cyclone configuration of its namespaces");
      }
      if (geteuid() != 0) {
        throw UsageError(
            "--substrate netns needs root (network namespaces, veth pairs, nftables); "
            "run as root or without --substrate netns");
      }
      ip = find_in_path("ip");
      if (ip.empty() || !run_command({ip, "netns", "list"}).ok()) {
        throw UsageError(
            "--substrate netns needs `ip netns` (iproute2): " +
            (ip.empty() ? std::string("ip is not installed") : "`ip netns list` fails here"));
      }
      if (n > NetnsPlan::kMaxVehicles) {
        throw UsageError("--substrate netns: at most " + std::to_string(NetnsPlan::kMaxVehicles) +
                         " vehicles");
      }
      if (realtime) {
        for (std::size_t i = 0; i < s.faults.size(); ++i) {
          const bpe::FaultSpec& f = s.faults[i];
          if (!applied_by_network(f.kind)) continue;
          NetFault nf{i, f, fault_pairs(f, n)};
          if (nf.pairs.empty()) {
            net_notes.push_back("fault " + std::to_string(i + 1) + " (" + describe_fault(f) +
                                ") concerns no pair of vehicles: nothing to drop");
            continue;
          }
          net_faults.push_back(std::move(nf));
        }
      }
      nft = find_in_path("nft");
      if (!net_faults.empty() && nft.empty()) {
        throw UsageError(
            "--substrate netns: the schedule's network faults need nftables (nft is "
            "not installed)");
      }
    }

    // ---- DDS Security: credentials given with --security-dir fix the partition and the domain.
    std::map<std::string, std::string> manifest;
    if (secure && !security_dir.empty()) {
      manifest = read_credentials_manifest(fs::path(security_dir) / "credentials.txt");
    }
    if (!manifest.empty()) {
      const std::string where = (fs::path(security_dir) / "credentials.txt").string();
      if (!partition.empty() && partition != manifest["partition"]) {
        throw UsageError("--partition " + partition + ": the credentials of " + where +
                         " are for partition " + manifest["partition"]);
      }
      if (domain && std::to_string(*domain) != manifest["domain"]) {
        throw UsageError("--domain " + std::to_string(*domain) + ": the credentials of " + where +
                         " are for domain " + manifest["domain"]);
      }
      if (manifest["agents"] != std::to_string(n) ||
          manifest["leader"] != std::to_string(s.leader + 1) ||
          manifest["centralized"] != (s.observer == bpe::ObserverKind::kCentralized ? "1" : "0")) {
        throw UsageError(where + " was made for " + manifest["agents"] + " agents, leader " +
                         manifest["leader"] + ", centralized " + manifest["centralized"] +
                         ": not for " + scenario_path);
      }
      partition = manifest["partition"];
      domain = std::stoi(manifest["domain"]);
    }

    std::mt19937_64 rng(std::random_device{}() ^ static_cast<std::uint64_t>(getpid()));
    const int dom = domain.value_or(1 + static_cast<int>(rng() % 200));
    if (partition.empty())
      partition = "bpe" + std::to_string(getpid()) + "x" + std::to_string(rng() % 100000);
    if (out.empty()) out = (fs::path("out") / s.name).string();
    const fs::path out_dir = fs::absolute(out);
    fs::create_directories(out_dir / "logs");
    lg.open(out_dir / "logs" / "launcher.log");
    const fs::path bins = bin_dir.empty() ? self_dir() : fs::path(bin_dir);
    // Every process of the run waits for the others up to the start timeout. Discovery's cost
    // grows with the square of the participants: on 2 cores a 67-process loopback run (64
    // vehicles) was up after 14-20 s on an idle machine and not within 30 s on a busy one. The
    // monitor, the recorder and the world besides the vehicles (the estimator lives in the
    // leader's process).
    const int processes = n + 3;
    const double start_wait =
        start_timeout.value_or(kStartTimeout + std::max(0, processes - kStartTimeoutProcesses));
    const double limit = timeout.value_or(mode == "lockstep" ? 90.0 + start_wait + 20.0 * dur
                                                             : 30.0 + start_wait + dur);
    const fs::path t0_file = out_dir / "logs" / "t0";
    fs::remove(t0_file);
    const fs::path network_json = out_dir / "network.json";
    fs::remove(network_json);  // the verdict read at the end is this run's

    fs::path sec_dir;
    if (secure) {
      sec_dir = security_dir.empty() ? out_dir / "security" : fs::absolute(security_dir);
      if (manifest.empty()) {
        const auto script = find_credentials_script();
        if (!script) {
          throw std::runtime_error(
              "--secure: cannot find deploy/security/make-credentials.sh (set BPE_SOURCE_DIR)");
        }
        std::vector<std::string> cmd{
            "/bin/bash",   script->string(),  "--out",    sec_dir.string(),
            "--partition", partition,         "--domain", std::to_string(dom),
            "--agents",    std::to_string(n), "--leader", std::to_string(s.leader + 1)};
        if (s.observer == bpe::ObserverKind::kCentralized) cmd.push_back("--centralized");
        if (security_dir.empty()) cmd.push_back("--force");  // <out>/security: this run's own
        const CommandResult r = run_command(cmd);
        if (!r.ok()) {
          throw std::runtime_error("--secure: " + join_command(cmd) + " failed:\n" + r.output);
        }
      }
    }

    // ---- Network: loopback unless told otherwise; on netns, the namespaces and their own
    // configuration.
    std::unique_ptr<Netns> netns;
    fs::path cfg;
    if (substrate == Substrate::kNetns) {
      for (const std::string& ns : Netns::remove_leftovers(ip)) {
        lg.out("bpe-launch: removed namespace " + ns + " of an earlier run that did not end");
      }
      NetnsPlan plan{std::string(kNetnsPrefix) + std::to_string(getpid()), n};
      netns = std::make_unique<Netns>(plan, ip, nft);
      cfg = out_dir / "logs" / "cyclonedds-netns.xml";
      std::ofstream(cfg) << netns_cyclone_config(plan);
      if (!net_faults.empty()) netns->nft_apply(nft_table(net_faults, n, dom, h));
    } else if (!config.empty()) {
      cfg = fs::absolute(config);
      if (!fs::is_regular_file(cfg)) throw std::runtime_error("no such file: " + cfg.string());
    } else {
      const auto found = find_loopback_config();
      if (!found) {
        throw std::runtime_error(
            "cannot find deploy/cyclonedds/loopback.xml (set BPE_SOURCE_DIR or pass --config)");
      }
      cfg = *found;
    }
    setenv("CYCLONEDDS_URI", ("file://" + cfg.string()).c_str(), 1);

    std::vector<std::string> common{scenario_path,       "--mode",      mode,     "--domain",
                                    std::to_string(dom), "--partition", partition};
    if (rate) common.insert(common.end(), {"--rate", std::to_string(*rate)});
    if (noise) common.insert(common.end(), {"--noise", *noise});
    if (seed) common.insert(common.end(), {"--seed", std::to_string(*seed)});
    if (duration) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", *duration);
      common.insert(common.end(), {"--duration", buf});
    }
    if (dead_timeout)
      common.insert(common.end(), {"--dead-timeout", std::to_string(*dead_timeout)});
    {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", start_wait);
      common.insert(common.end(), {"--start-timeout", buf});
    }
    if (substrate == Substrate::kNetns) common.insert(common.end(), {"--substrate", "netns"});
    if (quiet) common.push_back("--quiet");
    if (secure) common.insert(common.end(), {"--secure", "--security-dir", sec_dir.string()});

    ChildrenGuard guard{&children};
    auto add = [&](const std::string& name, int agent, const std::string& prog,
                   std::vector<std::string> extra, bool to_terminal) {
      Child c;
      c.name = name;
      c.agent = agent;
      if (netns) {
        c.argv = netns->exec_prefix(agent < 0 ? netns->plan().ground_ns()
                                              : netns->plan().vehicle_ns(agent));
      }
      c.argv.push_back(find_program(bins, prog).string());
      c.argv.insert(c.argv.end(), common.begin(), common.end());
      c.argv.insert(c.argv.end(), extra.begin(), extra.end());
      c.log = out_dir / "logs" / (name + ".log");
      c.stdout_to_terminal = to_terminal;
      children.push_back(std::move(c));
    };
    std::vector<std::string> monitor_args = {"--out", out_dir.string()};
    if (app.count("--dashboard") > 0) {
      monitor_args.insert(monitor_args.end(),
                          {"--dashboard", dashboard.empty() ? "8765" : dashboard, "--bind",
                           dashboard_bind, "--dashboard-linger", std::to_string(dashboard_linger)});
    }
    add("monitor", -1, "bpe-monitor", monitor_args, !quiet);
    // The recorder (docs/recording.md) starts before the vehicles and the world, so that it has
    // matched them by the run's first tick. With --secure it needs an identity of its own
    // (make-credentials.sh makes one); credentials made without it: the run is not recorded.
    bool record = !no_record;
    if (record && secure && !manifest.empty() &&
        (" " + manifest["processes"] + " ").find(" record ") == std::string::npos) {
      lg.err("bpe-launch: warning: the credentials of " + security_dir +
             " have no identity for the recorder (made before it had one): the run is not "
             "recorded; make them again with deploy/security/make-credentials.sh to record it");
      record = false;
    }
    if (record) add("record", -1, "bpe-record", {"--out", out_dir.string()}, false);
    // Their writers wait for the recorder's readers too before the run starts (--recorder).
    auto with_recorder = [&](std::vector<std::string> v) {
      if (record) v.push_back("--recorder");
      return v;
    };
    add("leader", s.leader, "bpe-leader", with_recorder({"--id", std::to_string(s.leader + 1)}),
        false);
    for (int i = 0; i < n; ++i) {
      if (i != s.leader)
        add("agent-" + std::to_string(i + 1), i, "bpe-agent",
            with_recorder({"--id", std::to_string(i + 1)}), false);
    }
    std::vector<std::string> world_extra;
    if (realtime) world_extra = {"--t0-file", t0_file.string()};
    world_extra = with_recorder(world_extra);
    add("world", -1, "bpe-world", world_extra, false);
    std::map<int, std::size_t> child_of_agent;
    for (std::size_t k = 0; k < children.size(); ++k) {
      if (children[k].agent >= 0) child_of_agent[children[k].agent] = k;
    }

    std::ostringstream head;
    head << "bpe-launch: " << s.name << ", " << n << " agents, " << mode << ", domain " << dom
         << ", partition " << partition << ", substrate " << substrate_name << ", run fingerprint "
         << fingerprint << (secure ? ", DDS Security (credentials " + sec_dir.string() + ")" : "")
         << ", start timeout " << start_wait << " s"
         << "\n  CYCLONEDDS_URI=file://" << cfg.string();
    if (netns) {
      head << "\n  namespaces " << netns->plan().prefix << "-*: switch "
           << netns->plan().switch_ns() << ", world and monitor " << NetnsPlan::ground_address();
      for (int i = 0; i < n; ++i) {
        head << (i % 6 == 0 ? "\n   " : ",") << " agent " << i + 1 << " "
             << NetnsPlan::vehicle_address(i);
      }
    }
    if (quiet) {
      lg.file(head.str());
    } else {
      lg.out(head.str());
    }
    for (const std::string& note : timeline.notes) lg.out("bpe-launch: fault schedule: " + note);
    for (const std::string& note : net_notes) lg.out("bpe-launch: fault schedule: " + note);
    if (!timeline.actions.empty()) {
      std::ostringstream plan;
      plan << "bpe-launch: fault schedule, " << timeline.actions.size()
           << " action(s) from the world's t = 0:";
      for (const FaultAction& a : timeline.actions) {
        plan << "\n  t = " << fmt("%.2f", a.t) << " s: " << to_string(a.kind);
        if (a.agent >= 0) plan << " agent " << a.agent + 1;
        plan << " (" << describe_fault(s.faults[a.fault]) << ")";
      }
      lg.out(plan.str());
    }
    for (Child& c : children) {
      c.pid = spawn_supervised(c.argv, c.log, false, c.stdout_to_terminal);
      c.running = true;
      c.incarnations = 1;
      const std::string line = "  started " + c.name + ": pid " + std::to_string(c.pid);
      if (quiet) {
        lg.file(line);
      } else {
        lg.out(line);
      }
    }

    const double t0 = now_s();
    double world_exit = -1.0, stop_sent = -1.0;
    constexpr double kGraceAfterWorld = 15.0;  // s for the others to finish after the world
    constexpr double kTermToKill = 3.0;        // s between SIGTERM and SIGKILL
    int forwarded = 0;
    std::optional<double> origin;  // CLOCK_REALTIME of scenario t = 0, once the world wrote it
    std::size_t next_action = 0;
    auto stop_all = [&](int sig) {
      for (Child& c : children) {
        if (c.running) {
          kill(-c.pid, sig);
          if (c.paused) kill(-c.pid, SIGCONT);  // a stopped process acts on signals only then
          c.paused = false;
          c.stopped_by_us = true;
        }
      }
    };
    auto counters_line = [&](const NetFault& f) {
      const auto cs = netns->counters();
      const std::string c = std::string("f").append(std::to_string(f.index));
      auto get = [&](const std::string& k) {
        const auto it = cs.find(k);
        return it == cs.end() ? std::string("?") : std::to_string(it->second);
      };
      return "switch counters of fault " + std::to_string(f.index + 1) + ": " + get(c + "_cross") +
             " DDS packets between its vehicles, " + get(c + "_dropped") + " dropped";
    };
    auto net_fault = [&](std::size_t index) -> const NetFault* {
      for (const NetFault& f : net_faults)
        if (f.index == index) return &f;
      return nullptr;
    };
    // One action of the schedule, at scenario time `t`.
    auto apply = [&](const FaultAction& a, double t) {
      const bpe::FaultSpec& f = s.faults[a.fault];
      std::string head = "bpe-launch: t = " + fmt("%.3f", t) + " s: ";
      const std::string what = " (fault " + std::to_string(a.fault + 1) + ", " + describe_fault(f) +
                               ", due at " + fmt("%.2f", a.t) + " s)";
      if (a.kind == ActionKind::kNetOn || a.kind == ActionKind::kNetOff) {
        const NetFault* nf = net_fault(a.fault);
        if (nf == nullptr) return;
        // The counters just before the rules go in and just after they come out: nothing is
        // dropped outside those two readings.
        const bool on = a.kind == ActionKind::kNetOn;
        const std::string before = on ? counters_line(*nf) : "";
        netns->nft_apply(on ? nft_window_on(*nf, h) : nft_window_off(*nf));
        lg.out(head + (on ? "network fault on" : "network fault off") + what + ": " +
               std::to_string(nf->pairs.size()) + " directed vehicle pair(s); " +
               (on ? before : counters_line(*nf)));
        return;
      }
      Child& c = children[child_of_agent.at(a.agent)];
      switch (a.kind) {
        case ActionKind::kKill:
          if (!c.running) {
            lg.out(head + "crash " + c.name + what + ": not running, nothing to kill");
            return;
          }
          kill(-c.pid, SIGKILL);
          if (c.paused) kill(-c.pid, SIGCONT);
          c.paused = false;
          c.killed_by_schedule = true;
          c.history.push_back("crashed by schedule at " + fmt("%.2f", f.from) + " s");
          lg.out(head + "crash " + c.name + what + ": SIGKILL to process group " +
                 std::to_string(c.pid));
          return;
        case ActionKind::kRestart: {
          if (c.running || !c.killed_by_schedule) {
            lg.out(head + "restart " + c.name + what + ": " +
                   (c.running ? "still running" : "did not crash by schedule") + ", not restarted");
            return;
          }
          if (world_exit > 0) {
            lg.out(head + "restart " + c.name + what + ": the world has finished, not restarted");
            return;
          }
          std::ofstream(c.log, std::ios::app)
              << "---- bpe-launch: restarted by schedule at t = " << fmt("%.3f", t)
              << " s (incarnation " << c.incarnations + 1 << ") ----" << std::endl;
          c.pid = spawn_supervised(c.argv, c.log, true, false);
          c.running = true;
          c.status = 0;
          c.killed_by_schedule = false;
          ++c.incarnations;
          c.history.back() += " (restarted at " + fmt("%.2f", f.until) + " s)";
          lg.out(head + "restart " + c.name + what + ": new incarnation, pid " +
                 std::to_string(c.pid));
          return;
        }
        case ActionKind::kStop:
          if (!c.running) {
            lg.out(head + "pause " + c.name + what + ": not running, nothing to stop");
            return;
          }
          kill(-c.pid, SIGSTOP);
          c.paused = true;
          c.paused_from = f.from;
          lg.out(head + "pause " + c.name + what + ": SIGSTOP to process group " +
                 std::to_string(c.pid));
          return;
        case ActionKind::kCont:
          if (!c.running || !c.paused) {
            lg.out(head + "resume " + c.name + what + ": not paused, nothing to continue");
            return;
          }
          kill(-c.pid, SIGCONT);
          c.paused = false;
          c.history.push_back("paused by schedule " + fmt("%.2f", f.from) + "-" +
                              fmt("%.2f", std::min(f.until, dur)) + " s");
          lg.out(head + "resume " + c.name + what + ": SIGCONT to process group " +
                 std::to_string(c.pid));
          return;
        default:
          return;
      }
    };

    for (;;) {
      int running = 0;
      for (Child& c : children) {
        if (!c.running) continue;
        int st = 0;
        rusage ru{};
        const pid_t r = wait4(c.pid, &st, WNOHANG, &ru);
        if (r == c.pid) {
          c.cpu_user += static_cast<double>(ru.ru_utime.tv_sec) +
                        1e-6 * static_cast<double>(ru.ru_utime.tv_usec);
          c.cpu_sys += static_cast<double>(ru.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(ru.ru_stime.tv_usec);
          c.wakeups += ru.ru_nvcsw;
          c.preempted += ru.ru_nivcsw;
          c.running = false;
          c.paused = false;
          c.status = st;
          if (c.name == "world") world_exit = now_s();
          if (c.killed_by_schedule) {
            lg.out("  " + c.name + " (pid " + std::to_string(c.pid) + ") gone as scheduled: " +
                   (WIFSIGNALED(st)
                        ? std::string("killed by signal ") + std::to_string(WTERMSIG(st))
                        : "exit code " + std::to_string(WEXITSTATUS(st))));
          } else if (!exited_ok(c) && !c.stopped_by_us) {
            lg.err("bpe-launch: " + c.name + " (pid " + std::to_string(c.pid) +
                   ") FAILED: " + describe(c) + " after " +
                   std::to_string(static_cast<int>(now_s() - t0)) + " s; the others go on");
          } else if (!quiet) {
            lg.out("  " + c.name + " finished: " + describe(c));
          }
        } else {
          ++running;
        }
      }
      if (running == 0) break;
      const int sig = g_signal.exchange(0);
      const double t = now_s();
      if (sig != 0) {
        lg.err(std::string("bpe-launch: ") + strsignal(sig) + ", stopping every process");
        stop_all(SIGTERM);
        ++forwarded;
        if (stop_sent < 0) stop_sent = t;
        if (forwarded > 1) stop_all(SIGKILL);  // second Ctrl-C: no more waiting
      }
      // The monitor's dashboard may keep serving the final state (--dashboard-linger) longer.
      const double linger = app.count("--dashboard") > 0 ? dashboard_linger : 0.0;
      const bool too_long =
          t - t0 > limit + linger || (world_exit > 0 && t - world_exit > kGraceAfterWorld + linger);
      if (too_long && stop_sent < 0) {
        lg.err("bpe-launch: timeout, stopping the " + std::to_string(running) +
               " process(es) still running");
        stop_all(SIGTERM);
        stop_sent = t;
      }
      if (stop_sent > 0 && t - stop_sent > kTermToKill) stop_all(SIGKILL);

      // ---- The fault schedule, on the world's clock (none once the run is being stopped).
      double sleep = 0.02;
      if (next_action < timeline.actions.size() && stop_sent < 0) {
        if (!origin) origin = read_time_origin(t0_file);
        if (origin) {
          const double ts = realtime_s() - *origin;
          while (next_action < timeline.actions.size() && timeline.actions[next_action].t <= ts) {
            apply(timeline.actions[next_action++], ts);
          }
          if (next_action < timeline.actions.size()) {
            sleep = std::clamp(timeline.actions[next_action].t - ts, 0.0005, 0.02);
          }
        }
      }
      if (world_exit > 0) {
        // Nothing of the run is left to pause for: let every paused process finish.
        for (Child& c : children) {
          if (c.running && c.paused) {
            kill(-c.pid, SIGCONT);
            c.paused = false;
            c.history.push_back("paused by schedule from " + fmt("%.2f", c.paused_from) +
                                " s to the end of the run");
            lg.out("bpe-launch: the world has finished: " + c.name + " continued");
          }
        }
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(sleep));
    }

    if (!timeline.actions.empty() && next_action < timeline.actions.size()) {
      if (!origin) {
        lg.err("bpe-launch: the world never started the run (no time origin in " +
               t0_file.string() + "): the fault schedule was not applied (" +
               std::to_string(timeline.actions.size()) + " action(s))");
      } else {
        lg.out("bpe-launch: the run ended before " +
               std::to_string(timeline.actions.size() - next_action) +
               " action(s) of the fault schedule were due; not applied");
      }
    }
    for (const NetFault& f : net_faults) lg.out("bpe-launch: at the end: " + counters_line(f));

    bool all_ok = true;
    for (const Child& c : children) all_ok = all_ok && ok(c);
    // The monitor's verdict: complete recording, no unscheduled loss, no failure reported.
    const MonitorVerdict verdict = read_verdict(network_json);
    std::vector<std::string> reasons = verdict.incomplete;
    if (!verdict.found && reasons.empty()) reasons.push_back("the monitor wrote no verdict");
    int stopped = 0;
    for (const Child& c : children) {
      if (ok(c)) continue;
      if (c.stopped_by_us && WIFSIGNALED(c.status)) {
        ++stopped;  // said once below, not per process
      } else {
        reasons.push_back(c.name + ": " + describe(c));
      }
    }
    if (stopped > 0) {
      reasons.push_back(std::to_string(stopped) + " process(es) stopped by bpe-launch (" +
                        (forwarded > 0 ? "signal" : "timeout") + ")");
    }
    const bool complete = all_ok && verdict.found && verdict.complete;
    std::string summary = "rejected samples " + verdict.rejected;
    if (!verdict.refused.empty()) {
      std::string list;
      for (const std::string& r : verdict.refused) list += (list.empty() ? "" : ", ") + r;
      summary += "; refused processes of another run fingerprint: " + list;
    }
    if (complete) {
      lg.out("bpe-launch: every process exited 0, run complete; " + summary);
    } else {
      std::string list;
      for (const std::string& r : reasons) list += (list.empty() ? "" : "; ") + r;
      lg.out("bpe-launch: FAILED, run incomplete: " + list + "; " + summary);
    }
    for (const Child& c : children) {
      if (!ok(c) || !quiet || !c.history.empty() || c.killed_by_schedule) {
        lg.out("  " + c.name + ": " + describe(c) + "  (log " + c.log.string() + ")");
      }
      lg.file("    " + c.name + " " + resources(c));  // for bench/distributed.sh
      if (!ok(c) && !c.stopped_by_us) tail_log(c, 5);
    }
    lg.out("outputs in " + out_dir.string());
    if (forwarded > 0) return 130;
    return complete ? 0 : 1;
  } catch (const bpe::ScenarioError& e) {
    lg.err(std::string("bpe-launch: ") + e.what());
    return 2;
  } catch (const UsageError& e) {
    lg.err(std::string("bpe-launch: ") + e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    lg.err(std::string("bpe-launch: ") + scenario_path + ": " + e.what());
    return 2;
  } catch (const std::exception& e) {
    lg.err(std::string("bpe-launch: ") + e.what());
    return 2;
  }
}

// bpe-launch: starts every process of a distributed run on this machine (world, monitor, leader,
// one bpe-agent per other vehicle), each in its own process group, over the loopback DDS
// configuration; supervises them, forwards SIGINT/SIGTERM, stops stragglers after a timeout and
// reports each exit code. Exit status 0 only if every process exited 0.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bpe/scenario/scenario.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal.store(sig); }

struct Child {
  std::string name;  ///< "world", "monitor", "leader", "agent-3"
  std::vector<std::string> argv;
  fs::path log;
  bool stdout_to_terminal = false;
  pid_t pid = -1;
  bool running = false;
  int status = 0;  ///< waitpid status once exited
  bool stopped_by_us = false;
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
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

fs::path find_program(const fs::path& bin_dir, const std::string& name) {
  const fs::path p = bin_dir / name;
  if (access(p.c_str(), X_OK) != 0) {
    throw std::runtime_error("cannot run " + p.string() + " (build it, or pass --bin-dir)");
  }
  return p;
}

void spawn(Child& c) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  if (!c.stdout_to_terminal) {
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, c.log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, c.log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group (Ctrl-C on the terminal reaches only the launcher, which forwards it),
  // default signal dispositions and an empty mask.
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, def;
  sigemptyset(&none);
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  sigaddset(&def, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &def);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> argv;
  for (std::string& a : c.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&c.pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    throw std::runtime_error("cannot start " + c.name + ": " + std::strerror(rc));
  }
  c.running = true;
}

std::string describe(const Child& c) {
  if (WIFEXITED(c.status)) return "exit code " + std::to_string(WEXITSTATUS(c.status));
  if (WIFSIGNALED(c.status)) {
    const int sig = WTERMSIG(c.status);
    return std::string("killed by signal ") + std::to_string(sig) + " (" + strsignal(sig) + ")" +
           (c.stopped_by_us ? ", stopped by bpe-launch" : "");
  }
  return "unknown status";
}

bool ok(const Child& c) { return WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0; }

void tail_log(const Child& c, int lines) {
  std::ifstream in(c.log);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  const std::size_t from = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0;
  for (std::size_t k = from; k < all.size(); ++k) std::cerr << "    | " << all[k] << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-launch: run a scenario as one process per vehicle over Cyclone DDS"};
  std::string scenario_path, out, mode = "lockstep", config, partition, bin_dir;
  std::optional<double> rate, duration, timeout, dead_timeout;
  std::optional<std::string> noise;
  std::optional<std::uint64_t> seed;
  std::optional<int> domain;
  bool quiet = false;
  app.add_option("scenario", scenario_path, "scenario file (YAML)")->required();
  app.add_option("--mode", mode, "lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--out", out, "output directory (default out/<scenario name>)");
  app.add_option("--rate", rate, "sample rate in Hz (overrides the scenario)");
  app.add_option("--noise", noise, "on | off (overrides the scenario)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--seed", seed, "random seed (overrides the scenario)");
  app.add_option("--duration", duration, "seconds (overrides the scenario)");
  app.add_flag("--quiet", quiet, "only the result");
  app.add_option("--domain", domain, "DDS domain id (default: picked per run)")
      ->check(CLI::Range(0, 230));
  app.add_option("--partition", partition, "DDS partition (default: unique per run)");
  app.add_option("--config", config,
                 "Cyclone DDS XML configuration (default deploy/cyclonedds/loopback.xml)");
  app.add_option("--timeout", timeout, "seconds before the processes still running are stopped");
  app.add_option("--dead-timeout", dead_timeout,
                 "lockstep: seconds without an answer before an agent is declared dead");
  app.add_option("--bin-dir", bin_dir, "where bpe-world, bpe-agent, ... are (default: here)");
  CLI11_PARSE(app, argc, argv);

  try {
    const bpe::Scenario s = bpe::load_scenario(scenario_path);
    const int n = s.n();
    const double dur = duration.value_or(s.duration);

    // ---- Network configuration: loopback unless told otherwise.
    fs::path cfg;
    if (!config.empty()) {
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

    std::mt19937_64 rng(std::random_device{}() ^ static_cast<std::uint64_t>(getpid()));
    const int dom = domain.value_or(1 + static_cast<int>(rng() % 200));
    if (partition.empty())
      partition = "bpe" + std::to_string(getpid()) + "x" + std::to_string(rng() % 100000);
    if (out.empty()) out = (fs::path("out") / s.name).string();
    const fs::path out_dir = fs::absolute(out);
    fs::create_directories(out_dir / "logs");
    const fs::path bins = bin_dir.empty() ? self_dir() : fs::path(bin_dir);
    const double limit = timeout.value_or(mode == "lockstep" ? 120.0 + 20.0 * dur : 60.0 + dur);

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
    if (quiet) common.push_back("--quiet");

    std::vector<Child> children;
    auto add = [&](const std::string& name, const std::string& prog, std::vector<std::string> extra,
                   bool to_terminal) {
      Child c;
      c.name = name;
      c.argv.push_back(find_program(bins, prog).string());
      c.argv.insert(c.argv.end(), common.begin(), common.end());
      c.argv.insert(c.argv.end(), extra.begin(), extra.end());
      c.log = out_dir / "logs" / (name + ".log");
      c.stdout_to_terminal = to_terminal;
      children.push_back(std::move(c));
    };
    add("monitor", "bpe-monitor", {"--out", out_dir.string()}, !quiet);
    add("leader", "bpe-leader", {"--id", std::to_string(s.leader + 1)}, false);
    for (int i = 0; i < n; ++i) {
      if (i != s.leader)
        add("agent-" + std::to_string(i + 1), "bpe-agent", {"--id", std::to_string(i + 1)}, false);
    }
    add("world", "bpe-world", {}, false);

    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    signal(SIGPIPE, SIG_IGN);

    if (!quiet) {
      std::cout << "bpe-launch: " << s.name << ", " << n << " agents, " << mode << ", domain "
                << dom << ", partition " << partition << "\n  CYCLONEDDS_URI=file://"
                << cfg.string() << "\n";
    }
    for (Child& c : children) {
      spawn(c);
      if (!quiet) std::cout << "  started " << c.name << ": pid " << c.pid << "\n";
    }
    std::cout.flush();

    const double t0 = now_s();
    double world_exit = -1.0, stop_sent = -1.0;
    constexpr double kGraceAfterWorld = 15.0;  // s for the others to finish after the world
    constexpr double kTermToKill = 3.0;        // s between SIGTERM and SIGKILL
    int forwarded = 0;
    auto stop_all = [&](int sig) {
      for (Child& c : children) {
        if (c.running) {
          kill(-c.pid, sig);
          c.stopped_by_us = true;
        }
      }
    };
    for (;;) {
      int running = 0;
      for (Child& c : children) {
        if (!c.running) continue;
        int st = 0;
        const pid_t r = waitpid(c.pid, &st, WNOHANG);
        if (r == c.pid) {
          c.running = false;
          c.status = st;
          if (c.name == "world") world_exit = now_s();
          if (!ok(c) && !c.stopped_by_us) {
            std::cerr << "bpe-launch: " << c.name << " (pid " << c.pid
                      << ") FAILED: " << describe(c) << " after " << static_cast<int>(now_s() - t0)
                      << " s; the others go on\n";
          } else if (!quiet) {
            std::cout << "  " << c.name << " finished: " << describe(c) << "\n";
          }
        } else {
          ++running;
        }
      }
      if (running == 0) break;
      const int sig = g_signal.exchange(0);
      const double t = now_s();
      if (sig != 0) {
        std::cerr << "bpe-launch: " << strsignal(sig) << ", stopping every process\n";
        stop_all(SIGTERM);
        ++forwarded;
        if (stop_sent < 0) stop_sent = t;
        if (forwarded > 1) stop_all(SIGKILL);  // second Ctrl-C: no more waiting
      }
      const bool too_long = t - t0 > limit || (world_exit > 0 && t - world_exit > kGraceAfterWorld);
      if (too_long && stop_sent < 0) {
        std::cerr << "bpe-launch: timeout, stopping the " << running
                  << " process(es) still running\n";
        stop_all(SIGTERM);
        stop_sent = t;
      }
      if (stop_sent > 0 && t - stop_sent > kTermToKill) stop_all(SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }

    bool all_ok = true;
    for (const Child& c : children) all_ok = all_ok && ok(c);
    std::cout << (all_ok ? "bpe-launch: every process exited 0" : "bpe-launch: FAILED") << "\n";
    for (const Child& c : children) {
      if (!ok(c) || !quiet) {
        std::cout << "  " << c.name << ": " << describe(c) << "  (log " << c.log.string() << ")\n";
      }
      if (!ok(c) && !c.stopped_by_us) tail_log(c, 5);
    }
    std::cout << "outputs in " << out_dir.string() << "\n";
    if (forwarded > 0) return 130;
    return all_ok ? 0 : 1;
  } catch (const bpe::ScenarioError& e) {
    std::cerr << "bpe-launch: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bpe-launch: " << e.what() << "\n";
    return 2;
  }
}

// bpe-sim SCENARIO [--out DIR] [--time-model continuous|sampled] [--rate HZ] [--noise on|off]
//         [--seed N] [--duration S] [--quiet] [--agent-columns auto|all|none]
// Runs a scenario in process and writes timeseries.csv, summary.json and plots into DIR.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <optional>
#include <string>

#include "bpe/report/report.hpp"
#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/scenario/command_line.hpp"
#include "bpe/scenario/scenario.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bpe-sim: in-process simulation of a bearing-only formation scenario"};
  bpe::cli::add_version(app, "bpe-sim");
  std::string path, out_dir, time_model, noise;
  std::optional<double> rate, duration;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
  std::string agent_columns = "auto";
  bpe::SimOptions sim_options;
  app.add_option("scenario", path, "scenario YAML file")->required();
  app.add_option("--out", out_dir, "output directory (default out/<scenario name>)");
  app.add_option("--time-model", time_model, "continuous or sampled (default: the scenario's)")
      ->check(CLI::IsMember({"continuous", "sampled"}));
  app.add_option("--rate", rate, "sample rate in Hz (continuous: output rate and step cap)")
      ->check(bpe::cli::positive());
  app.add_option("--noise", noise, "bearing noise on or off")->check(CLI::IsMember({"on", "off"}));
  app.add_option("--seed", seed, "seed of every random draw");
  app.add_option("--duration", duration, "simulated seconds")->check(bpe::cli::positive());
  app.add_flag("--quiet", quiet, "no progress line");
  app.add_option("--agent-columns", agent_columns,
                 "per-agent columns of timeseries.csv: auto (up to 64 agents; above, agents.csv "
                 "instead), all or none")
      ->check(CLI::IsMember({"auto", "all", "none"}));
  app.add_option("--threads", sim_options.threads,
                 "threads that step the agents of a sampled run (default 0: one per core from " +
                     std::to_string(bpe::SimOptions::kThreadedAgents) +
                     " vehicles up, else 1); the results are the same for any number")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  using Clock = std::chrono::steady_clock;
  const auto load_start = Clock::now();
  const std::clock_t load_cpu_start = std::clock();
  bpe::Scenario s;
  try {
    s = bpe::load_scenario(path);
  } catch (const bpe::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), e.what());
    return 2;
  }
  if (!time_model.empty()) {
    s.time_model =
        time_model == "continuous" ? bpe::TimeModel::kContinuous : bpe::TimeModel::kSampled;
  }
  if (rate) s.rate_hz = *rate;
  if (!noise.empty()) s.noise_on = noise == "on";
  if (seed) s.seed = *seed;
  if (duration) s.duration = *duration;
  if (out_dir.empty()) out_dir = "out/" + s.name;
  for (const std::string& w : s.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());

  const double load_wall = std::chrono::duration<double>(Clock::now() - load_start).count();
  const double load_cpu = static_cast<double>(std::clock() - load_cpu_start) / CLOCKS_PER_SEC;
  // Progress line on stderr, rewritten with \r at most ~3 times a second, after the first second.
  const auto start = Clock::now();
  auto last = start;
  bool shown = false;
  const bpe::SimProgress progress = [&](double f) {
    if (quiet) return;
    const auto now = Clock::now();
    if (now - start < std::chrono::seconds(1) || now - last < std::chrono::milliseconds(300)) {
      return;
    }
    last = now;
    shown = true;
    std::fprintf(stderr, "\r%s: t = %.2f / %.2f s (%3.0f%%)", s.name.c_str(), f * s.duration,
                 s.duration, 100.0 * f);
    std::fflush(stderr);
  };

  bpe::SimResult result;
  try {
    result = bpe::simulate(s, progress, sim_options);
  } catch (const std::exception& e) {
    if (shown) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "%s: simulation failed: %s\n", path.c_str(), e.what());
    return 1;
  }
  if (shown) std::fprintf(stderr, "\n");
  if (!s.faults.empty() && s.time_model == bpe::TimeModel::kContinuous) {
    std::fprintf(stderr,
                 "warning: the fault schedule acts on the sampled model only; the continuous "
                 "model has no network and ignores it\n");
  } else if (!s.faults.empty()) {
    // The fault-free run of the same scenario and seed: the reference of re-convergence.
    try {
      const bpe::SimResult reference = bpe::simulate(bpe::without_faults(s), {}, sim_options);
      result.summary.faults =
          bpe::fault_window_metrics(s, result.rows, &reference.rows, result.summary.events);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: the fault-free reference run failed: %s\n", path.c_str(), e.what());
      return 1;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();

  bpe::report::RunInfo info;
  info.integrator = result.integrator;
  info.messages = result.messages;
  info.trajectory = &result.trajectory;
  info.mode = "in process";
  bpe::report::ReportOptions ro;
  if (agent_columns == "all") ro.agent_columns_up_to = s.n();
  if (agent_columns == "none") ro.agent_columns_up_to = 0;
  bpe::report::ReportResult files;
  try {
    files = bpe::report::write_report(out_dir, s, result.rows, result.summary, info, ro);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  for (const std::string& w : result.summary.warnings) {
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  }
  for (const std::string& w : files.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!quiet) {
    const auto& m = result.summary.metrics;
    std::printf("%s (%s, %g Hz, noise %s, seed %llu): %.3f s wall (load %.3f s wall, %.3f s CPU)\n",
                s.name.c_str(),
                s.time_model == bpe::TimeModel::kContinuous ? "continuous" : "sampled", s.rate_hz,
                s.noise_on ? "on" : "off", static_cast<unsigned long long>(s.seed), wall, load_wall,
                load_cpu);
    for (const auto& x : m) {
      if (x.initial == 0.0 && x.final == 0.0) continue;
      std::printf("  %-8s initial %.4g  final %.4g  rms(last 20%%) %.4g\n", x.name.c_str(),
                  x.initial, x.final, x.rms_last20);
    }
    for (const auto& w : result.summary.faults) {
      std::printf("  fault %-34s err_p rms %.4g peak %.4g at end %.4g, re-converged ",
                  w.label.c_str(), w.rms_err_p, w.peak_err_p, w.err_p_end);
      if (w.reconverge_s >= 0.0) {
        std::printf("after %.2f s", w.reconverge_s);
      } else {
        std::printf("never");
      }
      if (w.detect_s >= 0.0) std::printf(", detected after %.2f s", w.detect_s);
      std::printf("\n");
    }
  }
  std::printf("outputs in %s\n", out_dir.c_str());
  return 0;
}

#include "bpe/suite/runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "bpe/dashboard/page.hpp"
#include "bpe/report/report.hpp"
#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/simulator.hpp"
#include "workers.hpp"

extern char** environ;

namespace bpe::suite {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + path.string());
  f << text;
  if (!f.flush()) throw std::runtime_error("cannot write " + path.string());
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

double rms_of(const RunSummary& s) {
  for (const MetricSummary& m : s.metrics) {
    if (m.name == "err_p") return m.rms_last20;
  }
  throw std::runtime_error("the run's summary has no err_p metric");
}

/// The err_p series kept for the plots (the rows themselves are dropped after judging).
void keep_series(RunRecord& rec, const std::vector<Row>& rows) {
  rec.t.reserve(rows.size());
  rec.err_p.reserve(rows.size());
  for (const Row& r : rows) {
    rec.t.push_back(r.t);
    rec.err_p.push_back(r.err_p);
  }
}

void judge(RunRecord& rec, const RunSpec& r, const std::vector<Row>& rows, double rms,
           const std::vector<LinkCount>& links) {
  rec.figures = compute_figures(r.scenario, rows, rms, rec.windows, links);
  rec.failed = check(r.expect, *rec.figures);
  rec.verdict = verdict_of(r.expect_fail, rec.failed);
  keep_series(rec, rows);
}

/// The fault-free reference of (scenario, seed).
Scenario reference_scenario(const BaseScenario& b, std::uint64_t seed) {
  Scenario s = b.parsed;
  s.seed = seed;
  return without_faults(s);
}

// ---- in process --------------------------------------------------------------------------

RunRecord run_in_process(const RunSpec& r, const SimResult& ref, const RunnerOptions& opt) {
  RunRecord rec;
  SimResult own;
  const SimResult* res = &ref;
  if (!r.is_reference) {  // a run without changes is its own reference: not simulated twice
    own = simulate(r.scenario);
    res = &own;
  }
  rec.windows = fault_window_metrics(r.scenario, res->rows, &ref.rows, res->summary.events,
                                     opt.reconverge_factor);
  RunSummary summary = res->summary;
  summary.faults = rec.windows;
  const fs::path dir = fs::path(opt.out_dir) / r.dir;
  fs::create_directories(dir);
  write_text(dir / "scenario.yaml", r.yaml);
  report::ReportOptions ro;
  ro.plots = false;  // one gnuplot for the whole suite instead (outputs.hpp)
  ro.producer = "bpe-suite";
  report::RunInfo info;
  info.integrator = res->integrator;
  info.messages = res->messages;
  // formation.html of the case, its scripts shared by the suite (kScriptsDir, run_suite).
  if (opt.pages) {
    info.trajectory = &res->trajectory;
    info.mode = "in process";
    info.page_scripts =
        (fs::path(opt.out_dir) / kScriptsDir).lexically_relative(dir).generic_string();
  }
  report::write_report(dir.string(), r.scenario, res->rows, summary, info, ro);
  judge(rec, r, res->rows, rms_of(res->summary), neighbour_links(summary, r.scenario.n()));
  return rec;
}

// ---- one process per vehicle -------------------------------------------------------------

/// Runs argv with stdout and stderr into log; returns the wait status.
int spawn_and_wait(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed for " + argv[0]);
  }
  return status;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by ") + strsignal(WTERMSIG(status));
  return "ended with status " + std::to_string(status);
}

/// network.json's process ids: agents are numbers from 1, other processes words.
int agent_of(const nlohmann::json& id, int n) {
  if (!id.is_number_integer()) return -1;
  const int a = id.get<int>() - 1;
  return a >= 0 && a < n ? a : -1;
}

std::vector<LinkCount> links_from_network_json(const nlohmann::json& j, int n) {
  std::vector<LinkCount> out;
  if (!j.contains("processes")) return out;
  for (const auto& p : j["processes"]) {
    if (!p.contains("links")) continue;
    for (const auto& l : p["links"]) {
      const int from = agent_of(l.value("from", nlohmann::json()), n);
      const int to = agent_of(l.value("to", nlohmann::json()), n);
      if (from < 0 || to < 0) continue;
      LinkCount c;
      c.from = from;
      c.to = to;
      c.received = l.value("received", std::uint64_t{0});
      c.delivered = l.value("delivered", std::uint64_t{0});
      if (l.contains("windows")) {
        for (const auto& w : l["windows"]) {
          c.windows.push_back(
              {w.value("sent", std::uint64_t{0}), w.value("delivered", std::uint64_t{0})});
        }
      }
      out.push_back(std::move(c));
    }
  }
  return out;
}

/// Lost / back declarations the monitor wrote into summary.json (`process_events`, agents
/// numbered from 1).
std::vector<ProcessEvent> events_from_summary(const nlohmann::json& j) {
  std::vector<ProcessEvent> out;
  if (!j.contains("process_events") || !j["process_events"].is_array()) return out;
  for (const auto& e : j["process_events"]) {
    ProcessEvent ev;
    ev.agent = e.value("agent", 0) - 1;
    ev.lost = e.value("event", std::string("lost")) == "lost";
    ev.t = e.value("t", 0.0);
    out.push_back(ev);
  }
  return out;
}

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

RunRecord run_distributed(const RunSpec& r, const SimResult& ref, const RunnerOptions& opt) {
  RunRecord rec;
  const fs::path dir = fs::absolute(fs::path(opt.out_dir) / r.dir);
  fs::create_directories(dir);
  const fs::path scenario_file = dir / "scenario.yaml";
  write_text(scenario_file, r.yaml);
  const fs::path log = dir / "launch.log";
  const int status = spawn_and_wait({opt.launcher, scenario_file.string(), "--mode",
                                     to_string(r.mode), "--out", dir.string(), "--quiet"},
                                    log);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("bpe-launch " + describe_status(status) + ", see " + log.string());
  }
  const Scenario& s = r.scenario;
  const std::vector<Row> rows =
      read_timeseries((dir / "timeseries.csv").string(), s.n(), s.rate_hz);
  const nlohmann::json summary = read_json(dir / "summary.json");
  const double rms = summary.at("metrics").at("err_p").at("rms_last20").get<double>();
  rec.windows =
      fault_window_metrics(s, rows, &ref.rows, events_from_summary(summary), opt.reconverge_factor);
  // The monitor saw the processes themselves: its detection times win over ours when given.
  if (summary.contains("faults") && summary["faults"].is_array()) {
    const auto& faults = summary["faults"];
    for (std::size_t k = 0; k < rec.windows.size() && k < faults.size(); ++k) {
      rec.windows[k].detect_s = number_or(faults[k], "detect_s", rec.windows[k].detect_s);
      rec.windows[k].back_t = number_or(faults[k], "back_t", rec.windows[k].back_t);
    }
  }
  std::vector<LinkCount> links;
  if (fs::exists(dir / "network.json")) {
    links = links_from_network_json(read_json(dir / "network.json"), s.n());
  }
  judge(rec, r, rows, rms, links);
  return rec;
}

}  // namespace

void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t k = next++; k < count; k = next++) fn(k);
  };
  const std::size_t threads =
      std::min<std::size_t>(count, static_cast<std::size_t>(std::max(1, jobs)));
  if (threads <= 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
}

std::vector<Row> read_timeseries(const std::string& path, int n, double rate_hz) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  if (!std::getline(in, line) || line.rfind("t,err_p,err_v,track_p,track_v", 0) != 0) {
    throw std::runtime_error(path + ":1: not a bpe timeseries.csv header");
  }
  // Runs with crash or pause faults have a last column `held` (agents whose estimate is held).
  const bool held = line.size() >= 5 && line.compare(line.size() - 5, 5, ",held") == 0;
  const std::size_t columns = 5 + 4 * static_cast<std::size_t>(n) + (held ? 1 : 0);
  std::vector<Row> rows;
  std::vector<double> x;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    x.clear();
    const char* p = line.c_str();
    char* end = nullptr;
    for (;;) {
      x.push_back(std::strtod(p, &end));
      if (end == p)
        throw std::runtime_error(path + ":" + std::to_string(number) + ": not a number");
      if (*end != ',') break;
      p = end + 1;
    }
    if (x.size() != columns) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " +
                               std::to_string(x.size()) + " columns, expected " +
                               std::to_string(columns));
    }
    Row r;
    r.t = x[0];
    r.tick = std::llround(x[0] * rate_hz);
    r.err_p = x[1];
    r.err_v = x[2];
    r.track_p = x[3];
    r.track_v = x[4];
    for (int i = 0; i < n; ++i) {
      r.err_p_i.push_back(x[5 + 4 * i]);
      r.err_v_i.push_back(x[6 + 4 * i]);
      r.track_p_i.push_back(x[7 + 4 * i]);
      r.track_v_i.push_back(x[8 + 4 * i]);
    }
    if (held) r.held = static_cast<int>(x.back());
    rows.push_back(std::move(r));
  }
  if (rows.empty()) throw std::runtime_error(path + ": no rows");
  return rows;
}

std::vector<RunRecord> run_suite(const std::vector<BaseScenario>& bases,
                                 const std::vector<RunSpec>& runs, const RunnerOptions& opt,
                                 const RunDone& done) {
  std::vector<RunRecord> records(runs.size());
  std::mutex done_mutex;
  const auto finish = [&](std::size_t k) {
    if (!done) return;
    const std::lock_guard<std::mutex> lock(done_mutex);
    done(k, records[k]);
  };

  // References first, one per (scenario, seed) that some run needs; every run reads them after.
  std::map<std::pair<std::size_t, std::uint64_t>, std::size_t> ref_index;
  std::vector<std::pair<std::size_t, std::uint64_t>> ref_keys;
  for (const RunSpec& r : runs) {
    if (r.skipped) continue;
    const auto key = std::make_pair(r.scenario_index, r.seed);
    if (ref_index.emplace(key, ref_keys.size()).second) ref_keys.push_back(key);
  }
  std::vector<SimResult> refs(ref_keys.size());
  std::vector<std::string> ref_errors(ref_keys.size());
  const int sim_jobs =
      opt.mode == Mode::kSim ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
  parallel_for(ref_keys.size(), sim_jobs, [&](std::size_t k) {
    try {
      refs[k] = simulate(reference_scenario(bases[ref_keys[k].first], ref_keys[k].second));
    } catch (const std::exception& e) {
      ref_errors[k] = std::string("the fault-free reference run failed: ") + e.what();
    }
  });

  // One run, judged; whatever it throws makes it an error.
  const auto one = [&](std::size_t k) {
    const RunSpec& r = runs[k];
    RunRecord rec;
    const auto t0 = Clock::now();
    const std::size_t ref = ref_index.at({r.scenario_index, r.seed});
    try {
      if (!ref_errors[ref].empty()) throw std::runtime_error(ref_errors[ref]);
      rec = r.mode == Mode::kSim ? run_in_process(r, refs[ref], opt)
                                 : run_distributed(r, refs[ref], opt);
    } catch (const RunDiverged& e) {
      // The observer diverged so far that its samples were refused: a judged outcome (it
      // violates every bound), expected where the case says expect_fail.
      rec = RunRecord{};
      rec.failed.push_back(std::string("the run diverged: ") + e.what());
      rec.verdict = verdict_of(r.expect_fail, rec.failed);
    } catch (const std::exception& e) {
      rec = RunRecord{};
      rec.verdict = Verdict::kError;
      rec.error = e.what();
    }
    rec.seconds = since(t0);
    return rec;
  };

  std::vector<std::size_t> todo;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (!runs[k].skipped) {
      todo.push_back(k);
      continue;
    }
    records[k].verdict = Verdict::kSkipped;
    finish(k);
  }
  if (opt.mode == Mode::kSim) {
    // The scripts of every case's formation.html, once for the suite.
    if (opt.pages) dashboard::write_page_scripts((fs::path(opt.out_dir) / kScriptsDir).string());
    // Worker processes rather than threads: a run that aborts the simulator costs only itself.
    const auto log_path = [&](std::size_t k) {
      const fs::path dir = fs::path(opt.out_dir) / runs[k].dir;
      std::error_code ec;
      fs::create_directories(dir, ec);
      return (dir / "sim.log").string();
    };
    detail::run_in_workers(todo, opt.jobs, one, log_path, [&](std::size_t k, RunRecord&& rec) {
      records[k] = std::move(rec);
      finish(k);
    });
  } else {
    // Each thread waits for its bpe-launch: the processes do the work.
    parallel_for(todo.size(), opt.jobs, [&](std::size_t i) {
      records[todo[i]] = one(todo[i]);
      finish(todo[i]);
    });
  }
  return records;
}

}  // namespace bpe::suite

// bpe-monitor: records a distributed run. Truth and estimates go into the runtime Recorder, the
// same one the in-process simulator uses, so that --out gets the same timeseries.csv and
// summary.json as bpe-sim; the StatusMsg of every process gives network.json (per-link delivery,
// latency percentiles, age of information, rejected samples, lost processes). While running it
// prints one live status line: time, error norms, drops, rejects.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "monitor_report.hpp"

namespace {

namespace fs = std::filesystem;
using bpe::dds::RunMode;
constexpr double kLinePeriod = 0.5;       // s between live status lines
constexpr double kHeartbeatPeriod = 0.5;  // s
constexpr double kDrainTimeout = 3.0;     // s to collect the last samples after the finish clock
constexpr std::chrono::milliseconds kBatchPeriod{5};
/// A process without a heartbeat this long is lost (twice the status deadline).
constexpr double kSilentTimeout = 4.0;  // s

std::string name_of(std::int32_t id) {
  if (id == bpe::kMonitorId) return "monitor";
  if (id == bpe::kEstimatorId) return "estimator";
  if (id == bpe::kWorldId) return "world";
  return "agent " + std::to_string(id + 1);
}

int run(const bpe::dds::ProcessOptions& o) {
  bpe::Scenario s = bpe::dds::load_scenario_with_overrides(o);
  s.time_model = bpe::TimeModel::kSampled;
  const std::int64_t K = bpe::num_intervals(s);
  const double h = 1.0 / s.rate_hz;
  const auto& stop = bpe::dds::install_stop_signals();
  const fs::path out = o.out.empty() ? fs::path("out") / s.name : fs::path(o.out);
  fs::create_directories(out);

  bpe::dds::DdsBusOptions bo;
  bo.domain = o.domain;
  bo.partition = o.partition;
  bo.profile = bpe::dds::profile_for(o.mode);
  bo.name = "monitor";
  bo.scenario = &s;  // every sample validated at the bus boundary
  bo.self = bpe::kMonitorId;
  bo.read_truth = bo.read_clock = true;
  bo.read_status = bpe::dds::AgentSet::every();
  bo.write_status = {bpe::kMonitorId};
  bo.read_estimate = bpe::dds::AgentSet::every();
  bpe::dds::DdsBus bus(bo);

  bpe::Recorder recorder(s);
  bpe::Validator validator(s, bpe::kMonitorId);
  std::map<std::int32_t, bpe::StatusMsg> last_status;
  std::set<std::int32_t> lost;
  std::int64_t clock_tick = -1;
  bool started = false, finished = false;
  const std::uint32_t incarnation = bpe::dds::new_incarnation();
  std::uint64_t seq_status = 0;

  auto note_reject = [&](const bpe::CheckResult& r, const char* topic, std::int32_t sender) {
    if (r.verdict == bpe::Verdict::kReject && r.first_of_kind) {
      spdlog::warn("rejected a {} sample from sender {}: {} (further ones are counted only)", topic,
                   sender, bpe::to_string(r.kind));
    }
    return r.verdict == bpe::Verdict::kAccept;
  };
  bpe::BusHandlers handlers;
  handlers.on_truth = [&](const bpe::TruthMsg& m) {
    if (note_reject(validator.check(m), "truth", m.header.sender)) recorder.on_truth(m);
  };
  handlers.on_estimate = [&](const bpe::EstimateMsg& m) {
    if (note_reject(validator.check(m), "estimate", m.header.sender)) recorder.on_estimate(m);
  };
  std::map<std::int32_t, double> last_seen;  // wall time of each sender's newest status
  handlers.on_status = [&](const bpe::StatusMsg& m) {
    if (!note_reject(validator.check(m), "status", m.header.sender)) return;
    last_status[m.header.sender] = m;
    last_seen[m.header.sender] = bpe::dds::wall_seconds();
    recorder.on_status(m);
  };
  handlers.on_clock = [&](const bpe::ClockMsg& m) {
    if (!note_reject(validator.check(m), "clock", m.header.sender)) return;
    started = true;
    clock_tick = std::max(clock_tick, m.tick);
    if (m.state == bpe::kClockFinished) finished = true;
  };
  auto status = [&](std::int32_t state) {
    bpe::StatusMsg st;
    st.header = {bpe::kMonitorId, incarnation, ++seq_status};
    st.role = bpe::kRoleMonitor;
    st.state = state;
    st.tick = static_cast<std::int64_t>(recorder.rows().size()) - 1;
    st.rejected = validator.rejected();
    const auto& by_kind = validator.by_kind();
    st.rejected_by_kind.assign(by_kind.begin(), by_kind.end());
    return st;
  };

  const bool tty = isatty(STDOUT_FILENO) != 0;
  auto live_line = [&](bool final_line) {
    if (o.quiet) return;
    const auto& rows = recorder.rows();
    std::uint64_t received = 0, delivered = 0, dropped = 0, rejected = validator.rejected();
    for (const auto& [id, st] : last_status) {
      if (id == bpe::kMonitorId) continue;
      received += st.received;
      delivered += st.delivered;
      dropped += st.dropped;
      rejected += st.rejected;
    }
    char buf[512];
    // The world's clock; the error norms are of the newest complete row.
    const double t = std::max(rows.empty() ? 0.0 : rows.back().t,
                              static_cast<double>(std::max<std::int64_t>(clock_tick, 0)) * h);
    std::snprintf(buf, sizeof buf,
                  "t %6.2f/%.2f s  err_p %.3e  err_v %.3e  track_p %.3e  | delivered %llu/%llu "
                  "(dropped %llu)  rejected %llu  lost %zu",
                  t, static_cast<double>(K) * h, rows.empty() ? 0.0 : rows.back().err_p,
                  rows.empty() ? 0.0 : rows.back().err_v, rows.empty() ? 0.0 : rows.back().track_p,
                  static_cast<unsigned long long>(delivered),
                  static_cast<unsigned long long>(received),
                  static_cast<unsigned long long>(dropped),
                  static_cast<unsigned long long>(rejected), lost.size());
    if (tty) {
      std::printf("\r%s\033[K%s", buf, final_line ? "\n" : "");
    } else {
      std::printf("%s\n", buf);
    }
    std::fflush(stdout);
  };

  bpe::dds::Periodic heartbeat(kHeartbeatPeriod);
  bpe::dds::Periodic line(tty ? kLinePeriod : 1.0);
  const double start_deadline = bpe::dds::wall_seconds() + o.start_timeout + 10.0;
  double finish_wall = -1.0;
  double run_start_wall = -1.0;
  bool interrupted = false;
  for (;;) {
    if (stop) {
      interrupted = true;
      break;
    }
    // The monitor has no deadline: take what has come in batches (the readers keep every
    // sample), instead of waking for each one.
    if (bus.poll(handlers, std::chrono::milliseconds(0)) == 0) {
      std::this_thread::sleep_for(kBatchPeriod);
    }
    // Lost: liveliness expired, or (a process that died before this monitor matched it) no
    // heartbeat for kSilentTimeout while the run goes on.
    std::vector<std::int32_t> gone = bus.take_lost();
    const double now_wall = bpe::dds::wall_seconds();
    if (started && !finished) {
      if (run_start_wall < 0) run_start_wall = now_wall;
      for (int i = 0; i < s.n(); ++i) {
        const auto seen = last_seen.find(i);
        const double since = seen == last_seen.end() ? run_start_wall : seen->second;
        if (now_wall - since > kSilentTimeout) gone.push_back(i);
      }
    }
    for (std::int32_t id : gone) {
      const auto it = last_status.find(id);
      const bool done = it != last_status.end() && it->second.state >= bpe::kStateDone;
      if (!done && lost.insert(id).second) {
        if (o.quiet) {
          spdlog::error("{} lost (liveliness or heartbeat) at tick {}", name_of(id), clock_tick);
        } else {
          std::printf("%s", tty ? "\n" : "");
          spdlog::error("{} lost (liveliness or heartbeat) at tick {}", name_of(id), clock_tick);
        }
      }
    }
    if (heartbeat.due()) bus.publish(status(started ? bpe::kStateRunning : bpe::kStateStarting));
    if (started && line.due()) live_line(false);
    if (!started && bpe::dds::wall_seconds() > start_deadline) {
      spdlog::error("the run did not start within {} s", o.start_timeout + 10.0);
      bus.publish(status(bpe::kStateFailed));
      return 2;
    }
    if (finished) {
      if (finish_wall < 0) finish_wall = bpe::dds::wall_seconds();
      const bool complete = static_cast<std::int64_t>(recorder.rows().size()) >= K + 1;
      if (complete || bpe::dds::wall_seconds() - finish_wall > kDrainTimeout) break;
    }
  }
  // The processes' final statuses.
  for (int k = 0; k < 20; ++k) bus.poll(handlers, std::chrono::milliseconds(5));
  live_line(true);

  bpe::RunSummary summary = recorder.finish();
  if (!s.faults.empty()) {
    // Re-convergence is measured against the fault-free run of the same scenario and seed, run
    // here in process (sampled model: what a fault-free lockstep run gives, bit for bit).
    bpe::Scenario ref = bpe::without_faults(s);
    ref.time_model = bpe::TimeModel::kSampled;
    const bpe::SimResult reference = bpe::simulate(ref);
    summary.faults =
        bpe::fault_window_metrics(s, recorder.rows(), &reference.rows, summary.events);
  }
  bpe::monitor::write_outputs(out, s, o, recorder.rows(), summary);
  bpe::monitor::write_network_json(out / "network.json", s, last_status, lost, validator,
                                   o.mode == RunMode::kLockstep, summary);
  bus.publish(status(interrupted ? bpe::kStateFailed : bpe::kStateDone));
  bus.flush(std::chrono::milliseconds(1000));
  if (!o.quiet) {
    std::printf("monitor: %zu rows (%llu completed late), %zu lost process(es); outputs in %s\n",
                recorder.rows().size(), static_cast<unsigned long long>(summary.incomplete_rows),
                lost.size(), out.string().c_str());
  }
  return interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-monitor: records a distributed bpe run (timeseries, summary, network)"};
  bpe::dds::ProcessOptions o;
  bpe::dds::add_process_options(app, o, /*with_id=*/false, /*with_out=*/true);
  return bpe::dds::run_process(
      app, argc, argv, o, [] { return std::string("monitor"); }, [&] { return run(o); });
}

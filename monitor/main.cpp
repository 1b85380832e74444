// bpe-monitor: records a distributed run. Truth and estimates go into the runtime Recorder, the
// same one the in-process simulator uses, so that --out gets the same timeseries.csv and
// summary.json as bpe-sim; the StatusMsg of every process gives network.json (per-link delivery,
// latency percentiles, age of information, rejected samples, lost processes). While running it
// prints one live status line: time, error norms, drops, rejects.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "bpe/dashboard/page.hpp"
#include "bpe/dashboard/server.hpp"
#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/process.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/online_excitation.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "monitor_report.hpp"

namespace {

namespace fs = std::filesystem;
using bpe::dds::RunMode;
constexpr double kLinePeriod = 0.5;         // s between live status lines
constexpr double kHeartbeatPeriod = 0.5;    // s
constexpr double kFirstEstimateWait = 3.0;  // s a tick waits for an agent's first estimate
constexpr double kDrainTimeout = 3.0;       // s to collect the last samples after the finish clock
constexpr std::chrono::milliseconds kBatchPeriod{5};
/// A process without a heartbeat this long is lost (four heartbeat periods of the world and the
/// vehicles, 1 s).
constexpr double kSilentTimeout = 4.0;  // s

using bpe::dds::process_name;

/// Seconds the exit may take once the outputs are written (or the start has failed), besides
/// --dashboard-linger: the final status's flush (at most 1 s), the final line, the dashboard
/// server's shutdown, the DDS participant's deletion and the static destructors.
constexpr double kExitGrace = 5.0;

/// --dashboard PORT (-1: none), --bind ADDRESS, --dashboard-linger SECONDS.
struct DashboardOptions {
  int port = -1;
  std::string bind = "127.0.0.1";
  double linger = 0.0;
};

int run(const bpe::dds::ProcessOptions& o, const DashboardOptions& dash) {
  bpe::Scenario s = bpe::dds::load_scenario_with_overrides(o);
  s.time_model = bpe::TimeModel::kSampled;
  const std::int64_t K = bpe::num_intervals(s);
  const double h = 1.0 / s.rate_hz;
  const fs::path out = o.out.empty() ? fs::path("out") / s.name : fs::path(o.out);
  fs::create_directories(out);

  bpe::dds::DdsBusOptions bo;
  bo.domain = o.domain;
  bo.partition = o.partition;
  bo.profile = bpe::dds::profile_for(o.mode);
  bo.name = "monitor";
  bo.scenario = &s;  // every sample validated at the bus boundary
  bo.self = bpe::kMonitorId;
  bo.keep_whole_run = true;  // the recorder keeps every tick: no estimate is too old for it
  bo.read_truth = bo.read_clock = true;
  bo.read_status = bpe::dds::AgentSet::every();
  bo.write_status = {bpe::kMonitorId};
  bo.read_estimate = bpe::dds::AgentSet::every();
  // Lockstep: the processes send what only the monitor reads in batches (DdsBus batch_records).
  bo.read_estimate_records = bpe::dds::batched_records(o);
  bpe::dds::DdsBus bus(bo);

  bpe::Recorder recorder(s);
  bpe::Validator validator(s, bpe::kMonitorId);
  // The live dashboard: the loop fills the store kEventHz times a second, the server's threads
  // read it.
  const char* mode_name = o.mode == RunMode::kLockstep ? "lockstep" : "realtime";
  std::optional<bpe::dashboard::RunStore> store;
  std::optional<bpe::dashboard::Server> server;
  if (dash.port >= 0) {
    store.emplace(s, nlohmann::json{{"producer", "bpe-monitor"}, {"mode", mode_name}});
    server.emplace(*store, dash.bind, dash.port);
    std::printf("dashboard: http://%s:%d/\n", dash.bind.c_str(), server->port());
    std::fflush(stdout);
  }
  const std::size_t dash_stride =
      std::max<std::size_t>(1, (static_cast<std::size_t>(K) + bpe::dashboard::kSeriesPoints) /
                                   bpe::dashboard::kSeriesPoints);
  std::size_t dash_rows = 0, dash_positions = 0;
  // The formation's online excitation, evaluated every kHeartbeatPeriod: excitation.csv, warnings.
  bpe::ExcitationHealth excitation(s);
  bpe::dds::Periodic excitation_period(kHeartbeatPeriod);
  std::vector<std::string> excitation_warnings;
  // The processes of the run: the only ones whose status is kept.
  std::vector<std::int32_t> agents;
  for (int i = 0; i < s.n(); ++i) agents.push_back(i);
  bpe::dds::ProcessCore::Options co;
  co.self = bpe::kMonitorId;
  co.fingerprint = bpe::dds::fingerprint_of(s, o);
  co.heartbeat_period = kHeartbeatPeriod;
  co.peers = agents;
  co.peers.push_back(bpe::kWorldId);
  if (s.observer == bpe::ObserverKind::kCentralized) co.peers.push_back(bpe::kEstimatorId);
  co.expected_losses = bpe::dds::scheduled_down(s);
  bpe::dds::ProcessCore core(co);
  core.guard(bus);  // a process of another run is refused by name at the bus boundary
  std::vector<std::int32_t> watched = agents;  // silent ones are lost
  watched.push_back(bpe::kWorldId);
  std::map<std::int32_t, bpe::StatusMsg> last_status;  // of the peers only (bounded)
  std::int64_t clock_tick = -1;
  bool started = false, finished = false;
  const std::uint32_t incarnation = bpe::dds::new_incarnation();
  std::uint64_t seq_status = 0;

  auto note_reject = &bpe::dds::ProcessCore::note;
  bpe::BusHandlers handlers;
  handlers.on_truth = [&](const bpe::TruthMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
    if (note_reject(validator.check(m), "truth", m.header.sender)) recorder.on_truth(m);
  };
  handlers.on_estimate = [&](const bpe::EstimateMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
    if (note_reject(validator.check(m), "estimate", m.header.sender)) recorder.on_estimate(m);
  };
  handlers.on_status = [&](const bpe::StatusMsg& m) {
    if (!core.on_status(m, [&] { return validator.check(m); })) return;
    if (core.peer(m.header.sender) == nullptr) return;  // not a process of the run
    last_status[m.header.sender] = m;
    recorder.on_status(m);
    excitation.on_status(m);
  };
  handlers.on_clock = [&](const bpe::ClockMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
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
    return core.stamped(std::move(st));
  };

  auto lost_now = [&] {
    std::size_t k = 0;
    for (const auto& [id, p] : core.peers()) k += p.lost ? 1 : 0;
    return k;
  };
  auto feed_dashboard = [&](bool finished_run, const std::string& outputs) {
    if (!store) return;
    const auto& rows = recorder.rows();
    for (; dash_rows < rows.size(); ++dash_rows) {
      if (dash_rows % dash_stride == 0 || (finished_run && dash_rows + 1 == rows.size()))
        store->add_row(rows[dash_rows]);
    }
    const bpe::PathRecord& tr = recorder.trajectory();
    for (; dash_positions < tr.t.size(); ++dash_positions) {
      store->add_positions(tr.t[dash_positions], tr.p[dash_positions], tr.p_hat[dash_positions],
                           tr.p_star[dash_positions]);
    }
    std::set<std::int32_t> lost_set;
    std::map<std::int32_t, int> losses;
    for (const auto& [id, p] : core.peers()) {
      if (p.lost) lost_set.insert(id);
      losses[id] = p.losses;
    }
    const auto& by_kind = validator.by_kind();
    nlohmann::json head = bpe::dashboard::head_json(
        last_status, lost_set, losses, std::vector<std::uint64_t>(by_kind.begin(), by_kind.end()));
    nlohmann::json levels = nlohmann::json::array();
    for (double x : excitation.levels())
      levels.push_back(std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x));
    head["excitation"] = {{"edges", levels},
                          {"bpe", std::isnan(excitation.bpe()) ? nlohmann::json(nullptr)
                                                               : nlohmann::json(excitation.bpe())},
                          {"warnings", excitation_warnings}};
    store->set_head(std::move(head));
    const double t_now = std::max(rows.empty() ? 0.0 : rows.back().t,
                                  static_cast<double>(std::max<std::int64_t>(clock_tick, 0)) * h);
    store->set_progress(t_now, finished_run, outputs);
  };
  bpe::dds::Periodic dash_period(1.0 / bpe::dashboard::kEventHz);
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
                  static_cast<unsigned long long>(rejected), lost_now());
    if (tty) {
      std::printf("\r%s\033[K%s", buf, final_line ? "\n" : "");
    } else {
      std::printf("%s\n", buf);
    }
    std::fflush(stdout);
  };

  // Real time: the data topics are volatile, so a sample written before this monitor's reader
  // has matched its writer never reaches it; DDS Security: each pair of processes authenticates
  // on its own (program.hpp, waits_for_matches). The world starts the run once it has heard every
  // process's status: this monitor sends its first only once its readers have matched the
  // world's truth and clock writers and every estimate writer of the run (decentralized: one
  // per agent; centralized: every agent's own and the estimator's of every other agent; not the
  // batched copies of a lockstep run, whose writers are made at their first sample), or after
  // match_wait().
  const int estimate_writers = bo.read_estimate_records                        ? 0
                               : s.observer == bpe::ObserverKind::kCentralized ? 2 * s.n() - 1
                                                                               : s.n();
  auto unmatched_writers = [&] {
    return bpe::dds::unmatched(bus,
                               {{bpe::dds::TopicKind::kTruth, 1, "truth"},
                                {bpe::dds::TopicKind::kClock, 1, "clock"},
                                {bpe::dds::TopicKind::kEstimate, estimate_writers, "estimate"}},
                               true);
  };
  auto matched_all = [&] { return unmatched_writers().empty(); };
  bool matched = !bpe::dds::waits_for_matches(o);
  const double match_wait = bpe::dds::match_wait(o);
  const double match_deadline = bpe::dds::wall_seconds() + match_wait;

  bpe::dds::Periodic line(tty ? kLinePeriod : 1.0);
  const double start_deadline = bpe::dds::wall_seconds() + o.start_timeout + 10.0;
  double finish_wall = -1.0;
  double run_start_wall = -1.0;
  bool interrupted = false;
  for (;;) {
    if (core.stop_requested()) {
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
    core.on_bus_lost(bus.take_lost());
    const double now_wall = bpe::dds::wall_seconds();
    if (started && !finished) {
      if (run_start_wall < 0) run_start_wall = now_wall;
      core.check_silence(watched, now_wall, run_start_wall, kSilentTimeout);
    }
    if (!matched && (started || matched_all() || now_wall > match_deadline)) {
      if (!started && !matched_all()) {
        spdlog::warn(
            "after {:.0f} s this monitor's readers have matched {}; announcing it anyway "
            "(the first samples of those may be missed)",
            match_wait, unmatched_writers());
      }
      matched = true;
    }
    if (matched && core.heartbeat_due())
      bus.publish(status(started ? bpe::kStateRunning : bpe::kStateStarting));
    if (started && line.due()) live_line(false);
    // Real time: a tick still incomplete 0.5 s behind the world's clock is completed with the
    // newest estimates (counted as completed late), so that the rows, the live line and the
    // dashboard go on. While an agent has sent no estimate yet such a tick would have no row:
    // the ticks wait kFirstEstimateWait instead (under 20% loss on one vehicle's container the
    // repair of its first lost samples held them back for more than 0.5 s: ticks 0..37 without
    // a row).
    if (o.mode == RunMode::kRealtime && clock_tick > 0) {
      const double lag = recorder.every_agent_heard() ? 0.5 : kFirstEstimateWait;
      recorder.complete_before(clock_tick -
                               static_cast<std::int64_t>(std::llround(lag * s.rate_hz)));
    }
    if (started && excitation_period.due()) {
      const double t_now = std::max(recorder.rows().empty() ? 0.0 : recorder.rows().back().t,
                                    static_cast<double>(std::max<std::int64_t>(clock_tick, 0)) * h);
      for (std::string& w : excitation.evaluate(t_now)) {
        spdlog::warn("{}", w);
        excitation_warnings.push_back(std::move(w));
      }
    }
    if (store && dash_period.due()) feed_dashboard(false, "");
    if (!started && bpe::dds::wall_seconds() > start_deadline) {
      spdlog::error("the run did not start within {} s", o.start_timeout + 10.0);
      bus.publish(status(bpe::kStateFailed));
      bpe::dds::bound_exit("bpe-monitor", 2, kExitGrace);
      return 2;
    }
    // The world has finished: its finish clock, or its final status (published right after
    // it; a finish clock that never came left this loop waiting until it was stopped, exit
    // 130). Without the world nothing more is recorded: a lost world ends the recording too.
    if (finished || (started && (core.done(bpe::kWorldId) || core.lost(bpe::kWorldId)))) {
      if (finish_wall < 0) finish_wall = bpe::dds::wall_seconds();
      const bool complete = static_cast<std::int64_t>(recorder.rows().size()) >= K + 1;
      if (complete || bpe::dds::wall_seconds() - finish_wall > kDrainTimeout) break;
    } else {
      finish_wall = -1.0;  // the world is back
    }
  }
  // The processes' final statuses: until every peer's is in (or 100 ms).
  for (int k = 0; k < 20; ++k) {
    const bool all_final = std::all_of(co.peers.begin(), co.peers.end(), [&](std::int32_t id) {
      const bpe::dds::PeerInfo* p = core.peer(id);
      return p == nullptr || p->done() || p->lost;
    });
    if (all_final) break;
    bus.poll(handlers, std::chrono::milliseconds(5));
  }
  // Nothing more is read: what still comes (a rogue's traffic) fills no history meanwhile.
  bus.stop_reading();
  live_line(true);
  // The excitation of the final statuses.
  for (std::string& w :
       excitation.evaluate(recorder.rows().empty() ? 0.0 : recorder.rows().back().t)) {
    spdlog::warn("{}", w);
    excitation_warnings.push_back(std::move(w));
  }

  bpe::RunSummary summary = recorder.finish();
  if (!s.faults.empty()) {
    // Re-convergence is measured against the fault-free run of the same scenario and seed, run
    // here in process (sampled model: what a fault-free lockstep run gives, bit for bit).
    bpe::Scenario ref = bpe::without_faults(s);
    ref.time_model = bpe::TimeModel::kSampled;
    const bpe::SimResult reference = bpe::simulate(ref);
    summary.faults = bpe::fault_window_metrics(s, recorder.rows(), &reference.rows, summary.events);
  }
  // ---- Is the run complete? The recording covers the duration, no process was lost unless the
  // fault schedule took it down, and none reported a failure.
  bpe::monitor::RunVerdict verdict;
  verdict.fingerprint = core.fingerprint();
  const auto rows = static_cast<std::int64_t>(recorder.rows().size());
  verdict.expected_rows = K + 1;
  verdict.rows = rows;
  if (rows < K + 1) {
    // Short of the end, or with ticks missing on the way (no truth, no estimate yet of an
    // agent): the verdict names them.
    char buf[160];
    const bool stops = rows == 0 || recorder.rows().back().tick < K;
    if (stops) {
      std::snprintf(buf, sizeof buf,
                    "the recording stops at t = %.3f s of %.3f s (%lld of %lld rows",
                    rows > 0 ? recorder.rows().back().t : 0.0, static_cast<double>(K) * h,
                    static_cast<long long>(rows), static_cast<long long>(K + 1));
    } else {
      std::snprintf(buf, sizeof buf, "the recording misses %lld of %lld rows (",
                    static_cast<long long>(K + 1 - rows), static_cast<long long>(K + 1));
    }
    const std::string missing = bpe::missing_text(summary.missing, summary.missing_rows);
    verdict.incomplete.push_back(std::string(buf) +
                                 (missing.empty() ? "" : (stops ? "; missing " : "missing ")) +
                                 missing + ")");
  }
  for (std::int32_t id : core.unexpected_losses()) {
    verdict.incomplete.push_back(process_name(id) + " was lost (no scheduled fault)");
  }
  for (const auto& [id, st] : last_status) {
    if (st.state == bpe::kStateFailed) {
      verdict.incomplete.push_back(process_name(id) + " reported a failure (see its log)");
    }
  }
  verdict.refused.assign(core.refusals().begin(), core.refusals().end());
  verdict.refused_count = core.refused_count();
  verdict.rejected = validator.rejected();
  verdict.rejected_by_kind.assign(validator.by_kind().begin(), validator.by_kind().end());
  if (const bpe::Validator* b = bus.boundary()) {
    // What the monitor's bus boundary refused (its statuses carry it, but no peer reports them).
    verdict.rejected += b->rejected();
    for (std::size_t k = 0; k < verdict.rejected_by_kind.size(); ++k) {
      verdict.rejected_by_kind[k] += b->by_kind()[k];
    }
  }
  for (const auto& [id, st] : last_status) {
    verdict.rejected += st.rejected;
    for (std::size_t k = 0; k < st.rejected_by_kind.size() && k < verdict.rejected_by_kind.size();
         ++k) {
      verdict.rejected_by_kind[k] += st.rejected_by_kind[k];
    }
  }
  std::set<std::int32_t> lost;
  for (const auto& [id, p] : core.peers()) {
    if (p.losses > 0) lost.insert(id);
  }
  const double t_outputs = bpe::dds::wall_seconds();
  {
    std::ofstream f(out / "excitation.csv", std::ios::binary | std::ios::trunc);
    f << excitation.csv();
    if (!f.flush()) spdlog::error("cannot write {}", (out / "excitation.csv").string());
  }
  summary.warnings.insert(summary.warnings.end(), excitation_warnings.begin(),
                          excitation_warnings.end());
  std::map<std::int32_t, int> losses;
  for (const auto& [id, p] : core.peers()) losses[id] = p.losses;
  const nlohmann::json page_head = bpe::dashboard::head_json(
      last_status, {}, losses,
      std::vector<std::uint64_t>(validator.by_kind().begin(), validator.by_kind().end()));
  bpe::monitor::write_outputs(out, s, o, recorder.rows(), summary, recorder.trajectory(),
                              page_head.dump());
  bpe::monitor::write_network_json(out / "network.json", s, last_status, lost, validator,
                                   bus.boundary(), o.mode == RunMode::kLockstep, summary, verdict);
  spdlog::info("outputs written in {:.3f} s", bpe::dds::wall_seconds() - t_outputs);
  const bool complete = verdict.incomplete.empty();
  const int code = interrupted ? 130 : complete ? 0 : 1;
  // What is left (the linger, the final status and its flush, the final line, the dashboard
  // server's shutdown, the participant's deletion) ends within a bound, whatever blocks.
  bpe::dds::bound_exit("bpe-monitor", code, dash.linger + kExitGrace);
  if (store) {
    feed_dashboard(true, fs::absolute(out).string());
    if (dash.linger > 0.0) {
      std::printf("dashboard: serving the final state for %g s more (Ctrl-C stops)\n", dash.linger);
      std::fflush(stdout);
      const double until = bpe::dds::wall_seconds() + dash.linger;
      while (bpe::dds::wall_seconds() < until && !core.stop_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
  }
  bus.publish(status(interrupted || !complete ? bpe::kStateFailed : bpe::kStateDone));
  bus.flush(std::chrono::milliseconds(1000));
  std::string refused;
  for (const bpe::dds::Refusal& r : verdict.refused) {
    refused += (refused.empty() ? "" : ", ") +
               (r.sender < 0 ? std::string("more")
                             : process_name(r.sender) + " (fingerprint " +
                                   bpe::dds::fingerprint_hex(r.fingerprint) + ")");
  }
  if (!o.quiet) {
    std::printf(
        "monitor: %zu rows (%llu completed late%s), %zu lost process(es), rejected samples "
        "%s%s%s; outputs in %s\n",
        recorder.rows().size(), static_cast<unsigned long long>(summary.incomplete_rows),
        summary.missing_rows > 0
            ? (", " + std::to_string(summary.missing_rows) + " missing").c_str()
            : "",
        lost.size(), bpe::monitor::rejected_text(verdict).c_str(),
        refused.empty() ? "" : ", refused processes: ", refused.c_str(), out.string().c_str());
    std::fflush(stdout);
  }
  if (!interrupted && !complete) {
    std::string list;
    for (const std::string& r : verdict.incomplete) list += (list.empty() ? "" : "; ") + r;
    spdlog::error("run incomplete: {}", list);
  }
  spdlog::default_logger()->flush();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-monitor: records a distributed bpe run (timeseries, summary, network)"};
  bpe::dds::ProcessOptions o;
  bpe::dds::add_process_options(app, o, /*with_id=*/false, /*with_out=*/true);
  DashboardOptions dash;
  app.add_option("--dashboard", dash.port,
                 "serve the live dashboard on this port (0: a free one, printed); see --bind")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", dash.bind,
                 "the dashboard's address (default 127.0.0.1; any other address shows the run to "
                 "every host that reaches it, without authentication or encryption)");
  app.add_option("--dashboard-linger", dash.linger,
                 "seconds the dashboard keeps serving the final state after the run")
      ->check(CLI::NonNegativeNumber);
  return bpe::dds::run_process(
      app, argc, argv, o, [] { return std::string("monitor"); }, [&] { return run(o, dash); });
}

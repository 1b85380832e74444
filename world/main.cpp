// bpe-world: the ground truth and the sensors of a distributed run (runtime WorldNode over DDS).
// Lockstep: tick k+1 starts when every live agent has answered tick k; an agent whose liveliness
// is lost, or that does not answer within --dead-timeout, is declared dead and no longer waited
// for. Real time: ticks on the wall clock, each agent's newest command held.
#include <spdlog/spdlog.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/process.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/runtime/world_node.hpp"

namespace {

using bpe::dds::RunMode;
constexpr std::chrono::milliseconds kPoll{5};
constexpr double kHeartbeatPeriod = 1.0;  // s (a status sender silent past 2 s may be replaced)
/// Real time: the fraction of the tick after which the world integrates the tick's interval.
constexpr double kEndOfTick = 0.9;
/// Lockstep: one ClockMsg every this many ticks.
constexpr std::int64_t kLockstepClockEvery = 50;
/// Lockstep: the truth samples leave in one batch every this many ticks (DdsBus batch_records).
constexpr std::int64_t kRecordBatch = 16;
/// Besides the final flush, what the exit may take once the final status is written (the final
/// line, the participant's deletion, the destructors) before bound_exit ends the process.
constexpr double kExitGrace = 5.0;  // s

using bpe::dds::process_name;

/// Real time: writes the wall-clock instant (CLOCK_REALTIME, seconds) of scenario t = 0 to
/// `path`, whole or not at all (written beside it, then renamed), for bpe-launch's fault schedule.
void write_time_origin(const std::string& path, double t0_realtime) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write the time origin to " + tmp);
  std::fprintf(f, "%.9f\n", t0_realtime);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write the time origin to " + tmp);
  std::filesystem::rename(tmp, path);
}

double realtime_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int run(const bpe::dds::ProcessOptions& o, const std::string& t0_file) {
  const double t_main = bpe::dds::wall_seconds();
  bpe::Scenario s = bpe::dds::load_scenario_with_overrides(o);
  const double t_loaded = bpe::dds::wall_seconds();
  s.time_model = bpe::TimeModel::kSampled;
  const int n = s.n();
  const std::int64_t K = bpe::num_intervals(s);
  const double h = 1.0 / s.rate_hz;
  const bool centralized = s.observer == bpe::ObserverKind::kCentralized;

  bpe::dds::DdsBusOptions bo;
  bo.domain = o.domain;
  bo.partition = o.partition;
  bo.profile = bpe::dds::profile_for(o.mode);
  bo.name = "world";
  bo.scenario = &s;  // every sample validated at the bus boundary
  bo.self = bpe::kWorldId;
  bo.read_command = true;
  bo.read_status = bpe::dds::AgentSet::every();
  bo.write_status = {bpe::kWorldId};
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  bo.write_sensing = bpe::dds::AgentSet::of(all);
  bo.write_truth = bo.write_clock = true;
  // Lockstep: the truth (the monitor's alone) leaves in batches of kRecordBatch ticks.
  bo.batch_records = bpe::dds::batched_records(o);
  bpe::dds::DdsBus bus(bo);
  const double t_bus = bpe::dds::wall_seconds();

  bpe::WorldNode world(s, bpe::dds::new_incarnation());
  // Every process of the run must be up (status heard) before tick 0.
  std::set<std::int32_t> expected;
  for (int i = 0; i < n; ++i) expected.insert(i);
  expected.insert(bpe::kMonitorId);
  if (centralized) expected.insert(bpe::kEstimatorId);
  // Agents declared dead that no scheduled fault explains: the run is incomplete.
  std::vector<std::string> unexpected_dead;
  const std::set<std::int32_t> down_by_schedule = bpe::dds::scheduled_down(s);
  auto declare_dead = [&](int i, const char* why) {
    if (!world.live(i)) return;
    world.set_live(i, false);
    spdlog::error("agent {} declared dead: {}; no longer waited for", i + 1, why);
    if (!down_by_schedule.count(i)) unexpected_dead.push_back(process_name(i) + " (" + why + ")");
  };
  bpe::dds::ProcessCore::Options co;
  co.self = bpe::kWorldId;
  co.fingerprint = bpe::dds::fingerprint_of(s, o);
  co.heartbeat_period = kHeartbeatPeriod;
  co.peers.assign(expected.begin(), expected.end());
  co.expected_losses = down_by_schedule;
  co.on_lost = [&](std::int32_t id) {
    if (id >= 0 && id < n) declare_dead(id, "liveliness lost");
  };
  bpe::dds::ProcessCore core(co);
  core.guard(bus);  // a process of another run is refused by name at the bus boundary
  auto publish_status = [&](bpe::StatusMsg st) { bus.publish(core.stamped(std::move(st))); };

  std::vector<std::int64_t> last_cmd(static_cast<std::size_t>(n), -1);
  bpe::BusHandlers handlers;
  handlers.on_command = [&](const bpe::CommandMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
    world.on_command(m);
    if (m.agent >= 0 && m.agent < n && m.header.sender == m.agent) {
      auto& t = last_cmd[static_cast<std::size_t>(m.agent)];
      t = std::max(t, m.tick);
    }
  };
  handlers.on_status = [&](const bpe::StatusMsg& m) {
    core.on_status(m, [&] { return world.check(m); });  // rejects counted in the world's status
  };

  // The readers this world's writers must have matched before tick 0 (real time, --secure): the
  // monitor's truth reader; the clock readers of every vehicle process and of the monitor; the
  // sensing readers, one per agent, plus the central estimator's of every other agent's
  // (bpe-record's are counted apart, with --recorder: a recorder matched first must not stand in
  // for the monitor).
  auto unmatched_readers = [&] {
    std::vector<bpe::dds::MatchNeed> needs = {
        {bpe::dds::TopicKind::kTruth, 1, "truth"},
        {bpe::dds::TopicKind::kClock, n + 1, "clock"},
        {bpe::dds::TopicKind::kSensing, centralized ? 2 * n - 1 : n, "sensing"}};
    if (o.recorder) {  // bpe-record's readers: one per writer
      needs.push_back({bpe::dds::TopicKind::kTruth, 1, "truth", true});
      needs.push_back({bpe::dds::TopicKind::kClock, 1, "clock", true});
      needs.push_back({bpe::dds::TopicKind::kSensing, n, "sensing", true});
    }
    const std::string text = bpe::dds::unmatched(bus, needs, false);
    return text.empty() ? text : "its writers have matched only " + text;
  };
  double all_up = -1.0;  // when every process's status was first in

  // ---- Start: every process of the run must be up before tick 0.
  const double start_deadline = bpe::dds::wall_seconds() + o.start_timeout;
  for (;;) {
    if (core.stop_requested()) return 130;
    if (core.heartbeat_due()) publish_status(world.status(bpe::kStateStarting));
    bus.poll(handlers, std::chrono::milliseconds(20));
    std::vector<std::string> missing;
    for (std::int32_t id : expected) {
      if (core.known(id)) continue;
      std::string what = process_name(id);
      for (const bpe::dds::Refusal& r : core.refusals()) {
        if (r.sender == id) {
          what += " (one refused: run fingerprint " + bpe::dds::fingerprint_hex(r.fingerprint) +
                  ", this run's " + bpe::dds::fingerprint_hex(core.fingerprint()) + ")";
          break;
        }
      }
      missing.push_back(what);
    }
    if (missing.empty()) {
      // Real time: the data topics are volatile, so what this process writes before a reader
      // is matched never reaches it (the monitor missed tick 0's truth, a vehicle the first
      // clocks). DDS Security: each pair of processes authenticates on its own, so that every
      // status is in says nothing of this world's pairs with the others. Every process is up:
      // wait (bounded) for the readers of the run, too (program.hpp, waits_for_matches).
      const std::string unmatched = bpe::dds::waits_for_matches(o) ? unmatched_readers() : "";
      if (unmatched.empty()) break;
      if (all_up < 0) all_up = bpe::dds::wall_seconds();
      if (bpe::dds::wall_seconds() - all_up > bpe::dds::kMatchTimeout ||
          bpe::dds::wall_seconds() > start_deadline) {
        spdlog::warn(
            "every process is up, but after {:.1f} s {}; starting anyway (their first samples "
            "may be missed)",
            bpe::dds::wall_seconds() - all_up, unmatched);
        break;
      }
      continue;
    }
    if (bpe::dds::wall_seconds() > start_deadline) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      spdlog::error(
          "not every process of the run showed up within {} s (missing: {}); check "
          "--domain/--partition and CYCLONEDDS_URI of each, and that all run the same scenario "
          "and options; a large run on a busy machine may only need more time to discover its "
          "peers (--start-timeout)",
          o.start_timeout, list);
      publish_status(world.status(bpe::kStateFailed));
      bpe::dds::bound_exit("bpe-world", 2, 1.0 + kExitGrace);
      bus.flush(std::chrono::milliseconds(1000));
      return 2;
    }
  }
  spdlog::info(
      "{} agents, {} ticks at {} Hz, {} mode, run fingerprint {}: starting (every process up "
      "{:.3f} s after this one's start: scenario loaded in {:.3f} s, participant in {:.3f} s)",
      n, K + 1, s.rate_hz, o.mode == RunMode::kLockstep ? "lockstep" : "real-time",
      bpe::dds::fingerprint_hex(core.fingerprint()), bpe::dds::wall_seconds() - t_main,
      t_loaded - t_main, t_bus - t_loaded);
  auto handle_lost = [&] { core.on_bus_lost(bus.take_lost()); };
  // Lockstep needs the clock only to start, to show progress and to finish (the sensing of a
  // tick is what an agent waits for), so it goes out every kLockstepClockEvery ticks there.
  auto publish = [&](const bpe::WorldOutput& w) {
    bus.publish(w.truth);
    for (const bpe::SensingMsg& m : w.sensing) bus.publish(m);
    if (o.mode == RunMode::kRealtime || w.clock.tick % kLockstepClockEvery == 0) {
      bus.publish(w.clock);
    }
  };

  std::uint64_t overruns = 0;
  bool interrupted = false;
  const double t_start = bpe::dds::wall_seconds();
  if (o.mode == RunMode::kRealtime && !t0_file.empty()) {
    // The same instant on the system clock: CLOCK_REALTIME now minus the steady time elapsed
    // since t_start.
    write_time_origin(t0_file, realtime_seconds() - (bpe::dds::wall_seconds() - t_start));
  }
  if (o.mode == RunMode::kLockstep) {
    for (std::int64_t k = 0; k <= K && !interrupted; ++k) {
      publish(world.begin_tick(k));
      if (k % kRecordBatch == kRecordBatch - 1) bus.flush_records();
      const double wait_start = bpe::dds::wall_seconds();
      // The last tick too waits for the agents, so that every estimate of tick K is out
      // before the finish clock.
      while (!world.ready(k)) {
        if (core.stop_requested()) {
          interrupted = true;
          break;
        }
        bus.poll(handlers, kPoll);
        handle_lost();
        if (bpe::dds::wall_seconds() - wait_start > o.dead_timeout) {
          for (int i = 0; i < n; ++i) {
            if (last_cmd[static_cast<std::size_t>(i)] < k) {
              declare_dead(i, "no command within --dead-timeout");
            }
          }
        }
        if (core.heartbeat_due()) publish_status(world.status(bpe::kStateRunning));
      }
      if (!interrupted && k < K) world.end_tick(k);
      if (core.heartbeat_due()) publish_status(world.status(bpe::kStateRunning));
    }
  } else {
    for (std::int64_t k = 0; k <= K && !interrupted; ++k) {
      const double t_k = static_cast<double>(k) * h;
      // Tick k starts at t_k on the wall clock; one that starts after t_{k+1} is overrun (the
      // truth still advances through every tick, in order).
      for (;;) {
        const double now = bpe::dds::wall_seconds() - t_start;
        const double wait = t_k - now;
        if (wait <= 0.0) {
          if (k > 0 && now >= t_k + h) ++overruns;
          break;
        }
        if (core.stop_requested()) {
          interrupted = true;
          break;
        }
        if (wait > 0.0002) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      }
      if (interrupted) break;
      publish(world.begin_tick(k));
      // The agents answer tick k at t_k + h/2 (dds/vehicle.cpp); integrate [t_k, t_k+1) with
      // their newest commands as late as possible, at t_k + kEndOfTick h, so that the input of
      // tick k is held over its own interval as in lockstep.
      for (;;) {
        const double wait = t_k + kEndOfTick * h - (bpe::dds::wall_seconds() - t_start);
        if (wait <= 0.0002 || core.stop_requested()) break;
        std::this_thread::sleep_for(std::chrono::duration<double>(wait));
      }
      bus.poll(handlers, std::chrono::milliseconds(0));
      handle_lost();
      if (k < K) world.end_tick_realtime(k);
      if (core.heartbeat_due()) {
        bpe::StatusMsg st = world.status(bpe::kStateRunning);
        st.overruns = overruns;
        publish_status(std::move(st));
      }
    }
  }
  const double elapsed = bpe::dds::wall_seconds() - t_start;
  bus.flush_records();
  bus.publish(world.finish(K + 1));
  const bool incomplete = !unexpected_dead.empty();
  bpe::StatusMsg st = world.status(interrupted || incomplete ? bpe::kStateFailed : bpe::kStateDone);
  st.overruns = overruns;
  publish_status(std::move(st));
  const int code = interrupted ? 130 : incomplete ? 1 : 0;
  // The finish and the final status are out: what is left (their flush, the participant's
  // deletion under whatever traffic still comes, the destructors) ends within a bound.
  bpe::dds::bound_exit("bpe-world", code, 2.0 + kExitGrace);
  bus.stop_reading();
  bus.flush(std::chrono::milliseconds(2000));
  int dead = 0;
  for (int i = 0; i < n; ++i) dead += world.live(i) ? 0 : 1;
  spdlog::info(
      "{} after {} ticks in {:.3f} s ({:.0f} ticks/s), {} overrun, {} dead agent(s), {} "
      "rejected samples, {} intervals corrected for late commands",
      interrupted ? "interrupted" : "finished", K + 1, elapsed,
      static_cast<double>(K + 1) / std::max(elapsed, 1e-9), overruns, dead, world.rejected(),
      world.late_commands());
  if (incomplete && !interrupted) {
    std::string list;
    for (const std::string& d : unexpected_dead) list += (list.empty() ? "" : ", ") + d;
    spdlog::error("run incomplete: declared dead without a scheduled fault: {}", list);
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-world: ground truth and sensors of a distributed bpe run (one process)"};
  bpe::dds::ProcessOptions o;
  bpe::dds::add_process_options(app, o, /*with_id=*/false, /*with_out=*/false);
  std::string t0_file;
  app.add_option("--t0-file", t0_file,
                 "real time: write the wall-clock instant (CLOCK_REALTIME, s) of t = 0 here");
  return bpe::dds::run_process(
      app, argc, argv, o, [] { return std::string("world"); }, [&] { return run(o, t0_file); });
}

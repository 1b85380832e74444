#include "bpe/dds/vehicle.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/process.hpp"
#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/central_estimator.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/online_excitation.hpp"
#include "bpe/runtime/validation.hpp"

namespace bpe::dds {
namespace {

constexpr std::chrono::milliseconds kPoll{5};
constexpr double kHeartbeatPeriod = 1.0;  // s (the monitor finds a peer silent after 4 s)
/// Lockstep, after a peer is lost: how long a tick whose sensing is in waits for the rest.
constexpr double kDegradedGrace = 0.2;  // s
/// Lockstep: a tick that waits this long is logged with what it waits for.
constexpr double kStallReport = 1.0;  // s
/// Real time: shorter waits than this are not slept.
constexpr double kMinSleep = 0.0002;  // s
/// Real time: the longest sleep between two looks at the bus and the stop flag (a clock fault
/// that sets the run clock back makes the next tick far away).
constexpr double kMaxSleep = 0.1;  // s
/// A vehicle that meets a world of another run fingerprint (and none of its own) waits this long
/// for one of its own before it leaves (exit 3); meanwhile the other run's processes refuse it.
constexpr double kForeignLinger = 3.0;  // s
/// Lockstep: the monitor's copies of the estimates leave every this many ticks.
constexpr std::int64_t kRecordBatch = 16;
/// Seconds past --start-timeout after which a vehicle whose run has not started leaves (the
/// monitor's margin: the world gives up at --start-timeout).
constexpr double kStartMargin = 10.0;
/// At the end: at most this long for the final samples' acknowledgements (DdsBus::flush).
constexpr double kFinalFlush = 2.0;  // s
/// Besides kFinalFlush, what the exit may take once the final status is written (the final
/// line, the participant's deletion, the destructors) before bound_exit ends the process.
constexpr double kExitGrace = 5.0;  // s

// The estimate readers that the writers of `written` match: those of every process that reads an
// agent's partition (its own process, its neighbours', the centralized estimator's host) and the
// monitor's (unless it reads the batched copies, `batched`), summed over the agents written.
int estimate_readers(const Scenario& s, const AgentSet& written, bool batched) {
  const bool central = s.observer == ObserverKind::kCentralized;
  int total = 0;
  for (int j = 0; j < s.n(); ++j) {
    if (!written.all && std::find(written.ids.begin(), written.ids.end(), j) == written.ids.end()) {
      continue;
    }
    const std::vector<int> nbrs = s.graph.neighbors(j);
    std::set<int> readers(nbrs.begin(), nbrs.end());
    readers.insert(j);
    if (central) readers.insert(s.leader);
    total += static_cast<int>(readers.size()) + (batched ? 0 : 1);  // + the monitor
  }
  return total;
}

}  // namespace

int run_vehicle(const ProcessOptions& o, bool leader_process) {
  // A vehicle needs the per-edge PE levels (pe_edges: auto), not the formation's bpe_level.
  Scenario s = load_scenario_with_overrides(o, LoadOptions{.formation_analysis = false});
  s.time_model = TimeModel::kSampled;
  const int n = s.n();
  const int id = (leader_process && o.id == 0) ? s.leader : o.id - 1;
  if (id < 0 || id >= n) {
    throw std::invalid_argument("--id " + std::to_string(o.id) + " is not an agent of " +
                                o.scenario + " (1.." + std::to_string(n) + ")");
  }
  if (leader_process && id != s.leader) {
    spdlog::warn("bpe-leader runs agent {}, but the scenario's leader is agent {}", id + 1,
                 s.leader + 1);
  }
  const bool hosts_estimator = leader_process && s.observer == ObserverKind::kCentralized;
  const std::int64_t K = num_intervals(s);
  const double h = 1.0 / s.rate_hz;

  // ---- The bus: this agent's sensing, its neighbours' estimates (and its own, which the
  // estimator sends in centralized scenarios); the estimator reads everything.
  DdsBusOptions bo;
  bo.domain = o.domain;
  bo.partition = o.partition;
  bo.profile = profile_for(o.mode);
  bo.name = "agent " + std::to_string(id + 1);
  bo.scenario = &s;  // every sample validated at the bus boundary
  bo.self = id;
  std::vector<int> about = s.graph.neighbors(id);
  about.push_back(id);
  std::sort(about.begin(), about.end());
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  bo.read_sensing = hosts_estimator ? AgentSet::every() : AgentSet::of({id});
  bo.read_estimate = hosts_estimator ? AgentSet::every() : AgentSet::of(about);
  // Peers whose loss matters: the neighbours (decentralized), the estimator (centralized), or
  // every agent (the estimator).
  std::set<std::int32_t> waited_for;
  if (hosts_estimator) {
    for (int i = 0; i < n; ++i) waited_for.insert(i);
  } else if (s.observer == ObserverKind::kCentralized) {
    waited_for.insert(kEstimatorId);
  } else {
    for (int j : s.graph.neighbors(id)) waited_for.insert(j);
  }
  waited_for.erase(id);
  // The world's status too: its fingerprint says whether this process is part of its run.
  std::vector<std::int32_t> watched(waited_for.begin(), waited_for.end());
  watched.push_back(kWorldId);
  bo.read_clock = true;
  bo.read_status = AgentSet::of(std::vector<int>(watched.begin(), watched.end()));
  bo.write_status = {id};
  if (hosts_estimator) bo.write_status.push_back(kEstimatorId);
  bo.write_estimate = hosts_estimator ? AgentSet::of(all) : AgentSet::of({id});
  bo.write_command = true;
  // Lockstep: the estimates' copies for the monitor leave in batches of kRecordBatch ticks.
  bo.batch_records = batched_records(o);
  if (o.mode == RunMode::kLockstep && !hosts_estimator) {
    bo.wake_on = {TopicKind::kSensing, TopicKind::kClock, TopicKind::kStatus};
  }
  DdsBus bus(bo);

  ProcessCore::Options co;
  co.self = id;
  co.fingerprint = fingerprint_of(s, o);
  co.heartbeat_period = kHeartbeatPeriod;
  co.peers = watched;
  co.expected_losses = scheduled_down(s);
  co.on_lost = [&](std::int32_t p) {
    if (waited_for.count(p)) spdlog::warn("running on without {}", process_name(p));
  };
  ProcessCore core(co);

  const std::uint32_t incarnation = new_incarnation();
  AgentNode agent(s, id, incarnation);
  std::optional<CentralEstimator> estimator;
  if (hosts_estimator) estimator.emplace(s, incarnation);

  std::map<std::int32_t, std::int64_t> newest_estimate;  // newest tick heard from each peer
  for (std::int32_t p : waited_for) newest_estimate[p] = -1;
  // A world status of another run fingerprint came before any of this run's: if no world of this
  // run shows up within kForeignLinger, this process is not part of the run (a forged one alone
  // cannot make it leave a run whose world it has heard).
  double foreign_since = -1.0;
  auto foreign_world = [&] {
    return foreign_since >= 0.0 && !core.known(kWorldId) &&
           wall_seconds() - foreign_since > kForeignLinger;
  };
  bool world_lost = false;         // lockstep: the world was lost for --dead-timeout
  std::int64_t sensing_tick = -1;  // newest tick whose SensingMsg for this agent is in
  double sensing_wall = 0.0;       // when it came
  bool finished = false;
  // Clock faults of this vehicle (real time): its run clock reads a faulted wall clock.
  const std::vector<ClockFault> clock_faults = clock_faults_of(s, id);
  RunClock clock(o.mode == RunMode::kRealtime ? clock_faults : std::vector<ClockFault>{});
  // The world starts the run once every process is up, or gives up after --start-timeout: a run
  // that has not started kStartMargin s later never will (a peer never came up, or the world
  // itself did not), so the vehicle leaves instead of waiting for ever (exit 2, as the monitor).
  const double start_deadline = wall_seconds() + o.start_timeout + kStartMargin;
  bool not_started = false;
  auto start_overdue = [&] { return !clock.started() && wall_seconds() > start_deadline; };
  for (const ClockFault& f : clock_faults) {
    if (o.mode == RunMode::kRealtime) {
      spdlog::warn(
          "clock fault active: offset {:+.6g} s, drift {:+.6g} ppm over scenario time [{:g}, {:g}) "
          "s; the run clock reads wall + offset + drift (wall - window start) there",
          f.offset, f.drift_ppm, f.from, f.until);
    } else {
      spdlog::info("clock fault (offset {:+.6g} s, drift {:+.6g} ppm) has no effect in lockstep",
                   f.offset, f.drift_ppm);
    }
  }
  // The windowed PE level of this vehicle's edges, from its measured bearings (its status).
  EdgeExcitationWindow excitation(s, id);
  BusHandlers handlers;
  handlers.on_sensing = [&](const SensingMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
    agent.on_sensing(m);
    if (m.agent == id && m.header.sender == kWorldId) {
      for (const BearingSample& b : m.bearings) {
        if (b.g.size() == static_cast<std::size_t>(s.d))
          excitation.add(b.neighbor, b.tick, b.g.data());
      }
    }
    if (estimator) estimator->on_sensing(m);
    if (m.agent == id && m.header.sender == kWorldId && m.tick > sensing_tick) {
      sensing_tick = m.tick;
      sensing_wall = wall_seconds();
    }
  };
  handlers.on_estimate = [&](const EstimateMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
    agent.on_estimate(m);
    if (estimator) estimator->on_estimate(m);
    const bool own = m.header.sender == m.agent || m.header.sender == kEstimatorId;
    if (own && waited_for.count(m.header.sender)) {
      auto& t = newest_estimate[m.header.sender];
      t = std::max(t, m.tick);
    }
  };
  // Clock and status samples are validated here (the nodes validate the other topics); the
  // rejects are counted in this process's status.
  bpe::Validator validator(s, id);
  handlers.on_clock = [&](const ClockMsg& m) {
    if (core.refused(m.header.sender, m.header.incarnation)) return;
    if (!ProcessCore::note(validator.check(m), "clock", m.header.sender)) return;
    clock.observe(m.t);
    if (m.state == kClockFinished) finished = true;
  };
  // A process of another run is refused by name at the bus boundary.
  core.guard(bus, [&](const StatusMsg& m) {
    if (m.header.sender == kWorldId && foreign_since < 0.0 && !core.known(kWorldId)) {
      foreign_since = wall_seconds();
    }
  });
  handlers.on_status = [&](const StatusMsg& m) {
    core.on_status(m, [&] { return validator.check(m); });
  };

  std::uint64_t overruns = 0;
  auto publish_status = [&](std::int32_t state) {
    StatusMsg st = agent.status(state);
    st.overruns = overruns;
    st.excitation = excitation.report();
    st.rejected += validator.rejected();
    for (int q = 0; q < kRejectKinds; ++q) st.rejected_by_kind[q] += validator.by_kind()[q];
    bus.publish(core.stamped(std::move(st)));
    if (estimator) bus.publish(core.stamped(estimator->status(state)));
  };
  auto handle_lost = [&] { core.on_bus_lost(bus.take_lost()); };
  // Ticks run once the world's status has confirmed the fingerprint.
  auto in_run = [&] { return core.known(kWorldId); };
  auto any_lost = [&] {
    return std::any_of(waited_for.begin(), waited_for.end(),
                       [&](std::int32_t p) { return core.lost(p); });
  };
  auto publish_agent = [&](const AgentOutput& out) {
    bus.publish(out.estimate);
    bus.publish(out.command);
  };
  auto publish_estimates = [&](const std::vector<EstimateMsg>& ms) {
    for (const EstimateMsg& m : ms) bus.publish(m);
  };

  std::int64_t ka = 0;                      // next tick of the agent
  std::int64_t ke = estimator ? 0 : K + 1;  // next tick of the estimator
  bool interrupted = false;
  // Lockstep emulates the schedule's process faults deterministically, as the in-process
  // simulator does: the ticks this process is down it neither computes nor publishes (it keeps
  // reading, as a paused process finds its samples waiting); after a crash with restart it runs
  // a new node, a new incarnation, from its initial estimate. Real time leaves them to bpe-launch
  // (SIGKILL, SIGSTOP), which does them to the real process.
  const NetworkEmulator schedule(s);
  // The agent and the estimator each start their new node when they reach the restart tick
  // (one may still be finishing the ticks before the crash when the other gets there).
  std::int64_t agent_start = 0, estimator_start = 0;  // first tick of the current nodes
  std::uint32_t restarted_incarnation = incarnation;
  auto skip_down = [&] {
    while (ka <= K && schedule.down(id, ka)) ++ka;
    if (estimator) {
      while (ke <= K && schedule.down(id, ke)) ++ke;
    }
    const std::int64_t a_start = ka <= K ? schedule.incarnation_start(id, ka) : agent_start;
    const std::int64_t e_start = ke <= K ? schedule.incarnation_start(id, ke) : estimator_start;
    if (a_start != agent_start || (estimator && e_start != estimator_start)) {
      if (std::max(a_start, e_start) > std::max(agent_start, estimator_start)) {
        restarted_incarnation = new_incarnation();
      }
    }
    if (a_start != agent_start) {
      agent_start = a_start;
      agent = AgentNode(s, id, restarted_incarnation, a_start);
      spdlog::warn(
          "restarted at tick {} (fault schedule): a new incarnation from the initial "
          "estimate",
          a_start);
    }
    if (estimator && e_start != estimator_start) {
      estimator_start = e_start;
      estimator.emplace(s, restarted_incarnation, e_start);
    }
  };
  // Real time: the data topics are volatile (dds/src/qos.cpp), so what this vehicle writes
  // before a reader is matched never reaches it. Discovery is not symmetric: under loss a reader
  // (the monitor's, which waits for its own matches) can know this writer a few hundred ms before
  // the writer knows the reader (the first 22 ticks of one vehicle were missing from a recording
  // with 20% loss on its container). DDS Security: each pair of participants authenticates on its
  // own. The world starts the run once it has heard every process's status, so this vehicle sends
  // its first only once its writers have matched their readers (and bpe-record's, --recorder),
  // or after match_wait() (program.hpp, waits_for_matches).
  if (waits_for_matches(o)) {
    const double match_deadline = wall_seconds() + match_wait(o);
    std::vector<MatchNeed> needs = {
        {TopicKind::kEstimate, estimate_readers(s, bo.write_estimate, bo.batch_records),
         "estimate"},
        {TopicKind::kCommand, 1, "command"}};
    if (o.recorder) {  // bpe-record's readers: one per writer
      needs.push_back(
          {TopicKind::kEstimate, static_cast<int>(bo.write_estimate.ids.size()), "estimate", true});
      needs.push_back({TopicKind::kCommand, 1, "command", true});
    }
    std::string missing = unmatched(bus, needs, false);
    while (!missing.empty() && !core.stop_requested() && wall_seconds() < match_deadline) {
      bus.poll(handlers, std::chrono::milliseconds(20));
      missing = unmatched(bus, needs, false);
    }
    if (!missing.empty() && !core.stop_requested()) {
      spdlog::warn(
          "its writers have matched only {}; announcing itself anyway (its first samples may be "
          "missed)",
          missing);
    }
  }
  if (o.mode == RunMode::kLockstep) {
    // A tick that waits longer than kStallReport is logged once, with what it waits for.
    std::int64_t stall_tick = -1;
    double stall_since = wall_seconds();
    // A vehicle crashed for good by the schedule stays in the run (reading) until it ends.
    const bool crashed_for_good = schedule.down(id, K);
    double world_lost_since = -1.0;
    std::int64_t flushed = 0;  // ticks whose records have been flushed
    // The world finishes a lockstep run only once every live vehicle's command of tick K is in,
    // so a finish clock while this vehicle still has ticks to run is forged (it passes the
    // boundary within kFinishSlack ticks of the end) unless the world has also said it is done
    // (it declared this vehicle dead, or it was interrupted).
    auto world_finished = [&] {
      return finished && (ka > K || crashed_for_good || core.done(kWorldId));
    };
    while ((ka <= K || ke <= K || crashed_for_good) && !world_finished() && !foreign_world()) {
      if (core.stop_requested()) {
        interrupted = true;
        break;
      }
      bus.poll(handlers, kPoll);
      handle_lost();
      if (core.heartbeat_due()) publish_status(clock.started() ? kStateRunning : kStateStarting);
      // Without the world no tick comes: after --dead-timeout without it, stop.
      if (core.lost(kWorldId)) {
        if (world_lost_since < 0) world_lost_since = wall_seconds();
        if (wall_seconds() - world_lost_since > o.dead_timeout) {
          world_lost = true;
          break;
        }
      } else {
        world_lost_since = -1.0;
      }
      if (start_overdue()) {
        not_started = true;
        break;
      }
      if (!in_run()) continue;
      bool progress = true;
      while (progress) {
        progress = false;
        skip_down();
        if (ke <= K && estimator->ready(ke)) {
          publish_estimates(estimator->step(ke++));
          progress = true;
        }
        if (ka <= K && agent.ready(ka)) {
          publish_agent(agent.step(ka++));
          progress = true;
        }
      }
      if (std::min(ka, ke) - flushed >= kRecordBatch) {
        bus.flush_records();
        flushed = std::min(ka, ke);
      }
      if (ka <= K && clock.started()) {
        if (stall_tick != ka) {
          stall_tick = ka;
          stall_since = wall_seconds();
        } else if (stall_since > 0.0 && wall_seconds() - stall_since > kStallReport) {
          spdlog::warn("tick {} has waited {} s for {}", ka, kStallReport, agent.waiting_for(ka));
          stall_since = -1.0;  // once per tick
        }
      }
      // A peer is gone: run the tick once its sensing and the newest estimates of the live
      // peers are in, predicting the lost one. Or nothing came for --dead-timeout: run with what
      // has arrived. Either way the run is no longer bit-reproducible, as expected after a loss.
      const std::int64_t k_next = std::min(ka, ke);
      const bool has_sensing = sensing_tick >= k_next;
      bool live_in = true;
      for (std::int32_t p : waited_for) {
        if (!core.lost(p) && newest_estimate[p] < k_next - 1) live_in = false;
      }
      const double waited = wall_seconds() - sensing_wall;
      // The tick's sensing is in but the node is not ready: what it still waits for is a
      // neighbour's estimate, so wake for those too until the tick has run.
      bus.wake_on_everything(has_sensing && ka <= K && ka <= sensing_tick);
      if (has_sensing &&
          ((any_lost() && (live_in || waited > kDegradedGrace)) || waited > o.dead_timeout)) {
        if (ke <= K && ke <= sensing_tick) {
          publish_estimates(estimator->step_realtime(ke, static_cast<double>(ke) * h));
          ++ke;
        }
        if (ka <= K && ka <= sensing_tick) {
          publish_agent(agent.step_realtime(ka, static_cast<double>(ka) * h));
          ++ka;
        }
      }
    }
  } else {
    // Real time: wait for the world's start, then tick at t_k + h/2.
    std::int64_t last = -1;
    int clock_faults_active = 0;
    while (!finished && !foreign_world()) {
      if (core.stop_requested()) {
        interrupted = true;
        break;
      }
      if (!clock.started() || !in_run()) {
        if (start_overdue()) {
          not_started = true;
          break;
        }
        bus.poll(handlers, std::chrono::milliseconds(20));
        if (core.heartbeat_due()) publish_status(kStateStarting);
        continue;
      }
      if (!clock_faults.empty()) {
        const int active = clock.active_faults();
        if (active != clock_faults_active) {
          spdlog::warn(
              "clock fault window {} at t = {:.3f} s: the run clock reads {:.3f} s ({:+.3f} s)",
              active > clock_faults_active ? "began" : "ended", clock.true_now(), clock.now(),
              clock.now() - clock.true_now());
          clock_faults_active = active;
        }
      }
      const double now = clock.now();
      const auto k = static_cast<std::int64_t>(std::floor(now / h - 0.5));
      if (k > last && k >= 0) {
        const std::int64_t kk = std::min(k, K);
        if (last < 0 && kk > 0) {
          // Joined a run under way (started late, or restarted: a new incarnation): the ticks
          // before were not this process's to run. Said once, not counted as overruns.
          spdlog::warn("joined the run at tick {} (t = {:.3f} s); ticks 0..{} not run", kk,
                       static_cast<double>(kk) * h, kk - 1);
        } else if (kk > last + 1) {
          overruns += static_cast<std::uint64_t>(kk - last - 1);
        }
        if (estimator) publish_estimates(estimator->step_realtime(kk, now));
        publish_agent(agent.step_realtime(kk, now));
        last = kk;
        if (kk >= K) break;
      }
      handle_lost();
      if (core.heartbeat_due()) publish_status(kStateRunning);
      // Sleep to the next tick, then take what came meanwhile (the readers keep it): one
      // wake-up per tick, whatever the traffic.
      const double next = (static_cast<double>(last + 1) + 0.5) * h;
      const double wait = next - clock.now();
      if (wait > kMinSleep) {
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, kMaxSleep)));
      }
      bus.poll(handlers, std::chrono::milliseconds(0));
    }
    ka = last + 1;
    if (!clock_faults.empty()) {
      spdlog::info(
          "clock faults: at the end the run clock read {:.3f} s, {:+.3f} s off the "
          "fault-free one",
          clock.now(), clock.now() - clock.true_now());
    }
  }
  const char* program = leader_process ? "bpe-leader" : "bpe-agent";
  if (foreign_world()) {
    // Meanwhile it went on heartbeating, so every process of that run (the monitor too, which
    // reports it) has matched and refused it.
    publish_status(kStateFailed);
    bound_exit(program, 3, kFinalFlush + kExitGrace);
    bus.stop_reading();
    bus.flush(std::chrono::milliseconds(static_cast<long>(kFinalFlush * 1000)));
    spdlog::error(
        "not part of the world's run: it runs with another fingerprint (see above; this "
        "process: {}); start every process of a run with the same scenario and options",
        fingerprint_hex(core.fingerprint()));
    return 3;
  }
  publish_status(interrupted || world_lost || not_started ? kStateFailed : kStateDone);
  const int code = not_started ? 2 : world_lost ? 1 : interrupted ? 130 : 0;
  // The final status is out: what is left (its flush, the participant's deletion under whatever
  // traffic still comes, the destructors) ends within a bound, whatever blocks.
  bound_exit(program, code, kFinalFlush + kExitGrace);
  bus.stop_reading();
  bus.flush(std::chrono::milliseconds(static_cast<long>(kFinalFlush * 1000)));
  if (not_started) {
    spdlog::error(
        "the run did not start within {} s (--start-timeout + {} s): no clock from the world of "
        "this run; check that the world and every other process of the run are up, with the same "
        "--domain/--partition and CYCLONEDDS_URI",
        o.start_timeout + kStartMargin, kStartMargin);
  } else if (world_lost) {
    spdlog::error("the world was lost at tick {} of {}; stopped after --dead-timeout ({} s)",
                  std::min(ka, K + 1), K + 1, o.dead_timeout);
  } else {
    spdlog::info("{} at tick {} of {}, {} overrun, {} rejected",
                 interrupted ? "interrupted" : "done", std::min(ka, K + 1), K + 1, overruns,
                 agent.rejected());
  }
  return code;
}

}  // namespace bpe::dds

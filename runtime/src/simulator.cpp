#include "bpe/runtime/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/central_estimator.hpp"
#include "bpe/runtime/in_memory_bus.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/runtime/world_node.hpp"
#include "tick_workers.hpp"

namespace bpe {

namespace {

// Calls the progress callback when the fraction grows by at least 1/200.
class Progress {
 public:
  explicit Progress(const SimProgress& cb) : cb_(cb) {}
  void operator()(double f) {
    if (cb_ && (f >= last_ + 0.005 || f >= 1.0)) {
      last_ = f;
      cb_(f);
    }
  }

 private:
  const SimProgress& cb_;
  double last_ = -1.0;
};

int sim_threads(const SimOptions& options, int n) {
  if (options.threads > 0) return std::min(options.threads, std::max(1, n));
  if (n < SimOptions::kThreadedAgents) return 1;
  return static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

// Every node of one run, both time models: the world, one agent per vehicle, the central
// estimator of a centralized scenario, and the recorder sized for ticks 0..K.
struct Nodes {
  WorldNode world;
  std::vector<AgentNode> agents;
  std::optional<CentralEstimator> estimator;
  Recorder recorder;
  /// scenario_scale(s), once for every agent's validator (O(n) each).
  double validation_scale;

  Nodes(const Scenario& s, std::int64_t K)
      : world(s), recorder(s), validation_scale(scenario_scale(s)) {
    agents.reserve(static_cast<std::size_t>(s.n()));
    for (int i = 0; i < s.n(); ++i) agents.emplace_back(s, i, 0, 0, validation_scale);
    if (s.observer == ObserverKind::kCentralized) estimator.emplace(s);
    recorder.reserve(static_cast<std::size_t>(K + 1));
  }
};

}  // namespace

std::int64_t num_intervals(const Scenario& s) {
  const auto K = static_cast<std::int64_t>(std::llround(s.duration * s.rate_hz));
  if (K < 1) {
    throw std::invalid_argument("duration " + std::to_string(s.duration) +
                                " s is shorter than one sample interval at " +
                                std::to_string(s.rate_hz) + " Hz");
  }
  return K;
}

SimResult simulate(const Scenario& scenario, const SimProgress& progress,
                   const SimOptions& options) {
  return scenario.time_model == TimeModel::kContinuous
             ? simulate_continuous(scenario, progress, options)
             : simulate_sampled(scenario, progress, options);
}

SimResult simulate_sampled(const Scenario& s, const SimProgress& progress,
                           const SimOptions& options) {
  const std::int64_t K = num_intervals(s);
  const int n = s.n();
  const bool centralized = s.observer == ObserverKind::kCentralized;
  Progress report(progress);

  // Each endpoint subscribes to what its node's DDS readers get (dds/vehicle.cpp, world/,
  // monitor/): an agent its own sensing and the estimates about itself and its neighbours.
  auto only = [](bool sensing, bool estimate, bool command, bool truth, bool status) {
    Subscription sub;
    sub.sensing = sensing;
    sub.estimate = estimate;
    sub.command = command;
    sub.truth = truth;
    sub.clock = false;
    sub.status = status;
    return sub;
  };
  InMemoryBus bus;
  InMemoryBus::Endpoint& world_ep = bus.endpoint(only(false, false, true, false, false));
  std::vector<InMemoryBus::Endpoint*> agent_ep;
  for (int i = 0; i < n; ++i) {
    Subscription sub = only(true, true, false, false, false);
    sub.sensing_of = {i};
    sub.estimates_about = s.graph.neighbors(i);
    // Centralized: the estimator's estimate of this agent. Decentralized, an agent's own
    // estimate would only come back to it to be ignored (it takes its neighbours').
    if (centralized) sub.estimates_about.push_back(i);
    agent_ep.push_back(&bus.endpoint(sub));
  }
  InMemoryBus::Endpoint* est_ep =
      centralized ? &bus.endpoint(only(true, true, false, false, false)) : nullptr;
  InMemoryBus::Endpoint& rec_ep = bus.endpoint(only(false, true, false, true, true));

  Nodes nodes(s, K);
  WorldNode& world = nodes.world;
  std::vector<AgentNode>& agents = nodes.agents;
  std::optional<CentralEstimator>& estimator = nodes.estimator;
  Recorder& recorder = nodes.recorder;

  BusHandlers world_h;
  world_h.on_command = [&](const CommandMsg& m) { world.on_command(m); };
  std::vector<BusHandlers> agent_h(n);
  for (int i = 0; i < n; ++i) {
    agent_h[i].on_sensing = [&, i](const SensingMsg& m) { agents[i].on_sensing(m); };
    agent_h[i].on_estimate = [&, i](const EstimateMsg& m) { agents[i].on_estimate(m); };
  }
  BusHandlers est_h;
  if (centralized) {
    est_h.on_sensing = [&](const SensingMsg& m) { estimator->on_sensing(m); };
    est_h.on_estimate = [&](const EstimateMsg& m) { estimator->on_estimate(m); };
  }
  SimResult r;
  const int d = s.d;
  BusHandlers rec_h;
  rec_h.on_truth = [&](const TruthMsg& m) {
    recorder.on_truth(m);
    if (options.keep_states) {
      StateSample st;
      st.t = m.t;
      st.p = Eigen::Map<const Vec>(m.p.data(), d * n);
      st.v = Eigen::Map<const Vec>(m.v.data(), d * n);
      st.p_hat = Vec::Zero(d * n);
      st.v_hat = Vec::Zero(d * n);
      r.states.push_back(std::move(st));
    }
  };
  rec_h.on_estimate = [&](const EstimateMsg& m) {
    recorder.on_estimate(m);
    const bool own = centralized ? m.header.sender == kEstimatorId : m.header.sender == m.agent;
    if (options.keep_states && own && static_cast<std::size_t>(m.tick) < r.states.size()) {
      StateSample& st = r.states[m.tick];
      st.p_hat.segment(d * m.agent, d) = Eigen::Map<const Vec>(m.p_hat.data(), d);
      st.v_hat.segment(d * m.agent, d) = Eigen::Map<const Vec>(m.v_hat.data(), d);
    }
  };
  rec_h.on_status = [&](const StatusMsg& m) { recorder.on_status(m); };
  const std::chrono::milliseconds no_wait{0};

  // Process faults of the schedule, as the lockstep processes emulate them (dds/vehicle.cpp): a
  // vehicle that is down neither computes nor publishes (it still receives: a paused process
  // finds its samples waiting); one restarted after a crash is a new node, a new incarnation,
  // starting from its initial estimate at the restart tick. The leader's process hosts the
  // estimator.
  const NetworkEmulator& schedule = world.emulator();
  std::vector<std::uint32_t> incarnation(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<std::int64_t>> restarts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) restarts[i] = schedule.restarts(i);
  auto restarts_at = [&](int i, std::int64_t k) {
    return std::find(restarts[i].begin(), restarts[i].end(), k) != restarts[i].end();
  };

  // A node that is not ready at its tick waits for a sample that will never come: in this
  // process that happens only when a sample was rejected, i.e. the run diverged (non-finite
  // estimates are refused by the validators). Stop with what happened, not an abort.
  auto stalled = [&](std::int64_t k, const std::string& who, const std::string& what) {
    throw RunDiverged("tick " + std::to_string(k) + " (t = " +
                      std::to_string(static_cast<double>(k) / s.rate_hz) + " s): " + who +
                      " cannot run" + (what.empty() ? "" : ", it waits for " + what) +
                      " (its samples were refused: the run diverged)");
  };

  detail::TickWorkers workers(sim_threads(options, n));
  std::vector<const AgentOutput*> output(static_cast<std::size_t>(n), nullptr);
  if (workers.threads() > 1) {
    world.set_for_each_agent(
        [&workers](int count, const std::function<void(int)>& f) { workers.run(count, f); });
  }

  // The tick protocol of docs/architecture.md, with the lockstep conditions demanded.
  for (std::int64_t k = 0; k <= K; ++k) {
    const WorldOutput& w = world.begin_tick(k);
    world_ep.publish(w.truth);
    for (const SensingMsg& m : w.sensing) world_ep.publish(m);
    if (centralized) {
      if (restarts_at(s.leader, k)) estimator.emplace(s, incarnation[s.leader] + 1, k);
      est_ep->poll(est_h, no_wait);
      if (!schedule.down(s.leader, k)) {
        if (!estimator->ready(k)) stalled(k, "the estimator", "");
        for (const EstimateMsg& m : estimator->step(k)) est_ep->publish(m);
      }
    }
    // The agents' steps touch only their own node and endpoint, so they run on the workers;
    // then their samples are published in agent order. An agent polls before the others
    // publish this tick's estimates: those are stamped k and due at k + 1 at the earliest
    // (neighbour data is at least one tick old), so they are taken from the next poll, with
    // the same result.
    workers.run(n, [&](int i) {
      output[i] = nullptr;
      if (restarts_at(i, k))
        agents[i] = AgentNode(s, i, ++incarnation[i], k, nodes.validation_scale);
      agent_ep[i]->poll(agent_h[i], no_wait);
      if (schedule.down(i, k)) return;
      if (!agents[i].ready(k)) {
        stalled(k, "agent " + std::to_string(i + 1), agents[i].waiting_for(k));
      }
      output[i] = &agents[i].step(k);
    });
    for (int i = 0; i < n; ++i) {
      if (output[i] == nullptr) continue;
      agent_ep[i]->publish(output[i]->estimate);
      agent_ep[i]->publish(output[i]->command);
    }
    rec_ep.poll(rec_h, no_wait);
    world_ep.poll(world_h, no_wait);
    if (k < K) {
      if (!world.ready(k)) stalled(k, "the world", "a command");
      world.end_tick(k);
    }
    report(static_cast<double>(k) / static_cast<double>(K));
  }
  // The last tick's estimates reach their receivers too (counted as received), as they would
  // have at a next tick.
  workers.run(n, [&](int i) { agent_ep[i]->poll(agent_h[i], no_wait); });
  world_ep.publish(world.finish(K + 1));
  world_ep.publish(world.status(kStateDone));
  for (int i = 0; i < n; ++i) agent_ep[i]->publish(agents[i].status(kStateDone));
  if (centralized) est_ep->publish(estimator->status(kStateDone));
  rec_ep.poll(rec_h, no_wait);

  r.summary = recorder.finish();
  r.rows = recorder.take_rows();
  r.trajectory = recorder.take_trajectory();
  r.ticks = static_cast<std::uint64_t>(K + 1);
  r.messages = bus.published();
  return r;
}

SimResult simulate_continuous(const Scenario& s, const SimProgress& progress,
                              const SimOptions& options) {
  const std::int64_t K = num_intervals(s);
  const int n = s.n();
  const int d = s.d;
  const double h = 1.0 / s.rate_hz;
  const bool centralized = s.observer == ObserverKind::kCentralized;
  Progress report(progress);

  Nodes nodes(s, K);
  WorldNode& world = nodes.world;
  std::vector<AgentNode>& agents = nodes.agents;
  std::optional<CentralEstimator>& estimator = nodes.estimator;
  Recorder& recorder = nodes.recorder;

  // Global state: world | agent 0 | ... | agent n-1 | central observer.
  std::vector<int> offset(n + 2);
  offset[0] = 0;
  int size = world.state_size();
  for (int i = 0; i < n; ++i) {
    offset[i + 1] = size;
    size += agents[i].state_size();
  }
  offset[n + 1] = size;
  if (centralized) size += estimator->state_size();
  Vec y(size);
  world.pack(y.segment(0, world.state_size()));
  for (int i = 0; i < n; ++i) agents[i].pack(y.segment(offset[i + 1], agents[i].state_size()));
  if (centralized) estimator->pack(y.segment(offset[n + 1], estimator->state_size()));

  std::int64_t noise_tick = 0;  // bearing noise of the current output interval, held over it
  Vec p, v, u(d * n);
  std::vector<SensingMsg> sensing(n);
  std::vector<EstimateMsg> snaps(n);
  std::vector<EstimateMsg> central;
  std::vector<StateSample> states;

  // Evaluates truth, instantaneous sensing and every node's snapshot at (t, y).
  auto evaluate = [&](double t, const Vec& yy) {
    world.truth_at(t, yy.segment(0, world.state_size()), p, v);
    for (int i = 0; i < n; ++i) sensing[i] = world.sense_at(i, t, p, noise_tick);
    if (centralized)
      central = estimator->snapshot(t, yy.segment(offset[n + 1], estimator->state_size()));
    for (int i = 0; i < n; ++i) {
      snaps[i] = agents[i].snapshot(t, yy.segment(offset[i + 1], agents[i].state_size()),
                                    centralized ? &central[i] : nullptr);
      u.segment(d * i, d) = Eigen::Map<const Vec>(snaps[i].u.data(), d);
    }
  };
  const OdeFunction f = [&](double t, const Vec& yy, Vec& dy) {
    evaluate(t, yy);
    dy.setZero(yy.size());
    world.derivative(yy.segment(0, world.state_size()), u, dy.segment(0, world.state_size()));
    for (int i = 0; i < n; ++i) {
      const int len = agents[i].state_size();
      agents[i].derivative(t, yy.segment(offset[i + 1], len), sensing[i], snaps,
                           dy.segment(offset[i + 1], len));
    }
    if (centralized) {
      const int len = estimator->state_size();
      estimator->derivative(t, yy.segment(offset[n + 1], len), sensing, u,
                            dy.segment(offset[n + 1], len));
    }
  };
  auto record = [&](std::int64_t k, double t) {
    evaluate(t, y);
    Vec p_star, v_star, u_star, p_hat(d * n), v_hat(d * n);
    world.desired_at(t, p_star, v_star, u_star);
    for (int i = 0; i < n; ++i) {
      const EstimateMsg& e = centralized ? central[i] : snaps[i];
      p_hat.segment(d * i, d) = Eigen::Map<const Vec>(e.p_hat.data(), d);
      v_hat.segment(d * i, d) = Eigen::Map<const Vec>(e.v_hat.data(), d);
    }
    recorder.add(k, t, p, v, p_star, v_star, p_hat, v_hat);
    if (options.keep_states) states.push_back({t, p, v, p_hat, v_hat});
  };

  IntegratorOptions opt;
  opt.max_step = h;
  IntegratorStats stats;
  double step = 0.0;
  for (std::int64_t k = 0; k <= K; ++k) {
    const double t = static_cast<double>(k) * h;
    noise_tick = k;
    record(k, t);
    if (k < K) integrate_dopri5(f, t, static_cast<double>(k + 1) * h, y, step, opt, &stats);
    report(static_cast<double>(k) / static_cast<double>(K));
  }

  SimResult r;
  r.summary = recorder.finish();
  r.rows = recorder.take_rows();
  r.trajectory = recorder.take_trajectory();
  r.integrator = stats;
  r.states = std::move(states);
  r.ticks = static_cast<std::uint64_t>(K + 1);
  return r;
}

}  // namespace bpe

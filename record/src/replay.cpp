#include "bpe/record/replay.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/central_estimator.hpp"
#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/in_memory_bus.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/scenario/yaml_reader.hpp"

namespace bpe::record {
namespace {

/// bpe::yaml::set_dotted, its errors said to be --set's.
void set_dotted(YAML::Node& root, const std::string& key, const YAML::Node& value) {
  try {
    yaml::set_dotted(root, key, value);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--set: ") + e.what());
  }
}

Scenario replay_scenario(const BagReader& bag, const ReplayOptions& o) {
  const std::string yaml = bag.meta("scenario_yaml");
  if (yaml.empty()) throw BagError(bag.path() + ": the recording has no scenario (metadata)");
  const std::string where = bag.path() + "#scenario";
  Scenario recorded = parse_scenario(yaml, where);
  if (o.observer.empty() && o.set.empty()) {
    recorded.time_model = TimeModel::kSampled;
    return recorded;
  }
  YAML::Node root = YAML::Load(yaml);
  if (!o.observer.empty()) set_dotted(root, "observer.kind", YAML::Node(o.observer));
  for (const auto& [key, value] : o.set) set_dotted(root, key, YAML::Load(value));
  std::ostringstream os;
  os << root;
  Scenario s = parse_scenario(os.str(), where + " with --set");
  s.time_model = TimeModel::kSampled;
  auto fixed = [&](bool same, const std::string& what) {
    if (!same) {
      throw std::invalid_argument("--set changes " + what +
                                  ", which the recording fixes (replay evaluates the observers "
                                  "on the recorded motion)");
    }
  };
  fixed(s.n() == recorded.n() && s.d == recorded.d, "the agents or the dimension");
  fixed(s.rate_hz == recorded.rate_hz, "the rate");
  fixed(s.duration == recorded.duration, "the duration");
  fixed(s.leader == recorded.leader, "the leader");
  return s;
}

}  // namespace

ReplayResult replay(const BagReader& bag, const ReplayOptions& options) {
  ReplayResult out;
  out.scenario = replay_scenario(bag, options);
  const Scenario& s = out.scenario;
  out.mode = bag.meta("mode");
  const bool realtime = out.mode == "realtime";
  const std::int64_t K = num_intervals(s);
  const int n = s.n();
  const bool centralized = s.observer == ObserverKind::kCentralized;

  // The world's samples, by tick (the first of each (agent, tick): a duplicate the network
  // repeated changes nothing).
  std::vector<std::vector<std::optional<SensingMsg>>> sensing(
      static_cast<std::size_t>(K + 1), std::vector<std::optional<SensingMsg>>(n));
  std::vector<std::optional<TruthMsg>> truth(static_cast<std::size_t>(K + 1));
  // The inputs the vehicles applied: each agent's recorded command of each tick.
  std::vector<std::vector<std::optional<std::vector<double>>>> command(
      static_cast<std::size_t>(K + 1), std::vector<std::optional<std::vector<double>>>(n));
  for (const BagRow& r : bag.rows({0, 2, 3})) {
    if (r.topic == 2 && r.sender && r.agent && *r.sender == *r.agent && *r.agent >= 0 &&
        *r.agent < n && r.tick && *r.tick >= 0 && *r.tick <= K) {
      auto& slot = command[static_cast<std::size_t>(*r.tick)][static_cast<std::size_t>(*r.agent)];
      if (slot) continue;
      std::string error;
      std::optional<AnyMsg> m = decode(r.topic, r.data.data(), r.data.size(), &error);
      if (!m) throw BagError(bag.path() + ": sample " + std::to_string(r.id) + ": " + error);
      const Payload& u = std::get<CommandMsg>(*m).u;
      slot.emplace(u.begin(), u.end());
      ++out.commands;
      continue;
    }
    if (!r.sender || *r.sender != kWorldId) continue;
    std::string error;
    std::optional<AnyMsg> m = decode(r.topic, r.data.data(), r.data.size(), &error);
    if (!m) throw BagError(bag.path() + ": sample " + std::to_string(r.id) + ": " + error);
    const std::int64_t k = tick_of(*m);
    if (k < 0 || k > K) continue;
    if (auto* sm = std::get_if<SensingMsg>(&*m)) {
      if (sm->agent < 0 || sm->agent >= n) continue;
      auto& slot = sensing[static_cast<std::size_t>(k)][static_cast<std::size_t>(sm->agent)];
      if (!slot) {
        slot = std::move(*sm);
        ++out.sensing;
      }
    } else if (auto* tm = std::get_if<TruthMsg>(&*m)) {
      auto& slot = truth[static_cast<std::size_t>(k)];
      if (!slot) {
        slot = std::move(*tm);
        ++out.truth;
      }
    }
  }
  if (out.truth == 0) throw BagError(bag.path() + ": the recording holds no truth of the world");

  // The nodes and their subscriptions, as in the simulator (runtime/src/simulator.cpp).
  InMemoryBus bus;
  auto only = [](bool sens, bool est) {
    Subscription sub;
    sub.sensing = sens;
    sub.estimate = est;
    sub.command = sub.truth = sub.clock = sub.status = false;
    return sub;
  };
  InMemoryBus::Endpoint& world_ep = bus.endpoint(only(false, false));
  std::vector<InMemoryBus::Endpoint*> agent_ep;
  for (int i = 0; i < n; ++i) {
    Subscription sub = only(true, true);
    sub.sensing_of = {i};
    sub.estimates_about = s.graph.neighbors(i);
    sub.estimates_about.push_back(i);
    agent_ep.push_back(&bus.endpoint(sub));
  }
  InMemoryBus::Endpoint* est_ep = centralized ? &bus.endpoint(only(true, true)) : nullptr;
  Subscription rec_sub = only(false, true);
  rec_sub.truth = true;
  InMemoryBus::Endpoint& rec_ep = bus.endpoint(rec_sub);

  std::vector<AgentNode> agents;
  agents.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) agents.emplace_back(s, i);
  std::optional<CentralEstimator> estimator;
  if (centralized) estimator.emplace(s);
  Recorder recorder(s);
  recorder.reserve(static_cast<std::size_t>(K + 1));

  std::vector<BusHandlers> agent_h(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    agent_h[i].on_sensing = [&, i](const SensingMsg& m) { agents[i].on_sensing(m); };
    agent_h[i].on_estimate = [&, i](const EstimateMsg& m) { agents[i].on_estimate(m); };
  }
  BusHandlers est_h;
  if (centralized) {
    est_h.on_sensing = [&](const SensingMsg& m) { estimator->on_sensing(m); };
    est_h.on_estimate = [&](const EstimateMsg& m) { estimator->on_estimate(m); };
  }
  BusHandlers rec_h;
  rec_h.on_truth = [&](const TruthMsg& m) { recorder.on_truth(m); };
  rec_h.on_estimate = [&](const EstimateMsg& m) { recorder.on_estimate(m); };
  const std::chrono::milliseconds no_wait{0};

  const NetworkEmulator schedule(s);
  std::vector<std::uint32_t> incarnation(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<std::int64_t>> restarts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) restarts[i] = schedule.restarts(i);
  auto restarts_at = [&](int i, std::int64_t k) {
    return std::find(restarts[i].begin(), restarts[i].end(), k) != restarts[i].end();
  };
  auto stalled = [&](std::int64_t k, const std::string& who, const std::string& what) {
    throw RunDiverged("replay, tick " + std::to_string(k) + ": " + who + " cannot run" +
                      (what.empty() ? "" : ", it waits for " + what) +
                      " (a lockstep recording misses it, or the replayed observer diverged)");
  };
  const double h = 1.0 / s.rate_hz;
  std::vector<const std::vector<double>*> held(static_cast<std::size_t>(n), nullptr);

  for (std::int64_t k = 0; k <= K; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (truth[kk]) world_ep.publish(*truth[kk]);
    for (int i = 0; i < n; ++i) {
      if (sensing[kk][i]) {
        world_ep.publish(*sensing[kk][i]);
      } else if (!schedule.down(i, k)) {
        ++out.missing_sensing;
      }
    }
    const double now = static_cast<double>(k) * h;
    if (centralized) {
      if (restarts_at(s.leader, k)) estimator.emplace(s, incarnation[s.leader] + 1, k);
      est_ep->poll(est_h, no_wait);
      if (!schedule.down(s.leader, k)) {
        if (!realtime && !estimator->ready(k)) stalled(k, "the estimator", "");
        for (const EstimateMsg& m :
             realtime ? estimator->step_realtime(k, now) : estimator->step(k))
          est_ep->publish(m);
      }
    }
    for (int i = 0; i < n; ++i) {
      if (restarts_at(i, k)) agents[i] = AgentNode(s, i, ++incarnation[i], k);
      agent_ep[i]->poll(agent_h[i], no_wait);
      if (schedule.down(i, k)) continue;
      if (!realtime && !agents[i].ready(k))
        stalled(k, "agent " + std::to_string(i + 1), agents[i].waiting_for(k));
      // The input the world applied over [t_k, t_k+1): the agent's command of tick k; in real
      // time, for a tick the agent skipped, its newest one (the world holds it).
      if (command[kk][i]) {
        held[i] = &*command[kk][i];
      } else if (!realtime) {
        held[i] = nullptr;
      }
      if (held[i] != nullptr) agents[i].hold_input(*held[i]);
      const AgentOutput& o = realtime ? agents[i].step_realtime(k, now) : agents[i].step(k);
      agent_ep[i]->publish(o.estimate);
    }
    rec_ep.poll(rec_h, no_wait);
  }
  rec_ep.poll(rec_h, no_wait);
  out.result.summary = recorder.finish();
  out.result.rows = recorder.take_rows();
  out.result.ticks = static_cast<std::uint64_t>(K + 1);
  out.result.messages = bus.published();
  if (!s.faults.empty()) {
    const SimResult reference = simulate(without_faults(s));
    out.result.summary.faults =
        fault_window_metrics(s, out.result.rows, &reference.rows, out.result.summary.events);
  }
  return out;
}

}  // namespace bpe::record

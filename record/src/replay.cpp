#include "bpe/record/replay.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/central_estimator.hpp"
#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/in_memory_bus.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/validation.hpp"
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

/// What the recording fixes, by tick: the world's samples (the first of each (agent, tick): a
/// duplicate the network repeated changes nothing) and the inputs the vehicles applied.
struct Recorded {
  std::vector<std::vector<std::optional<SensingMsg>>> sensing;           ///< [tick][agent]
  std::vector<std::optional<TruthMsg>> truth;                            ///< [tick]
  std::vector<std::vector<std::optional<std::vector<double>>>> command;  ///< [tick][agent]
};

/// One tick a node (an agent, or the centralized estimator) ran in a real-time run: at which
/// run clock, and the newest sample of each of its links it had received by then.
struct NodeTick {
  std::int64_t tick = 0;
  double ran_at = 0.0;
  std::uint32_t incarnation = 0;
  std::vector<std::int64_t> from;     ///< per sender of the replayed node (Node::senders)
  std::vector<std::int64_t> sensing;  ///< per sensed agent (Node::sensed): delivery tick
};

/// The recording has no usable timing for the replayed nodes: why (said once, then the link
/// model replays).
struct NoTiming {
  std::string why;
};

std::string node_name(int node, int n) {
  return node == n ? std::string("the estimator") : "agent " + std::to_string(node + 1);
}

/// The timing of every replayed node (agents 0..n-1, the estimator n when centralized), from the
/// recorded estimates' `heard` and `ran_at`, for the replayed scenario's links.
std::vector<std::vector<NodeTick>> recorded_timing(const BagReader& bag, const Scenario& s,
                                                   bool centralized,
                                                   const std::vector<std::vector<int>>& senders,
                                                   const std::vector<std::vector<int>>& sensed) {
  const int n = s.n();
  const std::int64_t K = num_intervals(s);
  const int nodes = n + (centralized ? 1 : 0);
  std::vector<std::map<std::int64_t, NodeTick>> by_tick(static_cast<std::size_t>(nodes));
  std::vector<std::uint64_t> reported(static_cast<std::size_t>(nodes), 0);
  std::vector<std::uint64_t> silent(static_cast<std::size_t>(nodes), 0);
  auto index_of = [](const std::vector<int>& v, int x) {
    const auto it = std::find(v.begin(), v.end(), x);
    return it == v.end() ? -1 : static_cast<int>(it - v.begin());
  };
  for (const BagRow& r : bag.rows({1})) {
    if (!r.sender || !r.agent || !r.tick || *r.agent < 0 || *r.agent >= n) continue;
    const bool from_estimator = *r.sender == kEstimatorId;
    if (!from_estimator && *r.sender != *r.agent) continue;
    if (from_estimator && !centralized) continue;
    if (*r.tick < 0 || *r.tick > K) continue;
    const int node = from_estimator ? n : *r.agent;
    std::string error;
    std::optional<AnyMsg> m = decode(r.topic, r.data.data(), r.data.size(), &error);
    if (!m) throw BagError(bag.path() + ": sample " + std::to_string(r.id) + ": " + error);
    const EstimateMsg& e = std::get<EstimateMsg>(*m);
    // Bounded and finite like at a receiver's boundary (validation.cpp): a recording is input.
    bool ok = !e.heard.empty() && e.heard.size() <= kMaxHeard && std::isfinite(e.ran_at);
    for (std::size_t q = 0; ok && q < e.heard.size(); ++q) {
      ok = e.heard[q].tick >= -1 && e.heard[q].tick <= K + 1 &&
           (q == 0 || e.heard[q].sender > e.heard[q - 1].sender);
    }
    if (!ok) {
      ++silent[static_cast<std::size_t>(node)];
      continue;
    }
    ++reported[static_cast<std::size_t>(node)];
    auto [it, fresh] = by_tick[static_cast<std::size_t>(node)].try_emplace(e.tick);
    NodeTick& t = it->second;
    if (fresh) {
      t.tick = e.tick;
      t.ran_at = e.ran_at;
      t.incarnation = e.header.incarnation;
      t.from.assign(senders[static_cast<std::size_t>(node)].size(), -2);  // -2: not reported
      t.sensing.assign(sensed[static_cast<std::size_t>(node)].size(), -2);
    } else if (t.incarnation != e.header.incarnation) {
      continue;  // another incarnation's message of the same tick: the first one's timing
    }
    for (const Heard& h : e.heard) {
      if (h.sender == kWorldId) {
        // An agent's own sensing; the estimator's message about agent a: a's sensing.
        const int q = index_of(sensed[static_cast<std::size_t>(node)], e.agent);
        if (q >= 0) t.sensing[static_cast<std::size_t>(q)] = h.tick;
        continue;
      }
      const int from = h.sender == kEstimatorId ? n : h.sender;
      if (from < 0 || from > n) continue;
      const int q = index_of(senders[static_cast<std::size_t>(node)], from);
      if (q >= 0) t.from[static_cast<std::size_t>(q)] = h.tick;
    }
  }
  if (centralized && reported[static_cast<std::size_t>(n)] == 0 &&
      silent[static_cast<std::size_t>(n)] == 0) {
    throw NoTiming{"the run had no centralized estimator, whose links' timing the replay needs"};
  }
  std::vector<std::vector<NodeTick>> out(static_cast<std::size_t>(nodes));
  for (int node = 0; node < nodes; ++node) {
    const auto u = static_cast<std::size_t>(node);
    if (reported[u] == 0 && silent[u] == 0) {
      throw NoTiming{node_name(node, n) + " has no estimate in the recording"};
    }
    if (reported[u] == 0) throw NoTiming{node_name(node, n) + "'s estimates carry no timing"};
    if (silent[u] > 0) {
      throw NoTiming{std::to_string(silent[u]) + " of " + node_name(node, n) +
                     "'s estimates carry no timing"};
    }
    std::vector<std::int64_t> from_prev(senders[u].size(), -1), sensing_prev(sensed[u].size(), -1);
    for (auto& [tick, t] : by_tick[u]) {
      // The estimator's timing comes in one message per agent: one the recorder missed leaves
      // that agent's links as they were (nothing newer assumed).
      for (std::size_t q = 0; q < t.from.size(); ++q) {
        if (t.from[q] == -2) {
          if (node < n) {
            throw NoTiming{node_name(node, n) + "'s estimates carry no timing of its link from " +
                           node_name(senders[u][q], n) + " (recorded with another observer?)"};
          }
          t.from[q] = from_prev[q];
        }
        from_prev[q] = t.from[q];
      }
      for (std::size_t q = 0; q < t.sensing.size(); ++q) {
        if (t.sensing[q] == -2) t.sensing[q] = sensing_prev[q];
        sensing_prev[q] = t.sensing[q];
      }
      out[u].push_back(std::move(t));
    }
  }
  return out;
}

/// Real time with the run's timing: each node runs the ticks its vehicle ran, at the run clock
/// it ran them, after it has been fed what it had received by then in the run: the recorded
/// sensing up to the newest delivery tick it had, and the replayed senders' estimates up to the
/// newest stamp it had of each (samples of one writer arrive in order). The nodes run in any
/// order that respects those dependencies (the run's causal order); the result does not depend
/// on which.
void replay_timed(const Scenario& s, const Recorded& rec, std::vector<std::vector<NodeTick>> timing,
                  const std::vector<std::vector<int>>& senders,
                  const std::vector<std::vector<int>>& sensed, ReplayResult& out) {
  const int n = s.n();
  const std::int64_t K = num_intervals(s);
  const bool centralized = s.observer == ObserverKind::kCentralized;
  const int nodes = n + (centralized ? 1 : 0);
  const double scale = scenario_scale(s);

  struct Node {
    std::vector<NodeTick> ticks;
    std::size_t next = 0;
    std::vector<std::int64_t> fed, fed_sensing;
    std::uint32_t incarnation = 0;
    std::uint32_t replayed_incarnation = 0;
    bool started = false;
    /// What it published, by tick (agents: its estimate; the estimator: one per agent).
    std::deque<std::pair<std::int64_t, std::vector<EstimateMsg>>> published;
    /// The tick it runs next; past the end when it has run them all.
    std::int64_t next_tick() const {
      return next < ticks.size() ? ticks[next].tick : std::numeric_limits<std::int64_t>::max();
    }
  };
  std::vector<Node> node(static_cast<std::size_t>(nodes));
  for (int r = 0; r < nodes; ++r) {
    Node& x = node[static_cast<std::size_t>(r)];
    x.ticks = std::move(timing[static_cast<std::size_t>(r)]);
    x.fed.assign(senders[static_cast<std::size_t>(r)].size(), -1);
    x.fed_sensing.assign(sensed[static_cast<std::size_t>(r)].size(), -1);
    out.node_ticks += x.ticks.size();
    if (!x.ticks.empty() && x.ticks.front().tick > out.first_tick) {
      out.first_tick = x.ticks.front().tick;
      out.first_late = node_name(r, n);
    }
  }
  // Who reads whom: per sender node, its (receiver node, link index) pairs.
  std::vector<std::vector<std::pair<int, std::size_t>>> readers(static_cast<std::size_t>(nodes));
  for (int r = 0; r < nodes; ++r) {
    const auto& from = senders[static_cast<std::size_t>(r)];
    for (std::size_t q = 0; q < from.size(); ++q) {
      readers[static_cast<std::size_t>(from[q])].emplace_back(r, q);
    }
  }

  std::vector<AgentNode> agents;
  agents.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) agents.emplace_back(s, i, 0, 0, scale);
  std::optional<CentralEstimator> estimator;
  if (centralized) estimator.emplace(s);
  Recorder recorder(s);
  recorder.reserve(static_cast<std::size_t>(K + 1));
  std::vector<const std::vector<double>*> held(static_cast<std::size_t>(n), nullptr);
  std::vector<const SensingMsg*> feed;

  // Node j has run every tick of its up to `s`.
  auto done_through = [&](int j, std::int64_t s_tick) {
    return node[static_cast<std::size_t>(j)].next_tick() > s_tick;
  };
  auto published_at = [&](const Node& x, std::int64_t k) -> const std::vector<EstimateMsg>* {
    const auto it = std::partition_point(x.published.begin(), x.published.end(),
                                         [&](const auto& e) { return e.first < k; });
    return it != x.published.end() && it->first == k ? &it->second : nullptr;
  };
  auto ready = [&](int r) {
    const Node& x = node[static_cast<std::size_t>(r)];
    const NodeTick& t = x.ticks[x.next];
    const auto& from = senders[static_cast<std::size_t>(r)];
    for (std::size_t q = 0; q < from.size(); ++q) {
      if (t.from[q] > x.fed[q] && !done_through(from[q], t.from[q])) return false;
    }
    return true;
  };
  // Feeds node r what it had received by its next tick, then runs that tick.
  auto run = [&](int r) {
    Node& x = node[static_cast<std::size_t>(r)];
    const NodeTick& t = x.ticks[x.next++];
    const std::int64_t k = t.tick;
    if (!x.started || t.incarnation != x.incarnation) {
      if (x.started) {
        // The vehicle's process restarted (a new incarnation): a fresh node from this tick,
        // which takes nothing stamped before it (sent to the process that died).
        ++x.replayed_incarnation;
        if (r < n) {
          agents[static_cast<std::size_t>(r)] = AgentNode(s, r, x.replayed_incarnation, k, scale);
        } else {
          estimator.emplace(s, x.replayed_incarnation, k);
        }
        for (auto& f : x.fed) f = std::max(f, k - 1);
        for (auto& f : x.fed_sensing) f = std::max(f, k - 1);
      }
      x.started = true;
      x.incarnation = t.incarnation;
    }
    // The world's sensing in the order it was sent (one writer: a receiver takes it in seq
    // order, and its validator refuses a seq lower than the last).
    const auto& sens = sensed[static_cast<std::size_t>(r)];
    feed.clear();
    for (std::size_t q = 0; q < sens.size(); ++q) {
      const int a = sens[q];
      for (std::int64_t d = x.fed_sensing[q] + 1; d <= std::min(t.sensing[q], K); ++d) {
        const auto& m = rec.sensing[static_cast<std::size_t>(d)][static_cast<std::size_t>(a)];
        if (m) feed.push_back(&*m);
      }
      x.fed_sensing[q] = std::max(x.fed_sensing[q], t.sensing[q]);
    }
    std::sort(feed.begin(), feed.end(), [](const SensingMsg* a, const SensingMsg* b) {
      return std::tie(a->header.incarnation, a->header.seq) <
             std::tie(b->header.incarnation, b->header.seq);
    });
    for (const SensingMsg* m : feed) {
      if (r < n) {
        agents[static_cast<std::size_t>(r)].on_sensing(*m);
      } else {
        estimator->on_sensing(*m);
      }
    }
    const auto& from = senders[static_cast<std::size_t>(r)];
    for (std::size_t q = 0; q < from.size(); ++q) {
      if (t.from[q] <= x.fed[q]) continue;
      const Node& j = node[static_cast<std::size_t>(from[q])];
      bool newest_found = false;
      for (auto it = std::partition_point(j.published.begin(), j.published.end(),
                                          [&](const auto& e) { return e.first <= x.fed[q]; });
           it != j.published.end() && it->first <= t.from[q]; ++it) {
        // The estimator's messages: the one about this agent; an agent's: its own.
        const EstimateMsg& m =
            from[q] == n ? it->second[static_cast<std::size_t>(r)] : it->second.front();
        if (r < n) {
          agents[static_cast<std::size_t>(r)].on_estimate(m);
        } else {
          estimator->on_estimate(m);
        }
        ++out.result.messages;
        newest_found = newest_found || it->first == t.from[q];
      }
      if (!newest_found) ++out.unrecorded;
      x.fed[q] = t.from[q];
    }
    std::vector<EstimateMsg> result;
    if (r < n) {
      const auto& cmd = rec.command[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
      if (cmd) held[static_cast<std::size_t>(r)] = &*cmd;
      AgentNode& a = agents[static_cast<std::size_t>(r)];
      if (held[static_cast<std::size_t>(r)] != nullptr)
        a.hold_input(*held[static_cast<std::size_t>(r)]);
      result.push_back(a.step_realtime(k, t.ran_at).estimate);
    } else {
      result = estimator->step_realtime(k, t.ran_at);
    }
    x.published.emplace_back(k, std::move(result));
  };

  // Rows in tick order once every node is past the tick: a tick a vehicle skipped in the run
  // holds its previous estimate (the one in hand at that tick).
  std::int64_t rows_next = 0;
  auto feed_rows = [&](std::int64_t below) {
    for (; rows_next < below && rows_next <= K; ++rows_next) {
      const std::int64_t k = rows_next;
      if (rec.truth[static_cast<std::size_t>(k)])
        recorder.on_truth(*rec.truth[static_cast<std::size_t>(k)]);
      bool all = true;
      for (int r = 0; r < nodes; ++r) {
        const std::vector<EstimateMsg>* ms = published_at(node[static_cast<std::size_t>(r)], k);
        if (ms == nullptr) {
          if (r == n || !centralized) all = false;
          continue;
        }
        for (const EstimateMsg& m : *ms) recorder.on_estimate(m);
      }
      if (!all) recorder.complete_before(k + 1);
    }
    // What no receiver and no row needs any more.
    for (int j = 0; j < nodes; ++j) {
      Node& x = node[static_cast<std::size_t>(j)];
      std::int64_t keep_from = rows_next;
      for (const auto& [r, q] : readers[static_cast<std::size_t>(j)]) {
        keep_from = std::min(keep_from, node[static_cast<std::size_t>(r)].fed[q] + 1);
      }
      while (!x.published.empty() && x.published.front().first < keep_from) x.published.pop_front();
    }
  };

  for (;;) {
    bool progress = false, left = false;
    for (int r = 0; r < nodes; ++r) {
      Node& x = node[static_cast<std::size_t>(r)];
      while (x.next < x.ticks.size() && ready(r)) {
        run(r);
        progress = true;
      }
      left = left || x.next < x.ticks.size();
    }
    std::int64_t low = K + 1;
    for (const Node& x : node) low = std::min(low, x.next_tick());
    feed_rows(low);
    if (!left) break;
    if (!progress) {
      // A trace of a real run is causal; this one is not (a corrupt or forged recording).
      for (int r = 0; r < nodes; ++r) {
        const Node& x = node[static_cast<std::size_t>(r)];
        if (x.next >= x.ticks.size()) continue;
        throw NoTiming{"the recorded timing is not causal (" + node_name(r, n) + "'s tick " +
                       std::to_string(x.ticks[x.next].tick) +
                       " waits for samples that wait for it)"};
      }
    }
  }
  feed_rows(K + 1);
  out.result.summary = recorder.finish();
  out.result.rows = recorder.take_rows();
}

/// The link model's replay: the nodes exchange their estimates over an in-memory bus under the
/// scenario's link model, every tick in order (lockstep: each node's ready(k) demanded; real
/// time: step_realtime at t_k).
void replay_link_model(const Scenario& s, const Recorded& rec, bool realtime, ReplayResult& out) {
  const std::int64_t K = num_intervals(s);
  const int n = s.n();
  const bool centralized = s.observer == ObserverKind::kCentralized;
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
    if (rec.truth[kk]) world_ep.publish(*rec.truth[kk]);
    for (int i = 0; i < n; ++i) {
      if (rec.sensing[kk][i]) world_ep.publish(*rec.sensing[kk][i]);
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
      if (rec.command[kk][i]) {
        held[i] = &*rec.command[kk][i];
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
  out.result.messages = bus.published();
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

  Recorded rec;
  rec.sensing.assign(static_cast<std::size_t>(K + 1), std::vector<std::optional<SensingMsg>>(n));
  rec.truth.resize(static_cast<std::size_t>(K + 1));
  rec.command.assign(static_cast<std::size_t>(K + 1),
                     std::vector<std::optional<std::vector<double>>>(n));
  for (const BagRow& r : bag.rows({0, 2, 3})) {
    if (r.topic == 2 && r.sender && r.agent && *r.sender == *r.agent && *r.agent >= 0 &&
        *r.agent < n && r.tick && *r.tick >= 0 && *r.tick <= K) {
      auto& slot =
          rec.command[static_cast<std::size_t>(*r.tick)][static_cast<std::size_t>(*r.agent)];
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
      auto& slot = rec.sensing[static_cast<std::size_t>(k)][static_cast<std::size_t>(sm->agent)];
      if (!slot) {
        slot = std::move(*sm);
        ++out.sensing;
      }
    } else if (auto* tm = std::get_if<TruthMsg>(&*m)) {
      auto& slot = rec.truth[static_cast<std::size_t>(k)];
      if (!slot) {
        slot = std::move(*tm);
        ++out.truth;
      }
    }
  }
  if (out.truth == 0) throw BagError(bag.path() + ": the recording holds no truth of the world");
  const NetworkEmulator schedule(s);
  for (std::int64_t k = 0; k <= K; ++k) {
    for (int i = 0; i < n; ++i) {
      if (!rec.sensing[static_cast<std::size_t>(k)][i] && !schedule.down(i, k))
        ++out.missing_sensing;
    }
  }

  out.timing = realtime ? "link model" : "lockstep";
  bool done = false;
  if (realtime && options.link_model) {
    out.fallback = "";
  } else if (realtime) {
    // The replayed nodes' links: a decentralized agent reads its neighbours, a centralized one
    // the estimator (node n), the estimator every agent; each reads its sensing (the estimator
    // every agent's).
    const int nodes = n + (centralized ? 1 : 0);
    std::vector<std::vector<int>> senders(static_cast<std::size_t>(nodes)),
        sensed(static_cast<std::size_t>(nodes));
    for (int i = 0; i < n; ++i) {
      senders[i] = centralized ? std::vector<int>{n} : s.graph.neighbors(i);
      sensed[i] = {i};
    }
    if (centralized) {
      for (int i = 0; i < n; ++i) {
        senders[static_cast<std::size_t>(n)].push_back(i);
        sensed[static_cast<std::size_t>(n)].push_back(i);
      }
    }
    try {
      ReplayResult timed = out;
      replay_timed(s, rec, recorded_timing(bag, s, centralized, senders, sensed), senders, sensed,
                   timed);
      timed.timing = "recorded";
      out = std::move(timed);
      done = true;
    } catch (const NoTiming& e) {
      out.fallback = e.why;
    }
  }
  if (!done) replay_link_model(s, rec, realtime, out);
  out.result.ticks = static_cast<std::uint64_t>(K + 1);
  if (!s.faults.empty()) {
    const SimResult reference = simulate(without_faults(s));
    out.result.summary.faults =
        fault_window_metrics(s, out.result.rows, &reference.rows, out.result.summary.events);
  }
  return out;
}

}  // namespace bpe::record

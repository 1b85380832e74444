// bpe-bench-core: cost of one sample step of the centralized and of the decentralized observer
// for n = 4 .. 256 agents in d = 3, of the whole paper closed-loop run (10 s at 1 kHz) in
// process, of an agent step under 100 ms of neighbour latency for each `delay_compensation`
// mode, and of the formation's BPE level (dense and sparse eigen-solvers) for rings of
// n = 16 .. 1000. Results and the command line are in docs/benchmarks.md.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bpe/core/centralized_observer.hpp"
#include "bpe/core/distributed_observer.hpp"
#include "bpe/core/edge_observer.hpp"
#include "bpe/core/excitation.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/core/graph.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/scenario/scenario.hpp"

namespace {

constexpr int kD = 3;
constexpr double kH = 1e-3;

// A ring of n agents plus a chord every 4 agents, on a helix so that no three are collinear.
struct Formation {
  bpe::Graph graph{2, {{0, 1}}};
  bpe::Vec p;
  std::vector<bool> pe;
};

Formation formation(int n) {
  std::vector<bpe::Edge> edges;
  for (int i = 0; i < n; ++i) edges.push_back({i, (i + 1) % n});
  for (int i = 0; i + 2 < n; i += 4) edges.push_back({i, i + 2});
  if (n == 2) edges.resize(1);
  Formation f;
  f.graph = bpe::Graph(n, edges);
  f.p.resize(kD * n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / n;
    f.p.segment<kD>(kD * i) << 3.0 * std::cos(a), 3.0 * std::sin(a), 0.1 * i;
  }
  for (int k = 0; k < f.graph.num_edges(); ++k) f.pe.push_back(k % 2 == 0);
  return f;
}

// One sample interval of thm:centralize: exact prediction, then the correction with every bearing.
void BM_CentralizedStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Formation f = formation(n);
  const bpe::Vec gbar = bpe::edge_bearings(f.graph, f.p, kD);
  const bpe::Vec u = bpe::Vec::Constant(kD * n, 0.1);
  const bpe::Vec p_leader = f.p.head(kD);
  const std::vector<bool> ok(f.graph.num_edges(), true);
  bpe::CentralizedObserver obs(f.graph, kD, 0, bpe::RiccatiGains{10.0, 1.0, 10.0, 0.01},
                               bpe::Vec::Zero(kD * n), bpe::Vec::Zero(kD * n));
  for (auto _ : state) {
    obs.predict(kH, u);
    obs.correct(gbar, p_leader, kH, ok, true);
    benchmark::DoNotOptimize(obs.x().data());
  }
  state.counters["agents"] = n;
  state.SetItemsProcessed(state.iterations() * n);  // agent-steps per second
}
BENCHMARK(BM_CentralizedStep)
    ->Arg(4)
    ->Arg(16)
    ->Arg(24)
    ->Arg(32)
    ->Arg(40)
    ->Arg(48)
    ->Arg(64)
    ->Arg(128)
    ->Arg(256)
    ->Unit(benchmark::kMicrosecond);

// One sample interval of the decentralized observer for the whole formation: every PE edge
// observer predicts and corrects (lem:estimator_ij), every agent builds its innovation from its
// incident edges and steps its share of eq:dist_observer. The work of all agents; per agent below.
void BM_DecentralizedStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Formation f = formation(n);
  const bpe::Graph& g = f.graph;
  const int m = g.num_edges();
  const bpe::Vec gbar = bpe::edge_bearings(g, f.p, kD);
  std::vector<bpe::EdgeObserver<kD>> edges;
  std::vector<int> edge_slot(m, -1);
  for (int k = 0; k < m; ++k) {
    if (!f.pe[k]) continue;
    edge_slot[k] = static_cast<int>(edges.size());
    edges.emplace_back(kD, bpe::RiccatiGains{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  std::vector<bpe::DistributedObserver<kD>> agents;
  for (int a = 0; a < n; ++a) {
    agents.emplace_back(kD, 10.0, 5.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  std::vector<std::vector<int>> incident(n);
  for (int a = 0; a < n; ++a) incident[a] = g.incident_edges(a);
  std::vector<Eigen::Vector3d> p_hat(n, Eigen::Vector3d::Zero());
  const Eigen::Vector3d u(0.1, 0.0, 0.0), ubar = Eigen::Vector3d::Zero();
  for (auto _ : state) {
    for (int k = 0; k < m; ++k) {
      if (edge_slot[k] < 0) continue;
      edges[edge_slot[k]].predict(kH, ubar);
      edges[edge_slot[k]].correct(gbar.segment<kD>(kD * k), kH);
    }
    for (int a = 0; a < n; ++a) {
      bpe::DistributedObserver<kD>::Innovation inn(kD);
      for (int k : incident[a]) {
        const int j = g.edge(k).i == a ? g.edge(k).j : g.edge(k).i;
        if (edge_slot[k] >= 0) {
          inn.add_edge(Eigen::Matrix3d::Identity(), g.sign(k, a) * edges[edge_slot[k]].pbar(),
                       p_hat[j]);
        } else {
          inn.add_edge(bpe::projection(Eigen::Vector3d(gbar.segment<kD>(kD * k))),
                       Eigen::Vector3d::Zero(), p_hat[j]);
        }
      }
      if (a == 0) inn.add_leader_fix(f.p.head<kD>());
      agents[a].step(kH, inn, u);
    }
    for (int a = 0; a < n; ++a) p_hat[a] = agents[a].p_hat();
    benchmark::DoNotOptimize(p_hat.data());
  }
  state.counters["agents"] = n;
  state.SetItemsProcessed(state.iterations() * n);  // agent-steps per second
}
BENCHMARK(BM_DecentralizedStep)->Arg(4)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);

// The whole sec:sim closed loop (Fig. 4), 10 s at 1 kHz, sampled model over the in-memory bus:
// world, 4 agent nodes with validation and network emulation, recorder. No files written.
void BM_PaperClosedLoop10sAt1kHz(benchmark::State& state) {
  bpe::Scenario s =
      bpe::load_scenario(std::string(BPE_BENCH_SOURCE_DIR) + "/scenarios/paper-closed-loop.yaml");
  s.rate_hz = 1000.0;
  s.duration = 10.0;
  s.time_model = bpe::TimeModel::kSampled;
  std::uint64_t ticks = 0;
  for (auto _ : state) {
    const bpe::SimResult r = bpe::simulate(s);
    ticks = r.ticks;
    benchmark::DoNotOptimize(r.rows.data());
  }
  state.counters["ticks"] = static_cast<double>(ticks);
}
BENCHMARK(BM_PaperClosedLoop10sAt1kHz)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// bpe_level of a moving ring (the analysis that a scenario load runs): n agents on a ring with
// chords to the second neighbour (m = 2n), each turning on its own circle as in `./bpe gen ring`,
// sampled every 0.05 s over 10 s (201 samples), windows of 2.1 s (160 windows).
std::vector<bpe::Vec> moving_ring(int n, bpe::Graph& g) {
  std::vector<bpe::Edge> edges;
  for (int i = 0; i < n; ++i) {
    edges.push_back({i, (i + 1) % n});
    if (n > 4) edges.push_back({i, (i + 2) % n});
  }
  g = bpe::Graph(n, edges);
  const double R = std::max(4.0, 1.2 * n / 3.14159265358979);
  std::vector<bpe::Vec> p(201, bpe::Vec(kD * n));
  for (int s = 0; s < 201; ++s) {
    const double t = 0.05 * s;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * 3.14159265358979 * i / n, w = 3.0 + 0.37 * (i % 7), ph = 0.7 * i;
      const double sgn = i % 2 ? 0.6 : -0.6;
      p[s].segment<kD>(kD * i) << R * std::cos(a) + 0.5 * std::cos(w * t + ph),
          R * std::sin(a) + 0.5 * sgn * std::sin(w * t + ph),
          (i % 2 ? 1.0 : -1.0) + 0.4 * std::sin(w * t + ph);
    }
  }
  return p;
}

template <bool Sparse>
void BM_BpeLevel(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  bpe::Graph g{2, {{0, 1}}};
  const std::vector<bpe::Vec> p = moving_ring(n, g);
  double mu = 0.0;
  for (auto _ : state) {
    mu = Sparse ? bpe::bpe_level_sparse(g, p, kD, 0.05, 2.1)
                : bpe::bpe_level_dense(g, p, kD, 0.05, 2.1);
    benchmark::DoNotOptimize(mu);
  }
  state.counters["mu"] = mu;
}
BENCHMARK_TEMPLATE(BM_BpeLevel, false)->Arg(16)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BpeLevel, true)
    ->Arg(16)
    ->Arg(64)
    ->Arg(128)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);

// The paper closed loop, 10 s at 100 Hz, every neighbour estimate 100 ms late (10 ticks), for
// delay_compensation replay (0), predict (1), none (2). `per_agent_step` is the wall time of the
// whole run divided by the agent steps (ticks x 4): world, bus and recorder included, so the
// difference between the modes is the replay's cost per agent-step.
void BM_PaperClosedLoop100msLatency(benchmark::State& state) {
  bpe::Scenario s =
      bpe::load_scenario(std::string(BPE_BENCH_SOURCE_DIR) + "/scenarios/paper-closed-loop.yaml");
  s.rate_hz = 100.0;
  s.duration = 10.0;
  s.noise_on = false;
  s.time_model = bpe::TimeModel::kSampled;
  s.network.neighbor.latency = 0.1;
  const bpe::DelayCompensation modes[] = {bpe::DelayCompensation::kReplay,
                                          bpe::DelayCompensation::kPredict,
                                          bpe::DelayCompensation::kNone};
  s.delay_compensation = modes[state.range(0)];
  std::uint64_t ticks = 0;
  for (auto _ : state) {
    const bpe::SimResult r = bpe::simulate(s);
    ticks = r.ticks;
    benchmark::DoNotOptimize(r.rows.data());
  }
  state.counters["per_agent_step"] = benchmark::Counter(
      static_cast<double>(ticks) * s.n(),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperClosedLoop100msLatency)
    ->ArgName("mode")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();

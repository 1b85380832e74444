// Late neighbour data (observer.delay_compensation, docs/math.md "Late neighbour data"):
//  - ReplayHistory, the replay mechanism shared by the edge histories, the distributed observer
//    and the central estimator: a ring of the last ticks, late samples marked at their tick, the
//    marked ticks handed back oldest first;
//  - replay in an agent: a neighbour's sample stamped s is applied at tick s, so once every
//    sample of a neighbour is in, the agent's estimate no longer depends on how late they came
//    (predict and none do depend on it);
//  - on the paper's runs, 100 ms of neighbour latency costs far less with replay than with the
//    prediction alone (the figures against the targets: bpe-bench-fidelity).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/world_node.hpp"
#include "replay_history.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

TEST(ReplayHistory, KeepsTheLastTicksInARingAndFindsThemByTick) {
  detail::ReplayHistory<int> h(3);
  EXPECT_TRUE(h.enabled());
  for (std::int64_t k = 10; k < 16; ++k) {
    h.push(k) = static_cast<int>(k * 10);
    h.trim();
  }
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h.oldest_tick(), 13);
  EXPECT_EQ(h.newest_tick(), 15);
  EXPECT_EQ(h.at(h.find(14)), 140);
  EXPECT_EQ(h.find(12), h.size()) << "dropped";
  EXPECT_EQ(h.find(16), h.size()) << "not yet";
  EXPECT_FALSE(detail::ReplayHistory<int>(0).enabled());
}

TEST(ReplayHistory, ReplaysFromTheOldestMarkedTickInOrderThenIsClean) {
  detail::ReplayHistory<int> h(5);
  for (std::int64_t k : {1, 2, 4, 7}) h.push(k) = 0;  // ticks skipped (real time)
  EXPECT_FALSE(h.dirty());
  h.mark(4);
  h.mark(3);  // a skipped tick: from the first kept tick after it
  h.mark(7);
  EXPECT_EQ(h.dirty_from(), 4);
  std::vector<std::int64_t> seen;
  std::vector<bool> first;
  h.replay([&](std::int64_t k, int& e, bool f) {
    seen.push_back(k);
    first.push_back(f);
    e = 1;
  });
  EXPECT_EQ(seen, (std::vector<std::int64_t>{4, 7}));
  EXPECT_EQ(first, (std::vector<bool>{true, false}));
  EXPECT_FALSE(h.dirty());
  h.replay([&](std::int64_t, int&, bool) { ADD_FAILURE() << "clean: nothing to replay"; });
  h.mark(0);  // older than the history: from its oldest tick
  EXPECT_EQ(h.dirty_from(), 1);
}

TEST(ReplayHistory, TheOldestTickStillTakesALateSampleInTheTickThatPushesANewOne) {
  detail::ReplayHistory<int> h(2);
  h.push(1) = 1;
  h.push(2) = 2;
  h.push(3) = 3;  // depth + 1 kept until trim()
  EXPECT_EQ(h.find(1), 0u);
  h.trim();
  EXPECT_EQ(h.find(1), h.size());
  EXPECT_EQ(h.size(), 2u);
}

// Agent 2 of paper-decentralized (prescribed motion: its input does not depend on its estimate)
// with synthetic neighbours 1 and 3 that send the estimates of a smooth made-up motion up to
// stamp kLast and then fall silent, every sample `lag_ticks` late. Returns the agent's p^ at
// every tick (real-time steps at t_k).
constexpr int kSelf = 1;
constexpr std::int64_t kLast = 120;
constexpr std::int64_t kTicks = 160;

EstimateMsg made_up_estimate(const Scenario& s, int j, std::int64_t tick) {
  const double t = static_cast<double>(tick) / s.rate_hz;
  EstimateMsg m;
  m.header = {j, 0, static_cast<std::uint64_t>(tick)};
  m.agent = j;
  m.tick = tick;
  m.t = t;
  m.p_hat = {1.0 * j + std::sin(2.0 * t), 0.5 * std::cos(t), 0.2 * t};
  m.v_hat = {2.0 * std::cos(2.0 * t), -0.5 * std::sin(t), 0.2};
  m.u = {-4.0 * std::sin(2.0 * t), -0.5 * std::cos(t), 0.0};
  return m;
}

std::vector<Vec> run_with_lag(Scenario s, DelayCompensation mode, double latency,
                              std::vector<EstimateMsg>* published = nullptr) {
  s.noise_on = false;
  s.delay_compensation = mode;
  s.network.neighbor = {latency, 0.0, 0.0};
  WorldNode world(s);
  for (int i = 0; i < s.n(); ++i) world.set_live(i, i == kSelf);
  AgentNode agent(s, kSelf);
  std::vector<Vec> p;
  for (std::int64_t k = 0; k < kTicks; ++k) {
    const WorldOutput w = world.begin_tick(k);
    agent.on_sensing(w.sensing[kSelf]);
    // Real-time steps (the neighbours fall silent, which lockstep would wait for): a sample
    // stamped s is handed over once s h + latency <= now.
    const AgentOutput& out = agent.step_realtime(k, static_cast<double>(k) / s.rate_hz + 1e-9);
    p.push_back(Eigen::Map<const Vec>(out.estimate.p_hat.data(), s.d));
    if (published != nullptr) published->push_back(out.estimate);
    // Sent right away; the agent's emulated link holds each until its delivery tick.
    if (k <= kLast) {
      for (int j : {0, 2}) agent.on_estimate(made_up_estimate(s, j, k));
    }
    world.on_command(out.command);
    world.end_tick(k);
  }
  return p;
}

double max_gap_after(const std::vector<Vec>& a, const std::vector<Vec>& b, std::int64_t from) {
  double gap = 0.0;
  for (std::size_t k = static_cast<std::size_t>(from); k < a.size(); ++k) {
    gap = std::max(gap, (a[k] - b[k]).norm());
  }
  return gap;
}

TEST(ReplayInAnAgent, OnceEverySampleIsInTheEstimateNoLongerDependsOnHowLateItCame) {
  const Scenario s = test::shipped_scenario("paper-decentralized");
  // 3 and 8 ticks of latency at 100 Hz; from tick kLast + 9 both runs hold every sample.
  const std::int64_t settled = kLast + 9;
  const double replay = max_gap_after(run_with_lag(s, DelayCompensation::kReplay, 0.03),
                                      run_with_lag(s, DelayCompensation::kReplay, 0.08), settled);
  const double predict = max_gap_after(run_with_lag(s, DelayCompensation::kPredict, 0.03),
                                       run_with_lag(s, DelayCompensation::kPredict, 0.08), settled);
  const double none = max_gap_after(run_with_lag(s, DelayCompensation::kNone, 0.03),
                                    run_with_lag(s, DelayCompensation::kNone, 0.08), settled);
  std::printf(
      "|p^(30 ms) - p^(80 ms)| after the last sample: replay %.3g, predict %.3g, none %.3g\n",
      replay, predict, none);
  EXPECT_LT(replay, 1e-9);
  EXPECT_GT(predict, 1e-4) << "predict uses each sample when it arrives";
  EXPECT_GT(none, 1e-4);
}

// Under neighbour latency every estimate carries the sender's revised estimate of the tick one
// lag before (docs/math.md, "Late neighbour data"): by then every neighbour sample stamped up to
// that tick is in, so the revised estimate of a tick is the same whatever the latency was, and
// differs from the first estimate published for that tick (which predicted what was missing).
TEST(ReplayInAnAgent, TheRevisedEstimateOfATickDoesNotDependOnHowLateItsDataCame) {
  const Scenario s = test::shipped_scenario("paper-decentralized");
  std::vector<EstimateMsg> a, b, on_time;
  run_with_lag(s, DelayCompensation::kReplay, 0.03, &a);
  run_with_lag(s, DelayCompensation::kReplay, 0.08, &b);
  run_with_lag(s, DelayCompensation::kReplay, 0.0, &on_time);
  for (const EstimateMsg& m : on_time) EXPECT_TRUE(m.revised.empty()) << "no extra latency";
  auto revised_of = [](const std::vector<EstimateMsg>& ms, std::int64_t lag, std::int64_t r) {
    const EstimateMsg& m = ms.at(static_cast<std::size_t>(r + lag));
    EXPECT_EQ(m.revised.size(), 1u);
    EXPECT_EQ(m.revised.at(0).tick, r);
    return Eigen::Map<const Vec>(m.revised.at(0).p_hat.data(), 3).eval();
  };
  double gap = 0.0, revision = 0.0;
  for (std::int64_t r = 10; r + 8 < kTicks && r <= kLast; ++r) {
    const Vec pa = revised_of(a, 3, r), pb = revised_of(b, 8, r);
    gap = std::max(gap, (pa - pb).norm());
    revision = std::max(revision, (pb - Eigen::Map<const Vec>(b[r].p_hat.data(), 3)).norm());
  }
  std::printf("revised estimates, 30 ms against 80 ms: %.3g; revised against first: %.3g\n", gap,
              revision);
  EXPECT_LT(gap, 1e-9);
  EXPECT_GT(revision, 1e-5);
}

// Paper runs at 100 Hz, noise off: RMS err_p over [8, 10] s with 100 ms of neighbour latency, as
// a ratio to the run without. The targets (1.5x) are judged by bpe-bench-fidelity; this guard
// holds replay to the figure it measured when it was written, with a margin, and checks that it
// beats the prediction alone.
constexpr double kReplayGuard = 3.6;  // measured 2.54 (decentralized), 2.99 (closed loop)

double rms(Scenario s) {
  s.noise_on = false;
  s.duration = 10.0;
  s.rate_hz = 100.0;
  return test::rms_from(simulate(s).rows, &Row::err_p, 8.0);
}

TEST(ReplayGuard, HundredMillisecondsOfNeighbourLatencyRegressionGuard) {
  for (const char* name : {"paper-decentralized", "paper-closed-loop"}) {
    Scenario s = test::shipped_scenario(name);
    const double base = rms(s);
    s.network.neighbor.latency = 0.1;
    const double replay = rms(s);
    s.delay_compensation = DelayCompensation::kPredict;
    const double predict = rms(s);
    std::printf("%s, 100 ms neighbour latency: replay %.3fx, predict %.3fx of no latency\n", name,
                replay / base, predict / base);
    EXPECT_LT(replay, predict) << name;
    EXPECT_LT(replay / base, kReplayGuard) << name << ": regression guard (target 1.5x)";
  }
}

}  // namespace
}  // namespace bpe

// The lockstep tick protocol (docs/architecture.md): an agent is ready for tick k exactly when
// its sensing of tick k and every neighbour sample the emulator delivers by k (and does not drop)
// are in hand; early samples wait, dropped ones are not waited for. And over a long lossy run the
// delivered fraction and latency of every link match the configured impairment.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/world_node.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

constexpr int kSelf = 1;  // paper-decentralized: neighbours 0 and 2
constexpr std::int64_t kTicks = 300;

// A neighbour's estimate of tick s (contents do not matter for readiness).
EstimateMsg neighbor_estimate(const Scenario& s, int j, std::int64_t tick) {
  EstimateMsg m;
  m.header = {j, 0, static_cast<std::uint64_t>(tick)};
  m.agent = j;
  m.tick = tick;
  m.t = static_cast<double>(tick) / s.rate_hz;
  m.p_hat = {1.0 * j, 0.5, 0.0};
  m.v_hat = {0.0, 0.0, 0.0};
  m.u = {0.0, 0.0, 0.0};
  return m;
}

class LockstepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    s_ = test::shipped_scenario("paper-decentralized");
    s_.network.neighbor = {0.05, 0.02, 0.3};  // 5..7 ticks at 100 Hz, 30% lost
    s_.noise_on = false;
  }
  Scenario s_;
};

// Runs agent kSelf for kTicks with synthetic neighbour estimates. kAsProduced: every sample
// arrives right after it is made (DDS is faster than the emulated link: all early). kJustInTime:
// samples arrive as late as possible, at the tick they are due, each sender's in order.
enum class Arrival { kAsProduced, kJustInTime };

struct LockstepRun {
  std::vector<AgentOutput> outputs;
  StatusMsg status;
  int waited = 0;   // ticks at which the agent had to wait for a due sample
  int dropped = 0;  // due samples dropped by the emulator, never waited for
};

LockstepRun run_agent(const Scenario& s, Arrival arrival) {
  const NetworkEmulator emu(s.network, 1.0 / s.rate_hz, s.seed);
  WorldNode world(s);
  for (int i = 0; i < s.n(); ++i) world.set_live(i, i == kSelf);  // the others are synthetic
  AgentNode agent(s, kSelf);
  LockstepRun run;
  std::map<int, std::int64_t> given = {{0, -1}, {2, -1}};
  for (std::int64_t k = 0; k < kTicks; ++k) {
    const WorldOutput w = world.begin_tick(k);
    EXPECT_FALSE(agent.ready(k)) << "tick " << k << " without its sensing";
    EXPECT_NE(agent.waiting_for(k).find("the sensing of tick " + std::to_string(k)),
              std::string::npos)
        << agent.waiting_for(k);
    agent.on_sensing(w.sensing[kSelf]);
    if (arrival == Arrival::kJustInTime) {
      for (int j : {2, 0}) {  // senders in no particular order
        std::int64_t last_due = given[j];
        bool needed = false;
        for (std::int64_t st = given[j] + 1; st < k; ++st) {
          const LinkDecision dec = emu.neighbor(j, kSelf, st);
          if (dec.delivery_tick > k) continue;
          last_due = st;
          needed = needed || !dec.dropped;
          if (dec.dropped && dec.delivery_tick == k) ++run.dropped;
        }
        if (needed) {
          EXPECT_FALSE(agent.ready(k)) << "tick " << k << ": a sample of " << j << " is due";
          EXPECT_NE(agent.waiting_for(k).find("from agent " + std::to_string(j + 1)),
                    std::string::npos)
              << agent.waiting_for(k);
          ++run.waited;
        }
        // Everything up to the newest due stamp, in order (some of it early, some dropped).
        for (std::int64_t st = given[j] + 1; st <= last_due; ++st) {
          agent.on_estimate(neighbor_estimate(s, j, st));
        }
        given[j] = last_due;
      }
    }
    EXPECT_TRUE(agent.ready(k)) << "tick " << k << " waits for " << agent.waiting_for(k);
    EXPECT_EQ(agent.waiting_for(k), "");
    if (!agent.ready(k)) break;
    run.outputs.push_back(agent.step(k));
    if (arrival == Arrival::kAsProduced) {
      for (int j : {0, 2}) agent.on_estimate(neighbor_estimate(s, j, k));
    }
    world.on_command(run.outputs.back().command);
    world.end_tick(k);
  }
  run.status = agent.status(kStateDone);
  return run;
}

TEST_F(LockstepTest, ReadyExactlyWhenEverythingDueAndNotDroppedIsInHand) {
  const LockstepRun jit = run_agent(s_, Arrival::kJustInTime);
  EXPECT_GT(jit.waited, kTicks / 2);  // the wait condition was exercised
  EXPECT_GT(jit.dropped, 30);         // and so was "dropped: not waited for"
  EXPECT_EQ(jit.status.rejected, 0u);
  for (const LinkStats& l : jit.status.links) {
    if (l.sender == kWorldId) continue;
    // Used exactly at the delivery tick: latency = (delivery - stamp) h, 50 + [0, 20] ms.
    EXPECT_GE(l.latency_p50, 0.05 - 1e-12);
    EXPECT_LE(l.latency_p99, 0.07 + 1e-12);
    EXPECT_NEAR(static_cast<double>(l.dropped) / static_cast<double>(l.received), 0.3, 0.1);
  }
}

TEST_F(LockstepTest, ArrivalTimesDoNotChangeTheResult) {
  // Lockstep over DDS (samples early) and the simulator (samples on time) must agree bit for bit.
  const LockstepRun early = run_agent(s_, Arrival::kAsProduced);
  const LockstepRun jit = run_agent(s_, Arrival::kJustInTime);
  ASSERT_EQ(early.outputs.size(), static_cast<std::size_t>(kTicks));
  ASSERT_EQ(jit.outputs.size(), static_cast<std::size_t>(kTicks));
  for (std::int64_t k = 0; k < kTicks; ++k) {
    EXPECT_EQ(early.outputs[k].estimate.p_hat, jit.outputs[k].estimate.p_hat) << "tick " << k;
    EXPECT_EQ(early.outputs[k].estimate.v_hat, jit.outputs[k].estimate.v_hat) << "tick " << k;
    EXPECT_EQ(early.outputs[k].command.u, jit.outputs[k].command.u) << "tick " << k;
  }
}

TEST_F(LockstepTest, RealTimeStepUsesOnlySamplesArrivedByNow) {
  // Real time: never waits; a sample is used once stamp time + emulated delay <= now.
  const NetworkEmulator emu(s_.network, 1.0 / s_.rate_hz, s_.seed);
  const double h = 1.0 / s_.rate_hz;
  WorldNode world(s_);
  AgentNode agent(s_, kSelf);
  std::uint64_t expected_delivered = 0;
  for (std::int64_t k = 0; k < kTicks; ++k) {
    const WorldOutput w = world.begin_tick(k);
    agent.on_sensing(w.sensing[kSelf]);
    const double now = static_cast<double>(k) * h + 0.5 * h;  // mid-tick wall clock
    agent.step_realtime(k, now);
    for (int j : {0, 2}) {
      agent.on_estimate(neighbor_estimate(s_, j, k));  // sent at once, arrives late (emulated)
      for (std::int64_t st = 0; st <= k; ++st) {
        const LinkDecision dec = emu.neighbor(j, kSelf, st);
        // Arrived during (now_{k-1}, now_k]: counted as delivered at step k (received before).
        if (!dec.dropped && dec.arrival_time <= now && dec.arrival_time > now - h && st < k) {
          ++expected_delivered;
        }
      }
    }
    world.end_tick_realtime(k);
  }
  const StatusMsg st = agent.status(kStateDone);
  EXPECT_EQ(st.delivered, expected_delivered);
  for (const LinkStats& l : st.links) {
    if (l.sender == kWorldId) continue;
    EXPECT_GE(l.latency_p50, 0.05);  // never used before its emulated arrival
    EXPECT_LE(l.latency_p99, 0.07 + h);
  }
}

TEST_F(LockstepTest, LongLossyRunDeliversTheConfiguredFraction) {
  s_.duration = 60.0;
  s_.noise_on = true;
  s_.network.neighbor = {0.03, 0.01, 0.2};
  const SimResult r = simulate_sampled(s_);  // BPE_DEMANDs ready(k) of every node at every tick
  int links = 0;
  for (const NodeStats& n : r.summary.nodes) {
    for (const LinkStats& l : n.last.links) {
      if (l.sender == kWorldId || n.sender >= s_.n()) continue;
      ++links;
      const double kept = static_cast<double>(l.delivered) / static_cast<double>(l.received);
      // 6000 samples: binomial sd 0.005; within a few % of the configured 0.8.
      EXPECT_NEAR(kept, 0.8, 0.03) << "link " << l.sender << " -> " << n.sender;
      // Every sample is delivered or dropped, but for those still in flight at the end.
      EXPECT_LE(l.delivered + l.dropped, l.received);
      EXPECT_LE(l.received - (l.delivered + l.dropped), 4u);  // at most 40 ms of samples
      EXPECT_GE(l.latency_p50, 0.03 - 1e-12);
      EXPECT_LE(l.latency_p99, 0.04 + 1e-12);
      EXPECT_GT(l.aoi_mean, 0.03);  // at least the latency
    }
  }
  EXPECT_EQ(links, 2 * s_.graph.num_edges());
  // Losing 20% of the neighbour data and 30-40 ms of delay still converges (TH-dec).
  EXPECT_LT(r.summary.metrics[0].final, 0.1 * r.summary.metrics[0].initial);
}

// Real time: commands that reach the world after their interval was integrated (repaired
// samples) still move the vehicle as if applied on board: once they are all in, the truth is
// what a world that got them on time holds, and they are counted.
TEST(WorldLateCommands, LateCommandsGiveTheStateOfOnTimeOnes) {
  const Scenario s = test::shipped_scenario("paper-closed-loop");
  WorldNode on_time(s), late(s);
  auto command = [](int agent, std::int64_t k) {
    CommandMsg c;
    c.header = {agent, 1, static_cast<std::uint64_t>(k)};
    c.agent = agent;
    c.tick = k;
    c.u = {0.5 * static_cast<double>(k % 7), -1.0 + 0.1 * static_cast<double>(k), 0.3};
    return c;
  };
  constexpr int kLateAgent = 2;
  constexpr std::int64_t kLateBy = 5, kTicks = 40;
  for (std::int64_t k = 0; k < kTicks; ++k) {
    on_time.begin_tick(k);
    late.begin_tick(k);
    for (int i = 0; i < s.n(); ++i) {
      on_time.on_command(command(i, k));
      if (i != kLateAgent) late.on_command(command(i, k));
    }
    if (k >= kLateBy) late.on_command(command(kLateAgent, k - kLateBy));
    on_time.end_tick_realtime(k);
    late.end_tick_realtime(k);
  }
  for (std::int64_t k = kTicks - kLateBy; k < kTicks; ++k) {
    late.on_command(command(kLateAgent, k));
  }
  const TruthMsg a = on_time.begin_tick(kTicks).truth;
  const TruthMsg b = late.begin_tick(kTicks).truth;
  ASSERT_EQ(a.p.size(), b.p.size());
  for (std::size_t c = 0; c < a.p.size(); ++c) {
    EXPECT_NEAR(a.p[c], b.p[c], 1e-12) << c;
    EXPECT_NEAR(a.v[c], b.v[c], 1e-12) << c;
  }
  EXPECT_EQ(on_time.late_commands(), 0u);
  EXPECT_GT(late.late_commands(), 0u);
}

}  // namespace
}  // namespace bpe

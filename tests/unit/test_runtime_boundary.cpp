// The validator in boundary mode (validation.hpp, docs/architecture.md "Validation"): the tick
// window around the receiver's own tick, the anti-replay window of seq, the seq ceiling that
// keeps a jump under a stolen incarnation within reach of the genuine samples, and the
// incarnation rule (replays under a fresh incarnation, alternating incarnations, lost senders).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "bpe/runtime/simulator.hpp"  // num_intervals
#include "bpe/runtime/validation.hpp"
#include "link_stats.hpp"  // detail::LatencyHistogram (runtime/src)
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

// paper-decentralized: 4 agents, 100 Hz, 10 s (K = 1000).
class BoundaryTest : public ::testing::Test {
 protected:
  Scenario s_ = test::shipped_scenario("paper-decentralized");
  Validator v_{s_, kAnyReceiver};

  void SetUp() override {
    v_.set_boundary(0);
    v_.set_now(0.0);
  }
  EstimateMsg estimate(int sender, std::uint32_t inc, std::uint64_t seq, std::int64_t tick) const {
    EstimateMsg m;
    m.header = {sender, inc, seq};
    m.agent = sender;
    m.tick = tick;
    m.t = static_cast<double>(tick) / s_.rate_hz;
    m.p_hat = {1, 2, 3};
    m.v_hat = {0, 0, 0};
    m.u = {0, 0, 0};
    return m;
  }
  CommandMsg command(int sender, std::uint64_t seq, std::int64_t tick) const {
    CommandMsg m;
    m.header = {sender, 7, seq};
    m.agent = sender;
    m.tick = tick;
    m.u = {0, 0, 0};
    return m;
  }
  ClockMsg clock(std::uint64_t seq, std::int64_t tick, std::int32_t state) const {
    ClockMsg m;
    m.header = {kWorldId, 5, seq};
    m.tick = tick;
    m.t = static_cast<double>(tick) / s_.rate_hz;
    m.state = state;
    return m;
  }
  template <class Msg>
  RejectKind rejected_as(const Msg& m) {
    const CheckResult r = v_.check(m);
    EXPECT_EQ(r.verdict, Verdict::kReject);
    return r.kind;
  }
  /// Agent 0's genuine estimates, incarnation 1, seq = tick = 1..10.
  void genuine_run() {
    for (std::int64_t k = 1; k <= 10; ++k) {
      v_.advance(k);
      ASSERT_EQ(v_.check(estimate(0, 1, static_cast<std::uint64_t>(k), k)).verdict,
                Verdict::kAccept);
    }
  }
};

TEST_F(BoundaryTest, ReplayUnderAFreshIncarnationIsRefused) {
  genuine_run();
  v_.set_now(0.1);  // the genuine sender is alive
  EXPECT_EQ(rejected_as(estimate(0, 2, 0, 5)), RejectKind::kIncarnation);   // a replay
  EXPECT_EQ(rejected_as(estimate(0, 2, 0, 11)), RejectKind::kIncarnation);  // new-looking
  EXPECT_EQ(v_.check(estimate(0, 1, 11, 11)).verdict, Verdict::kAccept);    // genuine goes on
  v_.set_now(1.0);  // silent for more than kSilenceSeconds: a restart may take over
  EXPECT_EQ(rejected_as(estimate(0, 3, 0, 5)), RejectKind::kIncarnation);  // but not old ticks
  v_.advance(12);
  EXPECT_EQ(v_.check(estimate(0, 3, 0, 12)).verdict, Verdict::kAccept);  // the restart
  EXPECT_EQ(v_.rejected(RejectKind::kIncarnation), 3u);
}

TEST_F(BoundaryTest, AlternatingIncarnationsCannotBringAnOldOneBack) {
  genuine_run();
  v_.set_now(1.0);
  v_.advance(11);
  ASSERT_EQ(v_.check(estimate(0, 2, 0, 11)).verdict, Verdict::kAccept);  // restarted as 2
  v_.set_now(2.0);
  // Incarnation 1's samples (replayed or new) never come back, even after a silence.
  EXPECT_EQ(rejected_as(estimate(0, 1, 11, 12)), RejectKind::kIncarnation);
  EXPECT_EQ(rejected_as(estimate(0, 1, 3, 3)), RejectKind::kIncarnation);
  v_.note_lost(0);
  EXPECT_EQ(rejected_as(estimate(0, 1, 12, 12)), RejectKind::kIncarnation);
  // A lost sender's next incarnation is accepted at once (no silence needed).
  EXPECT_EQ(v_.check(estimate(0, 9, 0, 12)).verdict, Verdict::kAccept);
  EXPECT_EQ(rejected_as(estimate(0, 2, 1, 12)), RejectKind::kIncarnation);  // 2 retired now
}

TEST_F(BoundaryTest, AntiReplayWindowAcceptsReorderedSamplesOnce) {
  v_.advance(20);
  for (std::uint64_t q : {3u, 1u, 2u, 6u, 4u, 5u}) {
    EXPECT_EQ(v_.check(estimate(0, 1, q, 20)).verdict, Verdict::kAccept) << q;
  }
  EXPECT_EQ(rejected_as(estimate(0, 1, 4, 20)), RejectKind::kStaleSequence);  // duplicate
  EXPECT_EQ(rejected_as(estimate(0, 1, 6, 20)), RejectKind::kStaleSequence);
  // Far ahead within the ceiling, then the skipped ones, then one out of the window.
  ASSERT_EQ(v_.check(estimate(0, 1, 100, 20)).verdict, Verdict::kAccept);
  EXPECT_EQ(v_.check(estimate(0, 1, 7, 20)).verdict, Verdict::kAccept);
  EXPECT_EQ(rejected_as(estimate(0, 1, 7, 20)), RejectKind::kStaleSequence);
}

TEST_F(BoundaryTest, SeqJumpUnderAStolenIncarnationLeavesTheGenuineSamplesIn) {
  genuine_run();
  // 2^62 and the jump bound are refused; so is anything past what agent 0 can have published
  // by the receiver's tick 10 (one estimate a tick, the lookahead, half the window).
  EXPECT_EQ(rejected_as(estimate(0, 1, std::uint64_t{1} << 62, 10)), RejectKind::kSequenceJump);
  EXPECT_EQ(rejected_as(estimate(0, 1, 10 + v_.max_seq_jump(), 10)), RejectKind::kSequenceJump);
  EXPECT_EQ(rejected_as(estimate(0, 1, 10 + Validator::kSeqWindow, 10)), RejectKind::kSequenceJump);
  // A jump within the ceiling (1 + 63 + 64 = 128 at tick 10) passes, one past it does not; the
  // genuine seq 11.. that follow are still inside the anti-replay window.
  EXPECT_EQ(v_.check(estimate(0, 1, 110, 10)).verdict, Verdict::kAccept);
  EXPECT_EQ(rejected_as(estimate(0, 1, 200, 10)), RejectKind::kSequenceJump);
  for (std::int64_t k = 11; k <= 40; ++k) {
    v_.advance(k);
    EXPECT_EQ(v_.check(estimate(0, 1, static_cast<std::uint64_t>(k), k)).verdict, Verdict::kAccept)
        << k;
  }
}

// A receiver that keeps the whole run (the monitor) takes the truth of a backlog before its
// estimates: its own tick is 300 when the sender's first sample (tick 0) comes. The seq ceiling
// counts from that sample's tick, not from the receiver's, so the genuine samples that follow
// are not taken for a jump.
TEST_F(BoundaryTest, ABacklogFirstSeenBehindTheOwnTickIsNoSeqJump) {
  v_.set_boundary(v_.last_tick());
  v_.advance(300);
  for (std::int64_t k = 0; k <= 300; ++k) {
    ASSERT_EQ(v_.check(estimate(0, 1, static_cast<std::uint64_t>(k), k)).verdict, Verdict::kAccept)
        << k;
  }
}

TEST_F(BoundaryTest, TicksOutsideTheWindowOfTheOwnTick) {
  const std::int64_t K = v_.last_tick();
  // Before the receiver has a tick of its own only the run's range applies.
  EXPECT_EQ(v_.check(command(1, 1, 900)).verdict, Verdict::kAccept);
  v_.advance(100);
  const std::int64_t ahead = 100 + v_.lookahead();
  EXPECT_EQ(v_.check(command(1, 2, ahead)).verdict, Verdict::kAccept);
  EXPECT_EQ(rejected_as(command(1, 3, ahead + 1)), RejectKind::kOutOfWindow);
  EXPECT_EQ(rejected_as(command(1, 4, std::numeric_limits<std::int64_t>::max())),
            RejectKind::kBadTick);
  // Older than the past window: dropped, not rejected (a genuine late sample).
  EXPECT_EQ(v_.check(command(1, 5, 100 - v_.past_window() - 1)).verdict, Verdict::kIgnore);
  EXPECT_EQ(v_.too_old(), 1u);
  // A forged "finished" clock far before the end; the genuine one at the end.
  EXPECT_EQ(v_.check(clock(1, 100, kClockRunning)).verdict, Verdict::kAccept);
  EXPECT_EQ(rejected_as(clock(2, K + 1, kClockFinished)), RejectKind::kOutOfWindow);
  v_.advance(K);
  EXPECT_EQ(v_.check(clock(3, K + 1, kClockFinished)).verdict, Verdict::kAccept);
}

// A forged finish sent before the run starts (the receiver has no tick of its own yet) ends
// nothing: before, it was accepted, and under load it reached the agents and the monitor before
// their first tick (every vehicle stopped, the world declared them dead: 0 rows).
TEST_F(BoundaryTest, AFinishBeforeTheReceiversFirstTickIsRejected) {
  const std::int64_t K = v_.last_tick();
  ASSERT_LT(v_.own_tick(), 0);
  EXPECT_EQ(rejected_as(clock(1, K + 1, kClockFinished)), RejectKind::kOutOfWindow);
  v_.advance(0);
  EXPECT_EQ(rejected_as(clock(2, K + 1, kClockFinished)), RejectKind::kOutOfWindow);
  EXPECT_EQ(v_.check(clock(3, 0, kClockRunning)).verdict, Verdict::kAccept);
  v_.advance(K + 1 - Validator::kFinishSlack);
  EXPECT_EQ(v_.check(clock(4, K + 1, kClockFinished)).verdict, Verdict::kAccept);
}

TEST_F(BoundaryTest, TablesStayBoundedWhateverIsReceived) {
  const std::size_t before = v_.table_size();
  for (std::int32_t id = 0; id < 100000; ++id) {
    EstimateMsg m = estimate(0, static_cast<std::uint32_t>(id), static_cast<std::uint64_t>(id), 1);
    m.header.sender = id % 2 == 0 ? id + 2000 : -id;  // unknown senders
    v_.check(m);
    m.header.sender = id % 4;  // incarnation games of known senders
    v_.check(m);
  }
  EXPECT_EQ(v_.table_size(), before);
  EXPECT_GE(v_.rejected(RejectKind::kUnknownSender), 100000u);
}

// A restart in the fault schedule lets one new incarnation in on each topic at its tick, even
// while the previous incarnation is neither lost nor silent (a restart emulated inside a lockstep
// process keeps its participant); a second new incarnation, or one before the restart's tick,
// is still refused.
TEST(BoundaryRestarts, AScheduledRestartLetsOneNewIncarnationInPerTopic) {
  const Scenario s = test::scenario_with(
      "paper-decentralized", "faults:\n  - {kind: crash, agent: 2, at: 1, restart: 2}\n");
  Validator v{s, kAnyReceiver};
  v.set_boundary(0);
  v.set_now(0.0);
  auto estimate = [&](std::uint32_t inc, std::uint64_t seq, std::int64_t tick) {
    EstimateMsg m;
    m.header = {1, inc, seq};  // agent 2 (0-based 1)
    m.agent = 1;
    m.tick = tick;
    m.t = static_cast<double>(tick) / s.rate_hz;
    m.p_hat = {1, 2, 3};
    m.v_hat = m.u = {0, 0, 0};
    return m;
  };
  auto command = [&](std::uint32_t inc, std::uint64_t seq, std::int64_t tick) {
    CommandMsg m;
    m.header = {1, inc, seq};
    m.agent = 1;
    m.tick = tick;
    m.u = {0, 0, 0};
    return m;
  };
  for (std::int64_t k = 90; k <= 99; ++k) {  // incarnation 1 before the crash (tick 100)
    v.advance(k);
    ASSERT_EQ(v.check(estimate(1, static_cast<std::uint64_t>(k), k)).verdict, Verdict::kAccept);
    ASSERT_EQ(v.check(command(1, static_cast<std::uint64_t>(k), k)).verdict, Verdict::kAccept);
  }
  v.advance(199);
  // Not silent, not lost, and the restart (tick 200) is not due by tick 150: refused.
  EXPECT_EQ(v.check(estimate(2, 0, 150)).kind, RejectKind::kIncarnation);
  // Due at tick 200: the new incarnation is in, on the estimates and, on its own, the commands.
  EXPECT_EQ(v.check(estimate(2, 0, 200)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(command(2, 0, 200)).verdict, Verdict::kAccept);
  // One restart, one new incarnation per topic: a third one, and the old one back, are refused.
  EXPECT_EQ(v.check(estimate(3, 0, 201)).kind, RejectKind::kIncarnation);
  EXPECT_EQ(v.check(command(1, 100, 201)).kind, RejectKind::kIncarnation);
  EXPECT_EQ(v.check(estimate(2, 1, 201)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.rejected(RejectKind::kIncarnation), 3u);
}

// A receiver that keeps the whole run (the monitor) ignores no sample as too old, however far its
// tick (the newest truth taken) ran ahead; a node's past window does.
TEST(BoundaryWindow, AWholeRunWindowIgnoresNothingAsTooOld) {
  const Scenario s = test::shipped_scenario("paper-decentralized");
  Validator node{s, kAnyReceiver}, monitor{s, kAnyReceiver};
  node.set_boundary(0);
  monitor.set_boundary(num_intervals(s) + 1);
  EstimateMsg m;
  m.header = {0, 1, 1};
  m.agent = 0;
  m.tick = 1;
  m.t = 1 / s.rate_hz;
  m.p_hat = {1, 2, 3};
  m.v_hat = m.u = {0, 0, 0};
  node.advance(900);
  monitor.advance(900);
  EXPECT_EQ(node.check(m).verdict, Verdict::kIgnore);
  EXPECT_EQ(monitor.check(m).verdict, Verdict::kAccept);
}

TEST(LatencyHistogram, ExactForWholeTicksBoundedForever) {
  detail::LatencyHistogram hist;
  // Lockstep latencies are whole ticks: 30% at 0.05 s, 60% at 0.06 s, 10% at 0.07 s.
  for (int q = 0; q < 1000; ++q) hist.add(q < 300 ? 0.05 : (q < 900 ? 0.06 : 0.07));
  EXPECT_EQ(hist.quantile(0.50), 0.06);
  EXPECT_EQ(hist.quantile(0.90), 0.06);
  EXPECT_EQ(hist.quantile(0.99), 0.07);
  EXPECT_NEAR(hist.mean(), 0.058, 1e-12);
  // A long real-time run: 1e6 latencies spread over 1 us .. 10 s; at most kBins bins, and the
  // quantiles within 2% above the exact ones.
  detail::LatencyHistogram wide;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-6.0, 1.0);
  std::vector<double> all;
  for (int q = 0; q < 1000000; ++q) {
    const double x = std::pow(10.0, u(rng));
    wide.add(x);
    if (q % 10 == 0) all.push_back(x);
  }
  EXPECT_LE(wide.bins_used(), static_cast<std::size_t>(detail::LatencyHistogram::kBins));
  std::sort(all.begin(), all.end());
  const double p90 = all[static_cast<std::size_t>(0.9 * static_cast<double>(all.size()))];
  EXPECT_GE(wide.quantile(0.90), p90 * 0.98);
  EXPECT_LE(wide.quantile(0.90), p90 * 1.04);
  wide.add(std::numeric_limits<double>::quiet_NaN());  // ignored
  EXPECT_EQ(wide.count(), 1000000u);
}

}  // namespace
}  // namespace bpe

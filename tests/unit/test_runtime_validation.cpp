// Validation of received samples (validation.hpp): each kind of bad sample is rejected and
// counted, samples for someone else are ignored, and a node fed garbage keeps running.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/central_estimator.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/runtime/world_node.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

// paper-decentralized: edges (0,1), (1,2), (2,3), (0,3); PE edges (0,1) and (0,3); leader 0.
class ValidationTest : public ::testing::Test {
 protected:
  Scenario s_ = test::shipped_scenario("paper-decentralized");
  static constexpr int kSelf = 1;  // neighbours 0 and 2

  SensingMsg good_sensing(std::uint64_t seq) const {
    SensingMsg m;
    m.header = {kWorldId, 0, seq};
    m.agent = kSelf;
    m.tick = 3;
    m.t = 0.03;
    m.bearings.push_back({0, 3, 0.03, {0.0, 0.6, 0.8}});
    m.bearings.push_back({2, 2, 0.02, {1.0, 0.0, 0.0}});
    return m;
  }
  EstimateMsg good_estimate(int sender, std::uint64_t seq) const {
    EstimateMsg m;
    m.header = {sender, 0, seq};
    m.agent = sender;
    m.tick = static_cast<std::int64_t>(seq);
    m.t = 0.01 * static_cast<double>(seq);
    m.p_hat = {1, 2, 3};
    m.v_hat = {0, 0, 0};
    m.u = {0, 0, 0};
    return m;
  }
  ClockMsg good_clock(std::int64_t tick, std::uint64_t seq) const {
    ClockMsg m;
    m.header = {kWorldId, 0, seq};
    m.tick = tick;
    m.t = static_cast<double>(tick) / s_.rate_hz;
    m.state = kClockRunning;
    return m;
  }
  CommandMsg good_command(int sender, std::int64_t tick, std::uint64_t seq) const {
    CommandMsg m;
    m.header = {sender, 0, seq};
    m.agent = sender;
    m.tick = tick;
    m.u = {0, 0, 0};
    return m;
  }
  StatusMsg good_status(std::int32_t sender, std::int32_t role, std::uint64_t seq) const {
    StatusMsg m;
    m.header = {sender, 0, seq};
    m.role = role;
    m.state = kStateRunning;
    m.tick = 5;
    m.rejected_by_kind.assign(kRejectKinds, 0);
    return m;
  }
};

// Expects `msg` rejected as `kind` and counted.
template <typename Msg>
void expect_reject(Validator& v, const Msg& msg, RejectKind kind) {
  const std::uint64_t before = v.rejected(kind);
  const CheckResult r = v.check(msg);
  EXPECT_EQ(r.verdict, Verdict::kReject) << to_string(kind);
  EXPECT_EQ(r.kind, kind) << "expected " << to_string(kind) << ", got " << to_string(r.kind);
  EXPECT_EQ(v.rejected(kind), before + 1);
}

TEST_F(ValidationTest, AcceptsWellFormedSamples) {
  Validator v(s_, kSelf);
  EXPECT_EQ(v.check(good_sensing(1)).verdict, Verdict::kAccept);
  EstimateMsg e = good_estimate(0, 1);
  e.edges.push_back({0, {1, 0, 0}, {0, 0, 0}});  // edge (0,1) is PE and owned by agent 0
  EXPECT_EQ(v.check(e).verdict, Verdict::kAccept);
  EXPECT_EQ(v.rejected(), 0u);
}

TEST_F(ValidationTest, RejectsEachBadKindAndCountsIt) {
  Validator v(s_, kSelf);
  auto expect_reject = [&](const auto& msg, RejectKind kind) {
    const std::uint64_t before = v.rejected(kind);
    const CheckResult r = v.check(msg);
    EXPECT_EQ(r.verdict, Verdict::kReject) << to_string(kind);
    EXPECT_EQ(r.kind, kind) << "expected " << to_string(kind) << ", got " << to_string(r.kind);
    EXPECT_EQ(v.rejected(kind), before + 1);
  };
  std::uint64_t seq = 10;
  {
    SensingMsg m = good_sensing(seq++);
    m.header.sender = 77;  // nobody
    expect_reject(m, RejectKind::kUnknownSender);
  }
  {
    SensingMsg m = good_sensing(seq++);
    m.header.sender = 2;  // an agent may not publish sensing
    expect_reject(m, RejectKind::kWrongRole);
  }
  {
    SensingMsg m = good_sensing(seq++);
    m.bearings[0].g[1] = std::numeric_limits<double>::quiet_NaN();
    expect_reject(m, RejectKind::kNonFinite);
  }
  {
    SensingMsg m = good_sensing(seq++);
    m.bearings[0].g = {0.0, 1.0};
    expect_reject(m, RejectKind::kWrongLength);
  }
  {
    SensingMsg m = good_sensing(seq++);
    m.bearings[0].g = {0.0, 0.6, 0.8 + 1e-5};
    expect_reject(m, RejectKind::kNotUnitBearing);
  }
  {
    SensingMsg m = good_sensing(seq++);
    m.bearings[0].neighbor = 3;  // 1 and 3 are not adjacent
    expect_reject(m, RejectKind::kNotNeighbor);
  }
  {
    SensingMsg m = good_sensing(seq++);
    m.agent = 9;
    expect_reject(m, RejectKind::kBadIndex);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.edges.push_back({1, {1, 0, 0}, {0, 0, 0}});  // edge (1,2) is not owned by 0 (nor PE)
    expect_reject(m, RejectKind::kNotNeighbor);
  }
  {
    EstimateMsg m = good_estimate(2, seq++);
    m.agent = 0;  // an agent speaks only for itself
    expect_reject(m, RejectKind::kBadIndex);
  }
  {
    CommandMsg m;
    m.header = {kWorldId, 0, seq++};
    m.agent = 0;
    m.u = {0, 0, 0};
    Validator world(s_, kWorldId);
    EXPECT_EQ(world.check(m).kind, RejectKind::kWrongRole);
  }
  {
    EXPECT_EQ(v.check(good_estimate(2, 50)).verdict, Verdict::kAccept);
    expect_reject(good_estimate(2, 50), RejectKind::kStaleSequence);  // duplicate
    expect_reject(good_estimate(2, 49), RejectKind::kStaleSequence);  // replay
  }
  EXPECT_EQ(v.rejected(), 11u);
}

TEST_F(ValidationTest, FirstRejectionOfEachKindIsFlaggedOnce) {
  Validator v(s_, kSelf);
  SensingMsg m = good_sensing(1);
  m.bearings[0].g = {0.0, 0.0, 2.0};
  EXPECT_TRUE(v.check(m).first_of_kind);
  m.header.seq = 2;
  EXPECT_FALSE(v.check(m).first_of_kind);
  m.bearings[0].g = {0.0, 1.0};
  EXPECT_TRUE(v.check(m).first_of_kind);  // another kind
  EXPECT_EQ(v.rejected_from(kWorldId), 3u);
}

TEST_F(ValidationTest, RefusalsBeforeTheChecksCountLikeTheirOwn) {
  // DDS Security's origin check drops an impostor's sample before the checks: counted by kind
  // and claimed sender, first of its kind flagged, and the claimed sender's sequence untouched.
  Validator v(s_, kSelf);
  EXPECT_TRUE(v.count_refused(RejectKind::kForeignOrigin, 2).first_of_kind);
  EXPECT_FALSE(v.count_refused(RejectKind::kForeignOrigin, 2).first_of_kind);
  EXPECT_EQ(v.rejected(RejectKind::kForeignOrigin), 2u);
  EXPECT_EQ(v.rejected(), 2u);
  EXPECT_EQ(v.rejected_from(2), 2u);
  EXPECT_EQ(v.check(good_estimate(2, 1)).verdict, Verdict::kAccept);
}

TEST_F(ValidationTest, NewIncarnationRestartsTheSequence) {
  Validator v(s_, kSelf);
  EXPECT_EQ(v.check(good_estimate(0, 100)).verdict, Verdict::kAccept);
  EstimateMsg restarted = good_estimate(0, 1);
  EXPECT_EQ(v.check(restarted).verdict, Verdict::kReject);
  restarted.header.incarnation = 1;  // the process restarted
  EXPECT_EQ(v.check(restarted).verdict, Verdict::kAccept);
}

TEST_F(ValidationTest, SamplesForOthersAreIgnoredNotRejected) {
  Validator v(s_, kSelf);
  SensingMsg other = good_sensing(1);
  other.agent = 3;
  other.bearings = {{2, 3, 0.03, {1.0, 0.0, 0.0}}};
  EXPECT_EQ(v.check(other).verdict, Verdict::kIgnore);
  EXPECT_EQ(v.check(good_estimate(3, 1)).verdict, Verdict::kIgnore);      // not a neighbour
  EXPECT_EQ(v.check(good_estimate(kSelf, 1)).verdict, Verdict::kIgnore);  // own, looped back
  EXPECT_EQ(v.rejected(), 0u);
}

TEST_F(ValidationTest, AgentFedGarbageCountsItAndKeepsStepping) {
  AgentNode agent(s_, kSelf);
  SensingMsg bad = good_sensing(1);
  bad.tick = 0;
  bad.t = 0.0;
  bad.bearings[0].g = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  agent.on_sensing(bad);
  EstimateMsg wrong = good_estimate(0, 1);
  wrong.p_hat.clear();
  agent.on_estimate(wrong);
  EXPECT_EQ(agent.rejected(), 2u);
  EXPECT_FALSE(agent.ready(0));  // the bad sensing sample did not count as tick 0
  SensingMsg ok = good_sensing(2);
  ok.tick = 0;
  ok.t = 0.0;
  ok.bearings = {{0, 0, 0.0, {0.0, 0.6, 0.8}}};
  agent.on_sensing(ok);
  ASSERT_TRUE(agent.ready(0));
  const AgentOutput out = agent.step(0);
  for (double x : out.estimate.p_hat) EXPECT_TRUE(std::isfinite(x));
  const StatusMsg st = agent.status(kStateRunning);
  EXPECT_EQ(st.rejected, 2u);
  ASSERT_EQ(st.rejected_by_kind.size(), static_cast<std::size_t>(kRejectKinds));
  EXPECT_EQ(st.rejected_by_kind[static_cast<int>(RejectKind::kNonFinite)], 1u);
  EXPECT_EQ(st.rejected_by_kind[static_cast<int>(RejectKind::kWrongLength)], 1u);
}

TEST_F(ValidationTest, EveryKindHasItsOwnName) {
  std::set<std::string> names;
  for (int k = 0; k < kRejectKinds; ++k) names.insert(to_string(static_cast<RejectKind>(k)));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kRejectKinds));
  EXPECT_EQ(names.count("?"), 0u);
}

TEST_F(ValidationTest, ClockOnlyFromTheWorldWithinTheRun) {
  const std::int64_t K = 1000;  // 10 s at 100 Hz
  Validator v(s_, kSelf);
  ASSERT_EQ(v.last_tick(), K);
  std::uint64_t seq = 1;
  EXPECT_EQ(v.check(good_clock(50, seq++)).verdict, Verdict::kAccept);
  {
    ClockMsg m = good_clock(K + 1, seq++);
    m.state = kClockFinished;
    m.header.sender = 2;  // a forged "finished" from an agent
    expect_reject(v, m, RejectKind::kWrongRole);
    m.header.sender = 4242;
    expect_reject(v, m, RejectKind::kUnknownSender);
  }
  {
    ClockMsg m = good_clock(60, seq++);
    m.t = 1e300;
    expect_reject(v, m, RejectKind::kBadTime);
    m.t = std::numeric_limits<double>::quiet_NaN();
    expect_reject(v, m, RejectKind::kNonFinite);
    m.t = std::numeric_limits<double>::infinity();
    expect_reject(v, m, RejectKind::kNonFinite);
  }
  {
    ClockMsg m = good_clock(0, seq++);
    m.tick = std::numeric_limits<std::int64_t>::max();
    expect_reject(v, m, RejectKind::kBadTick);
    m = good_clock(-1, seq++);
    expect_reject(v, m, RejectKind::kBadTick);
    m = good_clock(K + 1, seq++);  // running after the last tick
    expect_reject(v, m, RejectKind::kBadTick);
    m = good_clock(70, seq++);  // finished before the end
    m.state = kClockFinished;
    expect_reject(v, m, RejectKind::kBadTick);
    m = good_clock(70, seq++);
    m.state = 7;
    expect_reject(v, m, RejectKind::kBadState);
  }
  EXPECT_EQ(v.rejected(), 10u);
  // What the world really sends passes (another incarnation: its sequence starts afresh).
  WorldNode world(s_, 7);
  EXPECT_EQ(v.check(world.begin_tick(0).clock).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(world.finish(K + 1)).verdict, Verdict::kAccept);
}

TEST_F(ValidationTest, CommandTickOutsideTheRunRejectedAndLaterCommandsStillCount) {
  Validator v(s_, kWorldId);
  CommandMsg forged = good_command(2, std::numeric_limits<std::int64_t>::max(), 5);
  expect_reject(v, forged, RejectKind::kBadTick);
  forged.tick = -3;
  expect_reject(v, forged, RejectKind::kBadTick);
  forged = good_command(2, 4, 6);
  forged.u = {1e300, 0, 0};
  expect_reject(v, forged, RejectKind::kTooLarge);
  EXPECT_EQ(v.check(good_command(2, 1001, 7)).verdict, Verdict::kAccept);  // K + 1: in range

  // The world: a forged INT64_MAX tick does not make it ignore the agent's real commands.
  WorldNode world(s_);
  world.on_command(good_command(2, std::numeric_limits<std::int64_t>::max(), 1));
  EXPECT_EQ(world.rejected(), 1u);
  for (int i = 0; i < s_.n(); ++i) world.on_command(good_command(i, 0, 2));
  EXPECT_TRUE(world.ready(0));
}

// The revised past estimates an estimate carries (delay_compensation: replay) are checked like
// its own: earlier ticks only, d finite entries within the magnitude bound, at most kMaxRevised.
TEST_F(ValidationTest, RevisedPastEstimatesAreCheckedLikeTheEstimate) {
  Validator v(s_, kSelf);
  std::uint64_t seq = 10;
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.revised.push_back({m.tick - 5, {1, 2, 3}, {0, 0, 0}, {0, 0, 0}});
    EXPECT_EQ(v.check(m).verdict, Verdict::kAccept);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.revised.push_back({m.tick, {1, 2, 3}, {0, 0, 0}, {0, 0, 0}});  // not an earlier tick
    expect_reject(v, m, RejectKind::kBadTick);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.revised.push_back({m.tick - 1, {1, 2, 1e200}, {0, 0, 0}, {0, 0, 0}});
    expect_reject(v, m, RejectKind::kTooLarge);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.revised.push_back({m.tick - 1, {1, 2}, {0, 0, 0}, {0, 0, 0}});  // d - 1 entries
    EXPECT_EQ(v.check(m).verdict, Verdict::kReject);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.revised.assign(kMaxRevised + 1, {m.tick - 1, {1, 2, 3}, {0, 0, 0}, {0, 0, 0}});
    EXPECT_EQ(v.check(m).verdict, Verdict::kReject);
  }
}

// What a real-time estimate reports of its sender's incoming links (EstimateMsg::heard, read by
// the replay of a recording only) is bounded like every other field: at most kMaxHeard entries of
// known senders in ascending order (no duplicate), ticks in [-1, K+1], a finite run clock.
TEST_F(ValidationTest, HeardLinksAndRunClockAreBoundedAndOrdered) {
  Validator v(s_, kSelf);
  const std::int64_t K = v.last_tick();
  std::uint64_t seq = 10;
  auto with = [&](std::vector<Heard> heard, double ran_at = 0.105) {
    EstimateMsg m = good_estimate(0, seq++);
    m.heard = std::move(heard);
    m.ran_at = ran_at;
    return m;
  };
  EXPECT_EQ(v.check(with({{1, 9}, {3, -1}, {kWorldId, 10}})).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(with({})).verdict, Verdict::kAccept);  // lockstep: none
  EXPECT_EQ(v.check(with({{1, K + 1}, {kEstimatorId, 0}})).verdict, Verdict::kAccept);
  expect_reject(v, with({{1, K + 2}}), RejectKind::kBadTick);
  expect_reject(v, with({{1, -2}}), RejectKind::kBadTick);
  expect_reject(v, with({{1, std::numeric_limits<std::int64_t>::max()}}), RejectKind::kBadTick);
  expect_reject(v, with({{s_.n(), 3}}), RejectKind::kBadIndex);      // no agent
  expect_reject(v, with({{kMonitorId, 3}}), RejectKind::kBadIndex);  // sends no estimate
  expect_reject(v, with({{-1, 3}}), RejectKind::kBadIndex);
  expect_reject(v, with({{2, 3}, {1, 3}}), RejectKind::kBadIndex);  // not ascending
  expect_reject(v, with({{2, 3}, {2, 4}}), RejectKind::kBadIndex);  // twice
  expect_reject(v, with({{1, 3}}, std::nan("")), RejectKind::kNonFinite);
  expect_reject(v, with({{1, 3}}, std::numeric_limits<double>::infinity()), RejectKind::kNonFinite);
  std::vector<Heard> many;
  for (std::int32_t q = 0; q < static_cast<std::int32_t>(kMaxHeard) + 1; ++q)
    many.push_back({q, 0});
  expect_reject(v, with(many), RejectKind::kBadIndex);
  // A valid estimate after all that is accepted: the rejects left nothing behind.
  EXPECT_EQ(v.check(with({{kWorldId, 5}})).verdict, Verdict::kAccept);
}

TEST_F(ValidationTest, EstimateTimesTicksAndMagnitudesBounded) {
  Validator v(s_, kSelf);
  const double limit = v.magnitude_limit();
  EXPECT_GE(limit, Validator::kMagnitudeFactor);
  EXPECT_LT(limit, 1e9);  // paper-decentralized: a scale of metres
  std::uint64_t seq = 10;
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.t = 1e200;
    expect_reject(v, m, RejectKind::kBadTime);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.tick = 5000;  // past the end (K = 1000)
    m.t = 50.0;
    expect_reject(v, m, RejectKind::kBadTick);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.p_hat[2] = 2.0 * limit;
    expect_reject(v, m, RejectKind::kTooLarge);
    m.p_hat[2] = -2.0 * limit;
    expect_reject(v, m, RejectKind::kTooLarge);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.v_hat[0] = 1e200;
    expect_reject(v, m, RejectKind::kTooLarge);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.edges.push_back({0, {1e100, 0, 0}, {0, 0, 0}});
    expect_reject(v, m, RejectKind::kTooLarge);
  }
  {
    EstimateMsg m = good_estimate(0, seq++);
    m.p_hat[2] = 0.5 * limit;  // large, but within the bound
    EXPECT_EQ(v.check(m).verdict, Verdict::kAccept);
  }
  EXPECT_EQ(v.rejected(), 6u);
}

TEST_F(ValidationTest, SensingAndTruthTicksTimesAndMagnitudesBounded) {
  Validator agent(s_, kSelf);
  {
    SensingMsg m = good_sensing(1);
    m.t = 1e200;
    expect_reject(agent, m, RejectKind::kBadTime);
  }
  {
    SensingMsg m = good_sensing(2);
    m.tick = std::numeric_limits<std::int64_t>::max();
    expect_reject(agent, m, RejectKind::kBadTick);
  }
  {
    SensingMsg m = good_sensing(3);
    m.bearings[1].tick = -1;
    m.bearings[1].t = -0.01;
    expect_reject(agent, m, RejectKind::kBadTick);
  }
  {
    SensingMsg m = good_sensing(4);
    m.bearings[1].t = 7.0;  // not the time of its tick
    expect_reject(agent, m, RejectKind::kBadTime);
  }
  {
    Validator leader(s_, 0);
    SensingMsg m;
    m.header = {kWorldId, 0, 1};
    m.agent = 0;
    m.tick = 3;
    m.t = 0.03;
    m.has_fix = true;
    m.fix_tick = 3;
    m.fix_p = {1e100, 0, 0};
    expect_reject(leader, m, RejectKind::kTooLarge);
    m.fix_p = {1, 0, 0};
    m.fix_tick = -5;
    expect_reject(leader, m, RejectKind::kBadTick);
    m.fix_tick = 2;
    EXPECT_EQ(leader.check(m).verdict, Verdict::kAccept);
  }
  Validator monitor(s_, kMonitorId);
  WorldNode world(s_);
  TruthMsg truth = world.begin_tick(0).truth;
  EXPECT_EQ(monitor.check(truth).verdict, Verdict::kAccept);
  truth.header.seq += 1;
  truth.tick = -1;
  expect_reject(monitor, truth, RejectKind::kBadTick);
  truth.tick = 3;
  expect_reject(monitor, truth, RejectKind::kBadTime);  // t is of tick 0
  truth.tick = 0;
  truth.p[0] = 1e300;
  expect_reject(monitor, truth, RejectKind::kTooLarge);
}

TEST_F(ValidationTest, SequenceJumpWithAStolenIncarnationRejectedGenuineNextAccepted) {
  Validator v(s_, kSelf);
  EXPECT_EQ(v.check(good_estimate(0, 100)).verdict, Verdict::kAccept);
  EstimateMsg forged = good_estimate(0, 101);
  forged.header.seq = std::uint64_t{1} << 62;  // same (real) incarnation 0
  expect_reject(v, forged, RejectKind::kSequenceJump);
  forged.header.seq = 101 + v.max_seq_jump();
  expect_reject(v, forged, RejectKind::kSequenceJump);
  EXPECT_EQ(v.check(good_estimate(0, 101)).verdict, Verdict::kAccept);  // genuine, not stale
  // A large genuine gap (samples lost) within the bound is accepted.
  EstimateMsg later = good_estimate(0, 102);
  later.header.seq = 101 + v.max_seq_jump();
  EXPECT_EQ(v.check(later).verdict, Verdict::kAccept);
  EXPECT_GE(v.max_seq_jump(), Validator::kMinSeqJump);

  // The same on the clock and the status topics.
  EXPECT_EQ(v.check(good_clock(10, 10)).verdict, Verdict::kAccept);
  ClockMsg c = good_clock(11, std::uint64_t{1} << 62);
  expect_reject(v, c, RejectKind::kSequenceJump);
  EXPECT_EQ(v.check(good_clock(11, 11)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_status(2, kRoleAgent, 3)).verdict, Verdict::kAccept);
  expect_reject(v, good_status(2, kRoleAgent, std::uint64_t{1} << 62), RejectKind::kSequenceJump);
  EXPECT_EQ(v.check(good_status(2, kRoleAgent, 4)).verdict, Verdict::kAccept);
}

// An agent receiver keeps its neighbours' and the processes' sequences in a small table and any
// other sender's in a second one allocated on its first sample: each (sender, topic) still has
// its own sequence.
TEST_F(ValidationTest, SequencesOfNeighboursOthersAndProcessesKeptApart) {
  Validator v(s_, kSelf);
  const std::size_t before = v.table_size();
  EXPECT_EQ(v.check(good_estimate(0, 5)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_estimate(2, 5)).verdict, Verdict::kAccept);
  expect_reject(v, good_estimate(0, 5), RejectKind::kStaleSequence);
  EXPECT_EQ(v.check(good_estimate(2, 6)).verdict, Verdict::kAccept);
  // Agent 3 is no neighbour of agent 1: its commands take the other table.
  EXPECT_EQ(v.check(good_command(3, 4, 7)).verdict, Verdict::kAccept);
  expect_reject(v, good_command(3, 4, 7), RejectKind::kStaleSequence);
  EXPECT_EQ(v.check(good_command(3, 4, 8)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_command(0, 4, 7)).verdict, Verdict::kAccept);  // another sender
  expect_reject(v, good_command(0, 4, 6), RejectKind::kStaleSequence);
  EXPECT_EQ(v.check(good_command(kSelf, 4, 1)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_status(3, kRoleAgent, 7)).verdict, Verdict::kAccept);  // another topic
  EXPECT_EQ(v.check(good_clock(3, 9)).verdict, Verdict::kAccept);
  expect_reject(v, good_clock(4, 9), RejectKind::kStaleSequence);
  EXPECT_EQ(v.check(good_sensing(9)).verdict, Verdict::kAccept);  // the world, another topic
  EXPECT_EQ(v.table_size(), before);
}

TEST_F(ValidationTest, StatusFloodOfForgedSendersLeavesTablesBounded) {
  Validator v(s_, kWorldId);
  const std::size_t before = v.table_size();
  constexpr int kFlood = 100000;
  for (int q = 0; q < kFlood; ++q) {
    StatusMsg m = good_status(2000 + q, kRoleAgent, 1);
    if (q % 2 == 1) m.header.sender = -2 - q;
    EXPECT_EQ(v.check(m).kind, RejectKind::kUnknownSender);
  }
  EXPECT_EQ(v.table_size(), before);
  EXPECT_EQ(v.rejected(RejectKind::kUnknownSender), static_cast<std::uint64_t>(kFlood));
  EXPECT_EQ(v.rejected_from(2000), static_cast<std::uint64_t>(kFlood));  // one shared counter
  EXPECT_EQ(v.rejected_from(kMonitorId), 0u);
  EXPECT_EQ(v.rejected_from(0), 0u);
  // The real processes are still heard.
  EXPECT_EQ(v.check(good_status(kMonitorId, kRoleMonitor, 1)).verdict, Verdict::kAccept);
}

TEST_F(ValidationTest, StatusRoleStateAndSizesChecked) {
  Validator v(s_, kWorldId);
  std::uint64_t seq = 1;
  // Each process's own role; the leader (agent 0) as kRoleLeader.
  EXPECT_EQ(v.check(good_status(0, kRoleLeader, seq++)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_status(1, kRoleAgent, seq++)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_status(kMonitorId, kRoleMonitor, seq++)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_status(kEstimatorId, kRoleEstimator, seq++)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(good_status(kWorldId, kRoleWorld, seq++)).verdict, Verdict::kAccept);
  expect_reject(v, good_status(1, kRoleWorld, seq++), RejectKind::kWrongRole);
  expect_reject(v, good_status(1, kRoleLeader, seq++), RejectKind::kWrongRole);
  expect_reject(v, good_status(kMonitorId, kRoleAgent, seq++), RejectKind::kWrongRole);
  expect_reject(v, good_status(kLauncherId, kRoleMonitor, seq++), RejectKind::kWrongRole);
  {
    StatusMsg m = good_status(2, kRoleAgent, seq++);
    m.state = kStateFailed + 1;
    expect_reject(v, m, RejectKind::kBadState);
    m.state = -1;
    expect_reject(v, m, RejectKind::kBadState);
  }
  {
    StatusMsg m = good_status(2, kRoleAgent, seq++);
    m.tick = std::numeric_limits<std::int64_t>::max();
    expect_reject(v, m, RejectKind::kBadTick);
  }
  {
    StatusMsg m = good_status(2, kRoleAgent, seq++);
    m.rejected_by_kind.assign(1000000, 0);
    expect_reject(v, m, RejectKind::kWrongLength);
    m.rejected_by_kind.clear();
    expect_reject(v, m, RejectKind::kWrongLength);
  }
  {
    StatusMsg m = good_status(2, kRoleAgent, seq++);
    m.links.resize(static_cast<std::size_t>(s_.n() + 3));
    for (auto& l : m.links) l.sender = kWorldId;
    expect_reject(v, m, RejectKind::kWrongLength);
  }
  {
    StatusMsg m = good_status(2, kRoleAgent, seq++);
    m.links.resize(1);
    m.links[0].sender = kWorldId;
    m.links[0].windows.resize(s_.faults.size() + 1);
    expect_reject(v, m, RejectKind::kWrongLength);
    m.links[0].windows.clear();
    m.links[0].latency_p99 = std::numeric_limits<double>::quiet_NaN();
    expect_reject(v, m, RejectKind::kNonFinite);
    m.links[0].latency_p99 = 0.0;
    m.links[0].sender = 9999;
    expect_reject(v, m, RejectKind::kBadIndex);
  }
  EXPECT_EQ(v.rejected(), 13u);
  // What the nodes really send passes (other incarnations: their sequences start afresh).
  AgentNode agent(s_, kSelf, 7);
  EXPECT_EQ(v.check(agent.status(kStateRunning)).verdict, Verdict::kAccept);
  AgentNode leader(s_, 0, 7);
  EXPECT_EQ(v.check(leader.status(kStateDone)).verdict, Verdict::kAccept);
  Validator monitor(s_, kMonitorId);
  WorldNode world(s_);
  EXPECT_EQ(monitor.check(world.status(kStateStarting)).verdict, Verdict::kAccept);
}

TEST(ValidationCentralized, WhatTheProcessesSendPasses) {
  const Scenario s = test::shipped_scenario("paper-centralized");
  Validator v(s, kMonitorId);
  CentralEstimator estimator(s, 3);
  EXPECT_EQ(v.check(estimator.status(kStateRunning)).verdict, Verdict::kAccept);
  for (int i = 0; i < s.n(); ++i) {
    AgentNode agent(s, i, 3);
    EXPECT_EQ(v.check(agent.status(kStateRunning)).verdict, Verdict::kAccept) << i;
  }
  EXPECT_EQ(v.rejected(), 0u);
}

// The samples' inline payloads (messages.hpp): the std::vector interface the code uses, new
// entries 0 as std::vector's, and never more than 3 entries (an error, not a truncation).
TEST(Payload, BehavesAsTheVectorItReplaces) {
  Payload p{1.0, 2.0};
  EXPECT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1], 2.0);
  p.resize(3);
  EXPECT_EQ(p, (Payload{1.0, 2.0, 0.0}));
  p.resize(1);
  p.resize(3, 7.0);
  EXPECT_EQ(p, (Payload{1.0, 7.0, 7.0}));
  EXPECT_FALSE(p == (Payload{1.0, 7.0}));
  const std::vector<double> v{4.0, 5.0, 6.0};
  p.assign(v.begin(), v.end());
  EXPECT_TRUE(std::equal(p.begin(), p.end(), v.begin(), v.end()));
  EXPECT_EQ(p.data()[2], 6.0);
  p.clear();
  EXPECT_TRUE(p.empty());
  EXPECT_EQ(p.begin(), p.end());
  EXPECT_EQ(Payload(2, 3.0), (Payload{3.0, 3.0}));
}

TEST(Payload, MoreThanThreeEntriesThrow) {
  Payload p{1.0, 2.0, 3.0};
  EXPECT_THROW(p.resize(4), std::length_error);
  EXPECT_THROW(p.push_back(4.0), std::length_error);
  const std::vector<double> four{9.0, 9.0, 9.0, 9.0};
  EXPECT_THROW(p.assign(four.begin(), four.end()), std::length_error);
  EXPECT_THROW((Payload{1.0, 2.0, 3.0, 4.0}), std::length_error);
  EXPECT_EQ(p, (Payload{1.0, 2.0, 3.0}));  // unchanged by the refused calls
}

}  // namespace
}  // namespace bpe

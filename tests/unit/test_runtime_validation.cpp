// Validation of received samples (validation.hpp): each kind of bad sample is rejected and
// counted, samples for someone else are ignored, and a node fed garbage keeps running.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/validation.hpp"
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
};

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
  bad.bearings[0].g = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  agent.on_sensing(bad);
  EstimateMsg wrong = good_estimate(0, 1);
  wrong.p_hat.clear();
  agent.on_estimate(wrong);
  EXPECT_EQ(agent.rejected(), 2u);
  EXPECT_FALSE(agent.ready(0));  // the bad sensing sample did not count as tick 0
  SensingMsg ok = good_sensing(2);
  ok.tick = 0;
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

}  // namespace
}  // namespace bpe

// The Recorder as bpe-monitor feeds it from DDS in real time: rows in tick order, ticks completed
// late with the newest estimates (complete_before, finish), and the ticks of which no row can be
// made, named with their reason (RunSummary::missing, missing_text) instead of silently missing.
#include <gtest/gtest.h>

#include "bpe/dds/qos.hpp"
#include "bpe/runtime/recorder.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

/// paper-closed-loop (4 agents, 2-D) cut to ticks 0..10.
Scenario short_scenario() {
  Scenario s = test::shipped_scenario("paper-closed-loop");
  s.rate_hz = 100.0;
  s.duration = 0.1;
  return s;
}

std::int64_t last_tick(const Scenario& s) { return std::llround(s.duration * s.rate_hz); }

TruthMsg truth(const Scenario& s, std::int64_t k) {
  TruthMsg m;
  m.header = {kWorldId, 1, static_cast<std::uint64_t>(k + 1)};
  m.tick = k;
  m.t = static_cast<double>(k) / s.rate_hz;
  const auto dn = static_cast<std::size_t>(s.d * s.n());
  m.p.assign(dn, 0.0);
  m.v.assign(dn, 0.0);
  m.p_star.assign(dn, 0.0);
  m.v_star.assign(dn, 0.0);
  return m;
}

/// Agent i's own estimate of tick k: p_hat = (k, 0), so a row tells which tick's it holds.
EstimateMsg estimate(const Scenario& s, int i, std::int64_t k) {
  EstimateMsg m;
  m.header = {i, 1, static_cast<std::uint64_t>(k + 1)};
  m.agent = i;
  m.tick = k;
  m.t = static_cast<double>(k) / s.rate_hz;
  m.p_hat.assign(static_cast<std::size_t>(s.d), 0.0);
  m.p_hat[0] = static_cast<double>(k);
  m.v_hat.assign(static_cast<std::size_t>(s.d), 0.0);
  m.u.assign(static_cast<std::size_t>(s.d), 0.0);
  return m;
}

void feed_tick(Recorder& r, const Scenario& s, std::int64_t k, int skip_agent = -1) {
  r.on_truth(truth(s, k));
  for (int i = 0; i < s.n(); ++i) {
    if (i != skip_agent) r.on_estimate(estimate(s, i, k));
  }
}

TEST(Recorder, EveryTickInGivesEveryRowNoneLateNoneMissing) {
  const Scenario s = short_scenario();
  Recorder r(s);
  for (std::int64_t k = 0; k <= last_tick(s); ++k) feed_tick(r, s, k);
  const RunSummary sum = r.finish();
  EXPECT_EQ(r.rows().size(), static_cast<std::size_t>(last_tick(s) + 1));
  EXPECT_EQ(sum.incomplete_rows, 0u);
  EXPECT_EQ(sum.missing_rows, 0u);
  EXPECT_TRUE(sum.missing.empty());
}

// The last estimate of the last tick never came: finish() completes the row with the newest
// estimate, as complete_before() does mid-run, so the recording is whole and the row is counted
// as completed late.
TEST(Recorder, LastEstimateOfLastTickMissingIsCompletedLate) {
  const Scenario s = short_scenario();
  const std::int64_t K = last_tick(s);
  Recorder r(s);
  for (std::int64_t k = 0; k < K; ++k) feed_tick(r, s, k);
  feed_tick(r, s, K, /*skip_agent=*/2);
  EXPECT_EQ(r.rows().size(), static_cast<std::size_t>(K));  // tick K waits for agent 3
  const RunSummary sum = r.finish();
  ASSERT_EQ(r.rows().size(), static_cast<std::size_t>(K + 1));
  EXPECT_EQ(sum.incomplete_rows, 1u);
  EXPECT_EQ(sum.missing_rows, 0u);
  EXPECT_EQ(r.rows().back().tick, K);
}

// A truth overwritten in a starved reader (the real-time failure: ticks 225..230 of 601 had no
// row): the tick is completed around, and listed as missing with its reason.
TEST(Recorder, TickWithoutTruthIsListedMissing) {
  const Scenario s = short_scenario();
  const std::int64_t K = last_tick(s);
  Recorder r(s);
  for (std::int64_t k = 0; k <= K; ++k) {
    if (k == 4 || k == 5) {
      for (int i = 0; i < s.n(); ++i) r.on_estimate(estimate(s, i, k));
    } else {
      feed_tick(r, s, k);
    }
  }
  EXPECT_EQ(r.rows().size(), 4u);  // ticks 4 and 5 hold every later row
  r.complete_before(7);
  EXPECT_EQ(r.rows().size(), static_cast<std::size_t>(K - 1));
  ASSERT_EQ(r.missing().size(), 1u);
  EXPECT_EQ(r.missing()[0].from, 4);
  EXPECT_EQ(r.missing()[0].to, 5);
  EXPECT_EQ(r.missing()[0].why, "no truth");
  const RunSummary sum = r.finish();
  EXPECT_EQ(sum.missing_rows, 2u);
  EXPECT_EQ(r.rows().size() + sum.missing_rows, static_cast<std::size_t>(K + 1));
  EXPECT_EQ(missing_text(sum.missing, sum.missing_rows), "ticks 4..5 (no truth)");
  bool warned = false;
  for (const std::string& w : sum.warnings) warned |= w.find("ticks 4..5 (no truth)") != w.npos;
  EXPECT_TRUE(warned);
}

// Ticks completed before an agent had published any estimate have no row (nothing to hold); a
// later tick is completed with its newest estimate.
TEST(Recorder, TicksBeforeAnAgentsFirstEstimateAreListedMissing) {
  const Scenario s = short_scenario();
  const std::int64_t K = last_tick(s);
  Recorder r(s);
  for (std::int64_t k = 0; k <= 2; ++k) feed_tick(r, s, k, /*skip_agent=*/3);
  r.complete_before(2);  // agent 4 not heard yet: ticks 0 and 1 cannot be made
  feed_tick(r, s, 3, /*skip_agent=*/3);
  r.on_estimate(estimate(s, 3, 4));  // agent 4's first estimate
  r.complete_before(4);              // tick 2 and 3 with agent 4's tick-4 estimate
  for (std::int64_t k = 4; k <= K; ++k) feed_tick(r, s, k);
  const RunSummary sum = r.finish();
  ASSERT_EQ(sum.missing.size(), 1u);
  EXPECT_EQ(sum.missing[0].from, 0);
  EXPECT_EQ(sum.missing[0].to, 1);
  EXPECT_EQ(sum.missing[0].why, "no estimate of agent 4 yet");
  EXPECT_EQ(sum.incomplete_rows, 2u);
  ASSERT_EQ(r.rows().size(), static_cast<std::size_t>(K - 1));
  EXPECT_EQ(r.rows().front().tick, 2);
  // Row of tick 2 holds agent 4's newest estimate (of tick 4): err_p_4 = |4 - 0|.
  EXPECT_DOUBLE_EQ(r.rows().front().err_p_i[3], 4.0);
}

TEST(Recorder, EveryAgentHeardOnceEachHasSentAnEstimate) {
  const Scenario s = short_scenario();
  Recorder r(s);
  EXPECT_FALSE(r.every_agent_heard());
  feed_tick(r, s, 0, /*skip_agent=*/3);
  feed_tick(r, s, 1, /*skip_agent=*/3);  // the others twice: still not every agent
  EXPECT_FALSE(r.every_agent_heard());
  r.on_estimate(estimate(s, 3, 1));
  EXPECT_TRUE(r.every_agent_heard());
  r.on_estimate(estimate(s, 3, 2));
  EXPECT_TRUE(r.every_agent_heard());
}

// The world stopped at tick 6: the ticks of which nothing came are listed ("no sample").
TEST(Recorder, TicksAfterTheLastSampleAreListedMissing) {
  const Scenario s = short_scenario();
  const std::int64_t K = last_tick(s);
  Recorder r(s);
  for (std::int64_t k = 0; k <= 6; ++k) feed_tick(r, s, k);
  const RunSummary sum = r.finish();
  EXPECT_EQ(r.rows().size(), 7u);
  ASSERT_EQ(sum.missing.size(), 1u);
  EXPECT_EQ(sum.missing[0].from, 7);
  EXPECT_EQ(sum.missing[0].to, K);
  EXPECT_EQ(sum.missing[0].why, "no sample");
  EXPECT_EQ(sum.missing_rows, static_cast<std::uint64_t>(K - 6));
}

// A recorder fed rows directly (the simulator's continuous model) misses nothing.
TEST(Recorder, DirectRowsMissNothing) {
  const Scenario s = short_scenario();
  Recorder r(s);
  const Vec z = Vec::Zero(s.d * s.n());
  r.add(0, 0.0, z, z, z, z, z, z);
  const RunSummary sum = r.finish();
  EXPECT_EQ(sum.missing_rows, 0u);
}

TEST(Recorder, MissingTextCountsWhatIsNotListed) {
  const std::vector<MissingTicks> m = {{0, 0, "no truth"}, {5, 9, "no sample"}};
  EXPECT_EQ(missing_text(m, 6), "tick 0 (no truth), ticks 5..9 (no sample)");
  EXPECT_EQ(missing_text(m, 10), "tick 0 (no truth), ticks 5..9 (no sample), and 4 more rows");
  EXPECT_EQ(missing_text({}, 0), "");
}

// The monitor's real-time data readers keep every sample until taken (DdsBusOptions
// keep_whole_run): with KEEP_LAST kRealtimeDepth, a monitor starved of CPU for more than that
// many ticks lost the oldest truths to the newest, and those ticks had no row.
TEST(MonitorReaders, RealtimeKeepAllForTheRecording) {
  using dds::QosProfile;
  using dds::TopicKind;
  auto history = [](const dds::Qos& q) {
    dds_history_kind_t kind{};
    int32_t depth = 0;
    EXPECT_TRUE(dds_qget_history(q.get(), &kind, &depth));
    return std::make_pair(kind, depth);
  };
  for (TopicKind k : {TopicKind::kTruth, TopicKind::kEstimate, TopicKind::kClock}) {
    EXPECT_EQ(history(dds::reader_qos(k, QosProfile::kRealtime, true)).first, DDS_HISTORY_KEEP_ALL);
    const auto plain = history(dds::reader_qos(k, QosProfile::kRealtime));
    EXPECT_EQ(plain.first, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(plain.second, dds::kRealtimeDepth);
  }
  // Heartbeats stay the newest per process.
  EXPECT_EQ(history(dds::reader_qos(TopicKind::kStatus, QosProfile::kRealtime, true)).first,
            DDS_HISTORY_KEEP_LAST);
}

}  // namespace
}  // namespace bpe

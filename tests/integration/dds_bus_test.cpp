// DdsBus over loopback: conversion is exact both ways, samples reach the readers of their
// partition only, a reader that matched late gets the writer's whole history, and a deleted
// status writer is reported as lost; a flood of forged status ids, and estimates under forged
// agent keys, make no instance in the reader (its key filter) and are counted as rejects; a
// genuine status still gets through; a backlog is judged against the truth taken with it.
#include "bpe/dds/dds_bus.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bpe/dds/convert.hpp"
#include "bpe/dds/entity.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::dds {
namespace {

constexpr std::chrono::milliseconds kPollStep{50};
constexpr int kMaxPolls = 200;  // 10 s bound on every wait

void use_loopback() {
  const char* src = std::getenv("BPE_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "BPE_SOURCE_DIR must point at the source tree";
  const std::string uri = std::string("file://") + src + "/deploy/cyclonedds/loopback.xml";
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
}

std::string unique_partition(const std::string& what) {
  return "bpetest_" + what + "_" + std::to_string(getpid());
}

int test_domain() { return 100 + static_cast<int>(getpid() % 100); }

/// The paper's closed loop (BPE_SOURCE_DIR): the scenario of the boundary tests.
Scenario paper_scenario() {
  const char* src = std::getenv("BPE_SOURCE_DIR");
  if (src == nullptr) throw std::runtime_error("BPE_SOURCE_DIR must point at the source tree");
  return load_scenario(std::string(src) + "/scenarios/paper-closed-loop.yaml");
}

/// A monitor's bus of `scen` (boundary mode) in a partition of its own for `what`.
DdsBusOptions monitor_options(const Scenario& scen, const std::string& what) {
  DdsBusOptions o;
  o.domain = test_domain();
  o.partition = unique_partition(what);
  o.scenario = &scen;
  o.self = kMonitorId;
  return o;
}

TEST(DdsConvert, RoundTripIsBitExact) {
  EstimateMsg m;
  m.header = {3, 0xdeadbeefU, 42};
  m.agent = 3;
  m.tick = 1234567890123LL;
  m.t = 0.1 + 0.2;
  m.p_hat = {std::nextafter(1.0, 2.0), -0.0, std::numeric_limits<double>::denorm_min()};
  m.v_hat = {1e308, -1e-308, std::numeric_limits<double>::quiet_NaN()};
  m.u = {};
  m.edges = {{2, {1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}}, {5, {}, {7.0}}};
  m.heard = {{0, -1}, {2, std::numeric_limits<std::int64_t>::max()}, {kWorldId, 1234567890122LL}};
  m.ran_at = std::nextafter(0.3, 1.0);
  const Wire<EstimateMsg> wire(m);
  EstimateMsg back;
  from_wire(*wire.sample(), back);
  EXPECT_EQ(back.header.sender, 3);
  EXPECT_EQ(back.header.incarnation, 0xdeadbeefU);
  EXPECT_EQ(back.header.seq, 42U);
  EXPECT_EQ(back.tick, m.tick);
  ASSERT_EQ(back.p_hat.size(), 3U);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(std::signbit(back.p_hat[k]), std::signbit(m.p_hat[k]));
    EXPECT_EQ(std::memcmp(&back.p_hat[k], &m.p_hat[k], sizeof(double)), 0);
  }
  EXPECT_TRUE(std::isnan(back.v_hat[2]));
  ASSERT_EQ(back.edges.size(), 2U);
  EXPECT_EQ(back.edges[1].edge, 5);
  EXPECT_EQ(back.edges[1].vbar, bpe::Payload{7.0});
  // The real-time timing (EstimateMsg::heard, ran_at) as sent.
  ASSERT_EQ(back.heard.size(), m.heard.size());
  for (std::size_t q = 0; q < m.heard.size(); ++q) {
    EXPECT_EQ(back.heard[q].sender, m.heard[q].sender);
    EXPECT_EQ(back.heard[q].tick, m.heard[q].tick);
  }
  EXPECT_EQ(std::memcmp(&back.ran_at, &m.ran_at, sizeof(double)), 0);
}

// A clock sample can only arrive after it was sent: the run clock keeps the earliest origin the
// samples allow, so a late first sample is corrected by a prompt one and a late one never sets
// the clock back.
TEST(RunClock, KeepsTheEarliestOriginTheClockSamplesAllow) {
  RunClock clock;
  EXPECT_FALSE(clock.started());
  clock.observe(0.0);  // came late: the world was already further
  EXPECT_TRUE(clock.started());
  EXPECT_LT(clock.now(), 50.0);
  clock.observe(100.0);  // a prompt sample: the clock moves forward to it
  EXPECT_GE(clock.now(), 100.0);
  clock.observe(20.0);  // a late sample does not set it back
  EXPECT_GE(clock.now(), 100.0);
}

TEST(DdsBus, DeliversWithinTheAgentPartitionOnly) {
  use_loopback();
  const std::string part = unique_partition("partition");
  DdsBusOptions wo;
  wo.domain = test_domain();
  wo.partition = part;
  wo.write_sensing = AgentSet::of({0, 1});
  DdsBus writer(wo);

  DdsBusOptions ro = wo;
  ro.write_sensing = AgentSet::none();
  ro.read_sensing = AgentSet::of({1});
  DdsBus reader(ro);
  DdsBusOptions all = ro;
  all.read_sensing = AgentSet::every();
  DdsBus monitor(all);

  for (int agent : {0, 1}) {
    SensingMsg m;
    m.header = {kWorldId, 7, static_cast<std::uint64_t>(agent)};  // nodes number from 0
    m.agent = agent;
    m.tick = 0;
    m.bearings = {{1, 0, 0.0, {0.0, 0.6, 0.8}}};
    writer.publish(m);
  }
  std::vector<int> got_reader, got_monitor;
  BusHandlers hr, hm;
  hr.on_sensing = [&](const SensingMsg& m) { got_reader.push_back(m.agent); };
  hm.on_sensing = [&](const SensingMsg& m) { got_monitor.push_back(m.agent); };
  for (int k = 0; k < kMaxPolls && (got_monitor.size() < 2 || got_reader.empty()); ++k) {
    reader.poll(hr, kPollStep);
    monitor.poll(hm, kPollStep);
  }
  // Transient-local lockstep writers: samples written before the readers matched still arrive.
  EXPECT_EQ(got_reader, std::vector<int>{1});
  EXPECT_EQ(got_monitor.size(), 2U);
}

// A lockstep writer with emulated latency runs a few ticks ahead of a neighbour's reader that
// matched late; the late reader must get every earlier sample, not only the newest (Cyclone's
// durability-service history decides this for transient-local data; its default keeps one).
TEST(DdsBus, LateLockstepReaderGetsTheWholeHistory) {
  use_loopback();
  DdsBusOptions wo;
  wo.domain = test_domain();
  wo.partition = unique_partition("history");
  wo.write_estimate = AgentSet::of({2});
  DdsBus writer(wo);
  constexpr int kSamples = 6;
  for (int k = 0; k < kSamples; ++k) {
    EstimateMsg m;
    m.header = {2, 9, static_cast<std::uint64_t>(k)};
    m.agent = 2;
    m.tick = k;
    m.t = 0.01 * k;
    m.p_hat = {1.0, 2.0, 3.0};
    m.v_hat = {0.0, 0.0, 0.0};
    m.u = {0.0, 0.0, 0.0};
    writer.publish(m);
  }
  DdsBusOptions ro = wo;
  ro.write_estimate = AgentSet::none();
  ro.read_estimate = AgentSet::of({2});
  DdsBus reader(ro);  // created after every write
  std::vector<std::int64_t> ticks;
  BusHandlers h;
  h.on_estimate = [&](const EstimateMsg& m) { ticks.push_back(m.tick); };
  for (int k = 0; k < kMaxPolls && ticks.size() < kSamples; ++k) reader.poll(h, kPollStep);
  EXPECT_EQ(ticks, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5}));
}

TEST(DdsBus, ReportsALostStatusWriter) {
  use_loopback();
  DdsBusOptions o;
  o.domain = test_domain();
  o.partition = unique_partition("lost");
  o.read_status = AgentSet::every();
  DdsBus watcher(o);
  {
    DdsBusOptions po = o;
    po.read_status = AgentSet::none();
    po.write_status = {5};
    DdsBus peer(po);
    StatusMsg s;
    s.header = {5, 1, 1};
    s.role = kRoleAgent;
    peer.publish(s);
    int seen = 0;
    BusHandlers h;
    h.on_status = [&](const StatusMsg& m) { seen += (m.header.sender == 5); };
    for (int k = 0; k < kMaxPolls && seen == 0; ++k) watcher.poll(h, kPollStep);
    ASSERT_EQ(seen, 1);
  }
  std::vector<std::int32_t> lost;
  for (int k = 0; k < kMaxPolls && lost.empty(); ++k) {
    watcher.poll({}, kPollStep);
    lost = watcher.take_lost();
  }
  EXPECT_EQ(lost, std::vector<std::int32_t>{5});
}

// 3000 statuses of distinct forged sender ids (one raw writer, as bpe-rogue's flood), then one of
// the world: the boundary counts every forged one as an unknown sender, never more than two
// takes' worth (2 x 256) in one poll, and the world's status still comes through.
/// A raw writer of `kind` in partition `part` (another participant: the rogue), matched with
/// the bus's reader.
struct RawWriter {
  Entity participant, topic, pub, writer;
  RawWriter(int domain, TopicKind kind, const dds_topic_descriptor_t* desc, const std::string& part,
            QosProfile profile) {
    participant = Entity(dds_create_participant(domain, nullptr, nullptr), "participant");
    Qos tq = topic_qos(kind, profile);
    topic = Entity(dds_create_topic(participant.get(), desc, topic_name(kind), tq.get(), nullptr),
                   "topic");
    Qos pq;
    const char* names[] = {part.c_str()};
    dds_qset_partition(pq.get(), 1, names);
    pub = Entity(dds_create_publisher(participant.get(), pq.get(), nullptr), "publisher");
    Qos wq = writer_qos(kind, profile);
    writer = Entity(dds_create_writer(pub.get(), topic.get(), wq.get(), nullptr), "writer");
  }
  bool matched() const {
    dds_publication_matched_status_t st{};
    for (int k = 0; k < kMaxPolls && st.current_count == 0; ++k) {
      std::this_thread::sleep_for(kPollStep);
      dds_get_publication_matched_status(writer.get(), &st);
    }
    return st.current_count == 1;
  }
};

TEST(DdsBus, StatusFloodIsDroppedBeforeTheReaderAndCountedAsUnknown) {
  use_loopback();
  const Scenario scen = paper_scenario();
  DdsBusOptions o = monitor_options(scen, "flood");
  o.read_status = AgentSet::every();
  DdsBus reader(o);

  RawWriter rogue(o.domain, TopicKind::kStatus, Wire<StatusMsg>::descriptor(),
                  o.partition + ".status.0", o.profile);
  ASSERT_TRUE(rogue.matched());
  constexpr int kForged = 3000;
  StatusMsg m;
  m.role = kRoleAgent;
  m.state = kStateRunning;
  m.tick = 1;
  m.rejected_by_kind.assign(kRejectKinds, 0);
  for (int q = 0; q < kForged; ++q) {
    m.header = {5000 + q, 1, 1};
    const Wire<StatusMsg> wire(m);
    ASSERT_GE(dds_write(rogue.writer.get(), wire.sample()), 0);
  }
  ASSERT_EQ(dds_wait_for_acks(rogue.writer.get(), DDS_SECS(10)), DDS_RETCODE_OK);
  DdsBusOptions wo;
  wo.domain = o.domain;
  wo.partition = o.partition;
  wo.write_status = {kWorldId};
  DdsBus world(wo);
  StatusMsg w;
  w.header = {kWorldId, 7, 0};
  w.role = kRoleWorld;
  w.state = kStateRunning;
  w.rejected_by_kind.assign(kRejectKinds, 0);
  world.publish(w);
  ASSERT_TRUE(world.flush(std::chrono::seconds(10)));

  int worlds = 0;
  BusHandlers h;
  h.on_status = [&](const StatusMsg& s) { worlds += (s.header.sender == kWorldId); };
  const auto unknown = static_cast<int>(RejectKind::kUnknownSender);
  for (int k = 0; k < kMaxPolls && (worlds == 0 || reader.boundary()->by_kind()[unknown] <
                                                       static_cast<std::uint64_t>(kForged));
       ++k) {
    reader.poll(h, kPollStep);
  }
  EXPECT_EQ(worlds, 1);
  EXPECT_EQ(reader.boundary()->by_kind()[unknown], static_cast<std::uint64_t>(kForged));
  // The forged ids made no instance in the reader (the key filter), the world's did.
  EXPECT_FALSE(reader.holds_instance(TopicKind::kStatus, 5000));
  EXPECT_FALSE(reader.holds_instance(TopicKind::kStatus, 5000 + kForged - 1));
  EXPECT_TRUE(reader.holds_instance(TopicKind::kStatus, kWorldId));
}

TEST(DdsBus, EstimatesUnderForgedAgentKeysMakeNoReaderInstance) {
  use_loopback();
  const Scenario scen = paper_scenario();
  DdsBusOptions o = monitor_options(scen, "keys");
  o.read_estimate = AgentSet::every();  // KEEP_ALL (lockstep)
  DdsBus reader(o);

  RawWriter rogue(o.domain, TopicKind::kEstimate, Wire<EstimateMsg>::descriptor(),
                  o.partition + ".estimate.0", o.profile);
  ASSERT_TRUE(rogue.matched());
  constexpr int kForged = 20000;
  const int n = scen.n();
  EstimateMsg m;
  m.tick = 0;
  m.p_hat = m.v_hat = m.u = {0.0, 0.0, 0.0};
  for (int q = 0; q <= kForged; ++q) {
    // Agent n + q does not exist; the last one, agent 0, does (its content is the validator's).
    m.agent = q < kForged ? n + q : 0;
    m.header = {m.agent, 1, static_cast<std::uint64_t>(q)};
    const Wire<EstimateMsg> wire(m);
    ASSERT_GE(dds_write(rogue.writer.get(), wire.sample()), 0);
  }
  ASSERT_EQ(dds_wait_for_acks(rogue.writer.get(), DDS_SECS(20)), DDS_RETCODE_OK);
  const auto bad_index = static_cast<int>(RejectKind::kBadIndex);
  BusHandlers h;
  h.on_estimate = [](const EstimateMsg&) {};
  for (int k = 0; k < kMaxPolls &&
                  reader.boundary()->by_kind()[bad_index] < static_cast<std::uint64_t>(kForged);
       ++k) {
    reader.poll(h, kPollStep);
  }
  EXPECT_EQ(reader.boundary()->by_kind()[bad_index], static_cast<std::uint64_t>(kForged));
  EXPECT_FALSE(reader.holds_instance(TopicKind::kEstimate, n));
  EXPECT_FALSE(reader.holds_instance(TopicKind::kEstimate, n + kForged - 1));
  EXPECT_TRUE(reader.holds_instance(TopicKind::kEstimate, 0));
}

// A monitor starved of CPU in lockstep: 200 ticks of truth and of the leader's estimates queue
// up before its next poll. The truth tells the boundary where the run is, so it is taken first:
// none of the estimates may be judged against the tick of the poll before ("too far ahead")
// and lost to the recording.
TEST(DdsBus, ABacklogIsJudgedAgainstTheTruthTakenWithIt) {
  use_loopback();
  const Scenario scen = paper_scenario();
  DdsBusOptions o = monitor_options(scen, "backlog");
  o.keep_whole_run = true;
  o.read_truth = true;
  o.read_estimate = AgentSet::every();
  DdsBus monitor(o);
  DdsBusOptions wo;
  wo.domain = o.domain;
  wo.partition = o.partition;
  wo.write_truth = true;
  DdsBus world(wo);
  DdsBusOptions lo = wo;
  lo.write_truth = false;
  lo.write_estimate = AgentSet::of({1});
  DdsBus leader(lo);
  for (int k = 0; k < kMaxPolls && (monitor.matched_writers(TopicKind::kTruth) < 1 ||
                                    monitor.matched_writers(TopicKind::kEstimate) < 1);
       ++k) {
    std::this_thread::sleep_for(kPollStep);
  }
  const auto d = static_cast<std::size_t>(scen.d);
  const std::size_t dn = d * static_cast<std::size_t>(scen.n());
  constexpr int kTicks = 200;
  int truths = 0, estimates = 0;
  BusHandlers h;
  h.on_truth = [&](const TruthMsg&) { ++truths; };
  h.on_estimate = [&](const EstimateMsg&) { ++estimates; };
  auto publish = [&](int k) {
    const double t = k / scen.rate_hz;
    TruthMsg tr;
    tr.header = {kWorldId, 1, static_cast<std::uint64_t>(k)};
    tr.tick = k;
    tr.t = t;
    tr.p.assign(dn, 0.5);
    tr.v.assign(dn, 0.0);
    tr.p_star.assign(dn, 0.5);
    tr.v_star.assign(dn, 0.0);
    world.publish(tr);
    EstimateMsg e;
    e.header = {1, 1, static_cast<std::uint64_t>(k)};
    e.agent = 1;
    e.tick = k;
    e.t = t;
    e.p_hat.assign(d, 0.5);
    e.v_hat.assign(d, 0.0);
    e.u.assign(d, 0.0);
    leader.publish(e);
  };
  // Tick 0 taken: the monitor knows where the run is. Then it falls behind.
  publish(0);
  for (int k = 0; k < kMaxPolls && (truths < 1 || estimates < 1); ++k) monitor.poll(h, kPollStep);
  ASSERT_EQ(truths, 1);
  for (int k = 1; k < kTicks; ++k) publish(k);
  ASSERT_TRUE(world.flush(std::chrono::seconds(10)));
  ASSERT_TRUE(leader.flush(std::chrono::seconds(10)));
  for (int k = 0; k < kMaxPolls && (truths < kTicks || estimates < kTicks); ++k) {
    monitor.poll(h, kPollStep);
  }
  EXPECT_EQ(truths, kTicks);
  EXPECT_EQ(estimates, kTicks);
  EXPECT_EQ(monitor.boundary()->rejected(), 0U);
}

}  // namespace
}  // namespace bpe::dds

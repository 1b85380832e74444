// The process skeleton of the distributed runtime (dds/process.hpp) and the run fingerprint
// (dds/fingerprint.hpp): refused fingerprints, the bounded peer table, lost and back peers.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/process.hpp"
#include "bpe/scenario/scenario.hpp"

namespace {

namespace fs = std::filesystem;
using bpe::dds::ProcessCore;

std::string scenario_file(const std::string& name) {
  const char* env = std::getenv("BPE_SOURCE_DIR");
  const fs::path src = env != nullptr ? fs::path(env) : fs::path(BPE_SOURCE_DIR_DEFAULT);
  return (src / "scenarios" / name).string();
}

bpe::CheckResult accept() { return {}; }

bpe::StatusMsg status(std::int32_t sender, std::uint32_t incarnation, std::uint64_t fp,
                      std::int32_t state = bpe::kStateRunning) {
  bpe::StatusMsg m;
  m.header = {sender, incarnation, 1};
  m.state = state;
  m.fingerprint = fp;
  return m;
}

TEST(RunFingerprint, SameScenarioElsewhereSameFingerprintAnyOverrideAnother) {
  const std::string path = scenario_file("paper-closed-loop.yaml");
  const bpe::Scenario s = bpe::load_scenario(path);
  const fs::path copy = fs::temp_directory_path() / "bpe-test-fingerprint-copy.yaml";
  fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
  const bpe::Scenario c = bpe::load_scenario(copy.string());
  fs::remove(copy);
  const std::uint64_t fp = bpe::dds::run_fingerprint(s, "lockstep");
  EXPECT_NE(fp, 0u);
  EXPECT_EQ(fp, bpe::dds::run_fingerprint(c, "lockstep"));
  EXPECT_NE(fp, bpe::dds::run_fingerprint(s, "realtime"));
  auto changed = [&](auto edit) {
    bpe::Scenario t = s;
    edit(t);
    return bpe::dds::run_fingerprint(t, "lockstep");
  };
  EXPECT_NE(fp, changed([](bpe::Scenario& t) { t.seed += 1; }));
  EXPECT_NE(fp, changed([](bpe::Scenario& t) { t.rate_hz *= 2; }));
  EXPECT_NE(fp, changed([](bpe::Scenario& t) { t.duration += 1; }));
  EXPECT_NE(fp, changed([](bpe::Scenario& t) { t.noise_on = !t.noise_on; }));
  EXPECT_NE(fp, changed([](bpe::Scenario& t) {
              t.time_model = t.time_model == bpe::TimeModel::kSampled ? bpe::TimeModel::kContinuous
                                                                      : bpe::TimeModel::kSampled;
            }));
  EXPECT_EQ(bpe::dds::fingerprint_hex(0x1234abcdULL), "000000001234abcd");
}

ProcessCore::Options options(std::vector<std::int32_t> peers, std::uint64_t fp) {
  ProcessCore::Options o;
  o.self = bpe::kWorldId;
  o.fingerprint = fp;
  o.peers = std::move(peers);
  return o;
}

TEST(ProcessCore, RefusesAnotherFingerprintAndIgnoresItsIncarnation) {
  ProcessCore core(options({0, 1, bpe::kMonitorId}, 42));
  bool validated = false;
  EXPECT_FALSE(core.on_status(status(1, 7, 43), [&] {
    validated = true;
    return accept();
  }));
  EXPECT_FALSE(validated) << "the fingerprint is judged before the content";
  EXPECT_TRUE(core.refused(1, 7));
  EXPECT_FALSE(core.refused(1, 8));
  EXPECT_FALSE(core.known(1));
  ASSERT_EQ(core.refusals().size(), 1u);
  EXPECT_EQ(core.refusals()[0].fingerprint, 43u);
  EXPECT_TRUE(core.on_status(status(1, 8, 42), accept));
  EXPECT_TRUE(core.known(1));
  EXPECT_EQ(core.peer(1)->incarnation, 8u);
  // A sender announcing none (0) is refused too.
  EXPECT_FALSE(core.on_status(status(0, 9, 0), accept));
}

TEST(ProcessCore, RejectedStatusesLeaveTheTableAlone) {
  ProcessCore core(options({0}, 5));
  bpe::CheckResult reject{bpe::Verdict::kReject, bpe::RejectKind::kBadState, true};
  EXPECT_FALSE(core.on_status(status(0, 1, 5), [&] { return reject; }));
  EXPECT_FALSE(core.known(0));
}

TEST(ProcessCore, TableAndRefusalsStayBoundedUnderAFlood) {
  ProcessCore core(options({0, 1, 2}, 5));
  for (std::int32_t id = 0; id < 100000; ++id) {
    core.on_status(status(id, 1, 5), accept);
    core.on_status(status(id, 2, 6), accept);
  }
  EXPECT_EQ(core.peers().size(), 3u);
  EXPECT_EQ(core.refusals().size(), ProcessCore::kMaxRefusals + 1);  // and the "more" marker
  EXPECT_EQ(core.refusals().back().sender, -1);
  EXPECT_EQ(core.refused_count(), 100000u);
}

TEST(ProcessCore, LostAndBackAndExpectedLosses) {
  ProcessCore::Options o = options({0, 1, 2}, 5);
  o.expected_losses = {1};
  std::vector<std::int32_t> lost, back;
  o.on_lost = [&](std::int32_t id) { lost.push_back(id); };
  o.on_back = [&](std::int32_t id) { back.push_back(id); };
  ProcessCore core(o);
  core.on_bus_lost({0});  // never heard of: not lost (its slot is judged at the start)
  EXPECT_TRUE(lost.empty());
  for (std::int32_t id : {0, 1, 2}) core.on_status(status(id, 1, 5), accept);
  core.on_bus_lost({0, 1, 0});
  EXPECT_EQ(lost, (std::vector<std::int32_t>{0, 1}));
  EXPECT_TRUE(core.lost(0));
  EXPECT_EQ(core.unexpected_losses(), (std::vector<std::int32_t>{0}));
  core.on_status(status(0, 2, 5), accept);  // a new incarnation: back
  EXPECT_EQ(back, (std::vector<std::int32_t>{0}));
  EXPECT_FALSE(core.lost(0));
  EXPECT_EQ(core.unexpected_losses(), (std::vector<std::int32_t>{0})) << "once lost, said so";
  // A peer that is done may go away.
  core.on_status(status(2, 1, 5, bpe::kStateDone), accept);
  core.on_bus_lost({2});
  EXPECT_FALSE(core.lost(2));
  // Silence: a peer not heard of for the timeout is lost, one never heard of counts from `since`.
  ProcessCore quiet(options({0, 1}, 5));
  quiet.on_status(status(0, 1, 5), accept);
  const double now = quiet.peer(0)->last_seen;
  quiet.check_silence({0, 1}, now + 1.0, now, 4.0);
  EXPECT_FALSE(quiet.lost(0));
  EXPECT_FALSE(quiet.lost(1));
  quiet.check_silence({0, 1}, now + 5.0, now, 4.0);
  EXPECT_TRUE(quiet.lost(0));
  EXPECT_TRUE(quiet.lost(1));
}

}  // namespace

// The recording format: messages survive encode / decode bit for bit; a truncated or corrupt
// sample is refused (never read past its end); a recording holds what was committed, also when
// its writer is killed in the middle of a batch; truncated and foreign files are refused with
// a clear error; compare reads run directories.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "bpe/record/bag.hpp"
#include "bpe/record/compare.hpp"
#include "bpe/runtime/validation.hpp"

namespace {

namespace fs = std::filesystem;
using namespace bpe;
using bpe::record::AnyMsg;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("bpe-test-record-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

SensingMsg sensing(int agent, std::int64_t tick) {
  SensingMsg m;
  m.header = {kWorldId, 7, static_cast<std::uint64_t>(tick * 4 + agent)};
  m.agent = agent;
  m.tick = tick;
  m.t = 0.01 * static_cast<double>(tick);
  for (int j = 0; j < 3; ++j) {
    BearingSample b;
    b.neighbor = j;
    b.tick = tick - j;
    b.t = 0.01 * static_cast<double>(tick - j);
    b.g = {std::cos(0.1 * j), std::sin(0.1 * j)};
    m.bearings.push_back(b);
  }
  m.has_fix = agent == 0;
  m.fix_tick = tick;
  if (m.has_fix) m.fix_p = {1.0 / 3.0, -2.5e-300};
  return m;
}

std::vector<AnyMsg> one_of_each() {
  std::vector<AnyMsg> out;
  out.emplace_back(sensing(2, 11));
  EstimateMsg e;
  e.header = {1, 3, 99};
  e.agent = 1;
  e.tick = 5;
  e.t = 0.05;
  e.p_hat = {1.5, -0.25};
  e.v_hat = {0.0, 1e-17};
  e.u = {3.0, 4.0};
  e.edges.push_back({4, {0.1, 0.2}, {0.3, 0.4}});
  e.heard = {{0, 4}, {2, -1}, {kWorldId, 5}};
  e.ran_at = 0.0612345678901234;
  out.emplace_back(e);
  CommandMsg c;
  c.header = {1, 3, 100};
  c.agent = 1;
  c.tick = 5;
  c.u = {3.0, 4.0};
  out.emplace_back(c);
  TruthMsg t;
  t.header = {kWorldId, 7, 5};
  t.tick = 5;
  t.t = 0.05;
  t.p = {1, 2, 3, 4};
  t.v = {5, 6, 7, 8};
  t.p_star = {1, 2, 3, 4.5};
  t.v_star = {0, 0, 0, -1};
  out.emplace_back(t);
  ClockMsg k;
  k.header = {kWorldId, 7, 6};
  k.tick = 5;
  k.t = 0.05;
  k.state = kClockFinished;
  out.emplace_back(k);
  StatusMsg s;
  s.header = {kEstimatorId, 9, 1};
  s.role = kRoleEstimator;
  s.state = kStateRunning;
  s.tick = 5;
  s.rejected_by_kind.assign(static_cast<std::size_t>(kRejectKinds), 0);
  s.rejected_by_kind[2] = 3;
  s.fingerprint = 0x0123456789abcdefULL;
  out.emplace_back(s);
  return out;
}

TEST(RecordCodec, EveryTopicSurvivesEncodeAndDecodeBitForBit) {
  for (const AnyMsg& m : one_of_each()) {
    const std::vector<std::uint8_t> bytes = record::encode(m);
    std::string error;
    const auto back = record::decode(record::topic_of(m), bytes.data(), bytes.size(), &error);
    ASSERT_TRUE(back) << record::topic_name(record::topic_of(m)) << ": " << error;
    EXPECT_EQ(back->index(), m.index());
    EXPECT_EQ(record::encode(*back), bytes) << record::topic_name(record::topic_of(m));
    EXPECT_EQ(record::header_of(*back).seq, record::header_of(m).seq);
    EXPECT_EQ(record::tick_of(*back), record::tick_of(m));
  }
  const auto s = record::encode(AnyMsg(sensing(0, 3)));
  const auto back = record::decode(0, s.data(), s.size());
  ASSERT_TRUE(back);
  const auto& m = std::get<SensingMsg>(*back);
  EXPECT_EQ(m.fix_p, (Payload{1.0 / 3.0, -2.5e-300}));
  EXPECT_EQ(m.bearings.size(), 3u);
  EXPECT_EQ(m.bearings[2].tick, 1);
}

// The real-time timing of an estimate (EstimateMsg::heard, ran_at) goes through the DDS
// conversion and the stored CDR bit for bit; an estimate of a writer that has no such fields
// (an older recording: the appendable type's trailing members missing) decodes without it.
TEST(RecordCodec, EstimateTimingSurvivesBitForBitAndOlderSamplesHaveNone) {
  EstimateMsg e = std::get<EstimateMsg>(one_of_each()[1]);
  e.heard = {{0, 4}, {2, -1}, {kWorldId, std::numeric_limits<std::int64_t>::max()}};
  e.ran_at = std::nextafter(0.0612345678901234, 1.0);
  const std::vector<std::uint8_t> bytes = record::encode(AnyMsg(e));
  const auto back = record::decode(1, bytes.data(), bytes.size());
  ASSERT_TRUE(back);
  const EstimateMsg& m = std::get<EstimateMsg>(*back);
  ASSERT_EQ(m.heard.size(), e.heard.size());
  for (std::size_t q = 0; q < e.heard.size(); ++q) {
    EXPECT_EQ(m.heard[q].sender, e.heard[q].sender);
    EXPECT_EQ(m.heard[q].tick, e.heard[q].tick);
  }
  EXPECT_EQ(std::bit_cast<std::uint64_t>(m.ran_at), std::bit_cast<std::uint64_t>(e.ran_at));
  EXPECT_EQ(m.edges.size(), 1u);

  // The same estimate as an older writer sent it: XCDR2, the struct's DHEADER (its size) right
  // after the 4-byte encapsulation header, the two trailing members (the heard sequence's
  // DHEADER and length, both 0, and the 8-byte clock) cut off the end.
  EstimateMsg plain = e;
  plain.heard.clear();
  plain.ran_at = 0.0;
  std::vector<std::uint8_t> old = record::encode(AnyMsg(plain));
  ASSERT_EQ(old[1] & 0x0e, 0x08) << "expected D_CDR2 (appendable, XCDR2)";
  ASSERT_EQ(old[3] & 3, 0) << "no end padding";
  const bool little = (old[1] & 1) != 0;
  ASSERT_TRUE(little);
  std::uint32_t dheader = 0;
  std::memcpy(&dheader, old.data() + 4, 4);
  ASSERT_EQ(dheader, old.size() - 8);
  old.resize(old.size() - 16);
  dheader -= 16;
  std::memcpy(old.data() + 4, &dheader, 4);
  std::string error;
  const auto older = record::decode(1, old.data(), old.size(), &error);
  ASSERT_TRUE(older) << error;
  const EstimateMsg& o = std::get<EstimateMsg>(*older);
  EXPECT_TRUE(o.heard.empty());
  EXPECT_EQ(o.ran_at, 0.0);
  EXPECT_EQ(o.tick, e.tick);
  EXPECT_EQ(o.u, e.u);
  EXPECT_EQ(o.edges.size(), 1u);
}

TEST(RecordCodec, TruncatedOrCorruptSamplesAreRefused) {
  const std::vector<std::uint8_t> bytes = record::encode(AnyMsg(sensing(1, 4)));
  int refused = 0;
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    std::string error;
    if (!record::decode(0, bytes.data(), len, &error)) {
      ++refused;
      EXPECT_FALSE(error.empty());
    }
  }
  // Every prefix that cuts into the bearings is refused (the last bytes may be padding).
  EXPECT_GE(refused, static_cast<int>(bytes.size()) - 8);
  std::vector<std::uint8_t> bad = bytes;
  bad[0] = 0x7f;  // unknown encapsulation
  std::string error;
  EXPECT_FALSE(record::decode(0, bad.data(), bad.size(), &error));
  EXPECT_NE(error.find("encapsulation"), std::string::npos) << error;
  // A sequence length far beyond the buffer (the bearings' count, after the header).
  bad = bytes;
  for (std::size_t k = 4; k + 4 <= bad.size(); k += 4) {
    std::vector<std::uint8_t> b = bytes;
    b[k] = b[k + 1] = b[k + 2] = 0xff;
    b[k + 3] = 0x7f;
    (void)record::decode(0, b.data(), b.size());  // must not crash or read past the end
  }
  EXPECT_FALSE(record::decode(9, bytes.data(), bytes.size(), &error));
}

std::uint64_t count_rows(const std::string& path) { return record::BagReader(path).rows().size(); }

TEST(RecordBag, WriterAndReaderAgreeAndInfoCountsGaps) {
  const fs::path dir = temp_dir("rw");
  const std::string path = (dir / "run.db3").string();
  {
    record::BagWriter w(path);
    w.set_meta("mode", "lockstep");
    for (std::int64_t k = 0; k < 10; ++k) {
      if (k == 6) continue;  // a missing tick of agent 2
      SensingMsg sm = sensing(2, k);
      sm.header.seq = static_cast<std::uint64_t>(k);  // one seq per tick: tick 6 is one seq gap
      const AnyMsg m(sm);
      record::StoredSample s{0, 1000 + k, 2000 + k, record::encode(m)};
      ASSERT_TRUE(w.add(s, &m));
    }
    ASSERT_TRUE(w.commit());
    EXPECT_EQ(w.stored(), 9u);
    EXPECT_EQ(w.failed(), 0u);
  }
  record::BagReader r(path);
  EXPECT_EQ(r.meta("mode"), "lockstep");
  EXPECT_EQ(r.meta("format_version"), std::to_string(record::kFormatVersion));
  const auto rows = r.rows({0});
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(*rows[0].sender, kWorldId);
  EXPECT_EQ(*rows[0].agent, 2);
  EXPECT_EQ(*rows[8].tick, 9);
  EXPECT_EQ(rows[8].source_ns, 1009);
  EXPECT_TRUE(r.rows({3}).empty());
  const record::BagInfo info = record::bag_info(path);
  EXPECT_EQ(info.samples, 9u);
  ASSERT_EQ(info.topics[0].senders.size(), 1u);
  EXPECT_EQ(info.topics[0].senders[0].tick_gaps, 1u);
  EXPECT_EQ(info.topics[0].senders[0].seq_gaps, 1u);
  EXPECT_NE(record::format_info(info).find("INCOMPLETE"), std::string::npos);
  fs::remove_all(dir);
}

TEST(RecordBag, AWriterKilledMidBatchLeavesItsCommittedBatches) {
  const fs::path dir = temp_dir("kill");
  const std::string path = (dir / "run.db3").string();
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    record::BagWriter w(path);
    w.set_meta("complete", "0");
    for (std::int64_t k = 0; k < 300; ++k) {
      const AnyMsg m(sensing(0, k));
      w.add({0, k, k, record::encode(m)}, &m);
      if (k % 100 == 99) w.commit();
    }
    // 50 more in an open batch, then the parent kills this process.
    for (std::int64_t k = 300; k < 350; ++k) {
      const AnyMsg m(sensing(0, k));
      w.add({0, k, k, record::encode(m)}, &m);
    }
    const char ready = 'r';
    (void)!write(fds[1], &ready, 1);
    pause();
    _exit(0);
  }
  close(fds[1]);
  char c = 0;
  ASSERT_EQ(read(fds[0], &c, 1), 1);
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(count_rows(path), 300u);
  record::BagReader r(path);
  EXPECT_EQ(r.meta("complete"), "0");
  fs::remove_all(dir);
}

TEST(RecordBag, TruncatedCorruptAndForeignFilesAreRefusedClearly) {
  const fs::path dir = temp_dir("corrupt");
  const std::string path = (dir / "run.db3").string();
  {
    record::BagWriter w(path);
    for (std::int64_t k = 0; k < 2000; ++k) {
      const AnyMsg m(sensing(static_cast<int>(k % 4), k / 4));
      w.add({0, k, k, record::encode(m)}, &m);
    }
    w.commit();
  }
  auto refused = [](const std::string& p, const std::string& what) {
    try {
      record::bag_info(p);
    } catch (const record::BagError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(p, 0), 0u) << e.what();
      return true;
    }
    return false;
  };
  const auto size = fs::file_size(path);
  ASSERT_GT(size, 8192u);
  const std::string cut = (dir / "cut.db3").string();
  fs::copy_file(path, cut);
  fs::resize_file(cut, size / 2);
  EXPECT_TRUE(refused(cut, "corrupt or truncated"));
  const std::string garbled = (dir / "garbled.db3").string();
  fs::copy_file(path, garbled);
  {
    std::fstream f(garbled, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 3));
    const std::string junk(4096, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  EXPECT_TRUE(refused(garbled, "corrupt or truncated"));
  const std::string text = (dir / "text.db3").string();
  std::ofstream(text) << "not a database at all, just some text that is long enough";
  EXPECT_TRUE(refused(text, "not a recording"));
  const std::string empty = (dir / "empty.db3").string();
  std::ofstream{empty};
  EXPECT_TRUE(refused(empty, "not a recording"));
  EXPECT_TRUE(refused((dir / "none.db3").string(), "no such recording"));
  fs::remove_all(dir);
}

TEST(RecordCompare, ReadsRunDirectoriesAndNamesTheBadLine) {
  const fs::path dir = temp_dir("compare");
  fs::create_directories(dir / "a");
  std::ofstream(dir / "a" / "timeseries.csv")
      << "t,err_p,err_v,track_p,track_v\n0,4,2,1,1\n0.5,2,1,0.5,0.5\n1,1,0.5,0.25,0.25\n";
  const record::CompareEntry e = record::read_entry((dir / "a").string());
  EXPECT_EQ(e.rows, 3u);
  EXPECT_EQ(e.err_p.initial, 4.0);
  EXPECT_EQ(e.err_p.final, 1.0);
  EXPECT_EQ(e.err_p.max, 4.0);
  EXPECT_EQ(e.err_p.rms_last20, 1.0);  // only t = 1 is in the last 20%
  EXPECT_EQ(e.label, "a");
  EXPECT_NE(record::compare_table({e}).find("a "), std::string::npos);
  fs::create_directories(dir / "b");
  std::ofstream(dir / "b" / "timeseries.csv")
      << "t,err_p,err_v,track_p,track_v\n0,1,2,3,4\n0.1,x,2,3,4\n";
  try {
    record::read_entry((dir / "b").string());
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& ex) {
    EXPECT_NE(std::string(ex.what()).find("timeseries.csv:3:"), std::string::npos) << ex.what();
  }
  EXPECT_THROW(record::read_entry((dir / "missing").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace

// The replay of a real-time recording with the run's timing (docs/recording.md, "Real-time
// recordings: the run's timing"), without DDS: an in-process real-time run whose samples reach
// each receiver after random delays (whole ticks, in order per sender and receiver, as reliable
// DDS delivers them; late sensing too) and whose vehicles skip random ticks (overruns) is
// recorded as bpe-record stores it. Replayed with its own settings it gives the run's rows bit
// for bit; under the link model it does not. A recording without the timing falls back and
// says why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <deque>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "bpe/record/bag.hpp"
#include "bpe/record/replay.hpp"
#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/world_node.hpp"
#include "test_runtime_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace bpe;
using bpe::record::AnyMsg;

struct Recorded {
  std::string path;
  std::vector<Row> rows;
  int skipped = 0;
};

/// The run: world, agents, the monitor's Recorder; every sample of the world and of the agents
/// into a bag. `timing`: the agents' estimates keep their heard / ran_at (else cleared, as an
/// older writer sent them).
Recorded run_and_record(const Scenario& s, const std::string& path, bool timing) {
  const std::int64_t K = num_intervals(s);
  const int n = s.n();
  const double h = 1.0 / s.rate_hz;
  WorldNode world(s, 1);
  std::vector<AgentNode> agents;
  for (int i = 0; i < n; ++i) agents.emplace_back(s, i, 1, 0);
  Recorder recorder(s);
  record::BagWriter w(path);
  w.set_meta("mode", "realtime");
  w.set_meta("scenario_yaml", to_yaml(s));
  std::int64_t clock_ns = 0;
  auto store = [&](AnyMsg m) {
    ASSERT_TRUE(w.add({record::topic_of(m), clock_ns, clock_ns, record::encode(m)}, &m));
    ++clock_ns;
  };
  // Per receiver, what is on its way: (arrival tick, sample), in order per sender.
  struct InFlight {
    std::int64_t at;
    std::variant<SensingMsg, EstimateMsg> m;
  };
  std::vector<std::deque<InFlight>> to(static_cast<std::size_t>(n));
  std::vector<std::vector<std::int64_t>> last_at(static_cast<std::size_t>(n),
                                                 std::vector<std::int64_t>(n + 1, 0));
  std::mt19937_64 rng(11);
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto send = [&](int receiver, int sender_slot, std::int64_t at, auto m) {
    auto& prev = last_at[static_cast<std::size_t>(receiver)][static_cast<std::size_t>(sender_slot)];
    prev = std::max(prev, at);  // in order per sender and receiver
    to[static_cast<std::size_t>(receiver)].push_back({prev, std::move(m)});
  };
  Recorded out;
  out.path = path;
  for (std::int64_t k = 0; k <= K; ++k) {
    const WorldOutput& wo = world.begin_tick(k);
    store(wo.truth);
    recorder.on_truth(wo.truth);
    for (const SensingMsg& m : wo.sensing) {
      store(m);
      send(m.agent, n, k + uniform(0, 2) / 2, m);  // now and then a tick late
    }
    for (int i = 0; i < n; ++i) {
      auto& q = to[static_cast<std::size_t>(i)];
      for (auto it = q.begin(); it != q.end();) {
        if (it->at > k) {
          ++it;
          continue;
        }
        if (auto* sm = std::get_if<SensingMsg>(&it->m)) {
          agents[i].on_sensing(*sm);
        } else {
          agents[i].on_estimate(std::get<EstimateMsg>(it->m));
        }
        it = q.erase(it);
      }
      if (k > 0 && uniform(0, 19) == 0) {  // an overrun: the vehicle skips the tick
        ++out.skipped;
        continue;
      }
      const double now = static_cast<double>(k) * h + 0.5 * h + 1e-4 * uniform(0, 50);
      AgentOutput o = agents[i].step_realtime(k, now);
      EXPECT_EQ(o.estimate.ran_at, now);
      EXPECT_FALSE(o.estimate.heard.empty());
      if (!timing) {
        o.estimate.heard.clear();
        o.estimate.ran_at = 0.0;
      }
      store(o.estimate);
      store(o.command);
      world.on_command(o.command);
      recorder.on_estimate(o.estimate);
      for (int j : s.graph.neighbors(i)) send(j, i, k + uniform(1, 4), o.estimate);
    }
    world.end_tick_realtime(k);
    recorder.complete_before(k + 1);  // a skipped tick: the estimate in hand at the tick
  }
  EXPECT_TRUE(w.commit());
  recorder.finish();
  out.rows = recorder.take_rows();
  return out;
}

bool same_rows(const std::vector<Row>& a, const std::vector<Row>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t r = 0; r < a.size(); ++r) {
    if (a[r].tick != b[r].tick || a[r].err_p_i != b[r].err_p_i || a[r].err_v_i != b[r].err_v_i) {
      return false;
    }
  }
  return true;
}

class ReplayTiming : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("bpe-test-replay-timing-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    s_ = test::shipped_scenario("paper-closed-loop");
    s_.duration = 2.0;
    s_.time_model = TimeModel::kSampled;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  Scenario s_;
};

TEST_F(ReplayTiming, RealTimeRunWithRandomArrivalsReplaysBitForBit) {
  const Recorded run = run_and_record(s_, (dir_ / "run.db3").string(), true);
  ASSERT_EQ(run.rows.size(), static_cast<std::size_t>(num_intervals(s_) + 1));
  EXPECT_GT(run.skipped, 0);
  const record::BagReader bag(run.path);
  const record::ReplayResult timed = record::replay(bag, {});
  EXPECT_EQ(timed.timing, "recorded");
  EXPECT_TRUE(timed.fallback.empty()) << timed.fallback;
  EXPECT_EQ(timed.node_ticks + static_cast<std::uint64_t>(run.skipped),
            static_cast<std::uint64_t>(s_.n() * (num_intervals(s_) + 1)));
  EXPECT_EQ(timed.unrecorded, 0u);
  EXPECT_TRUE(same_rows(timed.result.rows, run.rows)) << "the replay differs from the run";

  record::ReplayOptions model;
  model.link_model = true;
  const record::ReplayResult m = record::replay(bag, model);
  EXPECT_EQ(m.timing, "link model");
  EXPECT_TRUE(m.fallback.empty());
  EXPECT_FALSE(same_rows(m.result.rows, run.rows)) << "the link model cannot tell the delays";

  // Other gains on the same trace: it replays (the question the timing answers).
  record::ReplayOptions gains;
  gains.set = {{"observer.kappa_o1", "20"}};
  const record::ReplayResult g = record::replay(bag, gains);
  EXPECT_EQ(g.timing, "recorded");
  EXPECT_FALSE(same_rows(g.result.rows, run.rows));
  // The other observer: no timing of the estimator's links exists; the link model, said why.
  record::ReplayOptions central;
  central.observer = "centralized";
  const record::ReplayResult c = record::replay(bag, central);
  EXPECT_EQ(c.timing, "link model");
  EXPECT_NE(c.fallback.find("no centralized estimator"), std::string::npos) << c.fallback;
}

TEST_F(ReplayTiming, ARecordingWithoutTheTimingFallsBackToTheLinkModel) {
  const Recorded run = run_and_record(s_, (dir_ / "old.db3").string(), false);
  const record::BagReader bag(run.path);
  const record::ReplayResult r = record::replay(bag, {});
  EXPECT_EQ(r.timing, "link model");
  EXPECT_NE(r.fallback.find("carry no timing"), std::string::npos) << r.fallback;
  record::ReplayOptions model;
  model.link_model = true;
  EXPECT_TRUE(same_rows(r.result.rows, record::replay(bag, model).result.rows));
}

}  // namespace

// Same inputs -> bit-identical timeseries.csv, in both time models, with noise, latency, jitter
// and loss; and the seed really drives every random decision. The number of threads that step
// the agents (SimOptions::threads) changes nothing either: rows, link statistics, events.

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

#include "bpe/report/report.hpp"
#include "bpe/runtime/simulator.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

std::string csv_of(const Scenario& s) { return report::timeseries_csv(simulate(s).rows, s.n()); }

TEST(SimDeterminism, SampledLossyNoisyRunIsBitIdenticalAndSeedDriven) {
  Scenario s = test::shipped_scenario("paper-closed-loop-lossy");
  s.duration = 5.0;
  const std::string a = csv_of(s);
  const std::string b = csv_of(s);
  EXPECT_EQ(a, b);
  s.seed += 1;
  EXPECT_NE(a, csv_of(s));
}

TEST(SimDeterminism, ContinuousNoisyRunIsBitIdentical) {
  Scenario s = test::shipped_scenario("paper-decentralized");
  s.time_model = TimeModel::kContinuous;
  s.duration = 3.0;
  const std::string a = csv_of(s);
  EXPECT_EQ(a, csv_of(s));
  s.seed += 1;
  EXPECT_NE(a, csv_of(s));
}

TEST(SimDeterminism, CentralizedSampledRunIsBitIdentical) {
  Scenario s = test::shipped_scenario("paper-centralized");
  s.duration = 3.0;
  s.network.neighbor = {0.02, 0.01, 0.1};
  EXPECT_EQ(csv_of(s), csv_of(s));
}

// The run's rows and its summary.json (per-link statistics, events, faults) with `threads`.
std::string run_with_threads(const Scenario& s, int threads) {
  SimOptions o;
  o.threads = threads;
  const SimResult r = simulate(s, {}, o);
  return report::timeseries_csv(r.rows, s.n(), report::has_process_faults(s)) +
         report::summary_json(s, r.summary, {}, {});
}

// `name` with `faults` appended, `duration` s: the same outputs with each number of threads as
// with one.
void expect_thread_count_changes_nothing(const std::string& name, const std::string& faults,
                                         double duration, std::initializer_list<int> threads) {
  Scenario s = test::scenario_with(name, faults);
  s.duration = duration;
  const std::string one = run_with_threads(s, 1);
  for (int t : threads) EXPECT_EQ(one, run_with_threads(s, t)) << name << ", " << t << " threads";
}

TEST(SimDeterminism, ThreadCountChangesNothingUnderFaults) {
  // Every kind of fault a vehicle's inbox sees, a crash with restart (a new node inside the
  // threaded step) and a pause, on the lossy closed loop.
  const std::string faults =
      "network: {neighbor: {latency: 0.01, jitter: 0.02, loss: 0.05}, sensing: {loss: 0.05}}\n"
      "faults:\n"
      "  - {kind: loss, from: 1, until: 3, p: 0.2}\n"
      "  - {kind: duplicate, p: 0.2}\n"
      "  - {kind: reorder, from: 1, until: 4, p: 0.1, extra: 0.05}\n"
      "  - {kind: partition, from: 2, until: 2.5, groups: [[1], [2, 3, 4]]}\n"
      "  - {kind: crash, agent: 3, at: 3, restart: 3.5}\n"
      "  - {kind: pause, agent: 4, from: 4, until: 4.5}\n";
  // 3 threads: chunks of 2, 2 and none; 8: more threads than agents.
  expect_thread_count_changes_nothing("paper-closed-loop", faults, 5.0, {2, 3, 8});
}

TEST(SimDeterminism, ThreadCountChangesNothingPrescribedWithLateLostSensing) {
  // Prescribed motion (the world plays the trajectories per agent on the threads), sensing
  // latency, loss and burst loss (the emulator's chains advance in call order), an outage.
  const std::string faults =
      "network: {neighbor: {latency: 0.02, jitter: 0.01}, sensing: {latency: 0.02, jitter: "
      "0.02, loss: 0.1}}\n"
      "faults:\n"
      "  - {kind: burst_loss, from: 0.5, p_enter: 0.1, p_leave: 0.3, p_bad: 0.9, p_good: 0.01}\n"
      "  - {kind: sensing_outage, from: 1, until: 1.5, agents: [2]}\n";
  expect_thread_count_changes_nothing("paper-decentralized", faults, 3.0, {2, 3});
}

TEST(SimDeterminism, ThreadCountChangesNothingCentralized) {
  expect_thread_count_changes_nothing(
      "paper-centralized", "network: {neighbor: {latency: 0.02, jitter: 0.01, loss: 0.1}}\n", 3.0,
      {2});
}

TEST(SimDeterminism, DivergedRunNamesTheSameAgentWithThreads) {
  // The paper's leader cut off for 5 s (test_runtime_faults.cpp, ADivergedRunStopsWithRunDiverged):
  // the refused estimates stall a node, and the error names the same tick and the first agent
  // that cannot run, whatever the threads.
  std::string text = test::read_text(test::source_dir() + "/scenarios/paper-closed-loop.yaml");
  const std::size_t at = text.find("\nduration: 10\n");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "\nduration: 16\n");
  text += "faults:\n  - {kind: partition, from: 8, until: 13, groups: [[1], [2, 3, 4]]}\n";
  const Scenario s = parse_scenario(text, "leader-cut-off.yaml");
  std::string message[2];
  for (int t = 1; t <= 2; ++t) {
    SimOptions o;
    o.threads = t;
    try {
      (void)simulate(s, {}, o);
    } catch (const RunDiverged& e) {
      message[t - 1] = e.what();
    }
  }
  EXPECT_NE(message[0].find("tick "), std::string::npos) << "the run did not diverge";
  EXPECT_EQ(message[0], message[1]);
}

}  // namespace
}  // namespace bpe

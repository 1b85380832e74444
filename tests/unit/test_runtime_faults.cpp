// Fault schedules at run time (scenarios/README.md, "Fault schedules"):
//  - the link model (NetworkEmulator) built from a parsed schedule: every fault kind does what
//    the README says to the samples stamped in its window and to nothing else, its statistics
//    match the configured probabilities, and every decision is a pure function;
//  - the in-process sampled simulator with a schedule: reproducible, the per-window link counts,
//    the held rows and lost / back events of crashes and pauses, duplicates and reordered samples
//    that are never used, and the fault-window metrics against the fault-free reference.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "bpe/runtime/fault_metrics.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/simulator.hpp"
#include "link_stats.hpp"  // detail::Inbox (runtime/src)
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

constexpr std::int64_t kNumStamps = 100000;
constexpr double kRel = 0.10;  // relative tolerance of the measured rates (several sigma at 1e5)

// ---- Scenarios with a schedule --------------------------------------------------------------

using test::read_text;
using test::scenario_with;

/// The paper's graph (agents 1..4, edges 1-2, 2-3, 3-4, 1-4; 100 Hz) with a schedule.
Scenario paper(const std::string& extra) { return scenario_with("paper-decentralized", extra); }

/// The directed neighbour links of s (0-based).
std::vector<std::pair<int, int>> directed_links(const Scenario& s) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < s.n(); ++i) {
    for (int j : s.graph.neighbors(i)) out.emplace_back(i, j);
  }
  return out;
}

double fraction(std::int64_t count, std::int64_t of) {
  return static_cast<double>(count) / static_cast<double>(of);
}

void expect_rel(double measured, double expected, double rel, const std::string& what) {
  EXPECT_NEAR(measured, expected, rel * expected) << what;
}

bool same_decision(const LinkDecision& a, const LinkDecision& b) {
  return a.dropped == b.dropped && a.delay == b.delay && a.delivery_tick == b.delivery_tick &&
         a.arrival_time == b.arrival_time && a.cause == b.cause && a.duplicate == b.duplicate &&
         a.held == b.held;
}

// ---- 1. The link model ---------------------------------------------------------------------

TEST(FaultEmulation, PartitionCutsOnlyBetweenGroupsAndOnlyInsideItsWindow) {
  const Scenario s =
      paper("faults:\n  - {kind: partition, from: 2, until: 4, groups: [[1, 2], [3, 4]]}\n");
  ASSERT_EQ(s.faults.size(), 1u);
  const NetworkEmulator emu(s);
  auto group = [](int a) { return a <= 1 ? 0 : 1; };  // 0-based: {0, 1} | {2, 3}
  int cut_links = 0, inner_links = 0;
  for (const auto& [from, to] : directed_links(s)) {
    const bool cut = group(from) != group(to);
    (cut ? cut_links : inner_links) += 1;
    for (std::int64_t k = 0; k < 1000; ++k) {
      const LinkDecision dec = emu.neighbor(from, to, k);
      const bool inside = k >= 200 && k < 400;
      EXPECT_EQ(dec.dropped, cut && inside) << from + 1 << "->" << to + 1 << " stamp " << k;
      EXPECT_EQ(dec.cause, cut && inside ? DropCause::kPartition : DropCause::kNone);
      if (!dec.dropped) {
        EXPECT_EQ(dec.delivery_tick, k + 1);
      }
    }
  }
  EXPECT_EQ(cut_links, 4);  // 2<->3, 1<->4
  EXPECT_EQ(inner_links, 4);
  // Bearings are physical sensing: a partition does not touch them.
  for (std::int64_t k = 200; k < 400; ++k) {
    EXPECT_FALSE(emu.sensing(1, 2, k).dropped);
    EXPECT_FALSE(emu.sensing(0, 3, k).dropped);
  }
}

TEST(FaultEmulation, BernoulliLossMatchesPAndComposesWithTheBaseLoss) {
  const Scenario fault_only = paper("faults:\n  - {kind: loss, p: 0.3}\n");
  const Scenario both =
      paper("network: {neighbor: {loss: 0.2}}\nfaults:\n  - {kind: loss, p: 0.3}\n");
  const Scenario one_link = paper("faults:\n  - {kind: loss, links: [[2, 1]], p: 0.3}\n");
  const NetworkEmulator a(fault_only), b(both), c(one_link);
  std::int64_t lost_a = 0, lost_b = 0, lost_c = 0, lost_c_other = 0, fault_cause = 0;
  for (std::int64_t k = 0; k < kNumStamps; ++k) {
    const LinkDecision da = a.neighbor(0, 1, k);
    lost_a += da.dropped ? 1 : 0;
    if (da.dropped) {
      EXPECT_EQ(da.cause, DropCause::kFaultLoss);
      ++fault_cause;
    }
    lost_b += b.neighbor(0, 1, k).dropped ? 1 : 0;
    lost_c += c.neighbor(1, 0, k).dropped ? 1 : 0;        // the listed direction 2 -> 1
    lost_c_other += c.neighbor(0, 1, k).dropped ? 1 : 0;  // not the reverse
  }
  expect_rel(fraction(lost_a, kNumStamps), 0.3, kRel, "loss p=0.3");
  expect_rel(fraction(lost_b, kNumStamps), 1.0 - (1.0 - 0.2) * (1.0 - 0.3), kRel,
             "base loss 0.2 and fault loss 0.3");
  expect_rel(fraction(lost_c, kNumStamps), 0.3, kRel, "loss on [2, 1]");
  EXPECT_EQ(lost_c_other, 0);
  EXPECT_EQ(fault_cause, lost_a);
}

TEST(FaultEmulation, LossActsOnlyInsideItsWindow) {
  const NetworkEmulator emu(paper("faults:\n  - {kind: loss, from: 3, until: 5, p: 1}\n"));
  for (std::int64_t k = 0; k < 1000; ++k) {
    EXPECT_EQ(emu.neighbor(3, 2, k).dropped, k >= 300 && k < 500) << k;
  }
}

// Runs of consecutive drops on one link's decisions.
struct Bursts {
  std::int64_t lost = 0;
  std::vector<std::int64_t> runs;
  double mean_run() const {
    return runs.empty()
               ? 0.0
               : static_cast<double>(std::accumulate(runs.begin(), runs.end(), std::int64_t{0})) /
                     static_cast<double>(runs.size());
  }
};

Bursts bursts(const std::vector<char>& dropped) {
  Bursts b;
  std::int64_t run = 0;
  for (char x : dropped) {
    if (x != 0) {
      ++b.lost;
      ++run;
    } else if (run > 0) {
      b.runs.push_back(run);
      run = 0;
    }
  }
  if (run > 0) b.runs.push_back(run);
  return b;
}

std::vector<char> drops(const NetworkEmulator& emu, int from, int to, std::int64_t n) {
  std::vector<char> out(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) out[k] = emu.neighbor(from, to, k).dropped ? 1 : 0;
  return out;
}

TEST(FaultEmulation, GilbertElliottLossRateAndMeanBurstLength) {
  // p_bad = 1, p_good = 0: every burst of the bad state is a run of drops of mean 1 / p_leave.
  {
    const double p_enter = 0.05, p_leave = 0.25;
    const NetworkEmulator emu(
        paper("faults:\n  - {kind: burst_loss, links: [[1, 2]], p_enter: 0.05, p_leave: 0.25, "
              "p_bad: 1}\n"));
    const Bursts b = bursts(drops(emu, 0, 1, kNumStamps));
    expect_rel(fraction(b.lost, kNumStamps), p_enter / (p_enter + p_leave), kRel, "loss rate");
    expect_rel(b.mean_run(), 1.0 / p_leave, kRel, "mean burst length");
    for (std::int64_t k = 0; k < 1000; ++k) {
      EXPECT_FALSE(emu.neighbor(1, 0, k).dropped) << "the reverse direction is not listed";
    }
  }
  // A lossy good state and a leaky bad state: (p_leave p_good + p_enter p_bad) / (p_enter +
  // p_leave).
  {
    const double p_enter = 0.1, p_leave = 0.3, p_bad = 0.8, p_good = 0.05;
    const NetworkEmulator emu(paper(
        "faults:\n  - {kind: burst_loss, p_enter: 0.1, p_leave: 0.3, p_bad: 0.8, p_good: 0.05}\n"));
    const Bursts b = bursts(drops(emu, 2, 3, kNumStamps));
    expect_rel(fraction(b.lost, kNumStamps),
               (p_leave * p_good + p_enter * p_bad) / (p_enter + p_leave), kRel,
               "loss rate with p_good > 0, p_bad < 1");
  }
}

TEST(FaultEmulation, GilbertElliottChainsAreIndependentPerDirectedLink) {
  const Scenario s =
      paper("faults:\n  - {kind: burst_loss, p_enter: 0.05, p_leave: 0.25, p_bad: 1}\n");
  const NetworkEmulator emu(s);
  const std::vector<char> a = drops(emu, 0, 1, kNumStamps);
  auto correlation = [](const std::vector<char>& x, const std::vector<char>& y) {
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      mx += x[k];
      my += y[k];
    }
    mx /= static_cast<double>(x.size());
    my /= static_cast<double>(y.size());
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      sxy += (x[k] - mx) * (y[k] - my);
      sxx += (x[k] - mx) * (x[k] - mx);
      syy += (y[k] - my) * (y[k] - my);
    }
    return sxy / std::sqrt(sxx * syy);
  };
  for (const auto& [from, to] : directed_links(s)) {
    if (from == 0 && to == 1) continue;
    const std::vector<char> b = drops(emu, from, to, kNumStamps);
    expect_rel(fraction(bursts(b).lost, kNumStamps), 0.05 / 0.3, kRel, "every link");
    // Independent chains: uncorrelated (standard error ~0.005 here); one shared chain gives 1.
    EXPECT_LT(std::abs(correlation(a, b)), 0.05) << "1->2 vs " << from + 1 << "->" << to + 1;
  }
}

TEST(FaultEmulation, DelayAddsLatencyAndJitterInsideItsWindowOnly) {
  const Scenario s = paper(
      "network: {neighbor: {latency: 0.02}}\n"
      "faults:\n  - {kind: delay, from: 2, until: 6, links: [[4, 1]], latency: 0.05, jitter: "
      "0.02}\n");
  const NetworkEmulator emu(s);
  const double h = 0.01;
  double sum = 0.0, lo = 1e9, hi = -1e9;
  int inside = 0;
  for (std::int64_t k = 0; k < 1000; ++k) {
    const LinkDecision dec = emu.neighbor(3, 0, k);
    const LinkDecision other = emu.neighbor(0, 3, k);  // the reverse direction: base only
    EXPECT_FALSE(dec.dropped);
    EXPECT_DOUBLE_EQ(other.delay, 0.02);
    EXPECT_EQ(dec.delivery_tick, k + std::max<std::int64_t>(1, delay_ticks(dec.delay, h)));
    if (k >= 200 && k < 600) {
      ++inside;
      sum += dec.delay;
      lo = std::min(lo, dec.delay);
      hi = std::max(hi, dec.delay);
      EXPECT_GE(dec.delivery_tick, k + 7) << k;  // 0.02 + 0.05 = 7 ticks at least
      EXPECT_LE(dec.delivery_tick, k + 9) << k;  // + at most 0.02
    } else {
      EXPECT_DOUBLE_EQ(dec.delay, 0.02) << k;
      EXPECT_EQ(dec.delivery_tick, k + 2) << k;
    }
  }
  EXPECT_GE(lo, 0.07 - 1e-12);
  EXPECT_LE(hi, 0.09 + 1e-12);
  EXPECT_GT(hi - lo, 0.015);               // the jitter is drawn over its range
  EXPECT_NEAR(sum / inside, 0.08, 0.003);  // mean of U[0, 0.02] is 0.01; s.e. 0.0003
  EXPECT_GE(emu.max_neighbor_lag(), 9);
}

TEST(FaultEmulation, DuplicateFlagsMatchP) {
  const NetworkEmulator emu(paper("faults:\n  - {kind: duplicate, p: 0.25}\n"));
  std::int64_t dup = 0;
  for (std::int64_t k = 0; k < kNumStamps; ++k) {
    const LinkDecision dec = emu.neighbor(2, 1, k);
    EXPECT_FALSE(dec.dropped);
    dup += dec.duplicate ? 1 : 0;
  }
  expect_rel(fraction(dup, kNumStamps), 0.25, kRel, "duplicate p=0.25");
  const NetworkEmulator windowed(
      paper("faults:\n  - {kind: duplicate, from: 1, until: 2, p: 1}\n"));
  for (std::int64_t k = 0; k < 1000; ++k) {
    EXPECT_EQ(windowed.neighbor(0, 1, k).duplicate, k >= 100 && k < 200) << k;
  }
}

TEST(FaultEmulation, ReorderHoldsSamplesBackSoThatLaterOnesOvertakeThem) {
  const NetworkEmulator emu(paper("faults:\n  - {kind: reorder, p: 0.2, extra: 0.05}\n"));
  std::int64_t held = 0, overtaken = 0;
  std::vector<LinkDecision> dec;
  for (std::int64_t k = 0; k < kNumStamps; ++k) dec.push_back(emu.neighbor(1, 2, k));
  for (std::int64_t k = 0; k < kNumStamps; ++k) {
    const LinkDecision& d = dec[k];
    EXPECT_FALSE(d.dropped);
    if (d.held) {
      ++held;
      EXPECT_DOUBLE_EQ(d.delay, 0.05);
      EXPECT_EQ(d.delivery_tick, k + 5);  // held `extra` = 5 ticks instead of the usual one
      bool later_first = false;
      for (std::int64_t q = k + 1; q < std::min<std::int64_t>(k + 5, kNumStamps); ++q) {
        later_first = later_first || dec[q].delivery_tick < d.delivery_tick;
      }
      overtaken += later_first ? 1 : 0;
    } else {
      EXPECT_EQ(d.delivery_tick, k + 1);
    }
  }
  expect_rel(fraction(held, kNumStamps), 0.2, kRel, "reorder p=0.2");
  // A later stamp is held too with probability 0.2 each: at least one of the next four passes
  // first with probability 1 - 0.2^4.
  EXPECT_GT(fraction(overtaken, held), 0.99);
  EXPECT_EQ(emu.max_neighbor_lag(), 5);
}

// Samples passed per sliding second on a 100 Hz link with a bandwidth fault over [1, 9) s.
void check_bandwidth(double rate, const std::string& text) {
  const NetworkEmulator emu(paper(text));
  std::vector<char> passed(1000);
  for (std::int64_t k = 0; k < 1000; ++k) {
    const LinkDecision dec = emu.neighbor(0, 3, k);
    passed[k] = dec.dropped ? 0 : 1;
    if (dec.dropped) {
      EXPECT_EQ(dec.cause, DropCause::kBandwidth);
    }
    if (k < 100 || k >= 900) {
      EXPECT_FALSE(dec.dropped) << "outside the window, stamp " << k;
    }
    if (!dec.dropped) {
      EXPECT_EQ(dec.delivery_tick, k + 1) << "no queue: what passes is not late";
    }
  }
  for (std::int64_t start = 100; start + 100 <= 900; ++start) {
    const int count = std::accumulate(passed.begin() + start, passed.begin() + start + 100, 0);
    EXPECT_LE(count, rate + 1) << "second from stamp " << start;
    EXPECT_GE(count, rate - 1) << "second from stamp " << start;
  }
  const int total = std::accumulate(passed.begin() + 100, passed.begin() + 900, 0);
  EXPECT_NEAR(total, 8 * rate, 1.0);
}

TEST(FaultEmulation, BandwidthPassesAtMostRateSamplesPerSecond) {
  check_bandwidth(30, "faults:\n  - {kind: bandwidth, from: 1, until: 9, rate: 30}\n");
  check_bandwidth(12.5, "faults:\n  - {kind: bandwidth, from: 1, until: 9, rate: 12.5}\n");
  check_bandwidth(1, "faults:\n  - {kind: bandwidth, from: 1, until: 9, rate: 1}\n");
}

TEST(FaultEmulation, SensingOutageDropsTheBearingsOfItsAgentsOnly) {
  const Scenario s =
      paper("faults:\n  - {kind: sensing_outage, from: 2, until: 3, agents: [1, 3]}\n");
  const NetworkEmulator emu(s);
  for (std::int64_t k = 0; k < 1000; ++k) {
    const bool inside = k >= 200 && k < 300;
    for (int i = 0; i < s.n(); ++i) {
      for (int j : s.graph.neighbors(i)) {
        const LinkDecision dec = emu.sensing(i, j, k);
        const bool listed = i == 0 || i == 2;
        EXPECT_EQ(dec.dropped, listed && inside)
            << "bearing " << i + 1 << "," << j + 1 << " at " << k;
        if (dec.dropped) {
          EXPECT_EQ(dec.cause, DropCause::kOutage);
        }
      }
    }
    EXPECT_FALSE(emu.sensing(0, 0, k).dropped) << "the leader's fix is not a bearing";
    for (const auto& [from, to] : directed_links(s)) {
      EXPECT_FALSE(emu.neighbor(from, to, k).dropped);
    }
  }
}

TEST(FaultEmulation, FixOutageDropsTheFixOnly) {
  const Scenario s = paper("faults:\n  - {kind: fix_outage, from: 4, until: 4.5}\n");
  const NetworkEmulator emu(s);
  for (std::int64_t k = 0; k < 1000; ++k) {
    const LinkDecision fix = emu.sensing(s.leader, s.leader, k);
    EXPECT_EQ(fix.dropped, k >= 400 && k < 450) << k;
    if (fix.dropped) {
      EXPECT_EQ(fix.cause, DropCause::kOutage);
    }
    for (int i = 0; i < s.n(); ++i) {
      for (int j : s.graph.neighbors(i)) {
        EXPECT_FALSE(emu.sensing(i, j, k).dropped);
      }
    }
    for (const auto& [from, to] : directed_links(s)) {
      EXPECT_FALSE(emu.neighbor(from, to, k).dropped);
    }
  }
}

TEST(FaultEmulation, CrashAndPauseTakeTheSenderDown) {
  const Scenario s = paper(
      "faults:\n"
      "  - {kind: crash, agent: 2, at: 1, restart: 2}\n"
      "  - {kind: crash, agent: 2, at: 3, restart: 4.5}\n"
      "  - {kind: crash, agent: 3, at: 6}\n"
      "  - {kind: pause, agent: 4, from: 2, until: 2.5}\n");
  const NetworkEmulator emu(s);
  EXPECT_TRUE(emu.has_process_faults());
  EXPECT_FALSE(NetworkEmulator(paper("faults:\n  - {kind: loss, p: 0.1}\n")).has_process_faults());
  EXPECT_EQ(emu.restarts(1), (std::vector<std::int64_t>{200, 450}));
  EXPECT_TRUE(emu.restarts(2).empty()) << "a crash without restart";
  EXPECT_TRUE(emu.restarts(3).empty()) << "a pause is not a restart";
  EXPECT_TRUE(emu.restarts(0).empty());
  auto down_expected = [](int agent, std::int64_t k) {
    switch (agent) {
      case 1:
        return (k >= 100 && k < 200) || (k >= 300 && k < 450);
      case 2:
        return k >= 600;
      case 3:
        return k >= 200 && k < 250;
      default:
        return false;
    }
  };
  for (std::int64_t k = 0; k < 1200; ++k) {  // past the end of the run: a crash stays down
    for (int a = 0; a < s.n(); ++a) {
      EXPECT_EQ(emu.down(a, k), down_expected(a, k)) << "agent " << a + 1 << " tick " << k;
    }
    EXPECT_EQ(emu.incarnation_start(1, k), k < 200 ? 0 : k < 450 ? 200 : 450) << k;
    EXPECT_EQ(emu.incarnation_start(2, k), 0) << k;
    EXPECT_EQ(emu.incarnation_start(3, k), 0) << "a pause keeps its incarnation, tick " << k;
    for (const auto& [from, to] : directed_links(s)) {
      const LinkDecision dec = emu.neighbor(from, to, k);
      EXPECT_EQ(dec.dropped, down_expected(from, k)) << from + 1 << "->" << to + 1 << " at " << k;
      if (dec.dropped) {
        EXPECT_EQ(dec.cause, DropCause::kSenderDown);
      }
    }
  }
}

TEST(FaultEmulation, DecisionsArePureFunctionsWhateverTheOrderOfCalls) {
  const std::string faults =
      "network: {neighbor: {latency: 0.01, jitter: 0.02, loss: 0.05}, sensing: {loss: 0.05}}\n"
      "faults:\n"
      "  - {kind: loss, from: 1, until: 7, p: 0.2}\n"
      "  - {kind: burst_loss, from: 0.5, p_enter: 0.05, p_leave: 0.3, p_bad: 0.9, p_good: 0.01}\n"
      "  - {kind: burst_loss, from: 2, until: 9, links: [[3, 4]], p_enter: 0.2, p_leave: 0.2, "
      "p_bad: 1}\n"
      "  - {kind: delay, from: 3, until: 5, latency: 0.03, jitter: 0.04}\n"
      "  - {kind: duplicate, p: 0.2}\n"
      "  - {kind: reorder, from: 1, until: 8, p: 0.1, extra: 0.05}\n"
      "  - {kind: bandwidth, from: 6, until: 8, links: [[1, 2]], rate: 20}\n"
      "  - {kind: partition, from: 4, until: 5, groups: [[1], [2, 3, 4]]}\n"
      "  - {kind: sensing_outage, from: 2, until: 3, agents: [2]}\n"
      "  - {kind: fix_outage, from: 5, until: 6}\n"
      "  - {kind: crash, agent: 3, at: 6, restart: 7}\n"
      "  - {kind: pause, agent: 4, from: 8, until: 8.5}\n";
  const Scenario s = paper(faults);
  const NetworkEmulator forward(s), other(s);
  const std::vector<std::pair<int, int>> links = directed_links(s);
  constexpr std::int64_t kTicks = 1000;
  // Forward: link by link, stamps ascending.
  std::vector<std::vector<LinkDecision>> a(links.size()), sa(links.size());
  std::vector<LinkDecision> fix_a;
  for (std::size_t l = 0; l < links.size(); ++l) {
    for (std::int64_t k = 0; k < kTicks; ++k) {
      a[l].push_back(forward.neighbor(links[l].first, links[l].second, k));
      sa[l].push_back(forward.sensing(links[l].first, links[l].second, k));
    }
  }
  for (std::int64_t k = 0; k < kTicks; ++k) fix_a.push_back(forward.sensing(0, 0, k));
  // The other emulator: stamps descending (the burst chains are extended from the far end
  // first), links interleaved in reverse, every decision asked twice.
  std::size_t compared = 0;
  for (std::int64_t k = kTicks - 1; k >= 0; --k) {
    for (std::size_t l = links.size(); l-- > 0;) {
      const auto [from, to] = links[l];
      for (int twice = 0; twice < 2; ++twice) {
        ASSERT_TRUE(same_decision(other.neighbor(from, to, k), a[l][k]))
            << from + 1 << "->" << to + 1 << " stamp " << k;
        ASSERT_TRUE(same_decision(other.sensing(from, to, k), sa[l][k]));
        ++compared;
      }
    }
    ASSERT_TRUE(same_decision(other.sensing(0, 0, k), fix_a[k]));
  }
  EXPECT_EQ(compared, 2 * links.size() * kTicks);
  // And a third emulator asked at random stamps agrees too.
  const NetworkEmulator random_order(s);
  std::uint64_t x = 12345;
  for (int q = 0; q < 20000; ++q) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto l = static_cast<std::size_t>((x >> 33) % links.size());
    const auto k = static_cast<std::int64_t>((x >> 13) % kTicks);
    ASSERT_TRUE(same_decision(random_order.neighbor(links[l].first, links[l].second, k), a[l][k]));
  }
}

TEST(FaultEmulation, ScheduleConstructorMatchesTheParsedSchedule) {
  // The same partition built in code (0-based agents, seconds) decides as the parsed one.
  FaultSpec f;
  f.kind = FaultKind::kPartition;
  f.from = 2.0;
  f.until = 4.0;
  f.groups = {{0, 1}, {2, 3}};
  FaultSpec loss;
  loss.kind = FaultKind::kLoss;
  loss.p = 0.3;
  const Scenario s = paper(
      "faults:\n  - {kind: partition, from: 2, until: 4, groups: [[1, 2], [3, 4]]}\n"
      "  - {kind: loss, p: 0.3}\n");
  const NetworkEmulator parsed(s);
  const NetworkEmulator coded(s.network, 1.0 / s.rate_hz, s.seed, {f, loss});
  for (const auto& [from, to] : directed_links(s)) {
    for (std::int64_t k = 0; k < 1000; ++k) {
      ASSERT_TRUE(same_decision(parsed.neighbor(from, to, k), coded.neighbor(from, to, k)));
    }
  }
}

// ---- 2. In-process runs (sampled model) -----------------------------------------------------

/// A shipped scenario with a schedule, shortened to `duration` seconds (the windows lie inside).
Scenario run_scenario(const std::string& name, const std::string& faults, double duration) {
  Scenario s = scenario_with(name, faults);
  s.duration = duration;
  return s;
}

::testing::AssertionResult same_rows(const std::vector<Row>& a, const std::vector<Row>& b) {
  if (a.size() != b.size()) {
    return ::testing::AssertionFailure() << a.size() << " rows vs " << b.size();
  }
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Row& x = a[k];
    const Row& y = b[k];
    const bool same = x.tick == y.tick && x.t == y.t && x.err_p == y.err_p && x.err_v == y.err_v &&
                      x.track_p == y.track_p && x.track_v == y.track_v && x.err_p_i == y.err_p_i &&
                      x.err_v_i == y.err_v_i && x.track_p_i == y.track_p_i &&
                      x.track_v_i == y.track_v_i && x.held == y.held;
    if (!same) {
      return ::testing::AssertionFailure()
             << "first difference at row " << k << " (t = " << x.t << "): err_p " << x.err_p
             << " vs " << y.err_p << ", track_p " << x.track_p << " vs " << y.track_p << ", held "
             << x.held << " vs " << y.held;
    }
  }
  return ::testing::AssertionSuccess();
}

/// The link statistics of `receiver`'s incoming link from `sender` (kWorldId: sensing), as its
/// last status reported them.
const LinkStats* link_of(const RunSummary& sum, std::int32_t receiver, std::int32_t sender) {
  for (const NodeStats& n : sum.nodes) {
    if (n.sender != receiver) continue;
    for (const LinkStats& l : n.last.links) {
      if (l.sender == sender) return &l;
    }
  }
  return nullptr;
}

std::uint64_t total(const RunSummary& sum, std::uint64_t LinkStats::*field) {
  std::uint64_t out = 0;
  for (const NodeStats& n : sum.nodes) {
    for (const LinkStats& l : n.last.links) out += l.*field;
  }
  return out;
}

std::vector<ProcessEvent> events_of(const RunSummary& sum, int agent) {
  std::vector<ProcessEvent> out;
  for (const ProcessEvent& e : sum.events) {
    if (e.agent == agent) out.push_back(e);
  }
  return out;
}

constexpr double kH = 0.01;  // the paper scenarios run at 100 Hz

// Every kind but reorder, and a delay that lasts to the end with a jitter of one tick at most, so
// that no sample overtakes an older one of its link (SamplesOvertakingOlderOnesDoNotStallTheRun
// covers those).
const std::string kMixedSchedule =
    "faults:\n"
    "  - {kind: loss, from: 0.5, until: 2, p: 0.3}\n"
    "  - {kind: burst_loss, from: 1, until: 3, links: [[1, 2], [3, 4]], p_enter: 0.1, p_leave: "
    "0.3, p_bad: 1}\n"
    "  - {kind: delay, from: 1.5, latency: 0.03, jitter: 0.01}\n"
    "  - {kind: duplicate, from: 0.2, until: 3.5, p: 0.3}\n"
    "  - {kind: bandwidth, from: 2, until: 3, links: [[2, 3]], rate: 25}\n"
    "  - {kind: partition, from: 2.2, until: 2.6, groups: [[1, 2], [3, 4]]}\n"
    "  - {kind: sensing_outage, from: 1, until: 1.3, agents: [3]}\n"
    "  - {kind: fix_outage, from: 3, until: 3.2}\n"
    "  - {kind: crash, agent: 2, at: 1.2, restart: 1.8}\n"
    "  - {kind: pause, agent: 4, from: 2.5, until: 2.9}\n";

TEST(FaultRuns, AScheduleRunIsBitIdenticalAndSeedDriven) {
  Scenario s = run_scenario("paper-closed-loop", kMixedSchedule, 4.0);
  const SimResult a = simulate(s);
  const SimResult b = simulate(s);
  EXPECT_TRUE(same_rows(a.rows, b.rows));
  ASSERT_EQ(a.rows.size(), 401u);
  EXPECT_FALSE(same_rows(a.rows, simulate(without_faults(s)).rows)) << "the faults act";
  s.seed += 1;
  EXPECT_FALSE(same_rows(a.rows, simulate(s).rows)) << "the seed drives the faults and noise";
}

TEST(FaultRuns, PartitionWindowCountsSentAndDeliveredPerLink) {
  const Scenario s = run_scenario(
      "paper-decentralized",
      "faults:\n  - {kind: partition, from: 1, until: 2, groups: [[1, 2], [3, 4]]}\n", 3.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.summary.nodes.size(), 5u) << "four agents and the world";
  auto group = [](int a) { return a <= 1 ? 0 : 1; };
  for (int i = 0; i < s.n(); ++i) {
    for (int j : s.graph.neighbors(i)) {
      const LinkStats* l = link_of(r.summary, i, j);
      ASSERT_NE(l, nullptr) << j + 1 << "->" << i + 1;
      ASSERT_EQ(l->windows.size(), 1u);
      const WindowCount& w = l->windows[0];
      EXPECT_EQ(w.sent, 100u) << j + 1 << "->" << i + 1 << ": stamps 100..199, sender up";
      if (group(i) != group(j)) {
        EXPECT_EQ(w.delivered, 0u) << "across the cut " << j + 1 << "->" << i + 1;
        EXPECT_EQ(l->dropped, 100u);
      } else {
        EXPECT_EQ(w.delivered, w.sent) << "inside a group " << j + 1 << "->" << i + 1;
        EXPECT_EQ(l->dropped, 0u);
      }
    }
    // Bearings are not cut: one per neighbour per tick (and the leader's fix), all delivered.
    const LinkStats* world = link_of(r.summary, i, kWorldId);
    ASSERT_NE(world, nullptr);
    ASSERT_EQ(world->windows.size(), 1u);
    const auto per_tick = s.graph.neighbors(i).size() + (i == s.leader ? 1 : 0);
    EXPECT_EQ(world->windows[0].sent, 100u * per_tick);
    EXPECT_EQ(world->windows[0].delivered, world->windows[0].sent);
  }
}

TEST(FaultRuns, OutageWindowsCountTheBearingsAndFixesDelivered) {
  const Scenario s = run_scenario("paper-decentralized",
                                  "faults:\n"
                                  "  - {kind: sensing_outage, from: 1, until: 1.5, agents: [3]}\n"
                                  "  - {kind: fix_outage, from: 2, until: 2.4}\n",
                                  3.0);
  const SimResult r = simulate(s);
  for (int i = 0; i < s.n(); ++i) {
    const LinkStats* world = link_of(r.summary, i, kWorldId);
    ASSERT_NE(world, nullptr);
    ASSERT_EQ(world->windows.size(), 2u);
    const std::uint64_t bearings = s.graph.neighbors(i).size();
    const std::uint64_t per_tick = bearings + (i == s.leader ? 1 : 0);
    EXPECT_EQ(world->windows[0].sent, 50u * per_tick) << "agent " << i + 1;
    EXPECT_EQ(world->windows[0].delivered, i == 2 ? 0u : 50u * per_tick) << "agent " << i + 1;
    EXPECT_EQ(world->windows[1].sent, 40u * per_tick) << "agent " << i + 1;
    EXPECT_EQ(world->windows[1].delivered, i == s.leader ? 40u * bearings : 40u * per_tick)
        << "agent " << i + 1 << ": only the leader's fix is cut";
    // Neighbour data is not touched by either.
    for (int j : s.graph.neighbors(i)) {
      const LinkStats* l = link_of(r.summary, i, j);
      ASSERT_NE(l, nullptr);
      EXPECT_EQ(l->dropped, 0u);
      EXPECT_EQ(l->windows[0].delivered, l->windows[0].sent);
    }
  }
}

// Loss of 0.3 over [0.5, 2.5) s while agent 2 is down over [1, 2) s.
const char* const kLossAndRestart =
    "faults:\n"
    "  - {kind: loss, from: 0.5, until: 2.5, p: 0.3}\n"
    "  - {kind: crash, agent: 2, at: 1, restart: 2}\n";

TEST(FaultRuns, WindowCountsOnTheLinksOfACrashedSenderSkipItsDownTicks) {
  const Scenario s = run_scenario("paper-decentralized", kLossAndRestart, 3.0);
  const SimResult r = simulate(s);
  for (int i : s.graph.neighbors(1)) {
    const LinkStats* l = link_of(r.summary, i, 1);
    ASSERT_NE(l, nullptr);
    ASSERT_EQ(l->windows.size(), 2u);
    EXPECT_EQ(l->windows[0].sent, 100u) << "agent 2 was up for 100 of the window's 200 stamps";
    EXPECT_LE(l->windows[0].delivered, l->windows[0].sent);
    EXPECT_GT(l->windows[0].delivered, 0u);
    EXPECT_EQ(l->windows[1].sent, 0u) << "down over the whole crash window";
    EXPECT_EQ(l->windows[1].delivered, 0u);
  }
}

// The per-window `sent` of a node of a later incarnation (AgentNode started at tick k > 0 after a
// crash restart, whose inboxes take nothing stamped before k) counts from the node's start, as
// `delivered` does: else the links into a restarted agent report losses that did not happen.
TEST(FaultRuns, WindowCountsOnTheLinksIntoARestartedAgentStartAtItsIncarnation) {
  const Scenario s = run_scenario("paper-decentralized", kLossAndRestart, 3.0);
  const SimResult r = simulate(s);
  for (int j : s.graph.neighbors(1)) {
    const LinkStats* l = link_of(r.summary, 1, j);
    ASSERT_NE(l, nullptr);
    ASSERT_EQ(l->windows.size(), 2u);
    EXPECT_EQ(l->windows[0].sent, 50u) << "stamps 200..249 from agent " << j + 1;
    EXPECT_LE(l->windows[0].delivered, l->windows[0].sent);
  }
  const LinkStats* world = link_of(r.summary, 1, kWorldId);
  ASSERT_NE(world, nullptr);
  EXPECT_EQ(world->windows[0].sent, 50u * 2) << "two bearings a tick, ticks 200..249";
  EXPECT_EQ(world->windows[0].delivered, world->windows[0].sent) << "no sensing loss";
}

TEST(FaultRuns, CrashWithoutRestartHoldsTheEstimateAndIsDeclaredLost) {
  const Scenario s =
      run_scenario("paper-decentralized", "faults:\n  - {kind: crash, agent: 2, at: 1.5}\n", 3.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.rows.size(), 301u);
  for (const Row& row : r.rows) {
    EXPECT_EQ(row.held, row.tick >= 150 ? 1 : 0) << "tick " << row.tick;
    // Agent 2 does not move (constant trajectory): its held estimate gives the same error.
    if (row.tick >= 150) {
      EXPECT_EQ(row.err_p_i[1], r.rows[149].err_p_i[1]) << row.tick;
    }
  }
  const std::vector<ProcessEvent> ev = events_of(r.summary, 1);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_TRUE(ev[0].lost);
  // Lost once its newest estimate (tick 149) is kLostAfter older than the truth.
  EXPECT_NEAR(ev[0].t, 1.5 + kLostAfter, kH + 1e-9);
  EXPECT_EQ(r.summary.events.size(), 1u) << "nobody else";
  const std::vector<FaultWindowMetrics> m =
      fault_window_metrics(s, r.rows, nullptr, r.summary.events);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_NEAR(m[0].detect_s, kLostAfter, kH + 1e-9);
  EXPECT_EQ(m[0].back_t, -1.0);
}

TEST(FaultRuns, CrashWithRestartComesBackFromTheInitialEstimate) {
  const Scenario s = run_scenario("paper-decentralized",
                                  "faults:\n  - {kind: crash, agent: 2, at: 1, restart: 2}\n", 3.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.rows.size(), 301u);
  for (const Row& row : r.rows) {
    EXPECT_EQ(row.held, row.tick >= 100 && row.tick < 200 ? 1 : 0) << "tick " << row.tick;
  }
  const std::vector<ProcessEvent> ev = events_of(r.summary, 1);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_TRUE(ev[0].lost);
  EXPECT_NEAR(ev[0].t, 1.0 + kLostAfter, kH + 1e-9);
  EXPECT_FALSE(ev[1].lost);
  EXPECT_NEAR(ev[1].t, 2.0, 1e-9) << "back at the restart tick";
  // The new incarnation starts from the initial estimate: agent 2 does not move, so its error
  // at the restart is its error at t = 0.
  const double initial = r.rows[0].err_p_i[1];
  EXPECT_NEAR(r.rows[200].err_p_i[1], initial, 0.01 * initial);
  EXPECT_LT(r.rows[199].err_p_i[1], 0.75 * initial) << "it had converged some way before the crash";
  // Held over the crash (the process published nothing), then the jump at the restart.
  EXPECT_EQ(r.rows[199].err_p_i[1], r.rows[99].err_p_i[1]);
  EXPECT_GT(r.rows[200].err_p_i[1] - r.rows[199].err_p_i[1], 0.25 * initial);
  // The other agents were never held.
  for (const ProcessEvent& e : r.summary.events) EXPECT_EQ(e.agent, 1);
  const std::vector<FaultWindowMetrics> m =
      fault_window_metrics(s, r.rows, nullptr, r.summary.events);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_NEAR(m[0].detect_s, kLostAfter, kH + 1e-9);
  // Centralized rows come from the estimator, whose estimate of a tick may be in before the
  // leader's own message of it: "back" is seen at the restart tick or the next.
  EXPECT_NEAR(m[0].back_t, 2.0, kH + 1e-9);
}

TEST(FaultRuns, PausedAgentIsBackAtThePauseEnd) {
  const Scenario s = run_scenario(
      "paper-closed-loop", "faults:\n  - {kind: pause, agent: 3, from: 1, until: 1.5}\n", 3.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.rows.size(), 301u);
  for (const Row& row : r.rows) {
    EXPECT_EQ(row.held, row.tick >= 100 && row.tick < 150 ? 1 : 0) << "tick " << row.tick;
  }
  const std::vector<ProcessEvent> ev = events_of(r.summary, 2);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_TRUE(ev[0].lost);
  EXPECT_NEAR(ev[0].t, 1.0 + kLostAfter, kH + 1e-9);
  EXPECT_FALSE(ev[1].lost);
  EXPECT_NEAR(ev[1].t, 1.5, 1e-9);
  EXPECT_EQ(r.summary.events.size(), 2u);
}

TEST(FaultRuns, DuplicatesAreCountedAndNeverUsed) {
  const Scenario s = run_scenario(
      "paper-closed-loop", "faults:\n  - {kind: duplicate, from: 0.5, until: 2.5, p: 0.3}\n", 3.0);
  const SimResult r = simulate(s);
  const SimResult ref = simulate(without_faults(s));
  EXPECT_GT(total(r.summary, &LinkStats::duplicates), 0u);
  EXPECT_EQ(total(ref.summary, &LinkStats::duplicates), 0u);
  EXPECT_EQ(total(r.summary, &LinkStats::superseded), 0u);
  EXPECT_TRUE(same_rows(r.rows, ref.rows)) << "a second copy changes nothing";
  const std::vector<FaultWindowMetrics> m =
      fault_window_metrics(s, r.rows, &ref.rows, r.summary.events);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].reconverge_s, 0.0) << "the window changed nothing";
}

// A sample that overtakes an older one of its link still in flight (reorder, the end of a delay
// window, a base jitter above one tick) is consumed and leaves the queue while `checked_` cannot
// pass the older, queued stamp: the inbox must count it as in hand (Inbox::taken_), or ready(k)
// never holds again (regression: simulate_sampled aborted, lockstep vehicles stalled).
TEST(FaultRuns, ReorderedSamplesAreSupersededByNewerOnes) {
  const Scenario s = run_scenario(
      "paper-closed-loop",
      "faults:\n  - {kind: reorder, from: 0.5, until: 2.5, p: 0.2, extra: 0.05}\n", 3.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.rows.size(), 301u);
  EXPECT_GT(total(r.summary, &LinkStats::superseded), 0u);
  EXPECT_EQ(total(r.summary, &LinkStats::duplicates), 0u);
  EXPECT_EQ(total(simulate(without_faults(s)).summary, &LinkStats::superseded), 0u);
}

TEST(FaultRuns, SamplesOvertakingOlderOnesDoNotStallTheRun) {
  // Each of these has a sample delivered before an older one of the same link, and each aborts
  // the sampled simulator today.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"paper-closed-loop", "faults:\n  - {kind: reorder, p: 0.2, extra: 0.03}\n"},
      {"paper-closed-loop", "faults:\n  - {kind: delay, from: 1, until: 2, latency: 0.03}\n"},
      {"paper-closed-loop", "network: {neighbor: {latency: 0.02, jitter: 0.05}}\n"},
      {"paper-centralized", "faults:\n  - {kind: delay, from: 1, until: 2, latency: 0.03}\n"},
      {"paper-centralized", "faults:\n  - {kind: reorder, p: 0.2, extra: 0.04}\n"},
  };
  for (const auto& [name, extra] : cases) {
    const SimResult r = simulate(run_scenario(name, extra, 3.0));
    EXPECT_EQ(r.rows.size(), 301u) << name << " with " << extra;
  }
}

TEST(FaultRuns, InboxIsReadyAfterASampleOvertookAnOlderOne) {
  // The samples of one sender, one per tick; stamp 5 is held back to tick 9, stamp 6 overtakes it
  // (due at 7). At every tick everything stamped before it and due by it is in hand.
  constexpr double h = 0.01;
  detail::Inbox in(
      1,
      [](std::int64_t stamp) {
        LinkDecision d;
        d.delivery_tick = stamp + (stamp == 5 ? 4 : 1);
        d.delay = static_cast<double>(d.delivery_tick - stamp) * h;
        d.arrival_time = static_cast<double>(stamp) * h + d.delay;
        d.held = stamp == 5;
        return d;
      },
      h);
  for (std::int64_t k = 0; k <= 20; ++k) {
    if (k > 0) {  // the sample the sender published at tick k - 1
      EstimateMsg m;
      m.header.sender = 1;
      m.agent = 1;
      m.tick = k - 1;
      m.t = static_cast<double>(k - 1) * h;
      in.receive(m);
    }
    ASSERT_TRUE(in.ready(k)) << "tick " << k << " waits for stamp " << in.missing(k);
    in.take_due(k);
    if (k > 0) {  // the newest stamp delivered (stamp 5 is in flight at tick 6)
      EXPECT_EQ(in.newest().tick, k == 6 ? 4 : k - 1) << "tick " << k;
    }
  }
  const LinkStats st = in.counter().stats(0);
  EXPECT_EQ(st.delivered, 20u);
  EXPECT_EQ(st.superseded, 1u) << "stamp 5 came after stamp 6";
}

/// reconverge_s by its definition (recorder.hpp): the rows at or after the window's end at which
/// err_p is not below factor x the reference; 0 if none, else from the row after the last of them,
/// -1 if the last row is one of them.
double reconverge_by_definition(const std::vector<Row>& rows, const std::vector<Row>& ref,
                                double until, double factor) {
  std::int64_t last_bad = -1;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].t >= until - 1e-9 && !(rows[k].err_p < factor * ref[k].err_p)) {
      last_bad = static_cast<std::int64_t>(k);
    }
  }
  if (last_bad < 0) return 0.0;
  if (last_bad + 1 >= static_cast<std::int64_t>(rows.size())) return -1.0;
  return rows[static_cast<std::size_t>(last_bad) + 1].t - until;
}

TEST(FaultRuns, ReconvergenceTimeOfAShortPartitionFollowsItsDefinition) {
  // Cutting the leader off for 0.5 s drives the closed loop's error above 1.5 x the fault-free
  // run's after the window (looked at: it does, briefly), then back below it for good.
  const Scenario s = run_scenario(
      "paper-closed-loop",
      "faults:\n  - {kind: partition, from: 1, until: 1.5, groups: [[1], [2, 3, 4]]}\n", 4.0);
  const SimResult r = simulate(s);
  const SimResult ref = simulate(without_faults(s));
  ASSERT_EQ(r.rows.size(), ref.rows.size());
  for (double factor : {kDefaultReconvergeFactor, 1.2, 1.05}) {
    const std::vector<FaultWindowMetrics> m =
        fault_window_metrics(s, r.rows, &ref.rows, r.summary.events, factor);
    ASSERT_EQ(m.size(), 1u);
    const double expected = reconverge_by_definition(r.rows, ref.rows, 1.5, factor);
    EXPECT_NEAR(m[0].reconverge_s, expected, 1e-9) << "factor " << factor;
    if (factor == kDefaultReconvergeFactor) {
      EXPECT_GT(m[0].reconverge_s, 0.0) << "out of the band after the window";
      EXPECT_LT(m[0].reconverge_s, 4.0 - 1.5) << "and back before the end";
    }
    // From then on err_p stays below factor x the reference, and the row before is not.
    if (m[0].reconverge_s >= 0.0) {
      const auto from = static_cast<std::size_t>(std::llround((1.5 + m[0].reconverge_s) / kH));
      for (std::size_t k = from; k < r.rows.size(); ++k) {
        EXPECT_LT(r.rows[k].err_p, factor * ref.rows[k].err_p) << "t = " << r.rows[k].t;
      }
      if (m[0].reconverge_s > 0.0) {
        EXPECT_GE(r.rows[from - 1].err_p, factor * ref.rows[from - 1].err_p);
      }
    }
    EXPECT_EQ(m[0].detect_s, -1.0) << "not a process fault";
    EXPECT_EQ(m[0].back_t, -1.0);
    EXPECT_NEAR(m[0].from, 1.0, 1e-12);
    EXPECT_NEAR(m[0].until, 1.5, 1e-12);
  }
}

TEST(FaultRuns, ReconvergenceTimeIsNullWhenTheErrorNeverComesBack) {
  // Agent 2 restarts from its initial estimate 0.1 s before the end: its error is still far above
  // the reference's at the last row.
  const Scenario s = run_scenario("paper-decentralized",
                                  "faults:\n"
                                  "  - {kind: crash, agent: 2, at: 2, restart: 2.9}\n"
                                  "  - {kind: sensing_outage, from: 2.5, agents: [4]}\n",
                                  3.0);
  const SimResult r = simulate(s);
  const SimResult ref = simulate(without_faults(s));
  const std::vector<FaultWindowMetrics> m =
      fault_window_metrics(s, r.rows, &ref.rows, r.summary.events);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_GE(r.rows.back().err_p, kDefaultReconvergeFactor * ref.rows.back().err_p);
  EXPECT_EQ(reconverge_by_definition(r.rows, ref.rows, 2.9, kDefaultReconvergeFactor), -1.0);
  EXPECT_EQ(m[0].reconverge_s, -1.0) << "still out of the band at the end";
  EXPECT_NEAR(m[0].detect_s, kLostAfter, kH + 1e-9);
  EXPECT_NEAR(m[0].back_t, 2.9, 1e-9);
  EXPECT_EQ(m[1].reconverge_s, -1.0) << "a window to the end has nothing to re-converge from";
  EXPECT_NEAR(m[1].until, 3.0, 1e-9) << "clipped to the run";
  // Without a reference there is no re-convergence time at all.
  for (const auto& x : fault_window_metrics(s, r.rows, nullptr, r.summary.events)) {
    EXPECT_EQ(x.reconverge_s, -1.0);
  }
}

TEST(FaultRuns, CentralizedLeaderCrashAndRestartRunsToTheEnd) {
  const Scenario s = run_scenario("paper-centralized",
                                  "faults:\n  - {kind: crash, agent: 1, at: 1, restart: 2}\n", 3.0);
  const SimResult r = simulate(s);
  ASSERT_EQ(r.rows.size(), 301u);
  EXPECT_NEAR(r.rows.back().t, 3.0, 1e-9);
  for (const Row& row : r.rows) {
    EXPECT_EQ(row.held, row.tick >= 100 && row.tick < 200 ? s.n() : 0) << "tick " << row.tick;
  }
  // The leader's process hosts the estimator: every row holds every agent's estimate, but only
  // the leader's own messages stop, so only the leader is declared lost, then back.
  ASSERT_EQ(r.summary.events.size(), 2u);
  const std::vector<ProcessEvent> ev = events_of(r.summary, s.leader);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_TRUE(ev[0].lost);
  EXPECT_NEAR(ev[0].t, 1.0 + kLostAfter, kH + 1e-9);
  EXPECT_FALSE(ev[1].lost);
  EXPECT_NEAR(ev[1].t, 2.0, kH + 1e-9);
  // The restarted estimator starts again from the initial estimates (the leader moves: about).
  EXPECT_NEAR(r.rows[200].err_p, r.rows[0].err_p, 0.05 * r.rows[0].err_p);
  EXPECT_LT(r.rows[199].err_p, 0.5 * r.rows[0].err_p);
  for (const Row& row : r.rows) EXPECT_TRUE(std::isfinite(row.err_p)) << row.t;
  const std::vector<FaultWindowMetrics> m =
      fault_window_metrics(s, r.rows, nullptr, r.summary.events);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_NEAR(m[0].detect_s, kLostAfter, kH + 1e-9);
  // Centralized rows come from the estimator, whose estimate of a tick may be in before the
  // leader's own message of it: "back" is seen at the restart tick or the next.
  EXPECT_NEAR(m[0].back_t, 2.0, kH + 1e-9);
}

// The paper's leader cut off from the others for 5 s: the formation diverges until the
// validators refuse the estimates (beyond the scenario's magnitude limit); the simulator then
// stops with RunDiverged naming the tick, instead of aborting or running on with refused samples.
TEST(FaultRuns, ADivergedRunStopsWithRunDiverged) {
  std::string text = read_text(test::source_dir() + "/scenarios/paper-closed-loop.yaml");
  const std::size_t at = text.find("\nduration: 10\n");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 14, "\nduration: 16\n");
  text += "faults:\n  - {kind: partition, from: 8, until: 13, groups: [[1], [2, 3, 4]]}\n";
  const Scenario s = parse_scenario(text, "leader-cut-off.yaml");
  try {
    (void)simulate(s);
    FAIL() << "the run was expected to diverge";
  } catch (const RunDiverged& e) {
    EXPECT_NE(std::string(e.what()).find("tick "), std::string::npos) << e.what();
  }
  // The same formation without the fault runs to the end.
  EXPECT_EQ(simulate(without_faults(s)).rows.size(), 1601u);
}

}  // namespace
}  // namespace bpe

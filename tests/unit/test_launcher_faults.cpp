// bpe-launch's part of the fault schedule (launcher/fault_timeline.hpp): which actions a
// schedule gives in real time and lockstep, on each substrate, in which order, and what it
// refuses; and the netns substrate's generated text (launcher/netns.hpp): the address pairs a
// network fault matches, the nftables rules, the Cyclone peers, the counter listing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <limits>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "fault_timeline.hpp"
#include "netns.hpp"

namespace bpe::launch {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

FaultSpec crash(int agent, double at, std::optional<double> restart = std::nullopt) {
  FaultSpec f;
  f.kind = FaultKind::kCrash;
  f.agent = agent;
  f.from = at;
  f.until = restart.value_or(kInf);
  f.restart = restart.has_value();
  return f;
}

FaultSpec pause(int agent, double from, double until) {
  FaultSpec f;
  f.kind = FaultKind::kPause;
  f.agent = agent;
  f.from = from;
  f.until = until;
  return f;
}

FaultSpec partition(double from, double until, std::vector<std::vector<int>> groups) {
  FaultSpec f;
  f.kind = FaultKind::kPartition;
  f.from = from;
  f.until = until;
  f.groups = std::move(groups);
  return f;
}

FaultSpec loss(double from, double until, double p) {
  FaultSpec f;
  f.kind = FaultKind::kLoss;
  f.from = from;
  f.until = until;
  f.p = p;
  return f;
}

struct Expected {
  double t;
  ActionKind kind;
  int agent;
  std::size_t fault;
};

void expect_actions(const Timeline& tl, const std::vector<Expected>& want) {
  ASSERT_EQ(tl.actions.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    SCOPED_TRACE("action " + std::to_string(k));
    EXPECT_DOUBLE_EQ(tl.actions[k].t, want[k].t);
    EXPECT_EQ(tl.actions[k].kind, want[k].kind) << to_string(tl.actions[k].kind);
    EXPECT_EQ(tl.actions[k].agent, want[k].agent);
    EXPECT_EQ(tl.actions[k].fault, want[k].fault);
  }
}

// The schedule of tests/integration/realtime_fault_schedule.sh (agents 3 and 4 are 2 and 3
// here): kill at 3, restart at 5, stop at 7, continue at 8.
TEST(FaultTimeline, CrashWithRestartAndPauseInRealTime) {
  const std::vector<FaultSpec> faults{crash(2, 3.0, 5.0), pause(3, 7.0, 8.0)};
  const Timeline tl = fault_timeline(faults, 4, 12.0, true, Substrate::kEmulated);
  expect_actions(tl, {{3.0, ActionKind::kKill, 2, 0},
                      {5.0, ActionKind::kRestart, 2, 0},
                      {7.0, ActionKind::kStop, 3, 1},
                      {8.0, ActionKind::kCont, 3, 1}});
  EXPECT_TRUE(tl.notes.empty());
}

TEST(FaultTimeline, SortedByTimeWhateverTheFileOrder) {
  const std::vector<FaultSpec> faults{pause(1, 6.0, 7.0), crash(0, 2.0), pause(2, 1.0, 9.0)};
  const Timeline tl = fault_timeline(faults, 3, 10.0, true, Substrate::kEmulated);
  expect_actions(tl, {{1.0, ActionKind::kStop, 2, 2},
                      {2.0, ActionKind::kKill, 0, 1},  // the leader's process may crash too
                      {6.0, ActionKind::kStop, 1, 0},
                      {7.0, ActionKind::kCont, 1, 0},
                      {9.0, ActionKind::kCont, 2, 2}});
}

// A window that ends where the next one of the same agent starts frees the agent first.
TEST(FaultTimeline, AtEqualTimesEndsComeBeforeStarts) {
  const std::vector<FaultSpec> faults{crash(1, 5.0, 6.0), pause(1, 4.0, 5.0)};
  const Timeline tl = fault_timeline(faults, 2, 10.0, true, Substrate::kEmulated);
  expect_actions(tl, {{4.0, ActionKind::kStop, 1, 1},
                      {5.0, ActionKind::kCont, 1, 1},
                      {5.0, ActionKind::kKill, 1, 0},
                      {6.0, ActionKind::kRestart, 1, 0}});
}

TEST(FaultTimeline, LockstepLeavesEverythingToTheProcesses) {
  const std::vector<FaultSpec> faults{crash(2, 3.0, 5.0), pause(3, 7.0, 8.0),
                                      partition(3.0, 6.0, {{0, 1}, {2, 3}})};
  for (Substrate sub : {Substrate::kEmulated, Substrate::kNetns}) {
    const Timeline tl = fault_timeline(faults, 4, 12.0, false, sub);
    EXPECT_TRUE(tl.actions.empty());
    ASSERT_FALSE(tl.notes.empty());
    EXPECT_NE(tl.notes[0].find("emulated by the processes"), std::string::npos) << tl.notes[0];
    EXPECT_EQ(tl.notes.size(), sub == Substrate::kNetns ? 2U : 1U);
  }
}

TEST(FaultTimeline, NetworkFaultsAreTheSwitchsOnlyOnNetns) {
  const std::vector<FaultSpec> faults{partition(3.0, 6.0, {{0, 1}, {2, 3}}), loss(1.0, kInf, 0.1)};
  EXPECT_TRUE(fault_timeline(faults, 4, 12.0, true, Substrate::kEmulated).actions.empty());
  const Timeline tl = fault_timeline(faults, 4, 12.0, true, Substrate::kNetns);
  // The loss lasts to the end: its rules go with the namespaces.
  expect_actions(tl, {{1.0, ActionKind::kNetOn, -1, 1},
                      {3.0, ActionKind::kNetOn, -1, 0},
                      {6.0, ActionKind::kNetOff, -1, 0}});
}

TEST(FaultTimeline, OtherKindsNeverGiveActions) {
  FaultSpec clock;
  clock.kind = FaultKind::kClock;
  clock.agent = 1;
  clock.from = 1.0;
  clock.until = 2.0;
  clock.offset = 0.5;
  FaultSpec delay;
  delay.kind = FaultKind::kDelay;
  delay.from = 0.0;
  delay.until = 5.0;
  delay.latency = 0.05;
  const Timeline tl = fault_timeline({clock, delay}, 3, 10.0, true, Substrate::kNetns);
  EXPECT_TRUE(tl.actions.empty());
  EXPECT_TRUE(tl.notes.empty());
}

TEST(FaultTimeline, WindowsPastTheEndOfTheRun) {
  const std::vector<FaultSpec> faults{crash(1, 12.0, 13.0), crash(2, 4.0, 10.0),
                                      pause(3, 8.0, kInf), partition(10.0, 11.0, {{0}, {1}})};
  const Timeline tl = fault_timeline(faults, 4, 10.0, true, Substrate::kNetns);
  // Crash at 12 and the partition at 10 never happen; the restart at 10 neither; the endless
  // pause is continued at the end so that the process can finish.
  expect_actions(tl, {{4.0, ActionKind::kKill, 2, 1},
                      {8.0, ActionKind::kStop, 3, 2},
                      {10.0, ActionKind::kCont, 3, 2}});
  EXPECT_EQ(tl.notes.size(), 4U);
}

TEST(FaultTimeline, RefusesWhatItCannotDo) {
  // Agent 5 of 4.
  EXPECT_THROW(fault_timeline({crash(4, 1.0)}, 4, 10.0, true, Substrate::kEmulated),
               std::invalid_argument);
  EXPECT_THROW(fault_timeline({pause(-1, 1.0, 2.0)}, 4, 10.0, true, Substrate::kEmulated),
               std::invalid_argument);
  // A pause inside a crash of the same agent, a crash without restart followed by a pause, and
  // two pauses that overlap: one process fault of an agent at a time (also in lockstep: the
  // same schedule must be good for both).
  EXPECT_THROW(fault_timeline({crash(1, 2.0, 6.0), pause(1, 3.0, 4.0)}, 4, 10.0, false,
                              Substrate::kEmulated),
               std::invalid_argument);
  EXPECT_THROW(fault_timeline({crash(1, 2.0), pause(1, 7.0, 8.0)}, 4, 10.0, true,
                              Substrate::kEmulated),
               std::invalid_argument);
  try {
    fault_timeline({pause(2, 1.0, 3.0), pause(2, 2.5, 4.0)}, 4, 10.0, true, Substrate::kEmulated);
    FAIL() << "overlapping pauses accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps"), std::string::npos) << e.what();
  }
  // Different agents may overlap.
  EXPECT_NO_THROW(fault_timeline({pause(1, 1.0, 3.0), pause(2, 2.0, 4.0)}, 4, 10.0, true,
                                 Substrate::kEmulated));
}

TEST(FaultTimeline, DescribesFaultsForTheLog) {
  EXPECT_EQ(describe_fault(crash(2, 3.0, 5.0)), "crash agent 3 at 3.00 s, restart at 5.00 s");
  EXPECT_EQ(describe_fault(crash(0, 4.0)), "crash agent 1 at 4.00 s, no restart");
  EXPECT_EQ(describe_fault(pause(3, 7.0, 8.0)), "pause agent 4 7.00 s to 8.00 s");
  EXPECT_EQ(describe_fault(partition(3.0, 6.0, {})), "partition 3.00 s to 6.00 s");
}

// ---- netns substrate

TEST(Netns, PartitionCutsEveryOrderedPairAcrossGroupsOnly) {
  const auto pairs = fault_pairs(partition(3.0, 6.0, {{0, 1}, {2, 3}}), 5);
  const std::vector<std::pair<int, int>> want{{0, 2}, {0, 3}, {1, 2}, {1, 3},
                                              {2, 0}, {2, 1}, {3, 0}, {3, 1}};
  EXPECT_EQ(pairs, want);  // agent 4 (in no group) keeps talking to everyone
}

TEST(Netns, LossOnAllLinksOrOnTheDirectedOnesGiven) {
  EXPECT_EQ(fault_pairs(loss(0, 1, 0.1), 3).size(), 6U);
  FaultSpec f = loss(0, 1, 0.1);
  f.all_links = false;
  f.links = {{0, 1}, {2, 1}, {0, 1}};
  const std::vector<std::pair<int, int>> want{{0, 1}, {2, 1}};
  EXPECT_EQ(fault_pairs(f, 3), want);
  EXPECT_TRUE(fault_pairs(crash(1, 1.0), 3).empty());
}

TEST(Netns, AddressesAndNames) {
  NetnsPlan plan{"bpenet42", 300};
  EXPECT_EQ(NetnsPlan::ground_address(), "10.78.0.1");
  EXPECT_EQ(NetnsPlan::vehicle_address(0), "10.78.0.2");
  EXPECT_EQ(NetnsPlan::vehicle_address(299), "10.78.1.45");
  EXPECT_EQ(plan.vehicle_ns(2), "bpenet42-v3");
  EXPECT_EQ(plan.all_namespaces().size(), 302U);
  EXPECT_EQ(plan.all_namespaces().back(), "bpenet42-sw");
  EXPECT_EQ(netns_owner("bpenet42-v3"), 42);
  EXPECT_EQ(netns_owner("bpenet42-sw"), 42);
  EXPECT_EQ(netns_owner("bpelan42-m1"), -1);
  EXPECT_EQ(netns_owner("bpenet-sw"), -1);
  EXPECT_EQ(dds_port_base(7), 9150);
}

TEST(Netns, CycloneConfigListsEveryMachine) {
  const std::string xml = netns_cyclone_config(NetnsPlan{"bpenet1", 7});
  const std::regex peer("<Peer address=\"10\\.78\\.0\\.([0-9]+)\" />");
  std::vector<int> hosts;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), peer); it != std::sregex_iterator();
       ++it) {
    hosts.push_back(std::stoi((*it)[1].str()));
  }
  EXPECT_EQ(hosts, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<NetworkInterface name=\"eth0\" />"), std::string::npos);
}

TEST(Netns, RulesMatchOnlyTheDomainsDdsTrafficBetweenTheVehiclesConcerned) {
  const FaultSpec part = partition(3.0, 6.0, {{0, 1}, {2, 3}});
  const NetFault nf{0, part, fault_pairs(part, 4)};
  FaultSpec burst;
  burst.kind = FaultKind::kBurstLoss;
  burst.p_enter = 0.05;
  burst.p_leave = 0.25;
  burst.p_bad = 0.9;
  burst.p_good = 0.001;
  const NetFault nb{2, burst, fault_pairs(burst, 4)};
  const std::string table = nft_table({nf, nb}, 4, 7, 0.02);
  // The domain's ports (7400 + 250 * 7 ..), vehicles only (never the ground, never DNS).
  EXPECT_NE(table.find("ip saddr @vehicles ip daddr @vehicles udp dport 9150-9399 jump f0"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("jump f2"), std::string::npos);
  EXPECT_EQ(table.find("10.78.0.1 "), std::string::npos);  // the ground is in no set
  const std::size_t f0 = table.find("set f0_links");
  ASSERT_NE(f0, std::string::npos);
  const std::string f0_links = table.substr(f0, table.find('}', f0) - f0);
  EXPECT_NE(f0_links.find("10.78.0.2 . 10.78.0.4"), std::string::npos) << f0_links;
  EXPECT_EQ(f0_links.find("10.78.0.2 . 10.78.0.3"), std::string::npos);  // same group
  EXPECT_EQ(std::count(f0_links.begin(), f0_links.end(), ','), 7);      // 8 pairs
  // Mean bad duration 1 / p_leave ticks of 20 ms.
  EXPECT_NE(table.find("timeout 80ms"), std::string::npos) << table;

  EXPECT_EQ(nft_window_on(nf, 0.02), "add rule bridge bpe_faults f0_on counter name f0_dropped drop\n");
  EXPECT_EQ(nft_window_off(nf), "flush chain bridge bpe_faults f0_on\n");
  const FaultSpec l = loss(1.0, 2.0, 0.25);
  EXPECT_EQ(nft_window_on(NetFault{1, l, fault_pairs(l, 4)}, 0.02),
            "add rule bridge bpe_faults f1_on numgen random mod 1000000 < 250000 counter name "
            "f1_dropped drop\n");
  const std::string on = nft_window_on(nb, 0.02);
  EXPECT_NE(on.find("numgen random mod 1000000 < 50000 add @f2_bad { ip saddr . ip daddr } "
                    "numgen random mod 1000000 < 900000 counter name f2_dropped drop"),
            std::string::npos)
      << on;
  EXPECT_NE(nft_window_off(nb).find("flush set bridge bpe_faults f2_bad"), std::string::npos);
}

TEST(Netns, ParsesCounterListings) {
  const std::string listing = R"(table bridge bpe_faults {
	counter f0_cross {
		packets 1234 bytes 99999
	}
	counter f0_dropped {
		packets 17 bytes 2000
	}
})";
  const auto c = parse_nft_counters(listing);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_EQ(c.at("f0_cross"), 1234U);
  EXPECT_EQ(c.at("f0_dropped"), 17U);
}

}  // namespace
}  // namespace bpe::launch

// NetworkEmulator: seeded latency, jitter and loss as pure functions of (seed, from, to, stamp),
// with the delivery-tick rules of the tick protocol (docs/architecture.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bpe/runtime/network_emulator.hpp"

namespace bpe {
namespace {

constexpr double kH = 0.01;
constexpr std::uint64_t kSeed = 7;
constexpr std::int64_t kNumStamps = 100000;

NetworkSpec lossy_spec() {
  NetworkSpec spec;
  spec.neighbor = {0.05, 0.01, 0.2};
  spec.sensing = {0.02, 0.0, 0.1};
  return spec;
}

TEST(NetworkEmulator, DeliveredFractionMatchesConfiguredLoss) {
  const NetworkEmulator emu(lossy_spec(), kH, kSeed);
  std::int64_t neighbor_kept = 0, sensing_kept = 0;
  for (std::int64_t s = 0; s < kNumStamps; ++s) {
    neighbor_kept += emu.neighbor(0, 1, s).dropped ? 0 : 1;
    sensing_kept += emu.sensing(1, 2, s).dropped ? 0 : 1;
  }
  // Binomial standard deviation sqrt(0.2 * 0.8 / 1e5) = 0.0013: 0.01 is ~8 sigma.
  EXPECT_NEAR(static_cast<double>(neighbor_kept) / kNumStamps, 0.8, 0.01);
  EXPECT_NEAR(static_cast<double>(sensing_kept) / kNumStamps, 0.9, 0.01);
}

TEST(NetworkEmulator, DelayIsLatencyPlusUniformJitterAndSetsTheDeliveryTick) {
  const NetworkEmulator emu(lossy_spec(), kH, kSeed);
  double sum = 0.0, lo = 1e9, hi = -1e9;
  for (std::int64_t s = 0; s < kNumStamps; ++s) {
    const LinkDecision dec = emu.neighbor(2, 3, s);
    lo = std::min(lo, dec.delay);
    hi = std::max(hi, dec.delay);
    sum += dec.delay;
    EXPECT_EQ(dec.delivery_tick, s + std::max<std::int64_t>(1, delay_ticks(dec.delay, kH)));
    EXPECT_DOUBLE_EQ(dec.arrival_time, s * kH + dec.delay);
    EXPECT_LE(dec.delivery_tick - s, emu.max_neighbor_lag());
  }
  EXPECT_GE(lo, 0.05);
  EXPECT_LE(hi, 0.06);
  EXPECT_NEAR(sum / kNumStamps, 0.055, 1e-4);  // mean of U[0, 0.01] is 0.005
  EXPECT_GT(hi - lo, 0.009);                   // the jitter is used over its whole range
}

TEST(NetworkEmulator, NeighborDataTakesAtLeastOneTickSensingMayArriveTheSameTick) {
  const NetworkEmulator emu(NetworkSpec{}, kH, kSeed);
  for (std::int64_t s = 0; s < 100; ++s) {
    EXPECT_EQ(emu.neighbor(0, 1, s).delivery_tick, s + 1);
    EXPECT_EQ(emu.sensing(0, 1, s).delivery_tick, s);
    EXPECT_FALSE(emu.neighbor(0, 1, s).dropped);
  }
  EXPECT_EQ(emu.max_neighbor_lag(), 1);
  EXPECT_EQ(emu.max_sensing_lag(), 0);
}

TEST(NetworkEmulator, WholeTickDelaysAreNotRoundedUp) {
  // 0.03 / 0.01 is 2.9999999999999996 in floating point: still 3 ticks, not 4.
  EXPECT_EQ(delay_ticks(0.03, 0.01), 3);
  EXPECT_EQ(delay_ticks(0.0, 0.01), 0);
  EXPECT_EQ(delay_ticks(0.0301, 0.01), 4);
}

TEST(NetworkEmulator, DecisionsArePureFunctionsOfSeedLinkAndStamp) {
  const NetworkEmulator a(lossy_spec(), kH, kSeed);
  const NetworkEmulator b(lossy_spec(), kH, kSeed);
  const NetworkEmulator other_seed(lossy_spec(), kH, kSeed + 1);
  constexpr std::int64_t kStamps = 1000;
  std::vector<LinkDecision> forward;
  for (std::int64_t s = 0; s < kStamps; ++s) forward.push_back(a.neighbor(1, 2, s));
  // Another instance, queried in the reverse order: the answers may not depend on call order.
  for (std::int64_t s = kStamps - 1; s >= 0; --s) {
    const LinkDecision y = b.neighbor(1, 2, s);
    EXPECT_EQ(forward[s].dropped, y.dropped);
    EXPECT_EQ(forward[s].delay, y.delay);
    EXPECT_EQ(forward[s].delivery_tick, y.delivery_tick);
  }
  int differ_seed = 0, differ_direction = 0;
  for (std::int64_t s = 0; s < kStamps; ++s) {
    differ_seed += other_seed.neighbor(1, 2, s).delay != forward[s].delay;
    differ_direction += a.neighbor(2, 1, s).delay != forward[s].delay;
  }
  EXPECT_GT(differ_seed, 990);       // another seed: other draws
  EXPECT_GT(differ_direction, 990);  // the two directions of a link are independent
}

TEST(NetworkEmulator, PerLinkOverrideAppliesToThatDirectionOnly) {
  NetworkSpec spec;
  spec.links[{0, 1}] = LinkImpairment{0.1, 0.0, 0.0};
  const NetworkEmulator emu(spec, kH, kSeed);
  EXPECT_EQ(emu.neighbor(0, 1, 5).delivery_tick, 15);
  EXPECT_EQ(emu.neighbor(1, 0, 5).delivery_tick, 6);
  EXPECT_EQ(emu.max_neighbor_lag(), 10);
}

}  // namespace
}  // namespace bpe

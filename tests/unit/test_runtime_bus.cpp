// InMemoryBus: every endpoint receives every sample, in publication order.

#include <gtest/gtest.h>

#include <vector>

#include "bpe/runtime/in_memory_bus.hpp"

namespace bpe {
namespace {

TEST(InMemoryBus, EveryEndpointGetsEverySampleInPublicationOrder) {
  InMemoryBus bus;
  Bus& a = bus.endpoint();
  Bus& b = bus.endpoint();
  for (int k = 0; k < 5; ++k) {
    EstimateMsg e;
    e.tick = k;
    (k % 2 == 0 ? a : b).publish(e);
    CommandMsg c;
    c.tick = 100 + k;
    a.publish(c);
  }
  for (Bus* ep : {&a, &b}) {
    std::vector<std::int64_t> order;
    BusHandlers h;
    h.on_estimate = [&](const EstimateMsg& m) { order.push_back(m.tick); };
    h.on_command = [&](const CommandMsg& m) { order.push_back(m.tick); };
    EXPECT_EQ(ep->poll(h, std::chrono::milliseconds(0)), 10);
    EXPECT_EQ(order, (std::vector<std::int64_t>{0, 100, 1, 101, 2, 102, 3, 103, 4, 104}));
    EXPECT_EQ(ep->poll(h, std::chrono::milliseconds(0)), 0);  // consumed
  }
  EXPECT_EQ(bus.published(), 10u);
}

TEST(InMemoryBus, UnsetHandlersDropTheirSamples) {
  InMemoryBus bus;
  Bus& a = bus.endpoint();
  a.publish(TruthMsg{});
  a.publish(StatusMsg{});
  int status = 0;
  BusHandlers h;
  h.on_status = [&](const StatusMsg&) { ++status; };
  EXPECT_EQ(a.poll(h, std::chrono::milliseconds(0)), 2);
  EXPECT_EQ(status, 1);
}

}  // namespace
}  // namespace bpe

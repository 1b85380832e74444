// InMemoryBus: every endpoint receives what it subscribes to, in publication order; recycled
// copies never change a sample a queue still holds.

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

TEST(InMemoryBus, SubscriptionsSelectKindsAndAgentsLikeTheDdsPartitions) {
  InMemoryBus bus;
  Bus& world = bus.endpoint();
  Subscription sub;
  sub.command = false;
  sub.sensing_of = {1};
  sub.estimates_about = {0, 2};
  Bus& agent1 = bus.endpoint(sub);
  for (int i = 0; i < 3; ++i) {
    SensingMsg m;
    m.agent = i;
    world.publish(m);
    EstimateMsg e;
    e.agent = i;
    world.publish(e);
  }
  world.publish(CommandMsg{});
  std::vector<int> sensing, estimates;
  BusHandlers h;
  h.on_sensing = [&](const SensingMsg& m) { sensing.push_back(m.agent); };
  h.on_estimate = [&](const EstimateMsg& m) { estimates.push_back(m.agent); };
  h.on_command = [&](const CommandMsg&) { ADD_FAILURE() << "commands not subscribed"; };
  EXPECT_EQ(agent1.poll(h, std::chrono::milliseconds(0)), 3);
  EXPECT_EQ(sensing, std::vector<int>{1});
  EXPECT_EQ(estimates, (std::vector<int>{0, 2}));
  EXPECT_EQ(world.poll({}, std::chrono::milliseconds(0)), 7);  // the default: everything
}

TEST(InMemoryBus, RecycledCopiesNeverChangeAQueuedSample) {
  InMemoryBus bus;
  Bus& a = bus.endpoint();
  Bus& slow = bus.endpoint();  // polls only at the end: holds every copy
  std::vector<std::int64_t> fast, held;
  BusHandlers hf, hs;
  hf.on_estimate = [&](const EstimateMsg& m) { fast.push_back(m.tick); };
  hs.on_estimate = [&](const EstimateMsg& m) {
    held.push_back(m.tick);
    EXPECT_EQ(m.p_hat, Payload(3, static_cast<double>(m.tick)));
  };
  auto publish = [&](int k) {  // a sample whose contents tell its tick
    EstimateMsg e;
    e.tick = k;
    e.p_hat.assign(3, static_cast<double>(k));
    a.publish(e);
  };
  for (int k = 0; k < 50; ++k) {
    publish(k);
    a.poll(hf, std::chrono::milliseconds(0));
  }
  slow.poll(hs, std::chrono::milliseconds(0));
  std::vector<std::int64_t> all(50);
  for (int k = 0; k < 50; ++k) all[k] = k;
  EXPECT_EQ(fast, all);
  EXPECT_EQ(held, all);
  // Once every queue has handed them over, copies are reused: still the right contents.
  for (int k = 50; k < 60; ++k) {
    publish(k);
    slow.poll(hs, std::chrono::milliseconds(0));
  }
  EXPECT_EQ(held.size(), 60u);
  EXPECT_EQ(bus.published(), 60u);
}

}  // namespace
}  // namespace bpe

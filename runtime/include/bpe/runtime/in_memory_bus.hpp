#pragma once
// The in-process Bus: every endpoint has its own queue; a published sample reaches every endpoint
// that subscribes to it (the publisher's own included, as DDS readers do by default), in
// publication order. A Subscription selects kinds and agents as the DDS runtime's partitions do
// (docs/qos.md): an agent reads its own sensing and the estimates about its neighbours. One copy
// is shared by all queues, and copies are recycled once every queue has handed them over, so a
// run in steady state does not allocate. Single-threaded: poll never waits.

#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <utility>
#include <variant>
#include <vector>

#include "bpe/runtime/bus.hpp"

namespace bpe {

/// What an endpoint receives. Agent lists are 0-based ids; an empty list means every agent.
struct Subscription {
  bool sensing = true, estimate = true, command = true, truth = true, clock = true, status = true;
  std::vector<int> sensing_of;       ///< SensingMsg.agent values received
  std::vector<int> estimates_about;  ///< EstimateMsg.agent values received

  /// Everything (the default).
  static Subscription all() { return {}; }
};

class InMemoryBus {
 public:
  using Sample = std::variant<SensingMsg, EstimateMsg, CommandMsg, TruthMsg, ClockMsg, StatusMsg>;

  class Endpoint : public Bus {
   public:
    void publish(const SensingMsg& m) override;
    void publish(const EstimateMsg& m) override;
    void publish(const CommandMsg& m) override;
    void publish(const TruthMsg& m) override;
    void publish(const ClockMsg& m) override;
    void publish(const StatusMsg& m) override;
    /// Hands over everything queued (including what handlers publish meanwhile to this
    /// endpoint); the timeout is ignored (nothing can arrive while we would wait).
    int poll(const BusHandlers& handlers, std::chrono::milliseconds timeout) override;
    std::size_t pending() const { return queue_.size(); }

   private:
    friend class InMemoryBus;
    Endpoint(InMemoryBus* bus, Subscription sub);
    InMemoryBus* bus_;
    std::array<bool, std::variant_size_v<Sample>> kinds_{};
    std::vector<bool> sensing_of_, estimates_about_;  ///< by agent id; empty: every agent
    std::deque<std::shared_ptr<const Sample>> queue_;
  };

  /// A new endpoint; the bus owns it, the reference stays valid for the bus's lifetime.
  Endpoint& endpoint(Subscription sub = Subscription::all());
  /// Samples published so far.
  std::uint64_t published() const { return published_; }

 private:
  template <class M>
  void publish_copy(const M& m);
  void deliver(const std::shared_ptr<Sample>& s);
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
  static constexpr std::size_t kKinds = std::variant_size_v<Sample>;
  /// Per kind, the endpoints that receive it whatever its agent.
  std::array<std::vector<Endpoint*>, kKinds> every_agent_;
  /// Sensing (kind 0) and estimates (kind 1): per agent, the endpoints that list that agent.
  std::array<std::vector<std::vector<Endpoint*>>, 2> by_agent_;
  /// Per kind, copies that queues may still hold; one no queue holds is reused (its vectors
  /// keep their capacity).
  std::array<std::vector<std::shared_ptr<Sample>>, std::variant_size_v<Sample>> pool_;
  std::array<std::size_t, std::variant_size_v<Sample>> cursor_{};
  std::uint64_t published_ = 0;
};

}  // namespace bpe

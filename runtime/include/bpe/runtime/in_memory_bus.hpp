#pragma once
// The in-process Bus: every endpoint has its own queue; a published sample reaches every endpoint
// (the publisher's own included, as DDS readers do by default), in publication order. One copy is
// shared by all queues. Single-threaded: poll never waits.

#include <chrono>
#include <deque>
#include <memory>
#include <utility>
#include <variant>
#include <vector>

#include "bpe/runtime/bus.hpp"

namespace bpe {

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
    /// Moves the sample onto the bus instead of copying it (in-process callers).
    template <class M>
    void publish_moved(M&& m) {
      bus_->deliver(std::make_shared<const Sample>(std::forward<M>(m)));
    }
    /// Hands over everything queued (including what handlers publish meanwhile to this
    /// endpoint); the timeout is ignored (nothing can arrive while we would wait).
    int poll(const BusHandlers& handlers, std::chrono::milliseconds timeout) override;
    std::size_t pending() const { return queue_.size(); }

   private:
    friend class InMemoryBus;
    explicit Endpoint(InMemoryBus* bus) : bus_(bus) {}
    InMemoryBus* bus_;
    std::deque<std::shared_ptr<const Sample>> queue_;
  };

  /// A new endpoint; the bus owns it, the reference stays valid for the bus's lifetime.
  Endpoint& endpoint();
  /// Samples published so far.
  std::uint64_t published() const { return published_; }

 private:
  void deliver(std::shared_ptr<const Sample> s);
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
  std::uint64_t published_ = 0;
};

}  // namespace bpe

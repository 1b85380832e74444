#include "bpe/runtime/in_memory_bus.hpp"

namespace bpe {

InMemoryBus::Endpoint& InMemoryBus::endpoint() {
  endpoints_.push_back(std::unique_ptr<Endpoint>(new Endpoint(this)));
  return *endpoints_.back();
}

void InMemoryBus::deliver(std::shared_ptr<const Sample> s) {
  ++published_;
  for (auto& e : endpoints_) e->queue_.push_back(s);
}

void InMemoryBus::Endpoint::publish(const SensingMsg& m) {
  bus_->deliver(std::make_shared<const Sample>(m));
}
void InMemoryBus::Endpoint::publish(const EstimateMsg& m) {
  bus_->deliver(std::make_shared<const Sample>(m));
}
void InMemoryBus::Endpoint::publish(const CommandMsg& m) {
  bus_->deliver(std::make_shared<const Sample>(m));
}
void InMemoryBus::Endpoint::publish(const TruthMsg& m) {
  bus_->deliver(std::make_shared<const Sample>(m));
}
void InMemoryBus::Endpoint::publish(const ClockMsg& m) {
  bus_->deliver(std::make_shared<const Sample>(m));
}
void InMemoryBus::Endpoint::publish(const StatusMsg& m) {
  bus_->deliver(std::make_shared<const Sample>(m));
}

int InMemoryBus::Endpoint::poll(const BusHandlers& handlers, std::chrono::milliseconds) {
  int count = 0;
  while (!queue_.empty()) {
    const std::shared_ptr<const Sample> s = std::move(queue_.front());
    queue_.pop_front();
    ++count;
    std::visit(
        [&](const auto& m) {
          using T = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<T, SensingMsg>) {
            if (handlers.on_sensing) handlers.on_sensing(m);
          } else if constexpr (std::is_same_v<T, EstimateMsg>) {
            if (handlers.on_estimate) handlers.on_estimate(m);
          } else if constexpr (std::is_same_v<T, CommandMsg>) {
            if (handlers.on_command) handlers.on_command(m);
          } else if constexpr (std::is_same_v<T, TruthMsg>) {
            if (handlers.on_truth) handlers.on_truth(m);
          } else if constexpr (std::is_same_v<T, ClockMsg>) {
            if (handlers.on_clock) handlers.on_clock(m);
          } else {
            if (handlers.on_status) handlers.on_status(m);
          }
        },
        *s);
  }
  return count;
}

}  // namespace bpe

#include "bpe/runtime/in_memory_bus.hpp"

namespace bpe {

namespace {

/// Copies a queue still holds are skipped; after this many a fresh one is made.
constexpr std::size_t kPoolProbes = 8;
/// Copies kept for reuse per kind (an endpoint that never polls must not make the pool grow).
constexpr std::size_t kPoolMax = 1024;

std::vector<bool> agent_mask(const std::vector<int>& ids) {
  std::vector<bool> mask;
  for (int i : ids) {
    if (i < 0) continue;
    if (static_cast<std::size_t>(i) >= mask.size()) mask.resize(static_cast<std::size_t>(i) + 1);
    mask[static_cast<std::size_t>(i)] = true;
  }
  return mask;
}

}  // namespace

InMemoryBus::Endpoint::Endpoint(InMemoryBus* bus, Subscription sub)
    : bus_(bus),
      kinds_{sub.sensing, sub.estimate, sub.command, sub.truth, sub.clock, sub.status},
      sensing_of_(agent_mask(sub.sensing_of)),
      estimates_about_(agent_mask(sub.estimates_about)) {}

InMemoryBus::Endpoint& InMemoryBus::endpoint(Subscription sub) {
  endpoints_.push_back(std::unique_ptr<Endpoint>(new Endpoint(this, std::move(sub))));
  Endpoint* e = endpoints_.back().get();
  // The delivery index: a sample goes to the endpoints of its kind that take every agent, and
  // (sensing, estimates) to those that list its agent: O(receivers) per sample, not O(endpoints).
  for (std::size_t kind = 0; kind < kKinds; ++kind) {
    if (!e->kinds_[kind]) continue;
    const std::vector<bool>* mask = kind == 0   ? &e->sensing_of_
                                    : kind == 1 ? &e->estimates_about_
                                                : nullptr;
    if (mask == nullptr || mask->empty()) {
      every_agent_[kind].push_back(e);
      continue;
    }
    auto& lists = by_agent_[kind];
    if (lists.size() < mask->size()) lists.resize(mask->size());
    for (std::size_t a = 0; a < mask->size(); ++a) {
      if ((*mask)[a]) lists[a].push_back(e);
    }
  }
  return *e;
}

template <class M>
void InMemoryBus::publish_copy(const M& m) {
  constexpr std::size_t kind = Sample(std::in_place_type<M>).index();
  auto& pool = pool_[kind];
  std::size_t& cursor = cursor_[kind];
  for (std::size_t probe = 0; probe < kPoolProbes && probe < pool.size(); ++probe) {
    cursor = (cursor + 1) % pool.size();
    std::shared_ptr<Sample>& s = pool[cursor];
    if (s.use_count() == 1) {  // no queue holds it
      std::get<M>(*s) = m;     // copy-assignment reuses the vectors' storage
      deliver(s);
      return;
    }
  }
  auto s = std::make_shared<Sample>(std::in_place_type<M>, m);
  if (pool.size() < kPoolMax) pool.push_back(s);
  deliver(s);
}

void InMemoryBus::deliver(const std::shared_ptr<Sample>& s) {
  ++published_;
  const std::size_t kind = s->index();
  for (Endpoint* e : every_agent_[kind]) e->queue_.push_back(s);
  if (kind > 1) return;
  const std::int32_t agent =
      kind == 0 ? std::get<SensingMsg>(*s).agent : std::get<EstimateMsg>(*s).agent;
  const auto& lists = by_agent_[kind];
  if (agent < 0 || static_cast<std::size_t>(agent) >= lists.size()) return;
  for (Endpoint* e : lists[static_cast<std::size_t>(agent)]) e->queue_.push_back(s);
}

void InMemoryBus::Endpoint::publish(const SensingMsg& m) { bus_->publish_copy(m); }
void InMemoryBus::Endpoint::publish(const EstimateMsg& m) { bus_->publish_copy(m); }
void InMemoryBus::Endpoint::publish(const CommandMsg& m) { bus_->publish_copy(m); }
void InMemoryBus::Endpoint::publish(const TruthMsg& m) { bus_->publish_copy(m); }
void InMemoryBus::Endpoint::publish(const ClockMsg& m) { bus_->publish_copy(m); }
void InMemoryBus::Endpoint::publish(const StatusMsg& m) { bus_->publish_copy(m); }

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

#pragma once
// The transport interface the nodes talk to. Two implementations: InMemoryBus (in-process
// simulator, unit tests) and bpe::dds::DdsBus (one process per vehicle over Cyclone DDS).
// A bus only moves samples; emulated latency, jitter and loss are applied by the receiving node
// (NetworkEmulator), so that both buses give the same decisions.

#include <chrono>
#include <functional>

#include "bpe/runtime/messages.hpp"

namespace bpe {

struct BusHandlers {
  std::function<void(const SensingMsg&)> on_sensing;
  std::function<void(const EstimateMsg&)> on_estimate;
  std::function<void(const CommandMsg&)> on_command;
  std::function<void(const TruthMsg&)> on_truth;
  std::function<void(const ClockMsg&)> on_clock;
  std::function<void(const StatusMsg&)> on_status;
};

class Bus {
 public:
  virtual ~Bus() = default;
  virtual void publish(const SensingMsg& m) = 0;
  virtual void publish(const EstimateMsg& m) = 0;
  virtual void publish(const CommandMsg& m) = 0;
  virtual void publish(const TruthMsg& m) = 0;
  virtual void publish(const ClockMsg& m) = 0;
  virtual void publish(const StatusMsg& m) = 0;
  /// Hands every sample received since the last call to the matching handler (unset handlers
  /// drop theirs), waiting up to `timeout` for the first one. Returns the number handed over.
  virtual int poll(const BusHandlers& handlers, std::chrono::milliseconds timeout) = 0;
};

}  // namespace bpe

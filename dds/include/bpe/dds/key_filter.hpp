#pragma once
// Forged keys: the key filter of one reader (Cyclone's topic filter, on a topic entity of the
// reader's own). A sample whose key no process of the run can have (an agent id outside [0, n)
// on the sensing, estimate and command topics; a status sender that is no process of the run)
// is dropped in Cyclone's delivery, before its reader makes an instance for the key: a rogue
// that writes samples under many forged keys grows no reader (a reader's instances are bounded
// by the run's ids, and its KEEP_ALL history by kLockstepReaderPerInstance samples each). A
// filtered sample is acknowledged as delivered: nothing stalls, unlike with a max_instances
// resource limit (docs/qos.md, "Forged keys"). Runs on Cyclone's receive thread. Used by the
// DDS bus (which folds the count into its boundary's rejects at the next take) and by
// bpe-record (which reports it at the end).

#include <dds/dds.h>

#include <atomic>
#include <cstdint>

#include "bpe/dds/qos.hpp"
#include "bpe/runtime/validation.hpp"

namespace bpe::dds {

struct KeyFilter {
  TopicKind kind = TopicKind::kStatus;
  int n = 0;                         ///< the run's agents
  const Validator* known = nullptr;  ///< statuses: Validator::is_known (pure, thread-safe)
  std::atomic<std::uint64_t> refused{0};
  std::atomic<std::int32_t> first{0};  ///< a refused key (for the log line), once refused > 0

  bool accepts(std::int32_t key) const;
  /// Cyclone's callback (DDS_TOPIC_FILTER_SAMPLE_ARG): `arg` is the KeyFilter.
  static bool accept(const void* sample, void* arg);
  /// Sets this filter on `topic`, a topic entity of one reader's own (Cyclone applies a topic's
  /// filter to its writers too). The filter must outlive the topic.
  void install(dds_entity_t topic);
};

/// The topics whose samples carry an agent or sender key (sensing, estimate, command, status).
bool keyed(TopicKind kind);

}  // namespace bpe::dds

#include "bpe/dds/qos.hpp"

namespace bpe::dds {
namespace {

constexpr dds_duration_t ns(std::chrono::nanoseconds d) { return d.count(); }

/// A lockstep writer may block this long when a reader's history is full before write fails.
constexpr dds_duration_t kMaxBlocking = DDS_SECS(10);

/// Instances are not limited: with Cyclone 0.10.2 a reader at its max_instances stalls the
/// delivery of every writer (a flood of 1e5 status ids stopped a lockstep run), so a flood of
/// forged keys costs reader memory instead (tests/integration/rogue_attacks.sh measures it).
constexpr int kMaxInstances = DDS_LENGTH_UNLIMITED;

}  // namespace

const char* topic_name(TopicKind kind) {
  switch (kind) {
    case TopicKind::kSensing:
      return "bpe_sensing";
    case TopicKind::kEstimate:
      return "bpe_estimate";
    case TopicKind::kCommand:
      return "bpe_command";
    case TopicKind::kTruth:
      return "bpe_truth";
    case TopicKind::kClock:
      return "bpe_clock";
    case TopicKind::kStatus:
      return "bpe_status";
  }
  return "bpe_unknown";
}

Qos topic_qos(TopicKind kind, QosProfile profile) {
  Qos q;
  dds_qos_t* p = q.get();
  dds_qset_reliability(p, DDS_RELIABILITY_RELIABLE, kMaxBlocking);
  dds_qset_destination_order(p, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  if (kind == TopicKind::kStatus) {
    // Heartbeats: the latest per process, also for a monitor that starts late; a process that
    // dies loses its liveliness within the lease, a silent one is found by the processes (the
    // monitor's ProcessCore::check_silence, the world's --dead-timeout). No DDS deadline (its
    // missed status was never read by any process): with Cyclone 0.10.2 a
    // deadline keeps a timer per instance in every reader, for ever: 1e5 forged sender ids cost
    // each reader 5-9% of a core after the flood, and their instances were never released
    // when the forging writer left (docs/qos.md, "Status topic").
    dds_qset_durability(p, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(p, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_liveliness(p, DDS_LIVELINESS_AUTOMATIC, ns(kStatusLease));
    return q;
  }
  if (profile == QosProfile::kLockstep) {
    dds_qset_durability(p, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(p, DDS_HISTORY_KEEP_LAST, kLockstepWriterDepth);
    // What a late-matched reader gets is set by the durability-service history, which Cyclone
    // applies to transient-local data too (default KEEP_LAST 1). With latency on a link, a
    // writer can be several ticks ahead of a reader that matched late; it must get them all.
    dds_qset_durability_service(p, 0, DDS_HISTORY_KEEP_LAST, kLockstepWriterDepth,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    // Volatile: an old sample is worthless to a process that joins late. Transient-local with a
    // late-join history of 128 samples (tried for the asymmetric discovery that the vehicles'
    // start now waits out, dds/src/vehicle.cpp) kept every sample of the history for repair:
    // under 10% wire loss each lost old sample was repaired before the newer ones behind it
    // were delivered, which delayed the neighbour data enough that real-time control over the
    // lossy LAN diverged in 3 of 8 runs (0 of 6 volatile; lan_lossy_namespaces.sh).
    dds_qset_durability(p, DDS_DURABILITY_VOLATILE);
    dds_qset_history(p, DDS_HISTORY_KEEP_LAST, kRealtimeDepth);
  }
  return q;
}

Qos writer_qos(TopicKind kind, QosProfile profile) {
  Qos q = topic_qos(kind, profile);
  // Samples of a writer that goes away stay with the readers (no automatic dispose).
  dds_qset_writer_data_lifecycle(q.get(), false);
  return q;
}

Qos reader_qos(TopicKind kind, QosProfile profile, bool keep_all) {
  Qos q = topic_qos(kind, profile);
  if (kind != TopicKind::kStatus && (profile == QosProfile::kLockstep || keep_all)) {
    // Keep every sample until the node takes it: a reader that falls behind slows nobody and
    // loses nothing, up to the resource limits: past them the reader refuses (does not
    // acknowledge) further samples, and the reliable writer repeats them once it has taken some.
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(q.get(), DDS_LENGTH_UNLIMITED, kMaxInstances,
                             kLockstepReaderPerInstance);
  }
  return q;
}

}  // namespace bpe::dds

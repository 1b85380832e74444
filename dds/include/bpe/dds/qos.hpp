#pragma once
// Topic names and the QoS of every topic, per run mode. docs/qos.md explains each choice.

#include <chrono>

#include "bpe/dds/entity.hpp"

namespace bpe::dds {

enum class TopicKind { kSensing, kEstimate, kCommand, kTruth, kClock, kStatus };
inline constexpr int kTopicKinds = 6;

/// Lockstep: no tick may be lost (reliable, transient-local so that a sample written before a
/// reader was discovered still reaches it, keep-all readers). Real time: freshest data, never
/// blocking a writer (reliable keep-last, volatile).
enum class QosProfile { kLockstep, kRealtime };

/// DDS topic name, e.g. "bpe_sensing".
const char* topic_name(TopicKind kind);

/// History depth per instance of lockstep writers (what a late-matched reader can still get).
inline constexpr int kLockstepWriterDepth = 256;
/// History depth per instance in real time (writers and readers).
inline constexpr int kRealtimeDepth = 8;
/// The USER_DATA of bpe-record's readers: a process waiting for its writers' readers before a
/// real-time run starts (the world, the vehicles) does not count them, so that a recorder that
/// matched first does not stand in for the monitor's reader (DdsBus::matched_readers).
inline constexpr char kRecorderUserData[] = "bpe-record";
/// Lockstep readers (KEEP_ALL): samples kept untaken per instance (resource limit; the monitor,
/// which the world does not wait for, may lag that far).
inline constexpr int kLockstepReaderPerInstance = 16384;
/// How often every process publishes its StatusMsg (at least).
inline constexpr std::chrono::milliseconds kStatusPeriod{200};
/// Liveliness lease of the status writers (automatic): a process silent this long is lost.
inline constexpr std::chrono::milliseconds kStatusLease{1500};

/// QoS of the topic entity (the reader and writer QoS start from it).
Qos topic_qos(TopicKind kind, QosProfile profile);
Qos writer_qos(TopicKind kind, QosProfile profile);
/// `keep_all`: a data reader keeps every sample until it is taken (KEEP_ALL, up to
/// kLockstepReaderPerInstance per instance) in real time too: the monitor's, whose recording
/// needs every tick (with KEEP_LAST kRealtimeDepth a monitor starved of CPU for a few ticks lost
/// the oldest truths to the newest).
Qos reader_qos(TopicKind kind, QosProfile profile, bool keep_all = false);

}  // namespace bpe::dds

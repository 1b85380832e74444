#include "bpe/dds/dds_bus.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "bpe/dds/convert.hpp"
#include "bpe/dds/error.hpp"
#include "bpe/dds/key_filter.hpp"
#include "bpe/dds/security.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/simulator.hpp"

namespace bpe::dds {
namespace {

constexpr int kTakeBatch = 64;

/// Status samples (valid or not) taken per take_all, at most: a flood of forged statuses (1e5
/// sender ids, each an instance of its own) is worked off over many polls instead of holding one
/// poll, and with it the tick it waits for, until the last is taken. Genuine statuses are one per
/// process and second (n + 3 processes, n <= kMaxAgents): one poll takes them all.
constexpr int kStatusesPerTake = 4 * kTakeBatch;

int index(TopicKind kind) { return static_cast<int>(kind); }

const dds_topic_descriptor_t* descriptor(TopicKind kind) {
  switch (kind) {
    case TopicKind::kSensing:
      return Wire<SensingMsg>::descriptor();
    case TopicKind::kEstimate:
      return Wire<EstimateMsg>::descriptor();
    case TopicKind::kCommand:
      return Wire<CommandMsg>::descriptor();
    case TopicKind::kTruth:
      return Wire<TruthMsg>::descriptor();
    case TopicKind::kClock:
      return Wire<ClockMsg>::descriptor();
    case TopicKind::kStatus:
      return Wire<StatusMsg>::descriptor();
  }
  throw std::logic_error("unknown topic kind");
}

bool per_agent(TopicKind kind) {
  return kind == TopicKind::kSensing || kind == TopicKind::kEstimate || kind == TopicKind::kStatus;
}

const char* short_name(TopicKind kind) {
  switch (kind) {
    case TopicKind::kSensing:
      return "sensing";
    case TopicKind::kEstimate:
      return "estimate";
    case TopicKind::kStatus:
      return "status";
    default:
      return "";
  }
}

const char* short_topic(TopicKind kind) {
  switch (kind) {
    case TopicKind::kCommand:
      return "command";
    case TopicKind::kTruth:
      return "truth";
    case TopicKind::kClock:
      return "clock";
    default:
      return short_name(kind);
  }
}

Entity make_group(bool publisher, dds_entity_t participant, const std::vector<std::string>& parts,
                  const std::string& what) {
  Qos q;
  std::vector<const char*> names;
  names.reserve(parts.size());
  for (const std::string& s : parts) names.push_back(s.c_str());
  dds_qset_partition(q.get(), static_cast<std::uint32_t>(names.size()), names.data());
  const dds_entity_t e = publisher ? dds_create_publisher(participant, q.get(), nullptr)
                                   : dds_create_subscriber(participant, q.get(), nullptr);
  return Entity(e, what);
}

}  // namespace

/// Seconds a sample may wait for its sender's previous one (DdsBus::Impl::reorder). Lockstep
/// loses nothing (reliable), so the predecessor will come: wait long rather than deliver out of
/// order, which the receiver would reject. Real time: the freshest data matters more.
constexpr double kHoldBackLockstep = 2.0;
constexpr double kHoldBackRealtime = 0.05;

/// At most this many samples held back for reordering (per topic), and this many senders in
/// the reordering table: bounds whatever is received (with a scenario, only known senders pass
/// the boundary anyway).
constexpr std::size_t kMaxHeld = 4096;
constexpr std::size_t kMaxSenders = 2 * kMaxAgents + 16;

bool KeyFilter::accepts(std::int32_t key) const {
  return kind == TopicKind::kStatus ? known->is_known(key) : key >= 0 && key < n;
}

bool KeyFilter::accept(const void* sample, void* arg) {
  auto* f = static_cast<KeyFilter*>(arg);
  std::int32_t key = 0;
  switch (f->kind) {
    case TopicKind::kSensing:
      key = static_cast<const Wire<SensingMsg>::C*>(sample)->agent;
      break;
    case TopicKind::kEstimate:
      key = static_cast<const Wire<EstimateMsg>::C*>(sample)->agent;
      break;
    case TopicKind::kCommand:
      key = static_cast<const Wire<CommandMsg>::C*>(sample)->agent;
      break;
    case TopicKind::kStatus:
      key = static_cast<const Wire<StatusMsg>::C*>(sample)->header.sender;
      break;
    default:
      return true;
  }
  if (f->accepts(key)) return true;
  if (f->refused.fetch_add(1, std::memory_order_relaxed) == 0) {
    f->first.store(key, std::memory_order_relaxed);
  }
  return false;
}

void KeyFilter::install(dds_entity_t topic) {
  dds_topic_filter f{};
  f.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
  f.f.sample_arg = &KeyFilter::accept;
  f.arg = this;
  check(dds_set_topic_filter_extended(topic, &f), "dds_set_topic_filter_extended");
}

bool keyed(TopicKind kind) {
  return kind == TopicKind::kSensing || kind == TopicKind::kEstimate ||
         kind == TopicKind::kCommand || kind == TopicKind::kStatus;
}

struct ReaderSlot {
  TopicKind kind;
  std::unique_ptr<KeyFilter> filter;  ///< with a scenario, on keyed topics; outlives the reader
  Entity topic;                       ///< the filtered topic entity (else the bus's)
  Entity subscriber;
  Entity reader;
  Entity condition;
  bool all = false;  ///< reads every agent's partition (wildcard)
  /// Per sender: its incarnation and the next seq expected, for reordering. A new incarnation
  /// replaces the entry.
  struct Next {
    std::uint32_t incarnation = 0;
    std::uint64_t seq = 0;
  };
  std::map<std::int32_t, Next> next_seq;
};

template <class Msg>
struct Held {
  double arrival;
  Msg m;
};

struct WriterSlot {
  Entity publisher;  ///< only for per-agent partitions (else the shared publisher)
  Entity writer;
};

class DdsBus::Impl {
 public:
  explicit Impl(DdsBusOptions o) : options(std::move(o)) {
    if (options.partition.empty() || options.partition.find_first_of("*?") != std::string::npos) {
      throw std::invalid_argument("DDS partition '" + options.partition +
                                  "' must be non-empty and have no '*' or '?'");
    }
    if (options.scenario != nullptr) {
      boundary = std::make_unique<Validator>(*options.scenario, kAnyReceiver);
      // The past window reaches back as far as the nodes' replay histories (edge_history.hpp).
      const std::int64_t lag = NetworkEmulator(*options.scenario).max_sensing_lag();
      boundary->set_boundary(options.keep_whole_run ? num_intervals(*options.scenario) + 1
                             : lag > 0              ? lag + 4
                                                    : 0);
    }
    open_secure_domain(options.domain);  // with --secure only (security.hpp)
    if (options.batch_records) enable_write_batch();
    participant = Entity(dds_create_participant(options.domain, nullptr, nullptr),
                         "dds_create_participant(domain " + std::to_string(options.domain) +
                             ") — check CYCLONEDDS_URI and the interface it names");
    if (security_enabled()) origin.emplace(options.partition);
    for (int k = 0; k < kTopicKinds; ++k) {
      const auto kind = static_cast<TopicKind>(k);
      Qos q = topic_qos(kind, options.profile);
      topics[k] = Entity(
          dds_create_topic(participant.get(), descriptor(kind), topic_name(kind), q.get(), nullptr),
          std::string("dds_create_topic(") + topic_name(kind) + ")");
    }
    shared_publisher = make_group(true, participant.get(), {options.partition},
                                  "dds_create_publisher(" + options.partition + ")");
    waitset = Entity(dds_create_waitset(participant.get()), "dds_create_waitset");
    if (!options.wake_on.empty()) {
      wake_waitset = Entity(dds_create_waitset(participant.get()), "dds_create_waitset(wake)");
    }

    add_reader(TopicKind::kSensing, options.read_sensing);
    add_reader(TopicKind::kEstimate, options.read_estimate);
    if (options.read_command) add_reader(TopicKind::kCommand, AgentSet::every());
    if (options.read_truth) add_reader(TopicKind::kTruth, AgentSet::every());
    if (options.read_clock) add_reader(TopicKind::kClock, AgentSet::every());
    add_reader(TopicKind::kStatus, options.read_status);

    for (int i : options.write_sensing.ids) writer(TopicKind::kSensing, i);
    for (int i : options.write_estimate.ids) writer(TopicKind::kEstimate, i);
    if (options.write_command) writer(TopicKind::kCommand, -1);
    if (options.write_truth) writer(TopicKind::kTruth, -1);
    if (options.write_clock) writer(TopicKind::kClock, -1);
    for (std::int32_t id : options.write_status) writer(TopicKind::kStatus, id);
  }

  /// Internal/WriteBatch for every participant of the process: writes wait in their writer's
  /// message until dds_write_flush (write() flushes every writer but the record ones).
  static void enable_write_batch() {
    static const char* kBatch =
        "<CycloneDDS><Domain Id=\"any\"><Internal><WriteBatch>true</WriteBatch></Internal>"
        "</Domain></CycloneDDS>";
    const char* uri = std::getenv("CYCLONEDDS_URI");
    std::string v = uri != nullptr ? uri : "";
    if (v.find("<WriteBatch>") != std::string::npos) return;
    v += v.empty() ? kBatch : std::string(",") + kBatch;
    setenv("CYCLONEDDS_URI", v.c_str(), 1);
  }

  ~Impl() {
    // Children before the participant (the participant's deletion would take them anyway).
    readers.clear();
    for (auto& m : writers) m.clear();
    record_writers.clear();
    wake_waitset.reset();
    waitset.reset();
    shared_publisher.reset();
    for (auto& t : topics) t.reset();
    participant.reset();
    if (origin) close_secure_domain();
  }

  std::string agent_partition(TopicKind kind, const std::string& agent) const {
    return options.partition + "." + short_name(kind) + "." + agent;
  }

  void add_reader(TopicKind kind, const AgentSet& set) {
    if (set.empty()) return;
    std::vector<std::string> parts;
    if (!per_agent(kind)) {
      parts.push_back(options.partition);
    } else if (kind == TopicKind::kEstimate && options.read_estimate_records) {
      // The monitor of a batched run: the record copies (same samples, batched datagrams).
      if (set.all) {
        parts.push_back(options.partition + ".record.*");
      } else {
        for (int i : set.ids) parts.push_back(options.partition + ".record." + std::to_string(i));
      }
    } else if (set.all) {
      parts.push_back(agent_partition(kind, "*"));
    } else {
      for (int i : set.ids) parts.push_back(agent_partition(kind, std::to_string(i)));
    }
    const std::string what = std::string(topic_name(kind)) + " reader";
    ReaderSlot slot;
    slot.kind = kind;
    slot.all = per_agent(kind) && set.all && kind != TopicKind::kStatus;
    dds_entity_t topic = topics[index(kind)].get();
    if (boundary && keyed(kind)) {
      // A topic entity of the reader's own: Cyclone applies a topic's filter to its writers too.
      slot.filter = std::make_unique<KeyFilter>();
      slot.filter->kind = kind;
      slot.filter->n = options.scenario->n();
      slot.filter->known = boundary.get();
      Qos tq = topic_qos(kind, options.profile);
      slot.topic = Entity(dds_create_topic(participant.get(), descriptor(kind), topic_name(kind),
                                           tq.get(), nullptr),
                          what + " topic");
      slot.filter->install(slot.topic.get());
      topic = slot.topic.get();
    }
    slot.subscriber = make_group(false, participant.get(), parts, what + " subscriber");
    Qos q = reader_qos(kind, options.profile, options.keep_whole_run);
    slot.reader = Entity(dds_create_reader(slot.subscriber.get(), topic, q.get(), nullptr),
                         "dds_create_reader(" + std::string(topic_name(kind)) + ")");
    slot.condition = Entity(dds_create_readcondition(slot.reader.get(), DDS_ANY_STATE),
                            "dds_create_readcondition(" + std::string(topic_name(kind)) + ")");
    check(dds_waitset_attach(waitset.get(), slot.condition.get(), 0), "dds_waitset_attach");
    if (wake_waitset &&
        std::find(options.wake_on.begin(), options.wake_on.end(), kind) != options.wake_on.end()) {
      // A condition may be attached to several waitsets.
      check(dds_waitset_attach(wake_waitset.get(), slot.condition.get(), 0),
            "dds_waitset_attach(wake)");
    }
    readers.push_back(std::move(slot));
  }

  /// The writer of `kind` (per-agent kinds: for agent `agent`), created on first use.
  dds_entity_t writer(TopicKind kind, int agent) {
    auto& map = writers[index(kind)];
    const int key = per_agent(kind) ? agent : -1;
    auto it = map.find(key);
    if (it != map.end()) return it->second.writer.get();
    WriterSlot slot;
    dds_entity_t parent = shared_publisher.get();
    if (per_agent(kind)) {
      const std::string part = agent_partition(kind, std::to_string(agent));
      slot.publisher = make_group(true, participant.get(), {part}, "publisher(" + part + ")");
      parent = slot.publisher.get();
    }
    Qos q = writer_qos(kind, options.profile);
    slot.writer = Entity(dds_create_writer(parent, topics[index(kind)].get(), q.get(), nullptr),
                         "dds_create_writer(" + std::string(topic_name(kind)) + ")");
    return map.emplace(key, std::move(slot)).first->second.writer.get();
  }

  /// The record writer of agent `agent` (batch_records), created on first use.
  dds_entity_t record_writer(int agent) {
    auto it = record_writers.find(agent);
    if (it != record_writers.end()) return it->second.writer.get();
    WriterSlot slot;
    const std::string part = options.partition + ".record." + std::to_string(agent);
    slot.publisher = make_group(true, participant.get(), {part}, "publisher(" + part + ")");
    Qos q = writer_qos(TopicKind::kEstimate, options.profile);
    slot.writer =
        Entity(dds_create_writer(slot.publisher.get(), topics[index(TopicKind::kEstimate)].get(),
                                 q.get(), nullptr),
               "dds_create_writer(bpe_estimate record)");
    return record_writers.emplace(agent, std::move(slot)).first->second.writer.get();
  }

  template <class Msg>
  void write(TopicKind kind, int agent, const Msg& m) {
    if constexpr (std::is_same_v<Msg, StatusMsg>) {
      if (boundary && m.header.sender == options.self && !m.rejected_by_kind.empty()) {
        // The boundary's rejections are the process's too.
        StatusMsg st = m;
        st.rejected += boundary->rejected();
        for (int k = 0; k < kRejectKinds && k < static_cast<int>(st.rejected_by_kind.size()); ++k) {
          st.rejected_by_kind[static_cast<std::size_t>(k)] += boundary->by_kind()[k];
        }
        const Wire<Msg> wire(st);
        check(dds_write(writer(kind, agent), wire.sample()),
              std::string("dds_write(") + topic_name(kind) + ")");
        ++counters[index(kind)].written;
        return;
      }
    } else {
      // The process's own tick, for the boundary's tick window.
      if (boundary) boundary->advance(m.tick);
    }
    const Wire<Msg> wire(m);
    const dds_entity_t w = writer(kind, agent);
    check(dds_write(w, wire.sample()), std::string("dds_write(") + topic_name(kind) + ")");
    ++counters[index(kind)].written;
    if (!options.batch_records) return;
    if constexpr (std::is_same_v<Msg, EstimateMsg>) {
      check(dds_write(record_writer(agent), wire.sample()), "dds_write(bpe_estimate record)");
    }
    // With WriteBatch on, a write waits for its flush: all but the records leave now.
    if (kind != TopicKind::kTruth) dds_write_flush(w);
  }

  void flush_records() {
    if (!options.batch_records) return;
    for (auto& [agent, slot] : record_writers) dds_write_flush(slot.writer.get());
    for (auto& [key, slot] : writers[index(TopicKind::kTruth)]) dds_write_flush(slot.writer.get());
  }

  /// DDS Security: the sample came from a writer of the partition of the id it claims, a
  /// command from the participant of that agent's status (security.hpp, OriginCheck). Always
  /// true without security.
  template <class M>
  bool from_own_partition(const ReaderSlot& slot, const dds_sample_info_t& info, const M& m) {
    if (!origin) return true;
    std::int32_t id = -1;
    if constexpr (requires { m.agent; }) id = m.agent;
    if (slot.kind == TopicKind::kStatus) id = m.header.sender;
    dds_entity_t status_reader = 0;
    for (const ReaderSlot& r : readers) {
      if (r.kind == TopicKind::kStatus) status_reader = r.reader.get();
    }
    const bool record_copy = slot.kind == TopicKind::kEstimate && options.read_estimate_records;
    if (origin->accepts(slot.reader.get(), info.publication_handle, slot.kind, id, status_reader,
                        record_copy)) {
      return true;
    }
    // Counted with the boundary's rejections (the process's status, network.json).
    if (boundary) boundary->count_refused(RejectKind::kForeignOrigin, m.header.sender);
    return false;
  }

  template <class Msg>
  int take(ReaderSlot& slot, const std::function<void(const Msg&)>& handler) {
    using C = typename Wire<Msg>::C;
    std::vector<Msg> received;
    std::array<void*, kTakeBatch> samples{};
    std::array<dds_sample_info_t, kTakeBatch> infos{};
    if (slot.filter) fold_filtered(*slot.filter);
    // Statuses come after the tick's data (take_all) and are taken kStatusesPerTake at most.
    int budget = std::is_same_v<Msg, StatusMsg> ? kStatusesPerTake : -1;
    for (;;) {
      samples[0] = nullptr;  // loaned buffers
      const dds_return_t n =
          check(dds_take(slot.reader.get(), samples.data(), infos.data(), kTakeBatch, kTakeBatch),
                std::string("dds_take(") + topic_name(slot.kind) + ")");
      if (boundary) boundary->set_now(dds_time() * 1e-9);
      for (dds_return_t s = 0; s < n; ++s) {
        const C& c = *static_cast<const C*>(samples[s]);
        if (infos[s].valid_data) {
          Msg m;
          // The origin (DDS Security) before the validator: an impostor's sample must not move
          // the claimed sender's sequence bookkeeping.
          if (from_own_partition(slot, infos[s], c) && admit(slot.kind, c, m)) {
            received.push_back(std::move(m));
          }
        } else if constexpr (std::is_same_v<Msg, StatusMsg>) {
          // Only the run's processes (a flood of forged ids leaves instances behind).
          if (infos[s].instance_state != DDS_IST_ALIVE &&
              (!boundary || boundary->is_known(c.header.sender)) &&
              from_own_partition(slot, infos[s], c)) {
            lost.push_back(c.header.sender);
            // Every writer gone (not a disposal, which anyone could send): the sender's next
            // incarnation may start at once.
            if (boundary && infos[s].instance_state == DDS_IST_NOT_ALIVE_NO_WRITERS) {
              boundary->note_lost(c.header.sender);
            }
          }
        }
      }
      if (n > 0) {
        check(dds_return_loan(slot.reader.get(), samples.data(), n), "dds_return_loan");
      }
      if (n < kTakeBatch) break;
      if (budget > 0 && (budget -= n) <= 0) break;  // the rest at the next poll
    }
    counters[index(slot.kind)].taken += received.size();
    // dds_take returns samples grouped by instance, not in the order they were written; the
    // receivers check that each sender's seq increases, so restore the sender's order.
    std::stable_sort(received.begin(), received.end(), [](const Msg& a, const Msg& b) {
      return std::tie(a.header.sender, a.header.incarnation, a.header.seq) <
             std::tie(b.header.sender, b.header.incarnation, b.header.seq);
    });
    if constexpr (std::is_same_v<Msg, SensingMsg> || std::is_same_v<Msg, EstimateMsg>) {
      // A reader of every agent's partition gets one sender's samples through several writers
      // (one per partition), which DDS does not order among themselves: hold a sample back until
      // its predecessor is in (bounded by kHoldBackLockstep / kHoldBackRealtime).
      if (slot.all) received = reorder(slot, std::move(received));
    }
    if (handler) {
      for (const Msg& m : received) handler(m);
    }
    return handler ? static_cast<int>(received.size()) : 0;
  }

  /// The samples a reader's KeyFilter dropped since the last take, counted as the boundary's
  /// rejects: an unknown sender (statuses) or an agent index out of range (logged once per kind).
  void fold_filtered(KeyFilter& f) {
    const std::uint64_t dropped = f.refused.exchange(0, std::memory_order_relaxed);
    if (dropped == 0) return;
    const std::int32_t key = f.first.load(std::memory_order_relaxed);
    const RejectKind kind =
        f.kind == TopicKind::kStatus ? RejectKind::kUnknownSender : RejectKind::kBadIndex;
    const std::int32_t sender = f.kind == TopicKind::kStatus ? key : -1;
    bool first_of_kind = false;
    for (std::uint64_t q = 0; q < dropped; ++q) {
      first_of_kind = boundary->refuse(kind, sender).first_of_kind || first_of_kind;
    }
    if (first_of_kind) {
      spdlog::warn(
          "{}: rejected a {} sample with key {}: {} (dropped before the reader; further ones are "
          "counted only)",
          options.name, short_topic(f.kind), key, to_string(kind));
    }
  }

  /// Run membership (set_membership): a status of this run's fingerprint; a sample not of a
  /// refused (sender, incarnation).
  bool of_run(const StatusMsg& m) const { return !status_gate || status_gate(m); }
  bool not_refused(const Header& h) const { return !refused || !refused(h.sender, h.incarnation); }

  /// The boundary: the sample `c` within its IDL bounds, converted into `m`, not of a refused
  /// incarnation, valid (a Validator in boundary mode) and, a status, of this run's fingerprint;
  /// false (counted, logged once per kind) otherwise. The fingerprint is judged after the
  /// validator (a flood of forged ids stays a count of unknown senders) but also on a status the
  /// incarnation rule refused: a process of another run that took an id of this run is refused
  /// by name, whichever of the two this process heard first.
  template <class C, class Msg>
  bool admit(TopicKind kind, const C& c, Msg& m) {
    constexpr bool kStatus = std::is_same_v<Msg, StatusMsg>;
    if (!boundary) {
      from_wire(c, m);
      if constexpr (kStatus) return of_run(m);
      return not_refused(m.header);
    }
    CheckResult r;
    if (!fits(c)) {
      r = boundary->refuse(RejectKind::kWrongLength, c.header.sender);
    } else if (kStatus && !boundary->is_known(c.header.sender)) {
      // An unknown sender, as check() would find, without converting the sample first: a flood
      // of forged ids costs a count per sample, no allocation (and never reaches the
      // fingerprint, which is judged on known senders only).
      r = boundary->refuse(RejectKind::kUnknownSender, c.header.sender);
    } else {
      from_wire(c, m);
      if (!not_refused(m.header)) return false;
      r = boundary->check(m);
      if constexpr (kStatus) {
        const bool judged = r.verdict == Verdict::kAccept ||
                            (r.verdict == Verdict::kReject && r.kind == RejectKind::kIncarnation);
        if (judged && !of_run(m)) return false;
      }
      if (r.verdict == Verdict::kAccept) {
        // The world's truth tells a process that publishes no ticks of its own (the monitor)
        // where the run is.
        if constexpr (std::is_same_v<Msg, TruthMsg>) boundary->advance(m.tick);
        return true;
      }
    }
    if (r.verdict == Verdict::kReject && r.first_of_kind) {
      spdlog::warn("{}: rejected a {} sample from sender {}: {} (further ones are counted only)",
                   options.name, short_topic(kind), c.header.sender, to_string(r.kind));
    }
    return false;
  }

  template <class Msg>
  std::vector<Msg> reorder(ReaderSlot& slot, std::vector<Msg> fresh) {
    auto& held = held_of<Msg>();
    const double now = dds_time() * 1e-9;
    for (Msg& m : fresh) held.push_back({now, std::move(m)});
    std::stable_sort(held.begin(), held.end(), [](const auto& a, const auto& b) {
      return std::tie(a.m.header.sender, a.m.header.incarnation, a.m.header.seq) <
             std::tie(b.m.header.sender, b.m.header.incarnation, b.m.header.seq);
    });
    std::vector<Msg> out;
    std::vector<Held<Msg>> keep;
    if (slot.next_seq.size() > kMaxSenders) slot.next_seq.clear();  // only without a scenario
    // Beyond kMaxHeld (a flood without a scenario), the oldest arrivals are released at once.
    double release_before = -1.0;
    if (held.size() > kMaxHeld) {
      std::vector<double> arrivals;
      arrivals.reserve(held.size());
      for (const auto& x : held) arrivals.push_back(x.arrival);
      const auto nth = arrivals.begin() + static_cast<std::ptrdiff_t>(held.size() - kMaxHeld);
      std::nth_element(arrivals.begin(), nth, arrivals.end());
      release_before = *nth;
    }
    for (Held<Msg>& x : held) {
      // Nodes number each topic from 0 per incarnation: a sender first seen at seq > 0 waits
      // for its earlier samples (a writer matched late delivers its history late).
      ReaderSlot::Next& next = slot.next_seq[x.m.header.sender];
      if (next.incarnation != x.m.header.incarnation) next = {x.m.header.incarnation, 0};
      const bool in_order = x.m.header.seq <= next.seq;
      const double hold_back =
          options.profile == QosProfile::kLockstep ? kHoldBackLockstep : kHoldBackRealtime;
      if (in_order || now - x.arrival > hold_back || x.arrival < release_before) {
        next.seq = std::max(next.seq, x.m.header.seq + 1);
        out.push_back(std::move(x.m));
      } else {
        keep.push_back(std::move(x));
      }
    }
    held = std::move(keep);
    return out;
  }

  template <class Msg>
  auto& held_of() {
    if constexpr (std::is_same_v<Msg, SensingMsg>) {
      return held_sensing;
    } else {
      return held_estimate;
    }
  }

  bool holding() const { return !held_sensing.empty() || !held_estimate.empty(); }

  int take_all(const BusHandlers& h) {
    int total = 0;
    // The truth first: for a process that publishes no ticks of its own (the monitor) it tells
    // the boundary where the run is, and every other sample is judged against that tick. Taken
    // after them, a backlog (the process starved of CPU while a lockstep run went on) would be
    // judged against the tick of the poll before, and its estimates more than the lookahead
    // ahead of it would be rejected and missing from the recording.
    for (ReaderSlot& slot : readers) {
      if (slot.kind == TopicKind::kTruth) total += take<TruthMsg>(slot, h.on_truth);
    }
    for (ReaderSlot& slot : readers) {
      switch (slot.kind) {
        case TopicKind::kSensing:
          total += take<SensingMsg>(slot, h.on_sensing);
          break;
        case TopicKind::kEstimate:
          total += take<EstimateMsg>(slot, h.on_estimate);
          break;
        case TopicKind::kCommand:
          total += take<CommandMsg>(slot, h.on_command);
          break;
        case TopicKind::kTruth:
          break;  // above
        case TopicKind::kClock:
          total += take<ClockMsg>(slot, h.on_clock);
          break;
        case TopicKind::kStatus:
          total += take<StatusMsg>(slot, h.on_status);
          break;
      }
    }
    return total;
  }

  int poll(const BusHandlers& h, std::chrono::milliseconds timeout) {
    int n = take_all(h);
    if (n > 0 || timeout.count() <= 0 || readers.empty()) return n;
    // Samples held back for reordering are released by time: do not sleep past that.
    const auto wait = holding() ? std::min<std::int64_t>(timeout.count(), 5) : timeout.count();
    const dds_entity_t ws = (wake_waitset && !wake_all) ? wake_waitset.get() : waitset.get();
    const dds_return_t rc = dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(wait));
    check(rc, "dds_waitset_wait");
    if (rc == 0 && !holding()) return 0;
    return take_all(h);
  }

  int matched(TopicKind kind, bool of_readers, bool recorders = false) const {
    int total = 0;
    if (of_readers) {
      for (const ReaderSlot& slot : readers) {
        if (slot.kind != kind) continue;
        dds_subscription_matched_status_t st{};
        check(dds_get_subscription_matched_status(slot.reader.get(), &st),
              "dds_get_subscription_matched_status");
        total += static_cast<int>(st.current_count);
      }
    } else {
      // The readers matched, but not bpe-record's (kRecorderUserData): the recorder is no
      // reader of the run's processes, and under loss it can match first. `recorders`: only
      // bpe-record's.
      const std::size_t marker = std::strlen(kRecorderUserData);
      std::vector<dds_instance_handle_t> handles;
      for (const auto& [key, slot] : writers[index(kind)]) {
        const dds_entity_t w = slot.writer.get();
        dds_return_t count = dds_get_matched_subscriptions(w, nullptr, 0);
        check(count, "dds_get_matched_subscriptions");
        if (count == 0) continue;  // (a non-null array of size 0 is a bad parameter)
        handles.resize(static_cast<std::size_t>(count));
        count = dds_get_matched_subscriptions(w, handles.data(), handles.size());
        check(count, "dds_get_matched_subscriptions");
        const auto got = std::min(static_cast<std::size_t>(count), handles.size());
        for (std::size_t i = 0; i < got; ++i) {
          dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(w, handles[i]);
          if (e == nullptr) continue;  // unmatched meanwhile
          void* data = nullptr;
          std::size_t size = 0;
          const bool recorder = e->qos != nullptr && dds_qget_userdata(e->qos, &data, &size) &&
                                size == marker && std::memcmp(data, kRecorderUserData, size) == 0;
          dds_free(data);
          dds_builtintopic_free_endpoint(e);
          if (recorder == recorders) ++total;
        }
      }
    }
    return total;
  }

  DdsBusOptions options;
  Entity participant;
  std::array<Entity, kTopicKinds> topics;
  Entity shared_publisher;
  Entity waitset;       ///< every read condition
  Entity wake_waitset;  ///< those of options.wake_on (if any)
  bool wake_all = false;
  std::vector<ReaderSlot> readers;
  std::array<std::map<int, WriterSlot>, kTopicKinds> writers;
  std::map<int, WriterSlot> record_writers;  ///< batch_records: estimate copies for the monitor
  std::array<TopicCounters, kTopicKinds> counters{};
  std::vector<std::int32_t> lost;
  std::vector<Held<SensingMsg>> held_sensing;
  std::vector<Held<EstimateMsg>> held_estimate;
  std::unique_ptr<Validator> boundary;  ///< with options.scenario
  DdsBus::StatusGate status_gate;       ///< set_membership
  DdsBus::RefusedGate refused;
  std::optional<OriginCheck> origin;  ///< with DDS Security only
};

DdsBus::DdsBus(DdsBusOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
DdsBus::~DdsBus() = default;

void DdsBus::publish(const SensingMsg& m) { impl_->write(TopicKind::kSensing, m.agent, m); }
void DdsBus::publish(const EstimateMsg& m) { impl_->write(TopicKind::kEstimate, m.agent, m); }
void DdsBus::publish(const CommandMsg& m) { impl_->write(TopicKind::kCommand, -1, m); }
void DdsBus::publish(const TruthMsg& m) { impl_->write(TopicKind::kTruth, -1, m); }
void DdsBus::publish(const ClockMsg& m) { impl_->write(TopicKind::kClock, -1, m); }
void DdsBus::publish(const StatusMsg& m) { impl_->write(TopicKind::kStatus, m.header.sender, m); }

int DdsBus::poll(const BusHandlers& handlers, std::chrono::milliseconds timeout) {
  return impl_->poll(handlers, timeout);
}

void DdsBus::wake_on_everything(bool on) { impl_->wake_all = on; }

std::vector<std::int32_t> DdsBus::take_lost() { return std::exchange(impl_->lost, {}); }

void DdsBus::flush_records() { impl_->flush_records(); }

void DdsBus::stop_reading() { impl_->readers.clear(); }

bool DdsBus::flush(std::chrono::milliseconds timeout) {
  impl_->flush_records();
  // One deadline for every writer: `timeout` bounds the whole flush, not each writer's wait (a
  // reader that acknowledges nothing would otherwise cost timeout times the writers).
  const dds_time_t deadline = dds_time() + DDS_MSECS(timeout.count());
  bool all = true;
  auto wait = [&](const WriterSlot& slot) {
    const dds_return_t rc =
        dds_wait_for_acks(slot.writer.get(), std::max<dds_duration_t>(deadline - dds_time(), 0));
    if (rc == DDS_RETCODE_TIMEOUT) {
      all = false;
    } else {
      check(rc, "dds_wait_for_acks");
    }
  };
  for (auto& map : impl_->writers) {
    for (auto& [key, slot] : map) wait(slot);
  }
  for (auto& [key, slot] : impl_->record_writers) wait(slot);
  return all;
}

int DdsBus::matched_writers(TopicKind kind) const { return impl_->matched(kind, true); }
int DdsBus::matched_readers(TopicKind kind) const { return impl_->matched(kind, false); }
int DdsBus::matched_recorders(TopicKind kind) const { return impl_->matched(kind, false, true); }

std::string unmatched(const DdsBus& bus, const std::vector<MatchNeed>& needs, bool of_writers) {
  std::string text;
  for (const MatchNeed& need : needs) {
    const int have = of_writers      ? bus.matched_writers(need.kind)
                     : need.recorder ? bus.matched_recorders(need.kind)
                                     : bus.matched_readers(need.kind);
    if (have >= need.want) continue;
    text += (text.empty() ? "" : ", ") + std::to_string(have) + " of " + std::to_string(need.want) +
            " " + need.topic +
            (of_writers      ? " writers"
             : need.recorder ? " recorder readers"
                             : " readers");
  }
  return text;
}

const TopicCounters& DdsBus::counters(TopicKind kind) const { return impl_->counters[index(kind)]; }
const DdsBusOptions& DdsBus::options() const { return impl_->options; }
const Validator* DdsBus::boundary() const { return impl_->boundary.get(); }

bool DdsBus::holds_instance(TopicKind kind, std::int32_t key) const {
  // The instance handle is the domain's for the key (any entity of the process may have made it);
  // whether the reader holds the instance is what reading it says (an error if not). The key
  // sample doubles as the read buffer (no loan); what a read puts in it is freed.
  auto holds = [&](dds_entity_t reader, auto& c, const dds_topic_descriptor_t* desc) {
    const dds_instance_handle_t ih = dds_lookup_instance(reader, &c);
    if (ih == DDS_HANDLE_NIL) return false;
    void* buf = &c;
    dds_sample_info_t info{};
    const dds_return_t rc = dds_read_instance(reader, &buf, &info, 1, 1, ih);
    if (rc > 0) dds_sample_free(&c, desc, DDS_FREE_CONTENTS);
    return rc >= 0;
  };
  for (const ReaderSlot& slot : impl_->readers) {
    if (slot.kind != kind) continue;
    bool found = false;
    switch (kind) {
      case TopicKind::kSensing: {
        Wire<SensingMsg>::C c{};
        c.agent = key;
        found = holds(slot.reader.get(), c, Wire<SensingMsg>::descriptor());
        break;
      }
      case TopicKind::kEstimate: {
        Wire<EstimateMsg>::C c{};
        c.agent = key;
        found = holds(slot.reader.get(), c, Wire<EstimateMsg>::descriptor());
        break;
      }
      case TopicKind::kCommand: {
        Wire<CommandMsg>::C c{};
        c.agent = key;
        found = holds(slot.reader.get(), c, Wire<CommandMsg>::descriptor());
        break;
      }
      case TopicKind::kStatus: {
        Wire<StatusMsg>::C c{};
        c.header.sender = key;
        found = holds(slot.reader.get(), c, Wire<StatusMsg>::descriptor());
        break;
      }
      default:
        break;
    }
    if (found) return true;
  }
  return false;
}

void DdsBus::set_membership(StatusGate status_gate, RefusedGate refused) {
  impl_->status_gate = std::move(status_gate);
  impl_->refused = std::move(refused);
}

}  // namespace bpe::dds

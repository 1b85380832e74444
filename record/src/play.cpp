#include "bpe/record/play.hpp"

#include <array>
#include <chrono>
#include <map>
#include <optional>
#include <thread>

#include "bpe/dds/convert.hpp"
#include "bpe/dds/entity.hpp"
#include "bpe/dds/error.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/dds/qos.hpp"

namespace bpe::record {
namespace {

using bpe::dds::Entity;
using bpe::dds::Qos;
using bpe::dds::TopicKind;

const dds_topic_descriptor_t* descriptor_of(int k) {
  switch (k) {
    case 0:
      return bpe::dds::Wire<SensingMsg>::descriptor();
    case 1:
      return bpe::dds::Wire<EstimateMsg>::descriptor();
    case 2:
      return bpe::dds::Wire<CommandMsg>::descriptor();
    case 3:
      return bpe::dds::Wire<TruthMsg>::descriptor();
    case 4:
      return bpe::dds::Wire<ClockMsg>::descriptor();
    default:
      return bpe::dds::Wire<StatusMsg>::descriptor();
  }
}

class Publisher {
 public:
  Publisher(int domain, std::string partition, bpe::dds::QosProfile profile)
      : partition_(std::move(partition)), profile_(profile) {
    participant_ = Entity(dds_create_participant(domain, nullptr, nullptr),
                          "dds_create_participant(domain " + std::to_string(domain) +
                              ") — check CYCLONEDDS_URI and the interface it names");
    for (int k = 0; k < kTopics; ++k) {
      const auto kind = static_cast<TopicKind>(k);
      Qos q = bpe::dds::topic_qos(kind, profile_);
      topics_[k] = Entity(dds_create_topic(participant_.get(), descriptor_of(k),
                                           bpe::dds::topic_name(kind), q.get(), nullptr),
                          "dds_create_topic");
    }
  }

  /// The writer of topic k in partition `part` (created at first use).
  dds_entity_t writer(int k, const std::string& part) {
    auto it = writers_.find({k, part});
    if (it != writers_.end()) return it->second.second.get();
    Qos pq;
    const char* name = part.c_str();
    dds_qset_partition(pq.get(), 1, &name);
    Entity pub(dds_create_publisher(participant_.get(), pq.get(), nullptr), "dds_create_publisher");
    Qos wq = bpe::dds::writer_qos(static_cast<TopicKind>(k), profile_);
    Entity w(dds_create_writer(pub.get(), topics_[k].get(), wq.get(), nullptr),
             "dds_create_writer");
    const dds_entity_t h = w.get();
    writers_.emplace(std::make_pair(k, part), std::make_pair(std::move(pub), std::move(w)));
    return h;
  }

  std::string partition_of(const AnyMsg& m) const {
    if (const auto* s = std::get_if<SensingMsg>(&m))
      return partition_ + ".sensing." + std::to_string(s->agent);
    if (const auto* e = std::get_if<EstimateMsg>(&m))
      return partition_ + ".estimate." + std::to_string(e->agent);
    if (const auto* st = std::get_if<StatusMsg>(&m))
      return partition_ + ".status." + std::to_string(st->header.sender);
    return partition_;
  }

  void write(const AnyMsg& m, bool record_copy) {
    const int k = topic_of(m);
    std::visit(
        [&](const auto& x) {
          using Msg = std::decay_t<decltype(x)>;
          const bpe::dds::Wire<Msg> wire(x);
          bpe::dds::check(dds_write(writer(k, partition_of(m)), wire.sample()), "dds_write");
          if constexpr (std::is_same_v<Msg, EstimateMsg>) {
            if (record_copy) {
              bpe::dds::check(
                  dds_write(writer(k, partition_ + ".record." + std::to_string(x.agent)),
                            wire.sample()),
                  "dds_write(record)");
            }
          }
        },
        m);
  }

  /// Some writer has a matched reader.
  bool matched() const {
    for (const auto& [key, pw] : writers_) {
      dds_publication_matched_status_t st{};
      if (dds_get_publication_matched_status(pw.second.get(), &st) == DDS_RETCODE_OK &&
          st.current_count > 0)
        return true;
    }
    return false;
  }

  /// Waits until every matched reader has acknowledged what was written (or `timeout`).
  void flush(std::chrono::milliseconds timeout) {
    for (auto& [key, pw] : writers_) {
      dds_wait_for_acks(pw.second.get(), DDS_MSECS(timeout.count()));
    }
  }

 private:
  std::string partition_;
  bpe::dds::QosProfile profile_;
  Entity participant_;
  std::array<Entity, kTopics> topics_;
  std::map<std::pair<int, std::string>, std::pair<Entity, Entity>> writers_;
};

}  // namespace

PlayResult play(const BagReader& bag, const PlayOptions& o) {
  const bool lockstep = bag.meta("mode") == "lockstep";
  Publisher pub(o.domain, o.partition.empty() ? bag.meta("partition") : o.partition,
                lockstep ? bpe::dds::QosProfile::kLockstep : bpe::dds::QosProfile::kRealtime);
  const std::vector<BagRow> rows = bag.rows(o.topics);
  std::vector<AnyMsg> msgs;
  msgs.reserve(rows.size());
  for (const BagRow& row : rows) {
    std::string error;
    std::optional<AnyMsg> m = decode(row.topic, row.data.data(), row.data.size(), &error);
    if (!m) throw BagError(bag.path() + ": sample " + std::to_string(row.id) + ": " + error);
    // Every writer up front, so that discovery is done before the first sample.
    pub.writer(row.topic, pub.partition_of(*m));
    msgs.push_back(std::move(*m));
  }
  // Readers: until one is matched (at most o.wait_s), then 1.5 s more for the others.
  const auto wait_end = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<std::int64_t>(1000 * o.wait_s));
  while (!pub.matched() && std::chrono::steady_clock::now() < wait_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (pub.matched()) std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  PlayResult r;
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t first = rows.empty() ? 0 : rows.front().reception_ns;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const BagRow& row = rows[i];
    const AnyMsg* m = &msgs[i];
    if (o.rate > 0.0) {
      const auto due = start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                   static_cast<double>(row.reception_ns - first) / o.rate));
      std::this_thread::sleep_until(due);
    }
    pub.write(*m, o.record_copies);
    ++r.written;
  }
  pub.flush(std::chrono::milliseconds(3000));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace bpe::record

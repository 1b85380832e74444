// bpe-record: records every sample of a distributed run into DIR/run.db3 (SQLite, WAL, batched
// transactions; docs/recording.md). Subscribes to every topic in every partition of the run
// (P, P.sensing.*, P.estimate.*, P.status.*) and stores each sample serialized as Cyclone gives
// it (dds_takecdr), with its source timestamp, the reception time, and the sender, incarnation,
// seq, agent and tick of its header. Publishes nothing: the run does not wait for it and cannot
// be disturbed by it. Stops after the world's finish clock (and a drain), when the world is gone,
// after 10 s without a sample, or on SIGINT/SIGTERM;
// a recorder killed outright leaves the database valid up to its last committed batch.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "bpe/dds/convert.hpp"
#include "bpe/dds/entity.hpp"
#include "bpe/dds/error.hpp"
#include "bpe/dds/fingerprint.hpp"
#include "bpe/dds/key_filter.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/dds/qos.hpp"
#include "bpe/dds/security.hpp"
#include "bpe/record/bag.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/validation.hpp"

namespace {

namespace fs = std::filesystem;
using bpe::dds::Entity;
using bpe::dds::Qos;
using bpe::dds::TopicKind;

constexpr std::uint32_t kTakeBatch = 256;
/// A batch is committed this often (or when it holds kCommitSamples).
constexpr double kCommitPeriod = 0.1;  // s
constexpr std::size_t kCommitSamples = 5000;
/// After the world's finish clock: the last statuses.
constexpr double kDrain = 1.0;  // s
constexpr std::chrono::milliseconds kWait{2};
/// Once started, a run that sends nothing this long has stalled.
constexpr double kSilence = 10.0;  // s

const dds_topic_descriptor_t* descriptor_of(int k) {
  switch (k) {
    case 0:
      return bpe::dds::Wire<bpe::SensingMsg>::descriptor();
    case 1:
      return bpe::dds::Wire<bpe::EstimateMsg>::descriptor();
    case 2:
      return bpe::dds::Wire<bpe::CommandMsg>::descriptor();
    case 3:
      return bpe::dds::Wire<bpe::TruthMsg>::descriptor();
    case 4:
      return bpe::dds::Wire<bpe::ClockMsg>::descriptor();
    default:
      return bpe::dds::Wire<bpe::StatusMsg>::descriptor();
  }
}

std::int64_t now_ns() { return dds_time(); }

int run(const bpe::dds::ProcessOptions& o) {
  bpe::Scenario s = bpe::dds::load_scenario_with_overrides(o);
  s.time_model = bpe::TimeModel::kSampled;
  const std::uint64_t fp = bpe::dds::fingerprint_of(s, o);
  const fs::path out = o.out.empty() ? fs::path("out") / s.name : fs::path(o.out);
  fs::create_directories(out);
  const std::string path = (out / "run.db3").string();
  bpe::record::BagWriter bag(path);
  const bool lockstep = o.mode == bpe::dds::RunMode::kLockstep;
  bag.set_meta("scenario_name", s.name);
  bag.set_meta("scenario_yaml", bpe::to_yaml(s));
  bag.set_meta("scenario_file", o.scenario);
  bag.set_meta("fingerprint", bpe::dds::fingerprint_hex(fp));
  bag.set_meta("mode", lockstep ? "lockstep" : "realtime");
  bag.set_meta("n", std::to_string(s.n()));
  bag.set_meta("rate_hz", std::to_string(s.rate_hz));
  bag.set_meta("domain", std::to_string(o.domain));
  bag.set_meta("partition", o.partition);
  bag.set_meta("started_ns", std::to_string(now_ns()));
  bag.set_meta("complete", "0");
  bag.commit();

  const bpe::dds::QosProfile profile = bpe::dds::profile_for(o.mode);
  bpe::dds::open_secure_domain(o.domain);  // with --secure only: its identity, record
  Entity participant(dds_create_participant(o.domain, nullptr, nullptr),
                     "dds_create_participant(domain " + std::to_string(o.domain) +
                         ") — check CYCLONEDDS_URI and the interface it names");
  // Every partition of the run (dds_bus.hpp); the lockstep record copies (P.record.*) are the
  // same estimates again and are left out.
  const std::vector<std::string> parts{o.partition, o.partition + ".sensing.*",
                                       o.partition + ".estimate.*", o.partition + ".status.*"};
  std::vector<const char*> names;
  for (const std::string& p : parts) names.push_back(p.c_str());
  Qos sq;
  dds_qset_partition(sq.get(), static_cast<std::uint32_t>(names.size()), names.data());
  Entity subscriber(dds_create_subscriber(participant.get(), sq.get(), nullptr),
                    "dds_create_subscriber");
  // Forged keys: every keyed topic's reader drops a sample under a key no process of the run can
  // have before Cyclone makes an instance for it (bpe/dds/key_filter.hpp), so a rogue's flood
  // of forged ids grows no table of this process. The filters outlive the topics.
  const bpe::Validator known(s, bpe::kMonitorId);  // is_known: the run's agents and processes
  std::array<bpe::dds::KeyFilter, bpe::record::kTopics> filters;
  std::array<Entity, bpe::record::kTopics> topics, readers;
  Entity waitset(dds_create_waitset(participant.get()), "dds_create_waitset");
  std::array<Entity, bpe::record::kTopics> conditions;
  for (int k = 0; k < bpe::record::kTopics; ++k) {
    const auto kind = static_cast<TopicKind>(k);
    Qos tq = bpe::dds::topic_qos(kind, profile);
    topics[k] = Entity(dds_create_topic(participant.get(), descriptor_of(k),
                                        bpe::dds::topic_name(kind), tq.get(), nullptr),
                       std::string("dds_create_topic(") + bpe::dds::topic_name(kind) + ")");
    if (bpe::dds::keyed(kind)) {
      filters[k].kind = kind;
      filters[k].n = s.n();
      filters[k].known = &known;
      filters[k].install(topics[k].get());
    }
    Qos rq = bpe::dds::reader_qos(kind, profile);
    // Marked, so that the run's processes do not count it among the readers they wait for.
    dds_qset_userdata(rq.get(), bpe::dds::kRecorderUserData,
                      std::strlen(bpe::dds::kRecorderUserData));
    readers[k] = Entity(dds_create_reader(subscriber.get(), topics[k].get(), rq.get(), nullptr),
                        std::string("dds_create_reader(") + bpe::dds::topic_name(kind) + ")");
    conditions[k] = Entity(dds_create_readcondition(readers[k].get(), DDS_ANY_STATE),
                           "dds_create_readcondition");
    bpe::dds::check(dds_waitset_attach(waitset.get(), conditions[k].get(), 0),
                    "dds_waitset_attach");
  }
  spdlog::info("recording partition {} (domain {}, {}) into {}", o.partition, o.domain,
               lockstep ? "lockstep" : "realtime", path);

  const std::atomic<bool>& stop = bpe::dds::install_stop_signals();
  std::array<ddsi_serdata*, kTakeBatch> buf{};
  std::array<dds_sample_info_t, kTakeBatch> infos{};
  std::uint64_t undecodable = 0;
  bool started = false, finished = false, world_gone = false;
  double last_sample = 0.0;
  // The world's status instance(s) (the topic is keyed by sender: one per world id), never the
  // others': a flood of forged sender ids would grow a table of every instance without bound.
  std::set<dds_instance_handle_t> world_status;
  double finish_wall = -1.0, last_commit = bpe::dds::wall_seconds();
  const double start_deadline = last_commit + o.start_timeout + 10.0;
  bpe::record::StoredSample st;
  int rc = 0;
  for (;;) {
    if (stop.load()) break;
    dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(kWait.count()));
    for (int k = 0; k < bpe::record::kTopics; ++k) {
      for (;;) {
        const dds_return_t n =
            dds_takecdr(readers[k].get(), buf.data(), kTakeBatch, infos.data(), DDS_ANY_STATE);
        if (n < 0) bpe::dds::check(n, "dds_takecdr");
        const std::int64_t recv = now_ns();
        for (dds_return_t i = 0; i < n; ++i) {
          ddsi_serdata* d = buf[static_cast<std::size_t>(i)];
          const dds_sample_info_t& info = infos[static_cast<std::size_t>(i)];
          if (!info.valid_data && k == static_cast<int>(TopicKind::kStatus) &&
              info.instance_state != DDS_IST_ALIVE) {
            // A status instance lost its writers or its liveliness: the world's ends the run.
            if (world_status.count(info.instance_handle) > 0) world_gone = true;
          }
          if (info.valid_data) {
            const std::uint32_t size = ddsi_serdata_size(d);
            st.topic = k;
            st.source_ns = infos[static_cast<std::size_t>(i)].source_timestamp;
            st.reception_ns = recv;
            st.data.resize(size);
            ddsi_serdata_to_ser(d, 0, size, st.data.data());
            const auto m = bpe::record::decode(k, st.data.data(), st.data.size());
            if (!m) ++undecodable;
            bag.add(st, m ? &*m : nullptr);
            started = true;
            if (m && k == static_cast<int>(TopicKind::kStatus) &&
                bpe::record::header_of(*m).sender == bpe::kWorldId && world_status.size() < 16) {
              world_status.insert(info.instance_handle);
            }
            last_sample = bpe::dds::wall_seconds();
            if (m && k == static_cast<int>(TopicKind::kClock)) {
              const auto& c = std::get<bpe::ClockMsg>(*m);
              if (c.header.sender == bpe::kWorldId && c.state == bpe::kClockFinished)
                finished = true;
            }
          }
          ddsi_serdata_unref(d);
        }
        if (n < static_cast<dds_return_t>(kTakeBatch)) break;
      }
    }
    const double now = bpe::dds::wall_seconds();
    if (bag.pending() >= kCommitSamples || now - last_commit >= kCommitPeriod) {
      if (!bag.commit()) spdlog::error("a batch could not be stored (counted)");
      last_commit = now;
    }
    // The end: the world's finish clock; or the world gone (its status instance lost or
    // deleted: killed, crashed); or nothing for kSilence once started (a stalled run).
    if (finished || world_gone || (started && now - last_sample > kSilence)) {
      if (finish_wall < 0) finish_wall = now;
      if (now - finish_wall > kDrain) {
        if (!finished) {
          spdlog::warn("the run did not finish ({}): recording stopped",
                       world_gone ? "the world is gone"
                                  : "no sample for " + std::to_string(kSilence) + " s");
        }
        break;
      }
    }
    if (!started && now > start_deadline) {
      spdlog::error("no sample of the run within {} s", o.start_timeout + 10.0);
      rc = 2;
      break;
    }
  }
  // What DDS itself lost or refused before the recorder could take it.
  std::uint64_t lost = 0, rejected = 0;
  for (const Entity& r : readers) {
    dds_sample_lost_status_t sl{};
    dds_sample_rejected_status_t sr{};
    if (dds_get_sample_lost_status(r.get(), &sl) == DDS_RETCODE_OK) lost += sl.total_count;
    if (dds_get_sample_rejected_status(r.get(), &sr) == DDS_RETCODE_OK) rejected += sr.total_count;
  }
  bag.commit();
  bag.set_meta("finished_ns", std::to_string(now_ns()));
  bag.set_meta("stored", std::to_string(bag.stored()));
  bag.set_meta("failed", std::to_string(bag.failed()));
  bag.set_meta("undecodable", std::to_string(undecodable));
  bag.set_meta("dds_lost", std::to_string(lost));
  bag.set_meta("dds_rejected", std::to_string(rejected));
  std::uint64_t forged = 0;
  for (const bpe::dds::KeyFilter& f : filters) forged += f.refused.load();
  bag.set_meta("forged_keys", std::to_string(forged));
  if (forged > 0) {
    spdlog::warn(
        "{} samples under keys no process of the run has (agent ids outside 1..{}, unknown "
        "status senders) were dropped, not stored",
        forged, s.n());
  }
  bag.set_meta("complete", finished ? "1" : "0");
  const bool meta_ok = bag.commit();
  const std::uint64_t not_stored = bag.failed() + lost + rejected;
  {
    // Always (the launcher keeps it in logs/record.log): what was stored and what was not.
    std::printf(
        "record: %llu samples in %llu batches into %s; not stored %llu, lost by DDS %llu, "
        "rejected by DDS %llu, undecodable %llu%s\n",
        static_cast<unsigned long long>(bag.stored()),
        static_cast<unsigned long long>(bag.batches()), path.c_str(),
        static_cast<unsigned long long>(bag.failed()), static_cast<unsigned long long>(lost),
        static_cast<unsigned long long>(rejected), static_cast<unsigned long long>(undecodable),
        finished ? "" : " (the run did not finish)");
    std::fflush(stdout);
  }
  if (rc != 0) return rc;
  if (!meta_ok || not_stored > 0) return 1;
  return stop.load() && !finished ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-record: records every sample of a distributed bpe run into DIR/run.db3"};
  bpe::dds::ProcessOptions o;
  bpe::dds::add_process_options(app, o, /*with_id=*/false, /*with_out=*/true);
  return bpe::dds::run_process(
      app, argc, argv, o, [] { return std::string("record"); }, [&] { return run(o); });
}

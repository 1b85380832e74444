// bpe-rogue (test program): joins a run's domain and partition and publishes hostile samples
// into it. The run must still finish and converge, and the receivers must count the rejects
// (runtime/validation.hpp, the DDS bus boundary). --attacks picks them (comma-separated):
//   basic      an unknown sender, NaN estimates, non-unit bearings, replays of genuine estimates
//              (same sender, incarnation and seq)
//   finish     a forged "finished" clock under the world's incarnation (stolen: sent in clear)
//   clock      absurd clocks: t = 1e300, NaN, tick INT64_MAX, an unknown state
//   command    a command of every agent at tick INT64_MAX under its stolen incarnation
//   time       a genuine estimate with t = 1e200
//   seqjump    a genuine estimate with seq + 2^62 and seq + 2^40 under its stolen incarnation
//   replay     a genuine estimate under the header of its sender's estimate two ticks back; each
//              agent's first genuine estimate under a fresh incarnation (alternating between
//              two), to the monitor (the record partitions of a batched lockstep run), once the
//              run is 1000 ticks in
//   flood      once, --flood-at seconds after the start (or once --flood-file exists, or once
//              the world's clock has reached --flood-tick):
//              --flood-ids statuses with distinct
//              sender ids (one writer); prints "flood done" when written
//   keys       once, as flood (--flood-at, --flood-file or --flood-tick): --flood-ids estimates
//              and as many sensing samples under forged agent keys (agents n, n+1, ...), one
//              writer each into every agent's partition; prints "keys done" when written
//   oversize   estimates with 1000-entry vectors and 300 edges, written with the unbounded
//              type of rogue.idl under bpe.idl's type name (the bounded type refuses to write
//              them); prints "oversize written" with the count
#include "rogue.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "bpe/dds/convert.hpp"
#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/entity.hpp"
#include "bpe/dds/error.hpp"
#include "bpe/dds/program.hpp"

namespace {

std::set<std::string> split(const std::string& s) {
  std::set<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.insert(item);
  return out;
}

/// 1e5 statuses with distinct sender ids through one raw writer of "P.status.0" (the bus makes
/// one writer per sender id, which a flood does not need).
void flood(int domain, const std::string& partition, bpe::dds::QosProfile profile, int ids) {
  using namespace bpe::dds;
  Entity participant(dds_create_participant(domain, nullptr, nullptr), "participant (flood)");
  Qos tq = topic_qos(TopicKind::kStatus, profile);
  Entity topic(dds_create_topic(participant.get(), Wire<bpe::StatusMsg>::descriptor(),
                                topic_name(TopicKind::kStatus), tq.get(), nullptr),
               "topic (flood)");
  Qos pq;
  const std::string part = partition + ".status.0";
  const char* names[] = {part.c_str()};
  dds_qset_partition(pq.get(), 1, names);
  Entity pub(dds_create_publisher(participant.get(), pq.get(), nullptr), "publisher (flood)");
  Qos wq = writer_qos(TopicKind::kStatus, profile);
  Entity writer(dds_create_writer(pub.get(), topic.get(), wq.get(), nullptr), "writer (flood)");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // discovery
  bpe::StatusMsg m;
  m.role = bpe::kRoleAgent;
  m.state = bpe::kStateRunning;
  m.tick = 1;
  m.rejected_by_kind.assign(bpe::kRejectKinds, 0);
  int written = 0, failed = 0;
  for (int q = 0; q < ids; ++q) {
    m.header = {5000 + q, 1, 1};
    const Wire<bpe::StatusMsg> wire(m);
    if (dds_write(writer.get(), wire.sample()) < 0) {
      ++failed;
    } else {
      ++written;
    }
  }
  spdlog::info("flood done: {} statuses of distinct ids written, {} refused", written, failed);
}

/// `ids` estimates and as many sensing samples under forged agent keys (n, n + 1, ...), each
/// through one raw writer whose publisher is in every agent's partition of its topic.
void forged_keys(int domain, const std::string& partition, bpe::dds::QosProfile profile, int n,
                 int d, int ids) {
  using namespace bpe::dds;
  Entity participant(dds_create_participant(domain, nullptr, nullptr), "participant (keys)");
  auto writer_of = [&](TopicKind kind, const dds_topic_descriptor_t* desc, const char* word,
                       std::vector<Entity>& keep) {
    Qos tq = topic_qos(kind, profile);
    keep.emplace_back(
        dds_create_topic(participant.get(), desc, topic_name(kind), tq.get(), nullptr), "topic");
    const dds_entity_t topic = keep.back().get();
    std::vector<std::string> parts;
    for (int i = 0; i < n; ++i) parts.push_back(partition + "." + word + "." + std::to_string(i));
    std::vector<const char*> names;
    for (const std::string& p : parts) names.push_back(p.c_str());
    Qos pq;
    dds_qset_partition(pq.get(), static_cast<std::uint32_t>(names.size()), names.data());
    keep.emplace_back(dds_create_publisher(participant.get(), pq.get(), nullptr), "publisher");
    const dds_entity_t pub = keep.back().get();
    Qos wq = writer_qos(kind, profile);
    keep.emplace_back(dds_create_writer(pub, topic, wq.get(), nullptr), "writer (keys)");
    return keep.back().get();
  };
  std::vector<Entity> keep;
  const dds_entity_t est =
      writer_of(TopicKind::kEstimate, Wire<bpe::EstimateMsg>::descriptor(), "estimate", keep);
  const dds_entity_t sen =
      writer_of(TopicKind::kSensing, Wire<bpe::SensingMsg>::descriptor(), "sensing", keep);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // discovery
  bpe::EstimateMsg e;
  e.p_hat.assign(static_cast<std::size_t>(d), 0.0);
  e.v_hat = e.u = e.p_hat;
  bpe::SensingMsg sm;
  int written = 0, failed = 0;
  for (int q = 0; q < ids; ++q) {
    e.agent = sm.agent = n + q;
    e.header = {n + q, 1, 1};
    sm.header = {bpe::kWorldId, 1, static_cast<std::uint64_t>(q)};
    const Wire<bpe::EstimateMsg> we(e);
    const Wire<bpe::SensingMsg> ws(sm);
    if (dds_write(est, we.sample()) >= 0 && dds_write(sen, ws.sample()) >= 0) {
      ++written;
    } else {
      ++failed;
    }
  }
  spdlog::info(
      "keys done: {} estimates and sensing samples under forged agent keys written, {} "
      "refused",
      written, failed);
}

/// The unbounded estimate type of rogue.idl, named as bpe.idl's and without type information
/// (matched by name).
const dds_topic_descriptor_t kOversizeEstimate = {
    rogue_idl_EstimateMsg_desc.m_size,
    rogue_idl_EstimateMsg_desc.m_align,
    rogue_idl_EstimateMsg_desc.m_flagset & ~static_cast<std::uint32_t>(DDS_TOPIC_XTYPES_METADATA),
    rogue_idl_EstimateMsg_desc.m_nkeys,
    "bpe_idl::EstimateMsg",
    rogue_idl_EstimateMsg_desc.m_keys,
    rogue_idl_EstimateMsg_desc.m_nops,
    rogue_idl_EstimateMsg_desc.m_ops,
    rogue_idl_EstimateMsg_desc.m_meta,
    {nullptr, 0},
    {nullptr, 0},
    rogue_idl_EstimateMsg_desc.restrict_data_representation};

/// Writes `count` oversize estimates claiming to come from every agent in turn, into each
/// agent's estimate partition.
void oversize(int domain, const std::string& partition, bpe::dds::QosProfile profile, int n,
              int count) {
  using namespace bpe::dds;
  Entity participant(dds_create_participant(domain, nullptr, nullptr), "participant (oversize)");
  Qos tq = topic_qos(TopicKind::kEstimate, profile);
  Entity topic(dds_create_topic(participant.get(), &kOversizeEstimate,
                                topic_name(TopicKind::kEstimate), tq.get(), nullptr),
               "topic (oversize)");
  std::vector<Entity> pubs, writers;
  for (int i = 0; i < n; ++i) {
    Qos pq;
    const std::string part = partition + ".estimate." + std::to_string(i);
    const char* names[] = {part.c_str()};
    dds_qset_partition(pq.get(), 1, names);
    pubs.emplace_back(dds_create_publisher(participant.get(), pq.get(), nullptr), "publisher");
    Qos wq = writer_qos(TopicKind::kEstimate, profile);
    writers.emplace_back(dds_create_writer(pubs.back().get(), topic.get(), wq.get(), nullptr),
                         "writer (oversize)");
  }
  // Discovery: every writer matched by a reader of the run (at most 20 s), so that the samples
  // are sent to the run's processes (in real time nothing is kept for late joiners).
  for (int k = 0; k < 200; ++k) {
    int unmatched = 0;
    for (const Entity& w : writers) {
      dds_publication_matched_status_t st{};
      dds_get_publication_matched_status(w.get(), &st);
      if (st.current_count == 0) ++unmatched;
    }
    if (unmatched == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::vector<double> big(1000, 0.5);  // past kMaxDim (3) and kMaxDegree (255), a few kB
  std::vector<rogue_idl_EdgeEstimate> edges(300);
  for (auto& e : edges) {
    e.pbar = {3, 3, big.data(), false};
    e.vbar = {3, 3, big.data(), false};
  }
  int written = 0, matched = 0;
  for (int q = 0; q < count; ++q) {
    const int i = q % n;
    rogue_idl_EstimateMsg m{};
    m.header = {i, 1, static_cast<std::uint64_t>(1000000 + q)};
    m.agent = i;
    m.tick = 1;
    m.t = 0.01;
    m.p_hat = {static_cast<std::uint32_t>(big.size()), static_cast<std::uint32_t>(big.size()),
               big.data(), false};
    m.v_hat = m.u = m.p_hat;
    m.edges = {static_cast<std::uint32_t>(edges.size()), static_cast<std::uint32_t>(edges.size()),
               edges.data(), false};
    if (dds_write(writers[static_cast<std::size_t>(i)].get(), &m) >= 0) ++written;
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writers[static_cast<std::size_t>(i)].get(), &st);
    matched = std::max(matched, static_cast<int>(st.current_count));
  }
  // The readers drop them (deserialization fails): whether that acknowledges them too.
  int acked = 0;
  for (const Entity& w : writers) {
    if (dds_wait_for_acks(w.get(), DDS_SECS(5)) == DDS_RETCODE_OK) ++acked;
  }
  spdlog::info(
      "oversize written: {} estimates of 1000-entry vectors ({} readers matched), {} of {} "
      "writers acknowledged by every reader",
      written, matched, acked, n);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-rogue: publishes hostile samples into a bpe run (integration tests)"};
  int domain = 0, n = 4, d = 3, flood_ids = 100000;
  std::int64_t last_tick = 1000;
  std::string partition = "bpe";
  double duration = 5.0, period = 0.02, rate = 100.0, flood_at = 2.0;
  std::string mode = "lockstep", attacks = "basic";
  app.add_option("--domain", domain)->required();
  app.add_option("--partition", partition)->required();
  app.add_option("--agents", n, "number of agents of the run");
  app.add_option("--dim", d, "dimension d");
  app.add_option("--rate", rate, "the run's rate (Hz)");
  app.add_option("--last-tick", last_tick, "K, the run's last tick (the finish clock is K+1)");
  app.add_option("--duration", duration, "seconds to keep publishing");
  app.add_option("--period", period, "seconds between bursts");
  app.add_option("--attacks", attacks,
                 "comma-separated: basic, finish, clock, command, time, "
                 "seqjump, replay, flood, keys; oversize (alone)");
  app.add_option("--flood-at", flood_at, "seconds after the start of the status flood");
  std::string flood_file;
  app.add_option("--flood-file", flood_file, "flood once this file exists (instead of --flood-at)");
  app.add_option("--flood-ids", flood_ids, "distinct sender ids of the status flood");
  std::int64_t flood_tick = -1;
  app.add_option("--flood-tick", flood_tick,
                 "flood once the world's clock has reached this tick (instead of --flood-at)");
  app.add_option("--mode", mode, "QoS profile of the run: lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  CLI11_PARSE(app, argc, argv);
  bpe::dds::setup_logging("rogue", false);
  const std::set<std::string> on = split(attacks);
  auto has = [&](const char* a) { return on.count(a) > 0; };
  try {
    bpe::dds::ProcessOptions po;
    bpe::dds::require_network_config(po);
    const auto profile =
        mode == "lockstep" ? bpe::dds::QosProfile::kLockstep : bpe::dds::QosProfile::kRealtime;
    if (has("oversize")) {
      // On its own (the bounded and the unbounded type of one topic in one process).
      std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(flood_at * 1000)));
      oversize(domain, partition, profile, n, 40);
      return 0;
    }
    bpe::dds::DdsBusOptions bo;
    bo.domain = domain;
    bo.partition = partition;
    // The run's profile: its readers accept only writers offering at least their durability.
    bo.profile = profile;
    bo.name = "rogue";
    bo.read_estimate = bpe::dds::AgentSet::every();
    bo.read_clock = bo.read_command = true;  // to steal incarnations and seqs
    bpe::dds::DdsBus bus(bo);

    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::int64_t int64_max = std::numeric_limits<std::int64_t>::max();
    const double h = 1.0 / rate;
    const bpe::Payload zero(static_cast<std::size_t>(d), 0.0);
    std::vector<bpe::EstimateMsg> genuine;    // this burst's
    std::map<int, bpe::EstimateMsg> recent;   // the latest poll's newest per sender (time, seqjump)
    std::map<int, bpe::CommandMsg> commands;  // newest genuine per agent
    bool have_clock = false;
    bpe::ClockMsg clock;
    std::map<int, bpe::EstimateMsg> first;    // each sender's first genuine estimate
    std::map<int, std::int64_t> sender_tick;  // each sender's newest tick
    bpe::BusHandlers hd;
    hd.on_estimate = [&](const bpe::EstimateMsg& m) {
      if (m.header.sender < 0 || m.header.sender >= n) return;
      if (genuine.size() < 64) genuine.push_back(m);
      // A poll after a wait takes a backlog, oldest first: the newest of each sender.
      auto [it, added] = recent.try_emplace(m.header.sender, m);
      if (!added && m.tick > it->second.tick) it->second = m;
      if (m.header.sender == m.agent) {
        first.emplace(m.agent, m);
        sender_tick[m.agent] = std::max(sender_tick[m.agent], m.tick);
      }
    };
    hd.on_command = [&](const bpe::CommandMsg& m) {
      if (m.header.sender >= 0 && m.header.sender < n) commands[m.header.sender] = m;
    };
    std::set<std::uint64_t> forged;  // clock seqs this rogue sent (they come back to it)
    hd.on_clock = [&](const bpe::ClockMsg& m) {
      if (forged.count(m.header.seq) > 0) return;
      if (m.header.sender == bpe::kWorldId && (!have_clock || m.header.seq > clock.header.seq)) {
        clock = m;
        have_clock = true;
      }
    };
    std::uint64_t sent = 0, seq = 1;
    const auto t0 = std::chrono::steady_clock::now();
    const auto t_end = t0 + std::chrono::milliseconds(static_cast<long>(duration * 1000.0));
    bool flooded = false;
    const std::uint32_t fresh = 0x5eed0000U;
    // The attacks on a genuine estimate's header (time, seqjump, replay) go out as soon as a
    // poll brings genuine estimates, once a burst, on those, and only on estimates of tick
    // kEstablished or later: by then every receiver has the sender's first samples (a forger
    // that speaks first for a sender owns its first incarnation: docs/architecture.md,
    // "Validation"). A vehicle ignores an estimate older than its own tick (past window 0
    // without link latency) before it judges its sequence number or incarnation, and a lockstep
    // run goes on by hundreds of ticks a second while this process waits for its next burst, so
    // the seq jumps and replays are moved `ahead` ticks past the sample's, within the receivers'
    // lookahead (ceil(0.5 s x rate) + 2): a jump past the seq ceiling, a seq already seen, are
    // refused whatever the tick.
    constexpr std::int64_t kEstablished = 10;
    const std::int64_t ahead = static_cast<std::int64_t>(std::ceil(0.4 * rate));
    auto moved = [&](bpe::EstimateMsg m) {
      m.tick = std::min(m.tick + ahead, last_tick);
      m.t = static_cast<double>(m.tick) * h;
      return m;
    };
    auto header_attacks = [&] {
      for (const auto& [sender, g] : recent) {
        if (g.tick < kEstablished) continue;
        if (has("time")) {
          bpe::EstimateMsg m = g;
          m.header.seq += 1;
          m.t = 1e200;
          bus.publish(m);
          ++sent;
        }
        if (has("replay") && g.header.seq >= 2) {
          // The header of the sender's estimate two ticks back (every neighbour has accepted it:
          // lockstep, the sender's tick k needed their k - 1, which needed its k - 2), moved
          // ahead: refused as a seq already seen whatever the tick.
          bpe::EstimateMsg m = moved(g);
          m.header.seq = g.header.seq - 2;
          bus.publish(m);
          ++sent;
        }
        if (has("seqjump")) {
          bpe::EstimateMsg m = moved(g);
          m.header.seq += std::uint64_t{1} << 62;
          bus.publish(m);
          m.header.seq = g.header.seq + (std::uint64_t{1} << 40);
          bus.publish(m);
          sent += 2;
        }
      }
    };
    // Replays under a fresh incarnation cannot be both judged by a vehicle and safe (judged
    // means at or past its own tick, where a fresh incarnation is accepted once the sender has
    // been silent for 0.5 s). They go to the monitor instead, whose boundary keeps the whole run:
    // each sender's first genuine estimate this process got under a fresh incarnation
    // (alternating between two), into the record partitions the monitor reads in a batched
    // lockstep run, once the sender is kRecorded ticks further (the monitor has its records by
    // then, so that tick is older than what it accepted: refused whatever the silence).
    constexpr std::int64_t kRecorded = 1000;
    std::vector<bpe::dds::Entity> record_writers;  // per agent: its publisher, its writer
    bpe::dds::Entity record_participant, record_topic;
    if (has("replay")) {
      using namespace bpe::dds;
      record_participant =
          Entity(dds_create_participant(domain, nullptr, nullptr), "participant (records)");
      Qos tq = topic_qos(TopicKind::kEstimate, profile);
      record_topic =
          Entity(dds_create_topic(record_participant.get(), Wire<bpe::EstimateMsg>::descriptor(),
                                  topic_name(TopicKind::kEstimate), tq.get(), nullptr),
                 "topic (records)");
      for (int i = 0; i < n; ++i) {
        Qos pq;
        const std::string part = partition + ".record." + std::to_string(i);
        const char* names[] = {part.c_str()};
        dds_qset_partition(pq.get(), 1, names);
        record_writers.emplace_back(
            dds_create_publisher(record_participant.get(), pq.get(), nullptr),
            "publisher (records)");
        Qos wq = writer_qos(TopicKind::kEstimate, profile);
        record_writers.emplace_back(
            dds_create_writer(record_writers.back().get(), record_topic.get(), wq.get(), nullptr),
            "writer (records)");
      }
    }
    auto fresh_replays = [&] {
      for (const auto& [i, m0] : first) {
        if (sender_tick[i] < m0.tick + kRecorded) continue;
        bpe::EstimateMsg m = m0;
        m.header.incarnation = fresh + static_cast<std::uint32_t>(seq % 2);
        m.header.seq = 0;
        const bpe::dds::Wire<bpe::EstimateMsg> wire(m);
        dds_write(record_writers[static_cast<std::size_t>(2 * i + 1)].get(), wire.sample());
        ++sent;
      }
    };
    while (std::chrono::steady_clock::now() < t_end) {
      // One burst per period (poll returns early when samples come in).
      const auto next = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<long>(period * 1000.0));
      bool header_attacked = false;
      while (std::chrono::steady_clock::now() < next) {
        recent.clear();
        bus.poll(hd, std::chrono::milliseconds(static_cast<long>(period * 1000.0)));
        if (!header_attacked && !recent.empty()) {
          header_attacks();
          header_attacked = true;
        }
      }
      if (has("replay")) fresh_replays();
      if (forged.size() > 100000) forged.clear();
      if (have_clock) forged.insert(clock.header.seq + 1);
      const double since =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool flood_now = flood_tick >= 0      ? have_clock && clock.tick >= flood_tick
                             : flood_file.empty() ? since >= flood_at
                                                  : std::filesystem::exists(flood_file);
      if ((has("flood") || has("keys")) && !flooded && flood_now) {
        if (have_clock) spdlog::info("flood at the world's tick {}", clock.tick);
        if (has("flood")) flood(domain, partition, bo.profile, flood_ids);
        if (has("keys")) forged_keys(domain, partition, bo.profile, n, d, flood_ids);
        flooded = true;
      }
      if (has("basic")) {
        for (int i = 0; i < n; ++i) {
          // Unknown sender: an agent id that does not exist, about agent i.
          bpe::EstimateMsg unknown;
          unknown.header = {n + 40, 99, seq};
          unknown.agent = i;
          unknown.p_hat = unknown.v_hat = unknown.u = zero;
          bus.publish(unknown);
          // NaN estimate claiming to come from agent i.
          bpe::EstimateMsg bad = unknown;
          bad.header = {i, 0xbad0000U + static_cast<std::uint32_t>(i), seq};
          bad.p_hat[0] = nan;
          bus.publish(bad);
          // Non-unit bearing claiming to come from the world.
          bpe::SensingMsg s;
          s.header = {bpe::kWorldId, 0xbad1000U, seq};
          s.agent = i;
          s.bearings = {{(i + 1) % n, 0, 0.0, bpe::Payload(static_cast<std::size_t>(d), 1.0)}};
          bus.publish(s);
          sent += 3;
        }
        // Replays: genuine estimates sent again, unchanged.
        for (const bpe::EstimateMsg& m : genuine) {
          bus.publish(m);
          ++sent;
        }
      }
      // In real time, within kFinishSlack ticks of the end a forged finish cannot be told from
      // the real one (validation.hpp): stop 10 ticks before. In lockstep a vehicle with ticks
      // left refuses any finish the world has not confirmed (dds/src/vehicle.cpp): forge it to
      // the end, where it passes the boundary.
      if (have_clock && has("finish") && (mode == "lockstep" || clock.tick < last_tick - 10)) {
        bpe::ClockMsg m = clock;
        m.header.seq += 1;
        m.tick = last_tick + 1;
        m.t = static_cast<double>(m.tick) * h;
        m.state = bpe::kClockFinished;
        bus.publish(m);
        ++sent;
      }
      if (have_clock && has("clock")) {
        bpe::ClockMsg m = clock;
        m.header.seq += 1;
        m.t = 1e300;
        bus.publish(m);
        m.t = nan;
        bus.publish(m);
        m.t = clock.t;
        m.tick = int64_max;
        bus.publish(m);
        m.tick = clock.tick;
        m.state = 7;
        bus.publish(m);
        sent += 4;
      }
      if (has("command")) {
        for (const auto& [i, c] : commands) {
          bpe::CommandMsg m = c;
          m.header.seq += 1;
          m.tick = int64_max;
          bus.publish(m);
          ++sent;
        }
      }
      genuine.clear();
      ++seq;
    }
    spdlog::info("published {} hostile samples", sent);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

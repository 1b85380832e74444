// bpe-secure-probe (test program): a participant on a run's domain and partition that tries to
// get in: it reads every topic of every partition and publishes forged samples that a run
// without DDS Security would take (a "finished" clock, truth, commands and estimates claiming
// to be agent 1's, statuses). It reports what it received and whether any of its writers was
// matched by a reader. Three ways in:
//   (no --security-dir)       a plain participant, no credentials at all;
//   --security-dir D --identity NAME
//                             NAME's real credentials (e.g. an agent's);
//   ... --permissions-dir F   NAME's real certificate and key with the permissions CA,
//                             governance and NAME/permissions.p7s of F (signed by another CA).
// --impersonate ID (with an agent's real credentials): publishes, through writers of the agent's
// own partitions P.estimate.<own> and P.status.<own>, and commands in P (which its permissions
// allow), estimates, statuses and commands that claim to be agent ID's: the receivers must
// refuse them (OriginCheck).
// --passive: reads what a monitor may read and publishes nothing (the tests' control: with the
// monitor's credentials it must receive the run's samples).
// --try-writers: creates one writer per topic and partition the run has and prints, per writer,
// "writer TOPIC PARTITION: created" or "... refused (reason)", then exits.
// Output: "probe: received N samples; writers matched by M readers; readers matched M' writers".
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "bpe/dds/convert.hpp"
#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/entity.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/dds/security.hpp"

namespace {

using bpe::dds::AgentSet;
using bpe::dds::TopicKind;

/// The incarnation of every forged sample (the probe does not count its own samples).
constexpr std::uint32_t kForged = 0x5ec0de;

struct Attempt {
  std::string topic, partition;
  std::function<void(bpe::dds::DdsBus&)> publish;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-secure-probe: tries to read and write a secure bpe run (integration tests)"};
  int domain = 0, n = 4, d = 3;
  std::string partition, security_dir, identity, permissions_dir, mode = "lockstep";
  double duration = 5.0;
  bool try_writers = false, passive = false, check_plugins = false;
  int impersonate = -1;
  app.add_option("--domain", domain, "the run's DDS domain");
  app.add_option("--partition", partition, "the run's partition");
  app.add_option("--agents", n, "number of agents of the run");
  app.add_option("--dim", d, "dimension d");
  app.add_option("--duration", duration, "seconds to keep reading and publishing");
  app.add_option("--mode", mode, "QoS profile of the run")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--security-dir", security_dir, "credentials (make-credentials.sh)");
  app.add_option("--identity", identity, "identity of those credentials (world, agent-2, ...)");
  app.add_option("--permissions-dir", permissions_dir,
                 "take the permissions CA, governance and permissions from here instead");
  app.add_flag("--try-writers", try_writers, "only try to create the run's writers");
  app.add_option("--impersonate", impersonate,
                 "claim to be this agent (0-based) in the identity's own partitions");
  app.add_flag(
      "--passive", passive,
      "read truth, clock, estimates and statuses only (a monitor's rights), publish nothing");
  app.add_flag("--check-plugins", check_plugins,
               "exit 0 if Cyclone's security plugins are found (printing where), 77 if not");
  CLI11_PARSE(app, argc, argv);
  if (check_plugins) {
    const auto dir = bpe::dds::security_plugin_dir();
    std::printf("%s\n", dir ? dir->c_str() : "no libdds_security_{auth,ac,crypto}.so found");
    return dir ? 0 : 77;
  }
  if (partition.empty()) {
    std::fprintf(stderr, "--partition is required\n");
    return 2;
  }
  bpe::dds::setup_logging("probe", false);
  const auto& stop = bpe::dds::install_stop_signals();
  try {
    bpe::dds::ProcessOptions po;
    bpe::dds::require_network_config(po);
    if (!security_dir.empty()) {
      bpe::dds::SecurityFiles f = bpe::dds::security_files(security_dir, identity);
      if (!permissions_dir.empty()) {
        const bpe::dds::SecurityFiles g = bpe::dds::security_files(permissions_dir, identity);
        f.permissions_ca = g.permissions_ca;
        f.governance = g.governance;
        f.permissions = g.permissions;
      }
      bpe::dds::enable_security(domain, f);
    }
    bpe::dds::DdsBusOptions bo;
    bo.domain = domain;
    bo.partition = partition;
    bo.profile =
        mode == "lockstep" ? bpe::dds::QosProfile::kLockstep : bpe::dds::QosProfile::kRealtime;
    bo.name = "probe";
    const bpe::Payload zero(static_cast<std::size_t>(d), 0.0);
    const bpe::Payload far(static_cast<std::size_t>(d), 50.0);

    // The forgeries, one per topic and partition of the run (agent 1 is id 0 on the wire).
    std::uint64_t seq = 0;
    std::vector<Attempt> attempts;
    attempts.push_back({"bpe_clock", partition, [&](bpe::dds::DdsBus& bus) {
                          bpe::ClockMsg c;
                          c.header = {bpe::kWorldId, kForged, seq};
                          c.tick = 5;
                          c.t = 0.05;
                          c.state = 1;  // finished
                          bus.publish(c);
                        }});
    attempts.push_back({"bpe_truth", partition, [&](bpe::dds::DdsBus& bus) {
                          bpe::TruthMsg t;
                          t.header = {bpe::kWorldId, kForged, seq};
                          t.tick = 1;
                          t.t = 0.01;
                          t.p = t.v = t.p_star = t.v_star =
                              std::vector<double>(static_cast<std::size_t>(n * d), 9.0);
                          bus.publish(t);
                        }});
    attempts.push_back({"bpe_sensing", partition + ".sensing.0", [&](bpe::dds::DdsBus& bus) {
                          bpe::SensingMsg s;
                          s.header = {bpe::kWorldId, kForged, seq};
                          s.agent = 0;
                          s.tick = 1;
                          s.t = 0.01;
                          bus.publish(s);
                        }});
    attempts.push_back({"bpe_command", partition, [&](bpe::dds::DdsBus& bus) {
                          bpe::CommandMsg c;
                          c.header = {0, kForged, seq};
                          c.agent = 0;
                          c.tick = static_cast<std::int64_t>(seq);
                          c.u = far;
                          bus.publish(c);
                        }});
    for (int i = 0; i < 2; ++i) {
      attempts.push_back({"bpe_estimate", partition + ".estimate." + std::to_string(i),
                          [&, i](bpe::dds::DdsBus& bus) {
                            bpe::EstimateMsg e;
                            e.header = {i, kForged, seq};
                            e.agent = i;
                            e.tick = static_cast<std::int64_t>(seq);
                            e.t = 0.01 * static_cast<double>(seq);
                            e.p_hat = far;
                            e.v_hat = e.u = zero;
                            bus.publish(e);
                          }});
    }
    attempts.push_back({"bpe_status", partition + ".status.1000", [&](bpe::dds::DdsBus& bus) {
                          bpe::StatusMsg s;
                          s.header = {bpe::kWorldId, kForged, seq};
                          s.role = 0;
                          s.state = 2;
                          bus.publish(s);
                        }});

    if (impersonate >= 0) {
      using bpe::dds::Entity;
      const int own = std::stoi(identity.substr(identity.find('-') + 1)) - 1;
      bpe::dds::open_secure_domain(domain);
      Entity participant(dds_create_participant(domain, nullptr, nullptr), "participant");
      auto writer_in = [&](TopicKind k, const dds_topic_descriptor_t* desc, Entity& topic,
                           Entity& pub) {
        bpe::dds::Qos tq = bpe::dds::topic_qos(k, bo.profile);
        topic = Entity(
            dds_create_topic(participant.get(), desc, bpe::dds::topic_name(k), tq.get(), nullptr),
            "topic");
        const std::string part = k == TopicKind::kCommand
                                     ? partition
                                     : partition +
                                           (k == TopicKind::kEstimate ? ".estimate." : ".status.") +
                                           std::to_string(own);
        bpe::dds::Qos pq;
        const char* names[] = {part.c_str()};
        dds_qset_partition(pq.get(), 1, names);
        pub = Entity(dds_create_publisher(participant.get(), pq.get(), nullptr), "publisher");
        bpe::dds::Qos wq = bpe::dds::writer_qos(k, bo.profile);
        return Entity(dds_create_writer(pub.get(), topic.get(), wq.get(), nullptr), "writer");
      };
      Entity et, ep, st, sp;
      Entity ew =
          writer_in(TopicKind::kEstimate, bpe::dds::Wire<bpe::EstimateMsg>::descriptor(), et, ep);
      Entity sw =
          writer_in(TopicKind::kStatus, bpe::dds::Wire<bpe::StatusMsg>::descriptor(), st, sp);
      Entity ct, cp;
      Entity cw =
          writer_in(TopicKind::kCommand, bpe::dds::Wire<bpe::CommandMsg>::descriptor(), ct, cp);
      int matched = 0;
      const auto t_end = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<long>(duration * 1000.0));
      while (!stop.load() && std::chrono::steady_clock::now() < t_end) {
        ++seq;
        bpe::EstimateMsg e;
        e.header = {impersonate, kForged, seq};
        e.agent = impersonate;
        e.tick = static_cast<std::int64_t>(seq);
        e.t = 0.01 * static_cast<double>(seq);
        e.p_hat = far;
        e.v_hat = e.u = zero;
        const bpe::dds::Wire<bpe::EstimateMsg> we(e);
        dds_write(ew.get(), we.sample());
        bpe::StatusMsg st_msg;
        st_msg.header = {impersonate, kForged, seq};
        st_msg.state = 2;
        const bpe::dds::Wire<bpe::StatusMsg> ws(st_msg);
        dds_write(sw.get(), ws.sample());
        bpe::CommandMsg cmd;
        cmd.header = {impersonate, kForged, seq};
        cmd.agent = impersonate;
        cmd.tick = static_cast<std::int64_t>(seq);
        cmd.u = far;
        const bpe::dds::Wire<bpe::CommandMsg> wc(cmd);
        dds_write(cw.get(), wc.sample());
        dds_publication_matched_status_t ms{};
        dds_get_publication_matched_status(ew.get(), &ms);
        matched = std::max(matched, static_cast<int>(ms.current_count));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      std::printf(
          "probe: impersonated agent %d from partitions of agent %d: %llu rounds; "
          "estimate writer matched by %d readers\n",
          impersonate, own, static_cast<unsigned long long>(seq), matched);
      ew.reset();
      sw.reset();
      cw.reset();
      cp.reset();
      ct.reset();
      sp.reset();
      st.reset();
      ep.reset();
      et.reset();
      participant.reset();
      bpe::dds::close_secure_domain();
      return 0;
    }

    if (try_writers) {
      bpe::dds::DdsBus bus(bo);
      for (const Attempt& a : attempts) {
        try {
          a.publish(bus);
          std::printf("writer %s %s: created\n", a.topic.c_str(), a.partition.c_str());
        } catch (const std::exception& e) {
          std::printf("writer %s %s: refused (%s)\n", a.topic.c_str(), a.partition.c_str(),
                      e.what());
        }
      }
      return 0;
    }

    bo.read_estimate = bo.read_status = AgentSet::every();
    bo.read_truth = bo.read_clock = true;
    if (!passive) {
      bo.read_sensing = AgentSet::every();
      bo.read_command = true;
    }
    bpe::dds::DdsBus bus(bo);
    std::uint64_t received = 0;
    bpe::BusHandlers h;
    h.on_sensing = [&](const bpe::SensingMsg& m) { received += m.header.incarnation != kForged; };
    h.on_estimate = [&](const bpe::EstimateMsg& m) { received += m.header.incarnation != kForged; };
    h.on_command = [&](const bpe::CommandMsg& m) { received += m.header.incarnation != kForged; };
    h.on_truth = [&](const bpe::TruthMsg& m) { received += m.header.incarnation != kForged; };
    h.on_clock = [&](const bpe::ClockMsg& m) { received += m.header.incarnation != kForged; };
    h.on_status = [&](const bpe::StatusMsg& m) { received += m.header.incarnation != kForged; };
    const TopicKind kinds[] = {TopicKind::kSensing, TopicKind::kEstimate, TopicKind::kCommand,
                               TopicKind::kTruth,   TopicKind::kClock,    TopicKind::kStatus};
    int matched_readers = 0, matched_writers = 0;
    const auto t_end = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(duration * 1000.0));
    while (!stop.load() && std::chrono::steady_clock::now() < t_end) {
      bus.poll(h, std::chrono::milliseconds(20));
      if (passive) continue;
      ++seq;
      for (const Attempt& a : attempts) a.publish(bus);
      // poll() returns at once when the probe's own samples are in: pace the rounds.
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      for (TopicKind k : kinds) {
        // Its own reader of each topic matches its own writers (two of estimates): others only.
        const int own = k == TopicKind::kEstimate ? 2 : 1;
        matched_readers = std::max(matched_readers, bus.matched_readers(k) - own);
        matched_writers = std::max(matched_writers, bus.matched_writers(k) - own);
      }
    }
    std::printf(
        "probe: received %llu samples; writers matched by %d readers; readers matched %d "
        "writers; published %llu rounds\n",
        static_cast<unsigned long long>(received), matched_readers, matched_writers,
        static_cast<unsigned long long>(seq));
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

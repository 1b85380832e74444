// bpe-rogue (test program): joins a run's domain and partition and publishes malformed samples
// into it: an unknown sender, NaN estimates, non-unit bearings, and replays of genuine estimates
// (same sender, incarnation and seq). The run must still converge, and the receivers must count
// the rejects (runtime/validation.hpp).
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "bpe/dds/dds_bus.hpp"
#include "bpe/dds/program.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bpe-rogue: publishes bad samples into a bpe run (integration tests)"};
  int domain = 0, n = 4, d = 3;
  std::string partition = "bpe";
  double duration = 5.0, period = 0.02;
  std::string mode = "lockstep";
  app.add_option("--domain", domain)->required();
  app.add_option("--partition", partition)->required();
  app.add_option("--agents", n, "number of agents of the run");
  app.add_option("--dim", d, "dimension d");
  app.add_option("--duration", duration, "seconds to keep publishing");
  app.add_option("--period", period, "seconds between bursts");
  app.add_option("--mode", mode, "QoS profile of the run: lockstep | realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  CLI11_PARSE(app, argc, argv);
  bpe::dds::setup_logging("rogue", false);
  try {
    bpe::dds::ProcessOptions po;
    bpe::dds::require_network_config(po);
    bpe::dds::DdsBusOptions bo;
    bo.domain = domain;
    bo.partition = partition;
    // The run's profile: its readers accept only writers offering at least their durability.
    bo.profile =
        mode == "lockstep" ? bpe::dds::QosProfile::kLockstep : bpe::dds::QosProfile::kRealtime;
    bo.name = "rogue";
    bo.read_estimate = bpe::dds::AgentSet::every();
    bpe::dds::DdsBus bus(bo);

    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> zero(static_cast<std::size_t>(d), 0.0);
    std::vector<bpe::EstimateMsg> genuine;
    bpe::BusHandlers h;
    h.on_estimate = [&](const bpe::EstimateMsg& m) {
      if (m.header.sender >= 0 && m.header.sender < n && genuine.size() < 64) genuine.push_back(m);
    };
    std::uint64_t sent = 0, seq = 1;
    const auto t_end = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(duration * 1000.0));
    while (std::chrono::steady_clock::now() < t_end) {
      bus.poll(h, std::chrono::milliseconds(static_cast<long>(period * 1000.0)));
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
        s.bearings = {{(i + 1) % n, 0, 0.0, std::vector<double>(static_cast<std::size_t>(d), 1.0)}};
        bus.publish(s);
        sent += 3;
      }
      // Replays: genuine estimates sent again, unchanged.
      for (const bpe::EstimateMsg& m : genuine) {
        bus.publish(m);
        ++sent;
      }
      genuine.clear();
      ++seq;
    }
    spdlog::info("published {} bad samples", sent);
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

// bpe-leader: the leader's vehicle (the scenario's leader unless --id says otherwise); in
// centralized scenarios this process also hosts the CentralEstimator (thm:centralize). The loop
// lives in bpe::dds::run_vehicle (dds/src/vehicle.cpp), shared with bpe-agent.

#include "bpe/dds/program.hpp"
#include "bpe/dds/vehicle.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bpe-leader: the leader vehicle of a distributed bpe run (+ central estimator)"};
  bpe::dds::ProcessOptions o;
  o.id = 0;  // 0: the scenario's leader
  bpe::dds::add_process_options(app, o, /*with_id=*/false, /*with_out=*/false);
  app.add_option("--id", o.id, "agent id, 1-based (default: the scenario's leader)");
  return bpe::dds::run_process(
      app, argc, argv, o, [] { return std::string("leader"); },
      [&] { return bpe::dds::run_vehicle(o, /*leader_process=*/true); });
}

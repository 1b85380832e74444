// bpe-agent: one vehicle of a distributed run, `--id N` (1-based). The loop lives in
// bpe::dds::run_vehicle (dds/src/vehicle.cpp), shared with bpe-leader.

#include "bpe/dds/program.hpp"
#include "bpe/dds/vehicle.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bpe-agent: one vehicle of a distributed bpe run (one process per vehicle)"};
  bpe::dds::ProcessOptions o;
  bpe::dds::add_process_options(app, o, /*with_id=*/true, /*with_out=*/false);
  return bpe::dds::run_process(
      app, argc, argv, o, [&] { return "agent " + std::to_string(o.id); },
      [&] { return bpe::dds::run_vehicle(o, /*leader_process=*/false); });
}

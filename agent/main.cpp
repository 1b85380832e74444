// bpe-agent: one vehicle of a distributed run, `--id N` (1-based). The loop lives in
// bpe::dds::run_vehicle (dds/src/vehicle.cpp), shared with bpe-leader.
#include <spdlog/spdlog.h>

#include "bpe/dds/program.hpp"
#include "bpe/dds/vehicle.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bpe-agent: one vehicle of a distributed bpe run (one process per vehicle)"};
  bpe::dds::ProcessOptions o;
  bpe::dds::add_process_options(app, o, /*with_id=*/true, /*with_out=*/false);
  CLI11_PARSE(app, argc, argv);
  try {
    bpe::dds::setup_logging("agent " + std::to_string(o.id), o.quiet);
    bpe::dds::require_network_config(o);
    return bpe::dds::run_vehicle(o, /*leader_process=*/false);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

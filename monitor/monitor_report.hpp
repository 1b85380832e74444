#pragma once
// The files bpe-monitor writes into --out.

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

#include "bpe/dds/program.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/validation.hpp"

namespace bpe::monitor {

/// timeseries.csv, summary.json and plots, through bpe::report exactly as bpe-sim writes them.
void write_outputs(const std::filesystem::path& out, const Scenario& s,
                   const dds::ProcessOptions& o, const std::vector<Row>& rows,
                   const RunSummary& summary);

/// network.json: per process and per incoming link, from each process's last StatusMsg, next to
/// the configured impairment; the monitor's own rejections; the processes lost during the run.
void write_network_json(const std::filesystem::path& file, const Scenario& s,
                        const std::map<std::int32_t, StatusMsg>& last_status,
                        const std::set<std::int32_t>& lost, const Validator& monitor_validator,
                        bool lockstep, const RunSummary& summary);

}  // namespace bpe::monitor

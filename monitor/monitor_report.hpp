#pragma once
// The files bpe-monitor writes into --out.

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bpe/dds/process.hpp"
#include "bpe/dds/program.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/validation.hpp"

namespace bpe::monitor {

/// timeseries.csv, summary.json and plots, through bpe::report exactly as bpe-sim writes them,
/// trajectories.png and formation.html (`page_head`: its network tables, JSON).
void write_outputs(const std::filesystem::path& out, const Scenario& s,
                   const dds::ProcessOptions& o, const std::vector<Row>& rows,
                   const RunSummary& summary, const PathRecord& trajectory,
                   const std::string& page_head);

/// Whether the run is complete, and what the monitor saw of foreign processes and rejects.
struct RunVerdict {
  std::uint64_t fingerprint = 0;
  std::vector<std::string> incomplete;  ///< reasons; empty: complete
  std::vector<dds::Refusal> refused;    ///< statuses refused for their fingerprint
  std::uint64_t refused_count = 0;
  std::uint64_t rejected = 0;  ///< samples rejected by every process, the monitor too
  std::vector<std::uint64_t> rejected_by_kind;  ///< the same by RejectKind
  std::int64_t expected_rows = 0, rows = 0;     ///< K + 1, and the rows recorded
};

/// "12 (bad_tick 10, unknown_sender 2)" or "0".
std::string rejected_text(const RunVerdict& v);

/// network.json: per process and per incoming link, from each process's last StatusMsg, next to
/// the configured impairment; the monitor's own rejections (its validator's and, when given, its
/// bus boundary's); the processes lost during the run.
void write_network_json(const std::filesystem::path& file, const Scenario& s,
                        const std::map<std::int32_t, StatusMsg>& last_status,
                        const std::set<std::int32_t>& lost, const Validator& monitor_validator,
                        const Validator* monitor_boundary, bool lockstep, const RunSummary& summary,
                        const RunVerdict& verdict);

}  // namespace bpe::monitor

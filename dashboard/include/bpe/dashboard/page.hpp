#pragma once
// The formation page: one HTML page (web/formation.html, web/formation.js) that draws a run's
// formation (true, estimated and desired positions, edges coloured by PE and link health,
// trails), its error curves on a log axis with the fault windows shaded, the per-link delivery,
// latency and age of information, lost and restarted processes, rejected samples by kind, the
// run's settings and progress. The same page is written into a run's outputs as formation.html
// (the run's data inlined as JSON and every script inlined: it opens from the file, without a
// server) and served live by bpe-monitor --dashboard (server.hpp), which feeds it from
// /api/state and Server-Sent Events. Its scripts are Debian's Chart.js, copied into the
// program at build time, never fetched from a CDN.

#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "bpe/core/excitation.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/recorder.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::dashboard {

/// A file the page loads: its URL path (/assets/...), MIME type and bytes (built in).
struct Asset {
  std::string_view path, mime, bytes;
};
/// Every asset of the page, the page itself ("/") first.
const std::vector<Asset>& assets();

/// Significant digits of the numbers the page is sent (curves, positions).
inline constexpr int kPageDigits = 6;
/// Series points kept at most (per run): the curves are decimated to this many.
inline constexpr std::size_t kSeriesPoints = 1000;
/// formation.html keeps at most about this many positions (vehicles x sampled instants): above,
/// every q-th sampled instant (and the last). Up to 166 vehicles it has every instant of the
/// PathRecord (about 600); 1000 vehicles get every 6th (about 100 instants over the run, a
/// 17 MB page instead of 87 MB).
inline constexpr std::size_t kPagePositions = 100000;
/// Per-vehicle curves up to this many vehicles.
inline constexpr int kMaxAgentCurves = 64;

/// What the page shows of a run, filled as the run goes (thread-safe): the monitor's loop adds,
/// the server's threads read.
class RunStore {
 public:
  /// `settings`: the run's settings (producer, mode, ...), merged into the scenario's own.
  RunStore(const Scenario& s, nlohmann::json settings);

  /// One point of the curves (a row of the run); per-agent err_p up to kMaxAgentCurves agents.
  void add_row(const Row& r);
  /// The positions at t (stacked, dn each).
  void add_positions(double t, const Vec& p, const Vec& p_hat, const Vec& p_star);
  /// Everything else, replaced at each update: links, processes, rejects, excitation, progress.
  void set_head(nlohmann::json head);
  /// The head's `progress` only.
  void set_progress(double t, bool finished, const std::string& outputs);

  /// Every point since the cursors (advanced) and the head; the whole run with zero cursors.
  struct Cursor {
    std::size_t rows = 0, positions = 0;
  };
  nlohmann::json since(Cursor& c) const;
  nlohmann::json full() const {
    Cursor c;
    return since(c);
  }
  /// Incremented at every change (the server's events wait for it).
  std::uint64_t version() const;

 private:
  mutable std::mutex mu_;
  nlohmann::json static_;  ///< settings, graph, faults
  nlohmann::json head_ = nlohmann::json::object();
  int n_, d_;
  std::vector<double> t_, err_p_, err_v_, track_p_, track_v_;
  std::vector<std::vector<double>> agent_err_p_;  ///< per row
  std::vector<double> pos_t_;
  std::vector<std::vector<double>> pos_;  ///< per sample: p, p_hat, p_star (3 dn)
  std::uint64_t version_ = 0;
};

/// The head's tables from the processes' last statuses (per link delivery, latency, age of
/// information; per process role, state, lost, restarts; rejects by kind).
nlohmann::json head_json(const std::map<std::int32_t, StatusMsg>& last_status,
                         const std::set<std::int32_t>& lost_now,
                         const std::map<std::int32_t, int>& losses,
                         const std::vector<std::uint64_t>& rejected_by_kind);

/// The page served live: its scripts by URL (/assets/...), its data from /api/state and
/// /api/events.
std::string live_page();
/// The page with the data and every script inlined (formation.html), about 1.4 MB; or, with
/// `scripts_url` (a relative URL such as "../../../scripts"), with the data inlined and the
/// scripts loaded from there (the many pages of a suite share one copy: write_page_scripts).
std::string static_page(const nlohmann::json& data, const std::string& scripts_url = "");

/// Writes the page's scripts (three.min.js, chart.min.js, formation.js) into dir (created).
/// @throws std::runtime_error if a file cannot be written.
void write_page_scripts(const std::string& dir);

/// formation.html of a finished run, from its rows and sampled positions (and, for a
/// distributed run, the head: network tables). Written to a temporary name and renamed.
/// `scripts_url`: see static_page.
void write_formation_html(const std::string& path, const Scenario& s, const std::vector<Row>& rows,
                          const PathRecord& trajectory, const RunSummary& summary,
                          nlohmann::json settings, const nlohmann::json& head = nullptr,
                          const std::string& scripts_url = "");

}  // namespace bpe::dashboard

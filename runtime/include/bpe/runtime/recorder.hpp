#pragma once
// Joins the truth with the estimates of each tick into error rows, collects network statistics,
// and computes the run's summary figures. Used by the in-process simulator and by bpe-monitor
// (which feeds it the samples it reads from DDS).

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// One output sample: Euclidean norms of the stacked errors over all agents, then per agent.
/// err = estimate - truth, track = truth - desired (0 in observer-only runs).
struct Row {
  std::int64_t tick = 0;
  double t = 0.0;
  double err_p = 0.0, err_v = 0.0, track_p = 0.0, track_v = 0.0;
  std::vector<double> err_p_i, err_v_i, track_p_i, track_v_i;  ///< n entries each
  /// Agents with no estimate of this tick because their process was down (fault schedule):
  /// the row holds the last estimate each of them published.
  int held = 0;
};

/// Summary figures of one metric's time series.
struct MetricSummary {
  std::string name;      ///< err_p, err_v, track_p, track_v
  double initial = 0.0;  ///< value of the first row
  double final = 0.0;    ///< value of the last row
  double max = 0.0;
  double t_10pct = -1.0;    ///< first time after which it stays below 10% of initial (-1: never)
  double t_1pct = -1.0;     ///< same for 1%
  double rms_last20 = 0.0;  ///< RMS over the last 20% of the run (by time)
};

/// Network statistics of one process, as its last StatusMsg reported them.
struct NodeStats {
  std::int32_t sender = -1;
  std::int32_t role = 0;
  StatusMsg last;
};

/// A vehicle's estimates stopped (lost) or came again (back), as the recorder saw them, row by
/// row: lost once the vehicle's own estimate has been missing from kLostAfter seconds of rows
/// (centralized: its own messages, since the estimator's estimates of it go on), back at its next.
struct ProcessEvent {
  int agent = -1;    ///< 0-based
  bool lost = true;  ///< false: back
  double t = 0.0;    ///< scenario time of the declaration (truth time)
};

/// What one fault window did to the run (fault_metrics.hpp computes it).
struct FaultWindowMetrics {
  int fault = -1;  ///< index in Scenario::faults
  std::string kind, label;
  double from = 0.0, until = 0.0;  ///< the window, clipped to the run
  double rms_err_p = 0.0;          ///< over the rows inside the window
  double peak_err_p = 0.0;
  double err_p_end = 0.0;  ///< at the first row at or after the window's end (the last row if
                           ///< the window lasts to the end)
  /// Seconds after the window's end from which err_p stays below factor x the reference's err_p
  /// at the same time to the end of the run; -1: never (or no reference). 0 if it never left.
  double reconverge_s = -1.0;
  /// Process faults: seconds from the fault's start to the monitor's "lost" (-1: not detected),
  /// and the time the process was heard again (-1: never).
  double detect_s = -1.0;
  double back_t = -1.0;
};

/// Positions of the run sampled for pictures (trajectories.png, formation.html): true, estimated
/// and desired positions, stacked (dn each), at most about kTrajectorySamples instants (every
/// `stride` rows; the last row too).
struct PathRecord {
  int n = 0, d = 0;
  std::int64_t stride = 1;
  std::vector<double> t;
  std::vector<Vec> p, p_hat, p_star;
};
inline constexpr std::int64_t kTrajectorySamples = 600;

/// A vehicle whose newest estimate is this much older than the truth is declared lost.
inline constexpr double kLostAfter = 0.2;  // s

/// Ticks of which no row could be made (consecutive ticks of one reason in one entry): their
/// truth never came, an agent had published no estimate yet when the tick was completed, or no
/// sample of them came at all (after the last one received).
struct MissingTicks {
  std::int64_t from = 0, to = 0;  ///< inclusive
  std::string why;                ///< "no truth", "no estimate of agent 3 yet", "no sample"
};
/// At most this many MissingTicks entries are kept (later ones are only counted).
inline constexpr std::size_t kMaxMissingEntries = 64;

struct RunSummary {
  std::vector<MetricSummary> metrics;  ///< err_p, err_v, track_p, track_v in this order
  std::vector<NodeStats> nodes;        ///< ascending sender; empty if no status was recorded
  /// Rows completed with the newest estimates of the agents whose own estimate of the tick was
  /// missing (by complete_before() or finish(): "completed late").
  std::uint64_t incomplete_rows = 0;
  std::vector<MissingTicks> missing;  ///< ticks without a row, in tick order
  std::uint64_t missing_rows = 0;     ///< how many (all of them, also past kMaxMissingEntries)
  std::vector<std::string> warnings;
  std::vector<ProcessEvent> events;        ///< lost / back, in time order
  std::vector<FaultWindowMetrics> faults;  ///< per fault window (filled by the caller that has
                                           ///< the reference run: fault_metrics.hpp)
};

class Recorder {
 public:
  /// Keeps a pointer to `scenario`, which must outlive it.
  explicit Recorder(const Scenario& scenario);

  /// Samples from the bus (validated; invalid or unrelated ones are ignored). Estimates come from
  /// the agents themselves (decentralized) or from kEstimatorId (centralized). A row is emitted
  /// when TruthMsg(k) and the n estimates of tick k are in, in tick order; an agent whose process
  /// the fault schedule has down at tick k (centralized: the leader's, which hosts the
  /// estimator) is not waited for, and the row holds its last estimate (Row::held). An agent
  /// held for kLostAfter seconds is declared lost, and back at its next estimate
  /// (RunSummary::events).
  void on_truth(const TruthMsg& m);
  void on_estimate(const EstimateMsg& m);
  void on_status(const StatusMsg& m);

  /// Direct row (continuous model): stacked truth, desired and estimates (dn each).
  void add(std::int64_t tick, double t, const Vec& p, const Vec& v, const Vec& p_star,
           const Vec& v_star, const Vec& p_hat, const Vec& v_hat);

  const std::vector<Row>& rows() const { return rows_; }
  /// The sampled positions (PathRecord).
  const PathRecord& trajectory() const { return trajectory_; }
  PathRecord take_trajectory() { return std::move(trajectory_); }
  /// Moves the rows out (after finish()).
  std::vector<Row> take_rows() { return std::move(rows_); }
  /// Expected number of rows (saves reallocation).
  void reserve(std::size_t rows) { rows_.reserve(rows); }
  /// Completes the pending ticks before `tick` as finish() does (real time: a tick whose
  /// estimate never comes, e.g. an overrun tick, would hold every later row until the end).
  void complete_before(std::int64_t tick);
  /// Every agent has an estimate in hand, so that a tick completed now gets a row.
  bool every_agent_heard() const { return agents_heard_ == newest_tick_.size(); }
  /// Completes pending ticks with the newest estimate of each agent (counted as incomplete),
  /// then computes the summary. A tick that cannot be completed (no truth, or an agent without
  /// any estimate yet) has no row and is listed in RunSummary::missing, and so are the ticks up
  /// to the scenario's last of which nothing came (once any sample came). Call once at the end.
  RunSummary finish();
  /// The ticks without a row so far (complete_before(), finish()).
  const std::vector<MissingTicks>& missing() const { return missing_; }

 private:
  /// What is known of one tick so far.
  struct Pending {
    bool has_truth = false;
    double t = 0.0;
    Vec p, v, p_star, v_star, p_hat, v_hat;  ///< dn each
    std::vector<char> have;                  ///< per agent: estimate in hand
    int count = 0;
    /// Agents below it have their estimate in hand or are down at this tick (try_emit resumes
    /// its check there: neither changes back).
    int checked = 0;
  };
  Pending* pending(std::int64_t k);
  void try_emit();
  void complete_front();
  void emit(std::int64_t k, Pending& pd);
  void note_missing(std::int64_t from, std::int64_t to, std::string why);

  bool down_at(int agent, std::int64_t k) const;

  const Scenario* scenario_;
  int n_, d_;
  bool controlled_, centralized_;
  std::deque<Pending> window_;  ///< ticks next_tick_, next_tick_ + 1, ...
  std::vector<Pending> spare_;  ///< recycled storage
  Vec newest_p_hat_, newest_v_hat_;
  std::vector<std::int64_t> newest_tick_;  ///< per agent, -1: none yet
  std::size_t agents_heard_ = 0;           ///< entries of newest_tick_ >= 0
  std::map<std::int32_t, NodeStats> nodes_;
  std::vector<Row> rows_;
  PathRecord trajectory_;
  Vec last_p_, last_p_hat_, last_p_star_;  ///< of the newest row (the trajectory's last sample)
  double last_t_ = 0.0;
  std::int64_t next_tick_ = 0;
  std::uint64_t incomplete_ = 0;
  NetworkEmulator schedule_;  ///< the fault schedule's process faults
  bool process_faults_ = false;
  Vec held_p_hat_, held_v_hat_;         ///< per agent, its last estimate emitted in a row
  std::vector<std::int64_t> held_run_;  ///< per agent, consecutive rows held
  std::vector<char> lost_;
  std::vector<ProcessEvent> events_;
  std::vector<std::int64_t> newest_own_;  ///< centralized: newest tick of each agent's own message
  std::int64_t last_tick_;                ///< of the scenario (K)
  bool fed_ = false;                      ///< a sample came (on_truth / on_estimate)
  std::vector<MissingTicks> missing_;
  std::uint64_t missing_rows_ = 0;
};

/// "tick 0 (no truth), ticks 5..9 (no sample)"; "and N more rows" past the entries kept.
std::string missing_text(const std::vector<MissingTicks>& missing, std::uint64_t missing_rows);

/// Summary of one metric over rows (exposed for tests and reports).
MetricSummary summarize_metric(const std::vector<Row>& rows, const std::string& name,
                               double Row::*field);

}  // namespace bpe

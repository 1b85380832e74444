#pragma once
// Excitation health as a run goes (issue: "online excitation health").
//  - EdgeExcitationWindow (each vehicle): the measured bearings of the edges it owns over the
//    last window (the scenario's analysis window, MotionAnalysis::window), their PE level
//    (def:pe, core pe_level over that one window) and the windowed mean of pi_g = I - g g^T.
//  - online_bpe_level (the monitor): the formation's BPE level (eq:pe_LB) from the windowed means
//    of every edge: the largest mu with Hbar^T blkdiag(mean pi_gk) Hbar >= mu L on range(L).
//  - ExcitationHealth (the monitor): warns once when a PE edge or the formation falls below its
//    threshold and once when it recovers; the levels over time for excitation.csv.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

class EdgeExcitationWindow {
 public:
  /// The edges owned by `agent` (edge (i, j) with i = agent); window and sample interval of `s`.
  EdgeExcitationWindow(const Scenario& s, int agent);
  /// One measured bearing towards `neighbor` at `tick` (older or repeated ticks are ignored).
  void add(int neighbor, std::int64_t tick, const double* g);
  /// The owned edges whose window is full, ascending edge index.
  std::vector<EdgeExcitation> report() const;
  int window_samples() const { return w_; }

 private:
  struct Edge {
    int index, neighbor;
    std::int64_t last_tick = -1;
    std::deque<Vec> g;  ///< the last w + 1 bearings
  };
  int d_, w_;
  double dt_;
  std::vector<Edge> edges_;
};

/// eq:pe_LB from the per-edge windowed means (mean_pi[k]: upper triangle, d (d + 1) / 2 entries;
/// empty: unknown). NaN while an edge is unknown, or above kMaxOnlineBpeAgents agents (dense).
double online_bpe_level(const Scenario& s, const std::vector<std::vector<double>>& mean_pi);
inline constexpr int kMaxOnlineBpeAgents = 64;

/// Thresholds of the warnings: an edge's PE level (only edges used as PE) and the formation's
/// BPE level.
inline constexpr double kOnlinePeThreshold = 1e-3;
inline constexpr double kOnlineBpeThreshold = 1e-3;

class ExcitationHealth {
 public:
  explicit ExcitationHealth(const Scenario& s);
  /// The reports of one status (a vehicle's).
  void on_status(const StatusMsg& m);
  /// Evaluates at scenario time t: appends a row to the record and returns the warnings that
  /// became due (below, recovered), each once per crossing.
  std::vector<std::string> evaluate(double t);
  /// excitation.csv: t, bpe, then per edge level_<i>_<j> (agents from 1); empty cells unknown.
  std::string csv() const;
  const std::vector<double>& levels() const { return level_; }  ///< per edge (NaN: unknown)
  double bpe() const { return bpe_; }

 private:
  const Scenario* s_;
  std::vector<double> level_;
  std::vector<std::vector<double>> mean_;
  std::vector<char> pe_, low_;
  double bpe_;
  bool bpe_low_ = false;
  std::vector<std::vector<double>> rows_;  ///< t, bpe, levels
};

}  // namespace bpe

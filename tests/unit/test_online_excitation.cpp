// Online excitation health: the windowed PE level of each edge from its bearings
// (EdgeExcitationWindow, what each vehicle reports), the formation's online BPE level
// (online_bpe_level) and the warnings of ExcitationHealth, on the paper's formation whose motion
// stops turning half way (the positions frozen from then on) and turns again later.
#include <gtest/gtest.h>

#include <cmath>

#include "bpe/core/excitation.hpp"
#include "bpe/runtime/online_excitation.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/scenario/scenario.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

struct Record {
  std::vector<std::vector<double>> levels;  // per evaluation, per edge
  std::vector<double> bpe, t;
  std::vector<std::vector<std::string>> warnings;  // per evaluation
};

// Bearings of the desired motion sampled at the scenario's rate; over [stop, resume) the
// positions stay where they were at `stop`. Evaluated every 0.5 s as the monitor does.
Record record(const Scenario& s, double stop, double resume) {
  const double h = 1.0 / s.rate_hz;
  const int K = static_cast<int>(std::lround(s.duration * s.rate_hz));
  const std::vector<Vec> p = sample_desired_positions(s, h, K + 1);
  std::vector<EdgeExcitationWindow> vehicles;
  for (int i = 0; i < s.n(); ++i) vehicles.emplace_back(s, i);
  ExcitationHealth health(s);
  Record out;
  const int k_stop = static_cast<int>(std::lround(stop / h));
  const int k_resume = static_cast<int>(std::lround(resume / h));
  const int every = static_cast<int>(std::lround(0.5 / h));
  for (int k = 0; k <= K; ++k) {
    // frozen at k_stop over [k_stop, k_resume), then the motion goes on from where it was
    const int at = k < k_stop ? k : (k < k_resume ? k_stop : k - (k_resume - k_stop));
    const Vec& x = p[static_cast<std::size_t>(at)];
    for (int e = 0; e < s.graph.num_edges(); ++e) {
      const int i = s.graph.edge(e).i, j = s.graph.edge(e).j;
      const Vec g = (x.segment(s.d * j, s.d) - x.segment(s.d * i, s.d)).normalized();
      vehicles[static_cast<std::size_t>(i)].add(j, k, g.data());
    }
    if (k % every != 0) continue;
    for (int i = 0; i < s.n(); ++i) {
      StatusMsg st;
      st.header.sender = i;
      st.excitation = vehicles[static_cast<std::size_t>(i)].report();
      health.on_status(st);
    }
    out.warnings.push_back(health.evaluate(k * h));
    out.levels.push_back(health.levels());
    out.bpe.push_back(health.bpe());
    out.t.push_back(k * h);
  }
  return out;
}

Scenario paper(double duration) {
  Scenario s = load_scenario(test::source_dir() + "/scenarios/paper-closed-loop.yaml");
  s.duration = duration;
  return s;
}

TEST(OnlineExcitation, MatchesTheLoadTimeAnalysisWhileTheMotionTurns) {
  const Scenario s = paper(8.0);
  const Record r = record(s, 100.0, 100.0);  // never stops
  const std::vector<bool> pe = s.pe_flags();
  // Once a window is in, every PE edge is PE, the formation is BPE, and nothing is warned.
  int evaluated = 0;
  for (std::size_t q = 0; q < r.t.size(); ++q) {
    EXPECT_TRUE(r.warnings[q].empty()) << r.warnings[q].front();
    if (std::isnan(r.bpe[q])) continue;
    ++evaluated;
    for (std::size_t e = 0; e < pe.size(); ++e) {
      if (pe[e]) {
        EXPECT_GE(r.levels[q][e], kOnlinePeThreshold) << "edge " << e << " t " << r.t[q];
      }
    }
    // The load-time level is the smallest over every window: the online one is at least it.
    EXPECT_GE(r.bpe[q], 0.9 * s.analysis.bpe_level) << "t " << r.t[q];
    EXPECT_LE(r.bpe[q], 1.0);
  }
  EXPECT_GT(evaluated, 8);
}

TEST(OnlineExcitation, MotionThatStopsTurningDropsAndWarnsOnceThenRecovers) {
  const Scenario s = paper(16.0);
  const Record r = record(s, 5.0, 10.0);  // stops half way through [0, 10), turns again at 10 s
  const std::vector<bool> pe = s.pe_flags();
  int below = 0, again = 0, formation_below = 0, formation_again = 0;
  double t_below = -1.0, t_again = -1.0;
  for (std::size_t q = 0; q < r.t.size(); ++q) {
    for (const std::string& w : r.warnings[q]) {
      if (w.find("no longer persistently exciting") != std::string::npos) ++below;
      if (w.find("persistently exciting again") != std::string::npos) ++again;
      if (w.find("no longer BPE") != std::string::npos) {
        ++formation_below;
        t_below = r.t[q];
      }
      if (w.find("is BPE again") != std::string::npos) {
        ++formation_again;
        t_again = r.t[q];
      }
    }
  }
  int pe_edges = 0;
  for (bool f : pe) pe_edges += f ? 1 : 0;
  // Each PE edge warned once on the drop and once on the recovery; the formation too.
  EXPECT_EQ(below, pe_edges);
  EXPECT_EQ(again, pe_edges);
  EXPECT_EQ(formation_below, 1);
  EXPECT_EQ(formation_again, 1);
  // The drop comes within a window after the stop, the recovery after the motion is back.
  EXPECT_GT(t_below, 5.0);
  EXPECT_LE(t_below, 5.0 + s.analysis.window + 0.5);
  EXPECT_GT(t_again, 10.0);
  // A window after the stop, every level is (numerically) zero: frozen bearings are not PE.
  for (std::size_t q = 0; q < r.t.size(); ++q) {
    if (r.t[q] < 5.0 + s.analysis.window + 0.5 || r.t[q] >= 10.0) continue;
    EXPECT_LT(r.bpe[q], 1e-9) << "t " << r.t[q];
    for (double x : r.levels[q]) EXPECT_LT(x, 1e-9) << "t " << r.t[q];
  }
}

TEST(OnlineExcitation, ExcitationCsvHasAColumnPerEdge) {
  const Scenario s = paper(4.0);
  ExcitationHealth health(s);
  health.evaluate(0.0);
  const std::string csv = health.csv();
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,bpe,level_1_2,level_2_3,level_3_4,level_1_4");
  EXPECT_EQ(csv.substr(csv.find('\n') + 1), "0,,,,,\n");  // nothing known yet
}

// A status's excitation is validated: only a vehicle's, of edges it owns (edges (1,2), (2,3),
// (3,4), (1,4): vehicle 2, 0-based 1, owns edge 1), ascending, d (d + 1) / 2 finite entries.
TEST(OnlineExcitation, StatusExcitationIsValidated) {
  const Scenario s = paper(4.0);
  Validator v(s, kMonitorId);
  std::uint64_t seq = 0;
  auto status = [&](std::int32_t sender, std::int32_t role) {
    StatusMsg m;
    m.header = {sender, 0, ++seq};
    m.role = role;
    m.state = kStateRunning;
    m.tick = 5;
    m.rejected_by_kind.assign(kRejectKinds, 0);
    m.excitation.push_back({1, 0.1, {0.5, 0, 0, 0.5, 0, 1}});
    return m;
  };
  EXPECT_EQ(v.check(status(1, kRoleAgent)).verdict, Verdict::kAccept);
  EXPECT_EQ(v.check(status(kWorldId, kRoleWorld)).kind, RejectKind::kWrongLength);
  StatusMsg m = status(2, kRoleAgent);  // vehicle 3 does not own edge 1
  EXPECT_EQ(v.check(m).kind, RejectKind::kBadIndex);
  m = status(1, kRoleAgent);
  m.excitation.push_back(m.excitation.front());  // repeated
  EXPECT_EQ(v.check(m).kind, RejectKind::kBadIndex);
  m = status(1, kRoleAgent);
  m.excitation.front().edge = 99;
  EXPECT_EQ(v.check(m).kind, RejectKind::kBadIndex);
  m = status(1, kRoleAgent);
  m.excitation.front().mean_pi.pop_back();
  EXPECT_EQ(v.check(m).kind, RejectKind::kWrongLength);
  m = status(1, kRoleAgent);
  m.excitation.front().level = std::nan("");
  EXPECT_EQ(v.check(m).kind, RejectKind::kNonFinite);
  m = status(1, kRoleAgent);
  m.excitation.front().mean_pi[2] = INFINITY;
  EXPECT_EQ(v.check(m).kind, RejectKind::kNonFinite);
}

}  // namespace
}  // namespace bpe

// bpe-bench-fidelity: the measurement behind the latency and fidelity targets (docs/math.md,
// "Late neighbour data", and docs/benchmarks.md). In process, noise off, RMS of err_p over the
// last 2 s of a 10 s run:
//  1. neighbour / sensing latency at 100 Hz, each delay_compensation mode, as a ratio to the same
//     scenario without extra latency (paper-decentralized and paper-closed-loop);
//  2. the sampled model against the continuous one at 20, 50 and 1000 Hz on the three sec:sim
//     scenarios (ratio sampled / continuous);
//  3. `oracle`: where the error under neighbour latency comes from (docs/math.md, "Late
//     neighbour data"): the receivers given their neighbours' final estimates (from a parallel
//     run without latency on the same truth), delayed, against the run's own first estimates,
//     and how far the neighbours' next estimates are from two predictions over the delay.
// Usage: bpe-bench-fidelity [latency|rates|all|oracle]   (default all)

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/world_node.hpp"
#include "bpe/scenario/scenario.hpp"

namespace {

bpe::Scenario shipped(const std::string& name) {
  return bpe::load_scenario(std::string(BPE_BENCH_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

double rms_err_p(bpe::Scenario s) {
  s.noise_on = false;
  s.duration = 10.0;
  const bpe::SimResult r = bpe::simulate(s);
  double sum = 0.0;
  int count = 0;
  for (const bpe::Row& row : r.rows) {
    if (row.t >= 8.0 - 1e-9) {
      sum += row.err_p * row.err_p;
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sum / count) : NAN;
}

const char* mode_name(bpe::DelayCompensation m) {
  return m == bpe::DelayCompensation::kReplay    ? "replay"
         : m == bpe::DelayCompensation::kPredict ? "predict"
                                                 : "none";
}

void latency() {
  struct Case {
    const char* name;
    double nbr_latency, sensing_latency, jitter, loss;
    double target;
  };
  const Case cases[] = {{"neighbour 50 ms", 0.05, 0.0, 0.0, 0.0, 1.2},
                        {"neighbour 100 ms", 0.1, 0.0, 0.0, 0.0, 1.5},
                        {"100 ms on sensing and neighbour", 0.1, 0.1, 0.0, 0.0, 1.6},
                        {"the same + 20 ms jitter, 20% loss", 0.1, 0.1, 0.02, 0.2, 2.0}};
  std::printf("## latency at 100 Hz: RMS err_p [8, 10] s / the same without latency\n\n");
  std::printf(
      "| case | scenario | target | replay | predict | none |\n|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    for (const char* name : {"paper-decentralized", "paper-closed-loop"}) {
      bpe::Scenario s = shipped(name);
      s.rate_hz = 100.0;
      const double base = rms_err_p(s);
      std::printf("| %s | %s | %.2g |", c.name, name, c.target);
      for (const auto mode : {bpe::DelayCompensation::kReplay, bpe::DelayCompensation::kPredict,
                              bpe::DelayCompensation::kNone}) {
        bpe::Scenario x = s;
        x.delay_compensation = mode;
        x.network.neighbor.latency = c.nbr_latency;
        x.network.neighbor.jitter = c.jitter;
        x.network.neighbor.loss = c.loss;
        x.network.sensing.latency = c.sensing_latency;
        x.network.sensing.jitter = c.jitter;
        x.network.sensing.loss = c.loss;
        double base_mode = base;
        if (mode != bpe::DelayCompensation::kReplay) {
          bpe::Scenario b = s;
          b.delay_compensation = mode;
          base_mode = rms_err_p(b);
        }
        const double ratio = rms_err_p(x) / base_mode;
        std::printf(" %.3g%s |", ratio,
                    mode == bpe::DelayCompensation::kReplay && ratio > c.target ? " (missed)" : "");
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  std::printf("\n(each mode against its own run without latency; modes: %s, %s, %s)\n\n",
              mode_name(bpe::DelayCompensation::kReplay),
              mode_name(bpe::DelayCompensation::kPredict),
              mode_name(bpe::DelayCompensation::kNone));
}

void rates() {
  std::printf("## sampled / continuous: RMS err_p [8, 10] s\n\n");
  std::printf(
      "| scenario | rate | target | sampled | continuous | ratio |\n"
      "|---|---|---|---|---|---|\n");
  struct Rate {
    double hz;
    const char* target;
    double lo, hi;
  };
  const Rate rates[] = {{20.0, "<= 1.5 (closed loop), <= 2", 0.0, 2.0},
                        {50.0, "<= 1.25", 0.0, 1.25},
                        {1000.0, "0.97 .. 1.03", 0.97, 1.03}};
  for (const char* name : {"paper-centralized", "paper-decentralized", "paper-closed-loop"}) {
    for (const Rate& r : rates) {
      bpe::Scenario s = shipped(name);
      s.rate_hz = r.hz;
      s.time_model = bpe::TimeModel::kSampled;
      const double sampled = rms_err_p(s);
      s.time_model = bpe::TimeModel::kContinuous;
      const double continuous = rms_err_p(s);
      const double ratio = sampled / continuous;
      const double hi = r.hz == 20.0 && std::string(name) == "paper-closed-loop" ? 1.5 : r.hi;
      std::printf("| %s | %g Hz | %s | %.5g | %.5g | %.3f%s |\n", name, r.hz, r.target, sampled,
                  continuous, ratio, ratio < r.lo || ratio > hi ? " (missed)" : "");
      std::fflush(stdout);
    }
  }
  std::printf("\n");
}

// One case: scenario, rate, neighbour latency, sensing latency, jitter, loss (both links).
int one(char** a) {
  bpe::Scenario s = shipped(a[0]);
  s.rate_hz = std::stod(a[1]);
  const double base = rms_err_p(s);
  for (const auto mode : {bpe::DelayCompensation::kReplay, bpe::DelayCompensation::kPredict,
                          bpe::DelayCompensation::kNone}) {
    bpe::Scenario x = s;
    x.delay_compensation = mode;
    x.network.neighbor = {std::stod(a[2]), std::stod(a[4]), std::stod(a[5])};
    x.network.sensing = {std::stod(a[3]), std::stod(a[4]), std::stod(a[5])};
    bpe::Scenario b = s;
    b.delay_compensation = mode;
    std::printf("%s: rms %.5g, %.3gx of no latency (replay's no latency %.5g)\n", mode_name(mode),
                rms_err_p(x), rms_err_p(x) / rms_err_p(b), base);
  }
  return 0;
}

// ---- Oracle: the receivers of a run with latency get, instead of their neighbours' estimates
// from that run, the estimates of the same instants from a parallel run without latency (the
// same truth: its world integrates the same commands, its agents hold the same inputs), delayed
// by the link's latency. What the receivers reach then bounds what any revision of the
// neighbours' past estimates can give; the predictor that bridges the delay is what is left.
struct OracleResult {
  double rms_first_pass = 0.0;  ///< the run's own neighbour data (as simulate)
  double rms_final = 0.0;       ///< neighbour data from the parallel run without latency
  double pred_di = 0.0;         ///< RMS |p^_j(t_k) - DI prediction from t_k-L| (parallel run)
  double pred_cl = 0.0;         ///< the same with the neighbour's innovation held over L
  double err_nbr = 0.0;         ///< RMS |p^_j - p_j| of the parallel run (per agent)
};

double oracle_run(const bpe::Scenario& s_lat, bool final_data,
                  std::vector<std::vector<double>>* A0p, std::vector<std::vector<double>>* A0v,
                  std::vector<std::vector<double>>* A0u, std::vector<std::vector<double>>* truth) {
  bpe::Scenario s0 = s_lat;
  s0.network = bpe::NetworkSpec{};
  const int n = s_lat.n(), d = s_lat.d;
  const auto K = bpe::num_intervals(s_lat);
  bpe::WorldNode W(s_lat), W0(s0);
  std::vector<bpe::AgentNode> A, A0;
  for (int i = 0; i < n; ++i) {
    A.emplace_back(s_lat, i);
    A0.emplace_back(s0, i);
  }
  double sum = 0.0;
  int count = 0;
  std::vector<double> per(static_cast<std::size_t>(n), 0.0);  // per agent
  for (std::int64_t k = 0; k <= K; ++k) {
    const bpe::WorldOutput& w = W.begin_tick(k);
    for (const auto& m : w.sensing) A[m.agent].on_sensing(m);
    const bpe::TruthMsg truth_k = w.truth;
    const bpe::WorldOutput& w0 = W0.begin_tick(k);
    for (const auto& m : w0.sensing) A0[m.agent].on_sensing(m);
    std::vector<bpe::EstimateMsg> est(n), est0(n);
    std::vector<bpe::CommandMsg> cmd(n);
    for (int i = 0; i < n; ++i) {
      if (!A[i].ready(k))
        throw std::runtime_error("oracle: agent not ready: " + A[i].waiting_for(k));
      const bpe::AgentOutput& o = A[i].step(k);
      est[i] = o.estimate;
      cmd[i] = o.command;
    }
    for (int i = 0; i < n; ++i) {
      A0[i].hold_input(std::vector<double>(cmd[i].u.begin(), cmd[i].u.end()));
      if (!A0[i].ready(k)) throw std::runtime_error("oracle: shadow not ready");
      est0[i] = A0[i].step(k).estimate;
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        A[j].on_estimate(final_data ? est0[i] : est[i]);
        A0[j].on_estimate(est0[i]);
      }
    }
    if (A0p != nullptr) {
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < d; ++c) {
          (*A0p)[i].push_back(est0[i].p_hat[c]);
          (*A0v)[i].push_back(est0[i].v_hat[c]);
          (*A0u)[i].push_back(est0[i].u[c]);
          (*truth)[i].push_back(truth_k.p[d * i + c]);
        }
      }
    }
    if (static_cast<double>(k) / s_lat.rate_hz >= 8.0 - 1e-9) {
      double e2 = 0.0;
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < d; ++c) {
          const double e = est[i].p_hat[c] - truth_k.p[d * i + c];
          e2 += e * e;
        }
      }
      sum += e2;
      ++count;
      for (int i = 0; i < n; ++i) {
        for (int c = 0; c < d; ++c) per[i] += std::pow(est[i].p_hat[c] - truth_k.p[d * i + c], 2);
      }
    }
    for (int i = 0; i < n; ++i) {
      W.on_command(cmd[i]);
      W0.on_command(cmd[i]);
    }
    if (k < K) {
      W.end_tick(k);
      W0.end_tick(k);
    }
  }
  std::printf("  per agent, %s:", final_data ? "final estimates" : "first estimates");
  for (int i = 0; i < n; ++i) std::printf(" %.3g", std::sqrt(per[i] / count));
  std::printf("\n");
  return std::sqrt(sum / count);
}

OracleResult oracle_case(const bpe::Scenario& s_lat, int lag) {
  OracleResult r;
  r.rms_first_pass = oracle_run(s_lat, false, nullptr, nullptr, nullptr, nullptr);
  const int n = s_lat.n(), d = s_lat.d;
  std::vector<std::vector<double>> P(n), V(n), U(n), T(n);
  r.rms_final = oracle_run(s_lat, true, &P, &V, &U, &T);
  // Predictors of the parallel run's estimates over `lag` ticks, offline, from its stream: the
  // innovation e of tick k is (v^(k) - v^(k-1) - h u(k-1)) / (h kappa_o2)
  // (DistributedObserver::step).
  const double h = 1.0 / s_lat.rate_hz, k1 = s_lat.kappa_o1, k2 = s_lat.kappa_o2;
  const double tau = lag * h;
  double sd = 0.0, sc = 0.0, se = 0.0;
  int cnt = 0;
  const auto K = static_cast<int>(P[0].size() / d) - 1;
  for (int k = static_cast<int>(std::lround(8.0 / h)); k <= K; ++k) {
    const int s = k - lag;
    for (int i = 0; i < n; ++i) {
      for (int c = 0; c < d; ++c) {
        auto at = [&](const std::vector<std::vector<double>>& X, int tick) {
          return X[i][d * tick + c];
        };
        const double e = (at(V, s) - at(V, s - 1) - h * at(U, s - 1)) / (h * k2);
        const double di = at(P, s) + tau * at(V, s) + 0.5 * tau * tau * at(U, s);
        const double cl =
            at(P, s) + tau * (at(V, s) + k1 * e) + 0.5 * tau * tau * (at(U, s) + k2 * e);
        sd += std::pow(at(P, k) - di, 2);
        sc += std::pow(at(P, k) - cl, 2);
        se += std::pow(at(P, k) - at(T, k), 2);
      }
      ++cnt;
    }
  }
  r.pred_di = std::sqrt(sd / cnt);
  r.pred_cl = std::sqrt(sc / cnt);
  r.err_nbr = std::sqrt(se / cnt);
  return r;
}

void oracle() {
  std::printf("## oracle at 100 Hz, replay: RMS err_p [8, 10] s / the same without latency\n\n");
  std::printf(
      "| case | scenario | first pass (the run's own data) | final (no-latency run's data, "
      "delayed) | DI prediction miss / err per agent | innovation-held miss |\n"
      "|---|---|---|---|---|---|\n");
  struct Case {
    const char* name;
    double nbr, sens;
    int lag;
  };
  const Case cases[] = {{"neighbour 0 ms (check: 1.00)", 0.0, 0.0, 1},
                        {"neighbour 50 ms", 0.05, 0.0, 5},
                        {"neighbour 100 ms", 0.1, 0.0, 10},
                        {"100 ms on sensing and neighbour", 0.1, 0.1, 10}};
  for (const Case& c : cases) {
    for (const char* name : {"paper-decentralized", "paper-closed-loop"}) {
      bpe::Scenario s = shipped(name);
      s.rate_hz = 100.0;
      s.noise_on = false;
      s.duration = 10.0;
      const double base = rms_err_p(s);
      bpe::Scenario x = s;
      x.network.neighbor.latency = c.nbr;
      x.network.sensing.latency = c.sens;
      const OracleResult r = oracle_case(x, c.lag);
      std::printf("| %s | %s | %.3g | %.3g | %.3g / %.3g m | %.3g m |\n", c.name, name,
                  r.rms_first_pass / base, r.rms_final / base, r.pred_di, r.err_nbr, r.pred_cl);
      std::fflush(stdout);
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  if (what == "one" && argc == 8) return one(argv + 2);
  if (what == "oracle") {
    oracle();
    return 0;
  }
  if (what != "all" && what != "latency" && what != "rates") {
    std::fprintf(stderr,
                 "usage: bpe-bench-fidelity [latency|rates|all|oracle]\n"
                 "       bpe-bench-fidelity one SCENARIO RATE NBR_LATENCY SENSING_LATENCY JITTER "
                 "LOSS\n");
    return 2;
  }
  if (what == "all" || what == "latency") latency();
  if (what == "all" || what == "rates") rates();
  return 0;
}

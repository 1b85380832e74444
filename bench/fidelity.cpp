// bpe-bench-fidelity: the measurement behind the latency and fidelity targets (docs/math.md,
// "Late neighbour data", and docs/benchmarks.md). In process, noise off, RMS of err_p over the
// last 2 s of a 10 s run:
//  1. neighbour / sensing latency at 100 Hz, each delay_compensation mode, as a ratio to the same
//     scenario without extra latency (paper-decentralized and paper-closed-loop);
//  2. the sampled model against the continuous one at 20, 50 and 1000 Hz on the three sec:sim
//     scenarios (ratio sampled / continuous).
// Usage: bpe-bench-fidelity [latency|rates|all]   (default all)

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bpe/runtime/simulator.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  if (what == "one" && argc == 8) return one(argv + 2);
  if (what != "all" && what != "latency" && what != "rates") {
    std::fprintf(stderr,
                 "usage: bpe-bench-fidelity [latency|rates|all]\n"
                 "       bpe-bench-fidelity one SCENARIO RATE NBR_LATENCY SENSING_LATENCY JITTER "
                 "LOSS\n");
    return 2;
  }
  if (what == "all" || what == "latency") latency();
  if (what == "all" || what == "rates") rates();
  return 0;
}

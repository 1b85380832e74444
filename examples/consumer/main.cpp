// bpe-consumer: a program outside the bpe tree that uses the installed library
// (find_package(bpe CONFIG REQUIRED), target bpe::core). On the graph of the paper's Section VI
// (4 agents, edges 12, 23, 34, 14, d = 3, agent 1 on its sinusoid, the others still) it
//   1. checks the Lemma 3 count: at least d(n-1) - (d-1)m = 1 PE edge is needed, the paper has 2;
//   2. measures the PE level of the bearing g12 and the BPE level of the formation;
//   3. runs the edge Riccati observer of edge (1, 2) from a zero estimate at 100 Hz for 10 s.
// Exit code 0 if the PE edges found are enough by Lemma 3 and the observer's error fell below 1%
// of its initial value, 1 otherwise.
#include <bpe/core/edge_observer.hpp>
#include <bpe/core/excitation.hpp>
#include <bpe/core/geometry.hpp>
#include <bpe/core/graph.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace {

constexpr double kR = 2.8284271247461903;  // 2 sqrt(2)
constexpr double kOmega = 2.0 * std::numbers::pi;

// Stacked positions (3n) at t: agent 1 moves on r + r/2 sin(2 pi t) along x and y.
bpe::Vec positions(double t) {
  bpe::Vec p(12);
  const double s = 0.5 * kR * std::sin(kOmega * t);
  p << kR + s, kR + s, 0, 0, kR, 0, 0, 0, 0, kR, 0, 0;
  return p;
}

// The input of agent 1 held over [t, t + h]: its mean acceleration there (the others are still).
Eigen::Vector3d mean_accel1(double t, double h) {
  const double a = 0.5 * kR * kOmega * (std::cos(kOmega * (t + h)) - std::cos(kOmega * t)) / h;
  return {a, a, 0.0};
}

}  // namespace

int main() {
  constexpr int d = 3, n = 4;
  const bpe::Graph g(n, {{0, 1}, {1, 2}, {2, 3}, {0, 3}});
  const int needed = bpe::lemma3_min_pe_edges(n, g.num_edges(), d);

  const double dt = 0.01, window = 1.0, duration = 10.0;
  const int steps = static_cast<int>(std::lround(duration / dt));
  std::vector<bpe::Vec> p_samples;
  for (int k = 0; k <= steps; ++k) p_samples.push_back(positions(k * dt));
  const std::vector<bool> pe = bpe::pe_edges(g, p_samples, d, dt, window, bpe::kDefaultPeThreshold);
  int num_pe = 0;
  for (bool b : pe) num_pe += b ? 1 : 0;
  std::vector<bpe::Vec> g12;
  for (const bpe::Vec& p : p_samples) g12.push_back(p.segment<3>(0) - p.segment<3>(3));
  const double pe12 = bpe::pe_level(g12, dt, window);
  const double mu = bpe::bpe_level(g, p_samples, d, dt, window);
  const bool ibr = bpe::is_infinitesimally_bearing_rigid(g, p_samples.front(), d);
  std::printf("graph: n = %d, m = %d, d = %d, IBR at t = 0: %s\n", n, g.num_edges(), d,
              ibr ? "yes" : "no");
  std::printf(
      "Lemma 3: at least %d PE edge(s); PE edges found: %d; pe_level(g12) = %.4g; "
      "bpe_level = %.4g\n",
      needed, num_pe, pe12, mu);

  // Edge (1, 2): pbar = p1 - p2, vbar = v1 - v2, from a zero estimate.
  bpe::EdgeObserver<3> obs(d, bpe::RiccatiGains{}, Eigen::Vector3d::Zero(),
                           Eigen::Vector3d::Zero());
  const auto truth = [](double t) -> Eigen::Vector3d {
    const bpe::Vec p = positions(t);
    return p.segment<3>(0) - p.segment<3>(3);
  };
  const double err0 = (obs.pbar() - truth(0.0)).norm();
  for (int k = 1; k <= steps; ++k) {
    const double t = k * dt;
    obs.predict(dt, mean_accel1(t - dt, dt));
    const Eigen::Vector3d pbar = truth(t);
    obs.correct(pbar.normalized(), dt);
  }
  const double err = (obs.pbar() - truth(duration)).norm();
  std::printf("edge observer (1, 2): |pbar^ - pbar| %.4g at t = 0, %.4g at t = %g s\n", err0, err,
              duration);
  const bool ok = num_pe >= needed && err < 0.01 * err0;
  std::printf("%s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

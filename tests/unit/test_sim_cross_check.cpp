// The simulator's continuous model (nodes' snapshots and derivatives assembled into one ODE,
// Dormand-Prince) against the independent dense stacked formulation of
// tests/support/dense_reference.hpp (eq:observer + riccati; eq:observer_ij + relativeM stacked
// with eq:dist_observer; and with eq:control and eq:n-systems in closed loop). Noise off.

#include <gtest/gtest.h>

#include "bpe/runtime/simulator.hpp"
#include "compare.hpp"
#include "dense_reference.hpp"
#include "test_runtime_support.hpp"

namespace bpe {
namespace {

constexpr double kHorizon = 3.0;
constexpr double kOutputRate = 10.0;  // compare every 0.1 s

test::DenseReferenceConfig reference_config(const Scenario& s) {
  using Mode = test::DenseReferenceConfig::Mode;
  test::DenseReferenceConfig cfg;
  cfg.mode = s.observer == ObserverKind::kCentralized ? Mode::kCentralizedObserver
             : s.motion == MotionKind::kControlled    ? Mode::kDecentralizedClosedLoop
                                                      : Mode::kDecentralizedObserver;
  cfg.graph = s.graph;
  cfg.d = s.d;
  cfg.leader = s.leader;
  cfg.centralized_gains = s.centralized_gains;
  cfg.edge_gains = s.edge_gains;
  cfg.kappa_o1 = s.kappa_o1;
  cfg.kappa_o2 = s.kappa_o2;
  cfg.controller = s.controller;
  cfg.pe_edge = s.pe_flags();
  std::vector<Trajectory> traj;
  const int n = s.n(), d = s.d, m = s.graph.num_edges();
  cfg.p0 = Vec(d * n);
  cfg.v0 = Vec(d * n);
  cfg.p_hat0 = Vec(d * n);
  cfg.v_hat0 = Vec(d * n);
  for (int i = 0; i < n; ++i) {
    traj.push_back(s.agents[i].trajectory);
    cfg.p0.segment(d * i, d) = s.agents[i].p0;
    cfg.v0.segment(d * i, d) = s.agents[i].v0;
    cfg.p_hat0.segment(d * i, d) = s.agents[i].p_hat0;
    cfg.v_hat0.segment(d * i, d) = s.agents[i].v_hat0;
  }
  cfg.motion = test::stack_trajectories(traj);
  cfg.pbar_hat0 = Vec::Zero(d * m);
  cfg.vbar_hat0 = Vec::Zero(d * m);
  for (int k = 0; k < m; ++k) {
    cfg.pbar_hat0.segment(d * k, d) = s.edges[k].pbar_hat0;
    cfg.vbar_hat0.segment(d * k, d) = s.edges[k].vbar_hat0;
  }
  return cfg;
}

class ContinuousModelMatchesDenseReference : public ::testing::TestWithParam<std::string> {};

TEST_P(ContinuousModelMatchesDenseReference, EstimatesAndTruthAgreeAtEveryOutput) {
  Scenario s = test::shipped_scenario(GetParam());
  s.time_model = TimeModel::kContinuous;
  s.noise_on = false;
  s.duration = kHorizon;
  s.rate_hz = kOutputRate;
  SimOptions opt;
  opt.keep_states = true;
  const SimResult sim = simulate(s, {}, opt);
  const auto dense = test::DenseReference(reference_config(s)).run(kHorizon, 1.0 / kOutputRate);
  ASSERT_EQ(sim.states.size(), dense.size());
  for (std::size_t k = 0; k < dense.size(); ++k) {
    ASSERT_NEAR(sim.states[k].t, dense[k].t, 1e-12);
    EXPECT_TRUE(test::CompareMatrices(sim.states[k].p, dense[k].p, test::kCrossCheckTolerance))
        << "truth p at t = " << dense[k].t;
    EXPECT_TRUE(test::CompareMatrices(sim.states[k].v, dense[k].v, test::kCrossCheckTolerance))
        << "truth v at t = " << dense[k].t;
    EXPECT_TRUE(
        test::CompareMatrices(sim.states[k].p_hat, dense[k].p_hat, test::kCrossCheckTolerance))
        << "p^ at t = " << dense[k].t;
    EXPECT_TRUE(
        test::CompareMatrices(sim.states[k].v_hat, dense[k].v_hat, test::kCrossCheckTolerance))
        << "v^ at t = " << dense[k].t;
  }
  // Not trivially equal: the estimates moved a long way from their initial values.
  EXPECT_GT((sim.states.back().p_hat - sim.states.front().p_hat).norm(), 1.0);
}

INSTANTIATE_TEST_SUITE_P(SecSim, ContinuousModelMatchesDenseReference,
                         ::testing::Values("paper-centralized", "paper-decentralized",
                                           "paper-closed-loop"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return test::test_name(info.param);
                         });

}  // namespace
}  // namespace bpe

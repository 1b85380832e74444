#pragma once
// The world: ground truth of every vehicle and the sensors. What runs in the bpe-world process,
// and once in the in-process simulator.
//
// Truth: controlled scenarios integrate the double integrators (eq:double integrator) exactly
// over [t_k, t_k+1) with each agent's CommandMsg(k) held; prescribed (observer-only) scenarios
// play the trajectories and ignore the commands' values. Sensing: every agent i gets the bearings
// g_ij = (p_j - p_i) / |p_j - p_i| to its neighbours sampled at t_k with the sec:sim noise
// (core noise.hpp, keyed by seed, tick and (i, j)); the leader also gets its position fix.
// Sensing latency and loss come from the NetworkEmulator; a SensingMsg is sent to every agent
// every tick, carrying the samples whose delivery tick is k (possibly measured earlier, possibly
// none).

#include <cstdint>
#include <functional>
#include <vector>

#include "bpe/core/types.hpp"
#include "bpe/runtime/messages.hpp"
#include "bpe/runtime/network_emulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// What the world publishes at the start of tick k.
struct WorldOutput {
  TruthMsg truth;                   ///< TruthMsg(k): p, v, p*, v* at t_k
  std::vector<SensingMsg> sensing;  ///< SensingMsg(i, k), i = 0..n-1
  ClockMsg clock;                   ///< ClockMsg(k), state kClockRunning
};

class WorldNode {
 public:
  /// Keeps a pointer to `scenario`, which must outlive it.
  explicit WorldNode(const Scenario& scenario, std::uint32_t incarnation = 0);

  /// Starts tick k (increasing; lockstep: 0, 1, 2, ...): the truth at t_k, the sensing due at
  /// tick k. Real time may skip ticks: the skipped intervals are integrated with the inputs held.
  /// The result lives in the node and is rebuilt by the next call (copy what must outlive it).
  const WorldOutput& begin_tick(std::int64_t k);
  /// Calls f(i) for every agent i in [0, n) and returns when all calls are done, in any order or
  /// concurrently (f(i) touches only agent i's entries).
  using ForEachAgent = std::function<void(int n, const std::function<void(int)>& f)>;
  /// begin_tick evaluates the prescribed trajectories and measures the bearings per agent with
  /// `each` (the in-process simulator's threads); the default is a plain loop. The results do
  /// not depend on it.
  void set_for_each_agent(ForEachAgent each) { each_ = std::move(each); }
  /// A command from an agent (validated; invalid ones are counted and dropped). One that comes
  /// after its interval was integrated (real time) replaces the older command that interval was
  /// integrated with, for up to the last 64 intervals: the state moves by the difference.
  void on_command(const CommandMsg& m);
  /// Commands so far that corrected an interval already integrated.
  std::uint64_t late_commands() const { return late_commands_; }
  /// Lockstep: CommandMsg(i, k) of every live agent in hand (an agent whose process the fault
  /// schedule has down at tick k is not waited for: its last command stays held).
  bool ready(std::int64_t k) const;
  /// Ends tick k: integrates [t_k, t_k+1) with the commands of tick k held (lockstep:
  /// BPE_DEMAND(ready(k))).
  void end_tick(std::int64_t k);
  /// Real time: integrates [t_k, t_k+1) with each agent's newest command (held if none arrived).
  void end_tick_realtime(std::int64_t k);
  /// The ClockMsg that tells every process the run is over (state kClockFinished).
  ClockMsg finish(std::int64_t k);

  /// An agent that is not live is not waited for (its last command stays held).
  void set_live(int agent, bool live);
  bool live(int agent) const;

  StatusMsg status(std::int32_t state) const;
  /// Validates another process's StatusMsg with the world's validator (counted in status()).
  CheckResult check(const StatusMsg& m) { return validator_.check(m); }
  std::uint64_t rejected() const { return validator_.rejected(); }
  /// The run's link model (base network and fault schedule).
  const NetworkEmulator& emulator() const { return emulator_; }

  // ---- Continuous model (in-process reference only).
  /// Controlled: (p, v) stacked, 2dn entries; prescribed: 0 (the truth is the trajectories).
  int state_size() const;
  void pack(Eigen::Ref<Vec> y_w) const;
  void unpack(const Eigen::Ref<const Vec>& y_w);
  /// True positions and velocities (dn each) at t from y_w.
  void truth_at(double t, const Eigen::Ref<const Vec>& y_w, Vec& p, Vec& v) const;
  /// Desired p*, v*, u* (dn each) at t (controlled: the desired trajectories; prescribed: the
  /// prescribed ones).
  void desired_at(double t, Vec& p_star, Vec& v_star, Vec& u_star) const;
  /// Instantaneous sensing of agent i at t from true positions p, no delay, no loss; the noise
  /// of sample interval `noise_tick` (held over the interval). tick field = noise_tick.
  SensingMsg sense_at(int agent, double t, const Vec& p, std::int64_t noise_tick) const;
  /// dy_w/dt given the agents' inputs u (dn).
  void derivative(const Eigen::Ref<const Vec>& y_w, const Vec& u, Eigen::Ref<Vec> dy_w) const;

  const Vec& p() const { return p_; }  ///< true positions at the current tick
  const Vec& v() const { return v_; }

 private:
  /// Bearing i -> j at tick k into b; false if undefined (the agents coincide).
  bool measure(int i, int j, std::int64_t k, BearingSample& b) const;
  void integrate_interval();  ///< [t_s, t_s+1) with u_ held, s = state_tick_

  const Scenario* scenario_;
  std::uint32_t incarnation_;
  int n_, d_;
  double h_;
  NetworkEmulator emulator_;
  Validator validator_;
  Vec p_, v_;
  std::vector<Vec> u_;                ///< newest command per agent
  std::vector<std::int64_t> u_tick_;  ///< tick of the newest command per agent (-1 none)
  std::vector<bool> live_;
  std::vector<std::vector<int>> neighbors_;  ///< per agent, ascending
  std::int64_t tick_ = -1;
  std::int64_t state_tick_ = 0;  ///< controlled: p_, v_ are the truth at t_{state_tick_}
  /// Sensing measured but not yet delivered: per agent, (delivery tick, sample).
  struct Pending {
    std::int64_t due = 0;
    BearingSample sample;
    bool defined = true;  ///< false: the agents coincide, no bearing (removed by begin_tick)
  };
  ForEachAgent each_;
  std::vector<std::size_t> fresh_;  ///< per agent: where this tick's pending samples start
  std::vector<std::vector<Pending>> pending_bearings_;
  std::vector<BearingSample> spare_bearings_;  ///< storage of delivered samples, for reuse
  /// Per agent, the command each of the last integrated intervals was integrated with (a late
  /// command replaces it, see on_command): a ring indexed by interval.
  struct Applied {
    std::int64_t interval, cmd_tick;  ///< interval -1: unused
    Vec u;
  };
  static constexpr std::size_t kAppliedDepth = 64;
  std::vector<std::vector<Applied>> applied_;
  std::uint64_t late_commands_ = 0;
  WorldOutput out_;  ///< begin_tick's result, rebuilt in place
  Vec p_star_, v_star_, u_star_;
  struct PendingFix {
    std::int64_t delivery, tick;
    Payload p;
  };
  std::vector<PendingFix> pending_fix_;
  std::uint64_t seq_truth_ = 0, seq_sensing_ = 0, seq_clock_ = 0;
  mutable std::uint64_t seq_status_ = 0;
};

}  // namespace bpe

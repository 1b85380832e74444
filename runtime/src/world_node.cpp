#include "bpe/runtime/world_node.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "bpe/core/noise.hpp"
#include "std_vec.hpp"

namespace bpe {

namespace {

using detail::assign;
using detail::to_payload;
using detail::to_std;

}  // namespace

WorldNode::WorldNode(const Scenario& scenario, std::uint32_t incarnation)
    : scenario_(&scenario),
      incarnation_(incarnation),
      n_(scenario.n()),
      d_(scenario.d),
      h_(1.0 / scenario.rate_hz),
      emulator_(scenario),
      validator_(scenario, kWorldId),
      p_(Vec::Zero(scenario.d * scenario.n())),
      v_(Vec::Zero(scenario.d * scenario.n())),
      u_(scenario.n(), Vec::Zero(scenario.d)),
      u_tick_(scenario.n(), -1),
      live_(scenario.n(), true),
      pending_bearings_(scenario.n()),
      applied_(scenario.n(),
               std::vector<Applied>(kAppliedDepth, Applied{-1, -1, Vec::Zero(scenario.d)})) {
  BPE_DEMAND(static_cast<int>(scenario.agents.size()) == n_);
  for (int i = 0; i < n_; ++i) neighbors_.push_back(scenario.graph.neighbors(i));
  for (int i = 0; i < n_; ++i) {
    p_.segment(d_ * i, d_) = scenario.agents[i].p0;
    v_.segment(d_ * i, d_) = scenario.agents[i].v0;
  }
}

bool WorldNode::measure(int i, int j, std::int64_t k, BearingSample& b) const {
  b.neighbor = j;
  b.tick = k;
  b.t = static_cast<double>(k) * h_;
  // g_ij = p_ij / |p_ij| (eq:eij), written straight into the sample's storage.
  b.g.resize(static_cast<std::size_t>(d_));
  Eigen::Map<Vec> g(b.g.data(), d_);
  g = p_.segment(d_ * j, d_) - p_.segment(d_ * i, d_);
  const double r = g.norm();
  if (!(r > 0.0)) return false;  // undefined bearing: no sample
  g /= r;
  const double sigma = scenario_->noise_on ? scenario_->noise_sigma : 0.0;
  if (sigma > 0.0) {
    const auto key = static_cast<std::uint64_t>(i * n_ + j);
    noisy_bearing(g, sigma, scenario_->seed, static_cast<std::uint64_t>(k), key, g);
  }
  return true;
}

const WorldOutput& WorldNode::begin_tick(std::int64_t k) {
  BPE_DEMAND(k > tick_);
  tick_ = k;
  if (scenario_->motion == MotionKind::kControlled) {
    while (state_tick_ < k) integrate_interval();  // real time: ticks skipped
  }
  const double t = static_cast<double>(k) * h_;
  auto for_each_agent = [&](const std::function<void(int)>& f) {
    if (each_) {
      each_(n_, f);
    } else {
      for (int i = 0; i < n_; ++i) f(i);
    }
  };
  const bool prescribed = scenario_->motion == MotionKind::kPrescribed;
  if (prescribed) {
    for_each_agent([&](int i) {
      scenario_->agents[i].trajectory.evaluate(t, 0, p_.segment(d_ * i, d_));
      scenario_->agents[i].trajectory.evaluate(t, 1, v_.segment(d_ * i, d_));
    });
  }
  // Every message is rebuilt in the storage of the previous tick's (no allocation once warm).
  WorldOutput& out = out_;
  if (prescribed) {  // the desired motion is the prescribed one: the same numbers
    p_star_ = p_;
    v_star_ = v_;
  } else {
    desired_at(t, p_star_, v_star_, u_star_);
  }
  out.truth.header = {kWorldId, incarnation_, seq_truth_++};
  out.truth.tick = k;
  out.truth.t = t;
  assign(out.truth.p, p_);
  assign(out.truth.v, v_);
  assign(out.truth.p_star, p_star_);
  assign(out.truth.v_star, v_star_);

  // Sample every sensor at t_k; the emulator decides when (and whether) each sample arrives
  // (in order: its burst-loss chains advance per call), then the bearings are measured per agent.
  fresh_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    fresh_[i] = pending_bearings_[i].size();
    for (int j : neighbors_[i]) {
      const LinkDecision dec = emulator_.sensing(i, j, k);
      if (dec.dropped) continue;
      Pending& e = pending_bearings_[i].emplace_back();
      if (!spare_bearings_.empty()) {
        e.sample = std::move(spare_bearings_.back());
        spare_bearings_.pop_back();
      }
      e.due = dec.delivery_tick;
      e.sample.neighbor = j;
    }
  }
  for_each_agent([&](int i) {
    auto& pend = pending_bearings_[i];
    for (std::size_t q = fresh_[i]; q < pend.size(); ++q) {
      pend[q].defined = measure(i, pend[q].sample.neighbor, k, pend[q].sample);
    }
  });
  for (int i = 0; i < n_; ++i) {
    auto& pend = pending_bearings_[i];
    for (std::size_t q = fresh_[i]; q < pend.size();) {
      if (pend[q].defined) {
        ++q;
        continue;
      }
      spare_bearings_.push_back(std::move(pend[q].sample));
      pend.erase(pend.begin() + static_cast<std::ptrdiff_t>(q));
    }
  }
  {
    const int l = scenario_->leader;
    const LinkDecision dec = emulator_.sensing(l, l, k);
    if (!dec.dropped) {
      PendingFix& f = pending_fix_.emplace_back();
      f.delivery = dec.delivery_tick;
      f.tick = k;
      assign(f.p, p_.segment(d_ * l, d_));
    }
  }

  out.sensing.resize(n_);
  for (int i = 0; i < n_; ++i) {
    SensingMsg& m = out.sensing[i];
    m.header = {kWorldId, incarnation_, seq_sensing_++};
    m.agent = i;
    m.tick = k;
    m.t = t;
    m.has_fix = false;
    m.fix_tick = 0;
    m.fix_p.clear();
    auto& pend = pending_bearings_[i];
    // Pending samples are in measurement order; keep that order (then by neighbour). Copying
    // into the message's own samples reuses their storage.
    std::size_t used = 0;
    for (Pending& e : pend) {
      if (e.due > k) continue;
      if (m.bearings.size() <= used) m.bearings.emplace_back();
      m.bearings[used++] = e.sample;
    }
    m.bearings.resize(used);
    std::size_t kept = 0;
    for (std::size_t q = 0; q < pend.size(); ++q) {
      if (pend[q].due <= k) {
        spare_bearings_.push_back(std::move(pend[q].sample));
      } else {
        if (kept != q) std::swap(pend[kept], pend[q]);
        ++kept;
      }
    }
    pend.resize(kept);
    if (i == scenario_->leader) {
      for (const PendingFix& f : pending_fix_) {
        if (f.delivery <= k && (!m.has_fix || f.tick > m.fix_tick)) {
          m.has_fix = true;
          m.fix_tick = f.tick;
          m.fix_p = f.p;
        }
      }
      std::erase_if(pending_fix_, [&](const PendingFix& f) { return f.delivery <= k; });
    }
  }
  out.clock.header = {kWorldId, incarnation_, seq_clock_++};
  out.clock.tick = k;
  out.clock.t = t;
  out.clock.state = kClockRunning;
  return out;
}

void WorldNode::on_command(const CommandMsg& m) {
  if (validator_.check(m).verdict != Verdict::kAccept) return;
  const int i = m.agent;
  const Eigen::Map<const Vec> u(m.u.data(), d_);
  // A command that came after its interval was integrated (real time: a repaired or late
  // sample): the vehicle applied it on board all the same, so the intervals integrated with an
  // older command get this one, and the state is moved by what it changes from there to now
  // (the agents' dynamics are independent double integrators). In lockstep every command comes
  // before its interval is integrated (m.tick == state_tick_): nothing to look at.
  if (m.tick < state_tick_) {
    for (Applied& a : applied_[i]) {
      if (a.interval < 0 || a.interval < m.tick || a.cmd_tick >= m.tick) continue;
      const Vec du = u - a.u;
      const double after = static_cast<double>(state_tick_ - (a.interval + 1)) * h_;
      p_.segment(d_ * i, d_) += (0.5 * h_ * h_ + h_ * after) * du;
      v_.segment(d_ * i, d_) += h_ * du;
      a.u = u;
      a.cmd_tick = m.tick;
      ++late_commands_;
    }
  }
  if (m.tick < u_tick_[i]) return;
  u_tick_[i] = m.tick;
  u_[i] = u;
}

bool WorldNode::ready(std::int64_t k) const {
  for (int i = 0; i < n_; ++i) {
    // A vehicle whose process is down (crash, pause) sends nothing: its last command is held.
    if (live_[i] && u_tick_[i] < k && !emulator_.down(i, k)) return false;
  }
  return true;
}

void WorldNode::end_tick(std::int64_t k) {
  BPE_DEMAND(k == tick_ && ready(k));
  end_tick_realtime(k);
}

void WorldNode::end_tick_realtime(std::int64_t k) {
  BPE_DEMAND(k == tick_);
  if (scenario_->motion != MotionKind::kControlled) return;  // prescribed: played at begin_tick
  if (state_tick_ == k) integrate_interval();
}

void WorldNode::integrate_interval() {
  // eq:double integrator, exact over [t_s, t_s+1) with u held (zero-order hold).
  for (int i = 0; i < n_; ++i) {
    p_.segment(d_ * i, d_) += h_ * v_.segment(d_ * i, d_) + 0.5 * h_ * h_ * u_[i];
    v_.segment(d_ * i, d_) += h_ * u_[i];
    Applied& a = applied_[i][static_cast<std::size_t>(state_tick_) % kAppliedDepth];
    a.interval = state_tick_;
    a.cmd_tick = u_tick_[i];
    a.u = u_[i];  // same size: no allocation
  }
  ++state_tick_;
}

ClockMsg WorldNode::finish(std::int64_t k) {
  ClockMsg c;
  c.header = {kWorldId, incarnation_, seq_clock_++};
  c.tick = k;
  c.t = static_cast<double>(k) * h_;
  c.state = kClockFinished;
  return c;
}

void WorldNode::set_live(int agent, bool live) {
  BPE_DEMAND(agent >= 0 && agent < n_);
  live_[agent] = live;
}

bool WorldNode::live(int agent) const {
  BPE_DEMAND(agent >= 0 && agent < n_);
  return live_[agent];
}

StatusMsg WorldNode::status(std::int32_t state) const {
  StatusMsg s;
  s.header = {kWorldId, incarnation_, seq_status_++};
  s.role = kRoleWorld;
  s.state = state;
  s.tick = tick_;
  s.rejected = validator_.rejected();
  s.rejected_by_kind.assign(validator_.by_kind().begin(), validator_.by_kind().end());
  return s;
}

int WorldNode::state_size() const {
  return scenario_->motion == MotionKind::kControlled ? 2 * d_ * n_ : 0;
}

void WorldNode::pack(Eigen::Ref<Vec> y_w) const {
  if (state_size() == 0) return;
  y_w.head(d_ * n_) = p_;
  y_w.tail(d_ * n_) = v_;
}

void WorldNode::unpack(const Eigen::Ref<const Vec>& y_w) {
  if (state_size() == 0) return;
  p_ = y_w.head(d_ * n_);
  v_ = y_w.tail(d_ * n_);
}

void WorldNode::truth_at(double t, const Eigen::Ref<const Vec>& y_w, Vec& p, Vec& v) const {
  if (scenario_->motion == MotionKind::kControlled) {
    p = y_w.head(d_ * n_);
    v = y_w.tail(d_ * n_);
    return;
  }
  p.resize(d_ * n_);
  v.resize(d_ * n_);
  for (int i = 0; i < n_; ++i) {
    p.segment(d_ * i, d_) = scenario_->agents[i].trajectory.position(t);
    v.segment(d_ * i, d_) = scenario_->agents[i].trajectory.velocity(t);
  }
}

void WorldNode::desired_at(double t, Vec& p_star, Vec& v_star, Vec& u_star) const {
  p_star.resize(d_ * n_);
  v_star.resize(d_ * n_);
  u_star.resize(d_ * n_);
  for (int i = 0; i < n_; ++i) {
    const Trajectory& tr = scenario_->agents[i].trajectory;
    tr.evaluate(t, 0, p_star.segment(d_ * i, d_));
    tr.evaluate(t, 1, v_star.segment(d_ * i, d_));
    tr.evaluate(t, 2, u_star.segment(d_ * i, d_));
  }
}

SensingMsg WorldNode::sense_at(int agent, double t, const Vec& p, std::int64_t noise_tick) const {
  SensingMsg m;
  m.header = {kWorldId, incarnation_, 0};
  m.agent = agent;
  m.tick = noise_tick;
  m.t = t;
  const double sigma = scenario_->noise_on ? scenario_->noise_sigma : 0.0;
  for (int j : neighbors_[agent]) {
    const Vec pij = p.segment(d_ * j, d_) - p.segment(d_ * agent, d_);
    const double r = pij.norm();
    if (!(r > 0.0)) {
      throw std::runtime_error("agents " + std::to_string(agent + 1) + " and " +
                               std::to_string(j + 1) + " coincide at t = " + std::to_string(t) +
                               ": bearing undefined");
    }
    BearingSample b;
    b.neighbor = j;
    b.tick = noise_tick;
    b.t = t;
    b.g = to_payload(noisy_bearing(pij / r, sigma, scenario_->seed,
                                   static_cast<std::uint64_t>(noise_tick),
                                   static_cast<std::uint64_t>(agent * n_ + j)));
    m.bearings.push_back(std::move(b));
  }
  if (agent == scenario_->leader) {
    m.has_fix = true;
    m.fix_tick = noise_tick;
    m.fix_p = to_payload(p.segment(d_ * agent, d_));
  }
  return m;
}

void WorldNode::derivative(const Eigen::Ref<const Vec>& y_w, const Vec& u,
                           Eigen::Ref<Vec> dy_w) const {
  if (state_size() == 0) return;
  dy_w.head(d_ * n_) = y_w.tail(d_ * n_);  // p' = v
  dy_w.tail(d_ * n_) = u;                  // v' = u
}

}  // namespace bpe

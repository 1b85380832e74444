// Fuzz harness: mutated samples of every topic (bit flips, extreme values, NaN/inf, huge and
// negative ticks, seq and incarnation games, oversize and empty sequences, unknown ids) through
// what a received sample meets in a process: the conversion of the DDS bus (Wire -> the IDL's C
// struct -> the bound check `fits` -> from_wire), the boundary validator (validation.hpp,
// boundary mode, as DdsBus runs it) and the nodes (agents, world, central estimator; the
// monitor's validator). A genuine lockstep run in process provides the valid samples; a second
// set of "victim" nodes gets the genuine samples and the mutated ones and steps in real-time
// mode (whatever arrived: nothing to wait for, so no hang). 1e5 mutated samples per topic.
// Asserted: no crash (and no sanitizer report in the asan pass), every output of the victims
// finite, the validators' tables fixed in size, and the resident memory bounded.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bpe/dds/convert.hpp"
#include "bpe/runtime/agent_node.hpp"
#include "bpe/runtime/central_estimator.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/runtime/validation.hpp"
#include "bpe/runtime/world_node.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {
namespace {

constexpr int kPerTopic = 100000;
constexpr std::int64_t kTicks = 200;  // of the genuine run; the mutations spread over them

std::string source_dir() {
  const char* dir = std::getenv("BPE_SOURCE_DIR");
  return dir != nullptr ? dir : BPE_SOURCE_DIR_DEFAULT;
}

/// Resident memory in kB (/proc/self/statm), 0 if unknown.
long rss_kb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(f >> pages >> resident)) return 0;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed, std::int64_t K) : rng_(seed), K_(K) {}

  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  bool coin(double p = 0.5) { return std::bernoulli_distribution(p)(rng_); }

  double value(double x) {
    switch (pick(9)) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return coin() ? std::numeric_limits<double>::infinity()
                      : -std::numeric_limits<double>::infinity();
      case 2:
        return coin() ? 1e300 : -1e300;
      case 3:
        return std::numeric_limits<double>::denorm_min();
      case 4:
        return 0.0;
      case 5:
        return x * 1e7;
      case 6:
        return -x;
      default: {  // one bit flipped
        auto bits = std::bit_cast<std::uint64_t>(x);
        bits ^= std::uint64_t{1} << pick(64);
        return std::bit_cast<double>(bits);
      }
    }
  }
  void vec(std::vector<double>& v) {
    switch (pick(6)) {
      case 0:
        v.clear();
        return;
      case 1:
        v.resize(v.size() + 1 + static_cast<std::size_t>(pick(3)), 1.0);
        return;
      case 2:
        v.resize(v.empty() ? 0 : v.size() - 1);
        return;
      case 3:
        v.assign(static_cast<std::size_t>(800 + pick(200)), 0.5);  // past every IDL bound
        return;
      default:
        if (!v.empty()) {
          double& x = v[static_cast<std::size_t>(pick(static_cast<int>(v.size())))];
          x = value(x);
        }
    }
  }
  // A d-entry payload holds at most 3 entries: sequences past the IDL bound are made on the
  // wire (DdsPayload.WireSequencesPastTheBoundAreRefused).
  void vec(Payload& v) {
    switch (pick(5)) {
      case 0:
        v.clear();
        return;
      case 1:
        v.resize(std::min(v.size() + 1 + static_cast<std::size_t>(pick(3)), Payload::capacity()),
                 1.0);
        return;
      case 2:
        v.resize(v.empty() ? 0 : v.size() - 1);
        return;
      default:
        if (!v.empty()) {
          double& x = v[static_cast<std::size_t>(pick(static_cast<int>(v.size())))];
          x = value(x);
        }
    }
  }
  std::int64_t tick(std::int64_t k) {
    switch (pick(8)) {
      case 0:
        return std::numeric_limits<std::int64_t>::max();
      case 1:
        return std::numeric_limits<std::int64_t>::min();
      case 2:
        return -1 - pick(1000);
      case 3:
        return K_ + 1;
      case 4:  // k may be any earlier mutation: wrap around as the bits would
        return std::bit_cast<std::int64_t>(std::bit_cast<std::uint64_t>(k) + 1 +
                                           static_cast<std::uint64_t>(pick(200)));
      case 5:
        return std::bit_cast<std::int64_t>(std::bit_cast<std::uint64_t>(k) - 1 -
                                           static_cast<std::uint64_t>(pick(200)));
      case 6:
        return std::bit_cast<std::int64_t>(std::bit_cast<std::uint64_t>(k) ^
                                           (std::uint64_t{1} << pick(64)));
      default:
        return K_ / 2;
    }
  }
  std::int32_t id(std::int32_t) {
    switch (pick(7)) {
      case 0:
        return -1 - pick(100);
      case 1:
        return 4 + pick(1000);  // unknown agents
      case 2:
        return static_cast<std::int32_t>(rng_());
      case 3:
        return kWorldId + pick(5);
      case 4:
        return std::numeric_limits<std::int32_t>::max();
      default:
        return pick(4);  // another (real) agent
    }
  }
  void header(Header& h) {
    switch (pick(9)) {
      case 0:
        h.sender = id(h.sender);
        return;
      case 1:
        h.incarnation = static_cast<std::uint32_t>(rng_());  // a fresh incarnation
        return;
      case 2:
        h.incarnation ^= 1U;  // alternating
        return;
      case 3:
        h.seq = std::uint64_t{1} << 62;
        return;
      case 4:
        h.seq = std::numeric_limits<std::uint64_t>::max();
        return;
      case 5:
        h.seq += 1 + static_cast<std::uint64_t>(pick(5000));
        return;
      case 6:
        h.seq = h.seq > 0 ? h.seq - 1 - static_cast<std::uint64_t>(pick(5)) : 0;  // replay
        return;
      default:
        return;  // the genuine header: a duplicate
    }
  }
  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
  std::int64_t K_;
};

template <class V>
bool finite(const V& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

/// One mutation of each message type, 1 to 3 changes.
void mutate(Mutator& f, SensingMsg& m) {
  for (int c = 0, n = 1 + f.pick(3); c < n; ++c) {
    switch (f.pick(9)) {
      case 0:
        f.header(m.header);
        break;
      case 1:
        m.tick = f.tick(m.tick);
        break;
      case 2:
        m.t = f.value(m.t);
        break;
      case 3:
        m.agent = f.id(m.agent);
        break;
      case 4:
        if (f.coin()) {
          m.bearings.clear();
        } else {
          m.bearings.resize(300 + static_cast<std::size_t>(f.pick(100)));  // oversize
        }
        break;
      case 5:
        m.has_fix = !m.has_fix;
        f.vec(m.fix_p);
        m.fix_tick = f.tick(m.fix_tick);
        break;
      default:
        if (!m.bearings.empty()) {
          BearingSample& b =
              m.bearings[static_cast<std::size_t>(f.pick(static_cast<int>(m.bearings.size())))];
          switch (f.pick(4)) {
            case 0:
              b.neighbor = f.id(b.neighbor);
              break;
            case 1:
              b.tick = f.tick(b.tick);
              break;
            case 2:
              b.t = f.value(b.t);
              break;
            default:
              f.vec(b.g);
          }
        }
    }
  }
}

// The real-time timing an estimate reports (EstimateMsg::heard, ran_at): lists past the IDL
// bound, unknown or repeated senders, unordered entries, absurd ticks and clocks.
void mutate_heard(Mutator& f, EstimateMsg& m) {
  switch (f.pick(6)) {
    case 0:
      m.heard.assign(static_cast<std::size_t>(259 + f.pick(300)), {0, 0});  // past kMaxLinks
      break;
    case 1:
      m.heard.clear();
      for (int q = 0, n = 1 + f.pick(6); q < n; ++q) m.heard.push_back({f.id(q), f.tick(m.tick)});
      break;
    case 2:
      m.heard = {{1, m.tick}, {0, m.tick}};  // not ascending
      break;
    case 3:
      m.ran_at = f.value(m.ran_at);
      break;
    default:
      if (m.heard.empty()) {
        // (m.tick may be a mutated extreme: no overflow in the harness itself)
        const std::int64_t before =
            m.tick > std::numeric_limits<std::int64_t>::min() ? m.tick - 1 : m.tick;
        m.heard = {{0, before}, {kWorldId, m.tick}};
      }
      {
        Heard& h = m.heard[static_cast<std::size_t>(f.pick(static_cast<int>(m.heard.size())))];
        if (f.coin()) {
          h.sender = f.id(h.sender);
        } else {
          h.tick = f.tick(h.tick);
        }
      }
  }
}

void mutate(Mutator& f, EstimateMsg& m) {
  for (int c = 0, n = 1 + f.pick(3); c < n; ++c) {
    switch (f.pick(10)) {
      case 8:
        mutate_heard(f, m);
        break;
      case 0:
      case 1:
        f.header(m.header);
        break;
      case 2:
        m.tick = f.tick(m.tick);
        break;
      case 3:
        m.t = f.value(m.t);
        break;
      case 4:
        m.agent = f.id(m.agent);
        break;
      case 5:
        f.vec(f.coin() ? m.p_hat : (f.coin() ? m.v_hat : m.u));
        break;
      case 6:
        if (f.coin()) {
          m.edges.clear();
        } else {
          m.edges.resize(260 + static_cast<std::size_t>(f.pick(100)), {0, {0, 0, 0}, {0, 0, 0}});
        }
        break;
      default:
        if (!m.edges.empty()) {
          EdgeEstimate& e =
              m.edges[static_cast<std::size_t>(f.pick(static_cast<int>(m.edges.size())))];
          if (f.coin()) {
            e.edge = f.id(e.edge);
          } else {
            f.vec(f.coin() ? e.pbar : e.vbar);
          }
        } else {
          f.vec(m.p_hat);
        }
    }
  }
}

void mutate(Mutator& f, CommandMsg& m) {
  for (int c = 0, n = 1 + f.pick(3); c < n; ++c) {
    switch (f.pick(4)) {
      case 0:
        f.header(m.header);
        break;
      case 1:
        m.tick = f.tick(m.tick);
        break;
      case 2:
        m.agent = f.id(m.agent);
        break;
      default:
        f.vec(m.u);
    }
  }
}

void mutate(Mutator& f, TruthMsg& m) {
  for (int c = 0, n = 1 + f.pick(3); c < n; ++c) {
    switch (f.pick(5)) {
      case 0:
        f.header(m.header);
        break;
      case 1:
        m.tick = f.tick(m.tick);
        break;
      case 2:
        m.t = f.value(m.t);
        break;
      default:
        f.vec(f.coin() ? m.p : (f.coin() ? m.v : (f.coin() ? m.p_star : m.v_star)));
    }
  }
}

void mutate(Mutator& f, ClockMsg& m) {
  for (int c = 0, n = 1 + f.pick(3); c < n; ++c) {
    switch (f.pick(5)) {
      case 0:
        f.header(m.header);
        break;
      case 1:
        m.tick = f.tick(m.tick);
        break;
      case 2:
        m.t = f.value(m.t);
        break;
      case 3:
        m.state = f.coin() ? kClockFinished : static_cast<std::int32_t>(f.rng()());
        break;
      default:  // a forged finish, consistent with itself
        m.state = kClockFinished;
        m.tick = f.tick(m.tick);
        m.t = static_cast<double>(m.tick) * 0.01;
    }
  }
}

void mutate(Mutator& f, StatusMsg& m) {
  for (int c = 0, n = 1 + f.pick(3); c < n; ++c) {
    switch (f.pick(8)) {
      case 0:
      case 1:
        f.header(m.header);
        break;
      case 2:
        m.role = f.id(m.role);
        break;
      case 3:
        m.state = f.id(m.state);
        break;
      case 4:
        m.tick = f.tick(m.tick);
        break;
      case 5:
        m.rejected_by_kind.resize(static_cast<std::size_t>(f.pick(40)));
        break;
      case 6:
        m.links.resize(static_cast<std::size_t>(f.pick(300)));  // past kMaxLinks sometimes
        break;
      default:
        if (!m.links.empty()) {
          LinkStats& l =
              m.links[static_cast<std::size_t>(f.pick(static_cast<int>(m.links.size())))];
          l.sender = f.id(l.sender);
          l.latency_p99 = f.value(l.latency_p99);
          l.windows.resize(static_cast<std::size_t>(f.pick(80)));
        }
    }
  }
}

/// The receive path of DdsBus with a scenario, without the participant: the C struct of the IDL
/// (what Cyclone hands over), the bound check, the conversion back and the boundary validator.
class Boundary {
 public:
  Boundary(const Scenario& s) : v_(s, kAnyReceiver) { v_.set_boundary(0); }
  template <class Msg>
  std::optional<Msg> admit(const Msg& sent) {
    const dds::Wire<Msg> wire(sent);
    if (!dds::fits(*wire.sample())) {
      v_.refuse(RejectKind::kWrongLength, sent.header.sender);
      ++oversize_;
      return std::nullopt;
    }
    Msg m;
    dds::from_wire(*wire.sample(), m);
    if (v_.check(m).verdict != Verdict::kAccept) return std::nullopt;
    return m;
  }
  Validator& validator() { return v_; }
  std::uint64_t oversize() const { return oversize_; }

 private:
  Validator v_;
  std::uint64_t oversize_ = 0;
};

void expect_finite(const AgentOutput& o, std::int64_t k) {
  ASSERT_TRUE(finite(o.estimate.p_hat) && finite(o.estimate.v_hat) && finite(o.command.u))
      << "agent " << o.estimate.agent << " tick " << k;
  for (const EdgeEstimate& e : o.estimate.edges) {
    ASSERT_TRUE(finite(e.pbar) && finite(e.vbar)) << "tick " << k;
  }
}

void fuzz_run(const std::string& name) {
  const Scenario s = load_scenario(source_dir() + "/scenarios/" + name + ".yaml");
  const int n = s.n();
  const bool centralized = s.observer == ObserverKind::kCentralized;
  const std::int64_t K = kTicks;
  const double h = 1.0 / s.rate_hz;
  // The genuine run (lockstep, in process) and the victims.
  WorldNode world(s, 11);
  WorldNode victim_world(s, 11);
  std::vector<AgentNode> agents, victims;
  for (int i = 0; i < n; ++i) {
    agents.emplace_back(s, i, 100 + static_cast<std::uint32_t>(i));
    victims.emplace_back(s, i, 100 + static_cast<std::uint32_t>(i));
  }
  std::unique_ptr<CentralEstimator> est, victim_est;
  if (centralized) {
    est = std::make_unique<CentralEstimator>(s, 77);
    victim_est = std::make_unique<CentralEstimator>(s, 77);
  }
  // One boundary per receiving process: the agents', the world's, the monitor's.
  std::vector<std::unique_ptr<Boundary>> agent_b;
  for (int i = 0; i < n; ++i) agent_b.push_back(std::make_unique<Boundary>(s));
  Boundary world_b(s), monitor_b(s);
  Validator monitor(s, kMonitorId);
  const std::size_t table = world_b.validator().table_size();

  Mutator f(0xb0e5 + static_cast<std::uint64_t>(n), static_cast<std::int64_t>(num_intervals(s)));
  const int per_tick = static_cast<int>((kPerTopic + K - 1) / K);
  std::array<int, 6> fed{};
  long rss_start = 0;
  std::vector<AgentOutput> last(static_cast<std::size_t>(n));
  std::vector<EstimateMsg> last_central;

  auto to_agents_sensing = [&](const SensingMsg& m) {
    for (int i = 0; i < n; ++i) {
      for (int b = 0; b < (centralized && i == s.leader ? 2 : 1); ++b) {
        // The leader's process hosts the estimator in centralized runs: it reads all sensing.
        if (auto a = agent_b[static_cast<std::size_t>(i)]->admit(m)) {
          if (b == 0) victims[static_cast<std::size_t>(i)].on_sensing(*a);
          if (b == 1) victim_est->on_sensing(*a);
        }
      }
    }
  };
  auto to_agents_estimate = [&](const EstimateMsg& m) {
    for (int i = 0; i < n; ++i) {
      if (auto a = agent_b[static_cast<std::size_t>(i)]->admit(m)) {
        victims[static_cast<std::size_t>(i)].on_estimate(*a);
        if (centralized && i == s.leader) victim_est->on_estimate(*a);
      }
    }
    if (auto a = monitor_b.admit(m)) monitor.check(*a);
  };
  auto to_world_command = [&](const CommandMsg& m) {
    if (auto a = world_b.admit(m)) victim_world.on_command(*a);
    if (auto a = monitor_b.admit(m)) monitor.check(*a);
  };
  auto to_monitor = [&](const auto& m) {
    if (auto a = monitor_b.admit(m)) monitor.check(*a);
    if (auto a = agent_b[0]->admit(m)) monitor.check(*a);
  };
  auto to_status = [&](const StatusMsg& m) {
    if (auto a = world_b.admit(m)) victim_world.check(*a);
    to_monitor(m);
  };

  for (std::int64_t k = 0; k <= K; ++k) {
    if (k == K / 10) rss_start = rss_kb();          // after the first allocations of every table
    const double now = static_cast<double>(k) * h;  // the receivers' wall clock
    for (auto& b : agent_b) b->validator().set_now(now);
    world_b.validator().set_now(now);
    monitor_b.validator().set_now(now);
    const WorldOutput w = world.begin_tick(k);
    const WorldOutput vw = victim_world.begin_tick(k);  // the victim world's own view
    world_b.validator().advance(k);                     // what the victim world publishes
    for (int i = 0; i < n; ++i) {
      agents[static_cast<std::size_t>(i)].on_sensing(w.sensing[static_cast<std::size_t>(i)]);
    }
    if (est) {
      for (const SensingMsg& m : w.sensing) est->on_sensing(m);
    }
    // The victims get what the victim world senses (their own closed loop), through the
    // boundary, then the mutations of this tick's genuine samples.
    for (const SensingMsg& m : vw.sensing) to_agents_sensing(m);
    to_monitor(vw.truth);
    to_monitor(vw.clock);
    for (int q = 0; q < per_tick; ++q) {
      SensingMsg sm = w.sensing[static_cast<std::size_t>(f.pick(n))];
      mutate(f, sm);
      to_agents_sensing(sm);
      TruthMsg tm = w.truth;
      mutate(f, tm);
      to_monitor(tm);
      ClockMsg cm = w.clock;
      mutate(f, cm);
      to_monitor(cm);
    }
    fed[0] += per_tick;
    fed[3] += per_tick;
    fed[4] += per_tick;

    // Genuine estimates of tick k-1 are in; the agents (and estimator) run tick k.
    if (est) {
      const std::vector<EstimateMsg> out = est->step(k);
      for (const EstimateMsg& m : out) agents[static_cast<std::size_t>(m.agent)].on_estimate(m);
      last_central = out;
    }
    std::vector<AgentOutput> outs;
    for (int i = 0; i < n; ++i) {
      AgentNode& a = agents[static_cast<std::size_t>(i)];
      ASSERT_TRUE(a.ready(k)) << name << ": genuine agent " << i << " waits at tick " << k
                              << " for " << a.waiting_for(k);
      outs.push_back(a.step(k));
    }
    for (const AgentOutput& o : outs) {
      if (!centralized) {
        for (AgentNode& b : agents) b.on_estimate(o.estimate);
      }
      if (est) est->on_estimate(o.estimate);
      world.on_command(o.command);
    }
    // Victims: real-time steps (what arrived), their outputs through the boundary as well.
    if (victim_est) {
      for (const EstimateMsg& m : victim_est->step_realtime(k, now)) {
        for (double x : m.p_hat) ASSERT_TRUE(std::isfinite(x)) << "estimator, tick " << k;
        to_agents_estimate(m);
      }
    }
    for (int i = 0; i < n; ++i) {
      const AgentOutput& o = victims[static_cast<std::size_t>(i)].step_realtime(k, now);
      agent_b[static_cast<std::size_t>(i)]->validator().advance(k);
      expect_finite(o, k);
      if (::testing::Test::HasFatalFailure()) return;
      if (!centralized) to_agents_estimate(o.estimate);
      to_world_command(o.command);
    }
    for (int q = 0; q < per_tick; ++q) {
      const AgentOutput& o = outs[static_cast<std::size_t>(f.pick(n))];
      EstimateMsg em = centralized && !last_central.empty() && f.coin()
                           ? last_central[static_cast<std::size_t>(f.pick(n))]
                           : o.estimate;
      mutate(f, em);
      to_agents_estimate(em);
      CommandMsg cm = o.command;
      mutate(f, cm);
      to_world_command(cm);
      StatusMsg st = f.coin() ? world.status(kStateRunning)
                              : agents[static_cast<std::size_t>(f.pick(n))].status(kStateRunning);
      mutate(f, st);
      to_status(st);
    }
    fed[1] += per_tick;
    fed[2] += per_tick;
    fed[5] += per_tick;
    if (k < K) world.end_tick(k);
    victim_world.end_tick_realtime(k);
    for (double x : victim_world.p()) ASSERT_TRUE(std::isfinite(x)) << "world, tick " << k;
  }

  for (int topic = 0; topic < 6; ++topic) EXPECT_GE(fed[topic], kPerTopic) << topic;
  EXPECT_EQ(world_b.validator().table_size(), table);
  EXPECT_EQ(monitor_b.validator().table_size(), table);
  // Every kind of check was exercised, oversize sequences among them.
  std::uint64_t rejected = monitor_b.validator().rejected() + world_b.validator().rejected();
  for (const auto& b : agent_b) rejected += b->validator().rejected();
  EXPECT_GT(rejected, static_cast<std::uint64_t>(kPerTopic));
  EXPECT_GT(agent_b[0]->oversize() + world_b.oversize() + monitor_b.oversize(), 0u);
  const long growth = rss_kb() - rss_start;
  std::printf(
      "%s: %d mutated samples per topic, %llu rejected at the boundaries, resident "
      "memory %+ld kB over the last 90%% of the run\n",
      name.c_str(), fed[0], static_cast<unsigned long long>(rejected), growth);
  // Memory bounded: the tables do not grow with what is received (64 MB is ample for the
  // allocator's own slack; an unbounded table of 1e5 entries per topic would exceed it).
  EXPECT_LT(growth, 64 * 1024);
}

TEST(FuzzSamples, DecentralizedClosedLoopSurvives) { fuzz_run("paper-closed-loop"); }
TEST(FuzzSamples, CentralizedSurvives) { fuzz_run("paper-centralized"); }

}  // namespace
}  // namespace bpe

namespace bpe {
namespace {

// A payload sequence past the IDL bound of 3 on the wire (what a hostile or broken writer could
// publish): the bound check refuses it before the conversion, so it is neither truncated into a
// Payload nor written past one; and the conversion on its own never keeps part of it.
TEST(DdsPayload, WireSequencesPastTheBoundAreRefused) {
  const Scenario s = load_scenario(source_dir() + "/scenarios/paper-closed-loop.yaml");
  std::array<double, 4> four{0.6, 0.8, 0.0, 0.0};
  const dds_sequence_double long_seq{4, 4, four.data(), false};
  SensingMsg sensing;
  sensing.header = {kWorldId, 1, 1};
  sensing.agent = 0;
  sensing.bearings.push_back({1, 0, 0.0, {0.6, 0.8, 0.0}});
  sensing.has_fix = true;
  sensing.fix_p = {1.0, 2.0, 3.0};
  EstimateMsg estimate;
  estimate.header = {1, 1, 1};
  estimate.agent = 1;
  estimate.p_hat = estimate.v_hat = estimate.u = {1.0, 2.0, 3.0};
  estimate.edges.push_back({0, {1.0, 2.0, 3.0}, {1.0, 2.0, 3.0}});
  CommandMsg command;
  command.header = {1, 1, 1};
  command.agent = 1;
  command.u = {1.0, 2.0, 3.0};
  const dds::Wire<SensingMsg> ws(sensing);
  const dds::Wire<EstimateMsg> we(estimate);
  const dds::Wire<CommandMsg> wc(command);
  ASSERT_TRUE(dds::fits(*ws.sample()) && dds::fits(*we.sample()) && dds::fits(*wc.sample()));

  int cases = 0;
  {
    auto c = *ws.sample();
    std::vector<bpe_idl_BearingSample> b(c.bearings._buffer, c.bearings._buffer + 1);
    c.bearings._buffer = b.data();
    b[0].g = long_seq;
    ++cases;
    EXPECT_FALSE(dds::fits(c));
    SensingMsg m;
    dds::from_wire(c, m);
    EXPECT_TRUE(m.bearings[0].g.empty());
  }
  {
    auto c = *ws.sample();
    c.fix_p = long_seq;
    ++cases;
    EXPECT_FALSE(dds::fits(c));
    SensingMsg m;
    dds::from_wire(c, m);  // the conversion alone: an empty payload, rejected as wrong length
    EXPECT_TRUE(m.fix_p.empty());
    Validator v(s, 0);
    EXPECT_EQ(v.check(m).verdict, Verdict::kReject);
    EXPECT_EQ(v.rejected(RejectKind::kWrongLength), 1u);
  }
  for (int field = 0; field < 5; ++field) {
    auto c = *we.sample();
    std::vector<bpe_idl_EdgeEstimate> e(c.edges._buffer, c.edges._buffer + 1);
    c.edges._buffer = e.data();
    dds_sequence_double* seq[] = {&c.p_hat, &c.v_hat, &c.u, &e[0].pbar, &e[0].vbar};
    *seq[field] = long_seq;
    ++cases;
    EXPECT_FALSE(dds::fits(c)) << "field " << field;
    EstimateMsg m;
    dds::from_wire(c, m);
    const Payload* got[] = {&m.p_hat, &m.v_hat, &m.u, &m.edges[0].pbar, &m.edges[0].vbar};
    EXPECT_TRUE(got[field]->empty()) << "field " << field;
  }
  {
    auto c = *wc.sample();
    c.u = long_seq;
    ++cases;
    EXPECT_FALSE(dds::fits(c));
  }
  {
    // The timing of a real-time estimate past its bound (kMaxLinks entries) is refused too; at
    // the bound it converts entry for entry.
    std::vector<bpe_idl_Heard> heard(bpe_idl_kMaxLinks + 1, bpe_idl_Heard{0, 0});
    for (std::size_t q = 0; q < heard.size(); ++q) heard[q] = {static_cast<std::int32_t>(q), 7};
    auto c = *we.sample();
    c.heard = {static_cast<std::uint32_t>(heard.size()), static_cast<std::uint32_t>(heard.size()),
               heard.data(), false};
    ++cases;
    EXPECT_FALSE(dds::fits(c));
    c.heard._length = bpe_idl_kMaxLinks;
    EXPECT_TRUE(dds::fits(c));
    EstimateMsg m;
    dds::from_wire(c, m);
    ASSERT_EQ(m.heard.size(), static_cast<std::size_t>(bpe_idl_kMaxLinks));
    EXPECT_EQ(m.heard.back().sender, bpe_idl_kMaxLinks - 1);
    EXPECT_EQ(m.heard.back().tick, 7);
  }
  EXPECT_EQ(cases, 9);
}

}  // namespace
}  // namespace bpe

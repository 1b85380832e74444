#include "bpe/runtime/recorder.hpp"

#include <algorithm>
#include <cmath>

#include "bpe/runtime/validation.hpp"

namespace bpe {

Recorder::Recorder(const Scenario& scenario)
    : scenario_(&scenario),
      n_(scenario.n()),
      d_(scenario.d),
      controlled_(scenario.motion == MotionKind::kControlled),
      centralized_(scenario.observer == ObserverKind::kCentralized),
      newest_p_hat_(Vec::Zero(scenario.d * scenario.n())),
      newest_v_hat_(Vec::Zero(scenario.d * scenario.n())),
      newest_tick_(scenario.n(), -1),
      schedule_(scenario),
      process_faults_(schedule_.has_process_faults()),
      held_p_hat_(Vec::Zero(scenario.d * scenario.n())),
      held_v_hat_(Vec::Zero(scenario.d * scenario.n())),
      held_run_(scenario.n(), 0),
      lost_(scenario.n(), 0),
      newest_own_(scenario.n(), -1),
      last_tick_(std::llround(scenario.duration * scenario.rate_hz)) {
  trajectory_.n = n_;
  trajectory_.d = d_;
  trajectory_.stride =
      std::max<std::int64_t>(1, (last_tick_ + kTrajectorySamples - 1) / kTrajectorySamples);
}

bool Recorder::down_at(int agent, std::int64_t k) const {
  if (!process_faults_) return false;
  return schedule_.down(centralized_ ? scenario_->leader : agent, k);
}

namespace {

// Ticks further ahead than this are not buffered (a sample from a confused or hostile sender).
constexpr std::int64_t kMaxLookahead = 1 << 12;

}  // namespace

Recorder::Pending* Recorder::pending(std::int64_t k) {
  if (k < next_tick_ || k >= next_tick_ + kMaxLookahead) return nullptr;
  const auto idx = static_cast<std::size_t>(k - next_tick_);
  while (window_.size() <= idx) {
    if (!spare_.empty()) {
      window_.push_back(std::move(spare_.back()));
      spare_.pop_back();
    } else {
      window_.emplace_back();
    }
    Pending& pd = window_.back();
    const int dn = d_ * n_;
    pd.has_truth = false;
    pd.count = 0;
    pd.checked = 0;
    pd.have.assign(n_, 0);
    pd.p_hat.setZero(dn);
    pd.v_hat.setZero(dn);
  }
  return &window_[idx];
}

void Recorder::on_truth(const TruthMsg& m) {
  const auto dn = static_cast<std::size_t>(d_ * n_);
  if (m.header.sender != kWorldId || m.p.size() != dn || m.v.size() != dn ||
      m.p_star.size() != dn || m.v_star.size() != dn) {
    return;
  }
  fed_ = true;
  Pending* pd = pending(m.tick);
  if (pd == nullptr) return;
  const auto len = static_cast<Eigen::Index>(dn);
  pd->has_truth = true;
  pd->t = m.t;
  pd->p = Eigen::Map<const Vec>(m.p.data(), len);
  pd->v = Eigen::Map<const Vec>(m.v.data(), len);
  pd->p_star = Eigen::Map<const Vec>(m.p_star.data(), len);
  pd->v_star = Eigen::Map<const Vec>(m.v_star.data(), len);
  try_emit();
}

void Recorder::on_estimate(const EstimateMsg& m) {
  // Decentralized: each agent's own estimate; centralized: the estimator's.
  const bool from_right =
      centralized_ ? m.header.sender == kEstimatorId : (m.header.sender == m.agent);
  // Centralized: an agent's own messages (its input for the estimator) say it is alive.
  if (centralized_ && m.header.sender == m.agent && m.agent >= 0 && m.agent < n_) {
    newest_own_[m.agent] = std::max(newest_own_[m.agent], m.tick);
  }
  const auto d = static_cast<std::size_t>(d_);
  if (!from_right || m.agent < 0 || m.agent >= n_ || m.p_hat.size() != d || m.v_hat.size() != d) {
    return;
  }
  fed_ = true;
  if (m.tick >= newest_tick_[m.agent]) {
    if (newest_tick_[m.agent] < 0 && m.tick >= 0) ++agents_heard_;
    newest_tick_[m.agent] = m.tick;
    newest_p_hat_.segment(d_ * m.agent, d_) = Eigen::Map<const Vec>(m.p_hat.data(), d_);
    newest_v_hat_.segment(d_ * m.agent, d_) = Eigen::Map<const Vec>(m.v_hat.data(), d_);
  }
  Pending* pd = pending(m.tick);
  if (pd == nullptr) return;
  pd->p_hat.segment(d_ * m.agent, d_) = Eigen::Map<const Vec>(m.p_hat.data(), d_);
  pd->v_hat.segment(d_ * m.agent, d_) = Eigen::Map<const Vec>(m.v_hat.data(), d_);
  if (!pd->have[m.agent]) {
    pd->have[m.agent] = 1;
    ++pd->count;
  }
  try_emit();
}

void Recorder::on_status(const StatusMsg& m) {
  // Only the run's processes: a table keyed by forged ids would grow without bound.
  const std::int32_t id = m.header.sender;
  if (!(id >= 0 && id < n_) && id != kWorldId && id != kMonitorId && id != kEstimatorId) return;
  NodeStats& s = nodes_[m.header.sender];
  s.sender = m.header.sender;
  s.role = m.role;
  s.last = m;
}

void Recorder::try_emit() {
  auto complete = [&](Pending& pd, std::int64_t k) {
    if (!pd.has_truth) return false;
    if (pd.count == n_) return true;
    for (; pd.checked < n_; ++pd.checked) {
      if (!pd.have[pd.checked] && !down_at(pd.checked, k)) return false;
    }
    return true;
  };
  while (!window_.empty() && complete(window_.front(), next_tick_)) {
    emit(next_tick_, window_.front());
    spare_.push_back(std::move(window_.front()));
    window_.pop_front();
    ++next_tick_;
  }
}

void Recorder::emit(std::int64_t k, Pending& pd) {
  // Rows are emitted in tick order: an agent without an estimate of this tick holds the last one
  // it had in a row, and a run of held rows longer than kLostAfter declares it lost.
  const double h = 1.0 / scenario_->rate_hz;
  int held = 0;
  for (int i = 0; i < n_; ++i) {
    if (pd.have[i]) {
      held_p_hat_.segment(d_ * i, d_) = pd.p_hat.segment(d_ * i, d_);
      held_v_hat_.segment(d_ * i, d_) = pd.v_hat.segment(d_ * i, d_);
      if (lost_[i] && !centralized_) {
        events_.push_back({i, false, pd.t});
        lost_[i] = 0;
      }
      held_run_[i] = 0;
      continue;
    }
    ++held;
    if (down_at(i, k)) {
      pd.p_hat.segment(d_ * i, d_) = held_p_hat_.segment(d_ * i, d_);
      pd.v_hat.segment(d_ * i, d_) = held_v_hat_.segment(d_ * i, d_);
    }
    ++held_run_[i];
  }
  for (int i = 0; i < n_; ++i) {
    // Decentralized: the rows this agent's own estimate was missing from; centralized: how long
    // since its own last message (the estimator's estimates of it go on without it).
    const double silent = centralized_ ? static_cast<double>(k - newest_own_[i]) * h
                                       : static_cast<double>(held_run_[i]) * h;
    if (!lost_[i] && silent >= kLostAfter - 1e-9) {
      lost_[i] = 1;
      events_.push_back({i, true, pd.t});
    } else if (lost_[i] && silent < kLostAfter - 1e-9 && centralized_) {
      lost_[i] = 0;
      events_.push_back({i, false, pd.t});
    }
  }
  add(k, pd.t, pd.p, pd.v, pd.p_star, pd.v_star, pd.p_hat, pd.v_hat);
  rows_.back().held = process_faults_ ? held : 0;
}

void Recorder::add(std::int64_t tick, double t, const Vec& p, const Vec& v, const Vec& p_star,
                   const Vec& v_star, const Vec& p_hat, const Vec& v_hat) {
  if (rows_.size() % static_cast<std::size_t>(trajectory_.stride) == 0) {
    trajectory_.t.push_back(t);
    trajectory_.p.push_back(p);
    trajectory_.p_hat.push_back(p_hat);
    trajectory_.p_star.push_back(p_star);
  } else {
    last_t_ = t;
    last_p_ = p;
    last_p_hat_ = p_hat;
    last_p_star_ = p_star;
  }
  Row r;
  r.tick = tick;
  r.t = t;
  r.err_p_i.resize(n_);
  r.err_v_i.resize(n_);
  r.track_p_i.assign(n_, 0.0);
  r.track_v_i.assign(n_, 0.0);
  double ep = 0.0, ev = 0.0, tp = 0.0, tv = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double a = (p_hat.segment(d_ * i, d_) - p.segment(d_ * i, d_)).squaredNorm();
    const double b = (v_hat.segment(d_ * i, d_) - v.segment(d_ * i, d_)).squaredNorm();
    r.err_p_i[i] = std::sqrt(a);
    r.err_v_i[i] = std::sqrt(b);
    ep += a;
    ev += b;
    if (controlled_) {
      const double c = (p.segment(d_ * i, d_) - p_star.segment(d_ * i, d_)).squaredNorm();
      const double e = (v.segment(d_ * i, d_) - v_star.segment(d_ * i, d_)).squaredNorm();
      r.track_p_i[i] = std::sqrt(c);
      r.track_v_i[i] = std::sqrt(e);
      tp += c;
      tv += e;
    }
  }
  r.err_p = std::sqrt(ep);
  r.err_v = std::sqrt(ev);
  r.track_p = std::sqrt(tp);
  r.track_v = std::sqrt(tv);
  rows_.push_back(std::move(r));
}

MetricSummary summarize_metric(const std::vector<Row>& rows, const std::string& name,
                               double Row::*field) {
  MetricSummary m;
  m.name = name;
  if (rows.empty()) return m;
  m.initial = rows.front().*field;
  m.final = rows.back().*field;
  for (const Row& r : rows) m.max = std::max(m.max, r.*field);
  // First time after which the metric stays below the threshold until the end.
  auto settle = [&](double frac) {
    const double thr = frac * m.initial;
    if (!(m.initial > 0.0)) return -1.0;
    double t = -1.0;
    for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
      if (!((*it).*field < thr)) break;
      t = it->t;
    }
    return t;
  };
  m.t_10pct = settle(0.1);
  m.t_1pct = settle(0.01);
  const double t0 = rows.front().t, t1 = rows.back().t;
  const double from = t1 - 0.2 * (t1 - t0);
  double sum = 0.0;
  std::size_t count = 0;
  for (const Row& r : rows) {
    if (r.t >= from) {
      sum += (r.*field) * (r.*field);
      ++count;
    }
  }
  m.rms_last20 = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
  return m;
}

std::string missing_text(const std::vector<MissingTicks>& missing, std::uint64_t missing_rows) {
  std::string text;
  std::uint64_t listed = 0;
  for (const MissingTicks& m : missing) {
    text += text.empty() ? "" : ", ";
    text += m.from == m.to ? "tick " + std::to_string(m.from)
                           : "ticks " + std::to_string(m.from) + ".." + std::to_string(m.to);
    text += " (" + m.why + ")";
    listed += static_cast<std::uint64_t>(m.to - m.from + 1);
  }
  if (missing_rows > listed) {
    text += (text.empty() ? "" : ", and ") + std::to_string(missing_rows - listed) + " more rows";
  }
  return text;
}

void Recorder::note_missing(std::int64_t from, std::int64_t to, std::string why) {
  missing_rows_ += static_cast<std::uint64_t>(to - from + 1);
  if (!missing_.empty() && missing_.back().to + 1 == from && missing_.back().why == why) {
    missing_.back().to = to;
  } else if (missing_.size() < kMaxMissingEntries) {
    missing_.push_back({from, to, std::move(why)});
  }
}

void Recorder::complete_front() {
  Pending& pd = window_.front();
  const std::int64_t k = next_tick_;
  ++next_tick_;
  // Without the truth, or without any estimate of an agent yet, there is nothing to make the row
  // of: the tick is missing (and the verdict says why).
  std::string why;
  if (!pd.has_truth) why = "no truth";
  for (int i = 0; i < n_ && why.empty(); ++i) {
    if (pd.have[i]) continue;
    if (newest_tick_[i] < 0) {
      why = "no estimate of agent " + std::to_string(i + 1) + " yet";
      break;
    }
    pd.p_hat.segment(d_ * i, d_) = newest_p_hat_.segment(d_ * i, d_);
    pd.v_hat.segment(d_ * i, d_) = newest_v_hat_.segment(d_ * i, d_);
  }
  if (why.empty()) {
    if (pd.count < n_) ++incomplete_;
    emit(k, pd);
  } else {
    note_missing(k, k, std::move(why));
  }
  spare_.push_back(std::move(window_.front()));
  window_.pop_front();
}

void Recorder::complete_before(std::int64_t tick) {
  while (!window_.empty() && next_tick_ < tick) complete_front();
  try_emit();
}

RunSummary Recorder::finish() {
  // Complete pending ticks with the newest estimate of each agent that is missing.
  while (!window_.empty()) complete_front();
  // Ticks of which nothing came, after the last one something came of (a recording fed by
  // samples only: add() has no ticks to miss).
  if (fed_ && next_tick_ <= last_tick_) note_missing(next_tick_, last_tick_, "no sample");
  // The trajectory ends at the last row.
  if (!rows_.empty() && (rows_.size() - 1) % static_cast<std::size_t>(trajectory_.stride) != 0) {
    trajectory_.t.push_back(last_t_);
    trajectory_.p.push_back(last_p_);
    trajectory_.p_hat.push_back(last_p_hat_);
    trajectory_.p_star.push_back(last_p_star_);
  }

  RunSummary s;
  s.metrics.push_back(summarize_metric(rows_, "err_p", &Row::err_p));
  s.metrics.push_back(summarize_metric(rows_, "err_v", &Row::err_v));
  s.metrics.push_back(summarize_metric(rows_, "track_p", &Row::track_p));
  s.metrics.push_back(summarize_metric(rows_, "track_v", &Row::track_v));
  for (const auto& [id, n] : nodes_) s.nodes.push_back(n);
  s.incomplete_rows = incomplete_;
  s.missing = missing_;
  s.missing_rows = missing_rows_;
  s.events = events_;
  if (incomplete_ > 0) {
    s.warnings.push_back(std::to_string(incomplete_) +
                         " rows were completed with stale estimates (samples missing)");
  }
  if (missing_rows_ > 0) {
    s.warnings.push_back(std::to_string(missing_rows_) +
                         " ticks have no row: " + missing_text(missing_, missing_rows_));
  }
  if (rows_.empty()) s.warnings.push_back("no rows recorded");
  return s;
}

}  // namespace bpe

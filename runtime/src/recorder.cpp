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
      newest_(scenario.n()) {}

namespace {

bool valid_truth(const TruthMsg& m, std::size_t dn) {
  return m.header.sender == kWorldId && m.p.size() == dn && m.v.size() == dn &&
         m.p_star.size() == dn && m.v_star.size() == dn;
}

}  // namespace

void Recorder::on_truth(const TruthMsg& m) {
  if (!valid_truth(m, static_cast<std::size_t>(d_ * n_)) || m.tick < next_tick_) return;
  truths_.insert_or_assign(m.tick, m);
  try_emit();
}

void Recorder::on_estimate(const EstimateMsg& m) {
  // Decentralized: each agent's own estimate; centralized: the estimator's.
  const bool from_right = centralized_ ? m.header.sender == kEstimatorId
                                       : (m.header.sender == m.agent);
  const auto d = static_cast<std::size_t>(d_);
  if (!from_right || m.agent < 0 || m.agent >= n_ || m.p_hat.size() != d || m.v_hat.size() != d ||
      m.tick < next_tick_) {
    return;
  }
  if (newest_[m.agent].agent < 0 || m.tick >= newest_[m.agent].tick) newest_[m.agent] = m;
  auto [it, inserted] = estimates_.try_emplace(m.tick);
  if (inserted) it->second.resize(n_);
  it->second[m.agent] = m;
  try_emit();
}

void Recorder::on_status(const StatusMsg& m) {
  NodeStats& s = nodes_[m.header.sender];
  s.sender = m.header.sender;
  s.role = m.role;
  s.last = m;
}

void Recorder::try_emit() {
  while (true) {
    auto t = truths_.find(next_tick_);
    auto e = estimates_.find(next_tick_);
    if (t == truths_.end() || e == estimates_.end()) return;
    std::vector<const EstimateMsg*> est(n_);
    for (int i = 0; i < n_; ++i) {
      if (e->second[i].agent < 0) return;
      est[i] = &e->second[i];
    }
    emit(next_tick_, t->second, est);
    truths_.erase(t);
    estimates_.erase(e);
    ++next_tick_;
  }
}

void Recorder::emit(std::int64_t k, const TruthMsg& truth,
                    const std::vector<const EstimateMsg*>& est) {
  const int dn = d_ * n_;
  Vec p_hat(dn), v_hat(dn);
  for (int i = 0; i < n_; ++i) {
    p_hat.segment(d_ * i, d_) = Eigen::Map<const Vec>(est[i]->p_hat.data(), d_);
    v_hat.segment(d_ * i, d_) = Eigen::Map<const Vec>(est[i]->v_hat.data(), d_);
  }
  add(k, truth.t, Eigen::Map<const Vec>(truth.p.data(), dn),
      Eigen::Map<const Vec>(truth.v.data(), dn), Eigen::Map<const Vec>(truth.p_star.data(), dn),
      Eigen::Map<const Vec>(truth.v_star.data(), dn), p_hat, v_hat);
}

void Recorder::add(std::int64_t tick, double t, const Vec& p, const Vec& v, const Vec& p_star,
                   const Vec& v_star, const Vec& p_hat, const Vec& v_hat) {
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

RunSummary Recorder::finish() {
  // Complete pending ticks with the newest estimate of each agent.
  for (auto& [k, truth] : truths_) {
    if (k < next_tick_) continue;
    std::vector<const EstimateMsg*> est(n_);
    bool any_missing = false, all_known = true;
    auto e = estimates_.find(k);
    for (int i = 0; i < n_; ++i) {
      if (e != estimates_.end() && e->second[i].agent >= 0) {
        est[i] = &e->second[i];
      } else if (newest_[i].agent >= 0) {
        est[i] = &newest_[i];
        any_missing = true;
      } else {
        all_known = false;
      }
    }
    if (!all_known) continue;
    if (any_missing) ++incomplete_;
    emit(k, truth, est);
    next_tick_ = k + 1;
  }
  truths_.clear();
  estimates_.clear();

  RunSummary s;
  s.metrics.push_back(summarize_metric(rows_, "err_p", &Row::err_p));
  s.metrics.push_back(summarize_metric(rows_, "err_v", &Row::err_v));
  s.metrics.push_back(summarize_metric(rows_, "track_p", &Row::track_p));
  s.metrics.push_back(summarize_metric(rows_, "track_v", &Row::track_v));
  for (const auto& [id, n] : nodes_) s.nodes.push_back(n);
  s.incomplete_rows = incomplete_;
  if (incomplete_ > 0) {
    s.warnings.push_back(std::to_string(incomplete_) +
                         " rows were completed with stale estimates (samples missing)");
  }
  if (rows_.empty()) s.warnings.push_back("no rows recorded");
  return s;
}

}  // namespace bpe

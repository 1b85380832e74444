#include "bpe/runtime/online_excitation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "bpe/core/excitation.hpp"

namespace bpe {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

EdgeExcitationWindow::EdgeExcitationWindow(const Scenario& s, int agent)
    : d_(s.d), dt_(1.0 / s.rate_hz) {
  w_ = std::max(1, static_cast<int>(std::lround(s.analysis.window * s.rate_hz)));
  for (int k = 0; k < s.graph.num_edges(); ++k) {
    if (s.graph.edge(k).i == agent) edges_.push_back({k, s.graph.edge(k).j, -1, {}});
  }
}

void EdgeExcitationWindow::add(int neighbor, std::int64_t tick, const double* g) {
  for (Edge& e : edges_) {
    if (e.neighbor != neighbor || tick <= e.last_tick) continue;
    e.last_tick = tick;
    e.g.push_back(Eigen::Map<const Vec>(g, d_));
    if (static_cast<int>(e.g.size()) > w_ + 1) e.g.pop_front();
  }
}

std::vector<EdgeExcitation> EdgeExcitationWindow::report() const {
  std::vector<EdgeExcitation> out;
  for (const Edge& e : edges_) {
    if (static_cast<int>(e.g.size()) < w_ + 1) continue;
    const std::vector<Vec> samples(e.g.begin(), e.g.end());
    EdgeExcitation x;
    x.edge = e.index;
    x.level = pe_level(samples, dt_, w_ * dt_);
    // The same windowed mean (trapezoidal rule) for the formation's level.
    Mat m = Mat::Zero(d_, d_);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const Vec g = samples[k].normalized();
      const double wk = (k == 0 || k + 1 == samples.size()) ? 0.5 : 1.0;
      m += wk * (Mat::Identity(d_, d_) - g * g.transpose());
    }
    m /= static_cast<double>(w_);
    for (int r = 0; r < d_; ++r) {
      for (int c = r; c < d_; ++c) x.mean_pi.push_back(m(r, c));
    }
    out.push_back(std::move(x));
  }
  return out;
}

double online_bpe_level(const Scenario& s, const std::vector<std::vector<double>>& mean_pi) {
  const int n = s.n(), d = s.d, dn = d * n;
  if (n > kMaxOnlineBpeAgents) return kNaN;
  const auto entries = static_cast<std::size_t>(d * (d + 1) / 2);
  Mat LB = Mat::Zero(dn, dn), L = Mat::Zero(dn, dn);
  for (int k = 0; k < s.graph.num_edges(); ++k) {
    const auto& m = mean_pi[static_cast<std::size_t>(k)];
    if (m.size() != entries) return kNaN;
    Mat M(d, d);
    std::size_t q = 0;
    for (int r = 0; r < d; ++r) {
      for (int c = r; c < d; ++c) M(r, c) = M(c, r) = m[q++];
    }
    const int i = s.graph.edge(k).i, j = s.graph.edge(k).j;
    const Mat I = Mat::Identity(d, d);
    for (auto [A, X] : {std::pair<Mat*, const Mat*>{&LB, &M}, {&L, &I}}) {
      A->block(d * i, d * i, d, d) += *X;
      A->block(d * j, d * j, d, d) += *X;
      A->block(d * i, d * j, d, d) -= *X;
      A->block(d * j, d * i, d, d) -= *X;
    }
  }
  // On range(L): U+ (its eigenvectors of nonzero eigenvalue), L^{-1/2} on it.
  Eigen::SelfAdjointEigenSolver<Mat> el(L);
  std::vector<int> keep;
  for (int c = 0; c < dn; ++c) {
    if (el.eigenvalues()(c) > 1e-9 * std::max(1.0, el.eigenvalues().maxCoeff())) keep.push_back(c);
  }
  if (keep.empty()) return 0.0;
  Mat T(dn, static_cast<Eigen::Index>(keep.size()));
  for (std::size_t c = 0; c < keep.size(); ++c) {
    T.col(static_cast<Eigen::Index>(c)) =
        el.eigenvectors().col(keep[c]) / std::sqrt(el.eigenvalues()(keep[c]));
  }
  const Mat B = T.transpose() * LB * T;
  return Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (B + B.transpose())).eigenvalues().minCoeff();
}

ExcitationHealth::ExcitationHealth(const Scenario& s)
    : s_(&s),
      level_(static_cast<std::size_t>(s.graph.num_edges()), kNaN),
      mean_(static_cast<std::size_t>(s.graph.num_edges())),
      low_(static_cast<std::size_t>(s.graph.num_edges()), 0),
      bpe_(kNaN) {
  const std::vector<bool> flags = s.pe_flags();
  pe_.assign(flags.begin(), flags.end());
}

void ExcitationHealth::on_status(const StatusMsg& m) {
  for (const EdgeExcitation& e : m.excitation) {
    if (e.edge < 0 || e.edge >= static_cast<int>(level_.size())) continue;
    if (s_->graph.edge(e.edge).i != m.header.sender) continue;
    level_[static_cast<std::size_t>(e.edge)] = e.level;
    mean_[static_cast<std::size_t>(e.edge)] = e.mean_pi;
  }
}

std::vector<std::string> ExcitationHealth::evaluate(double t) {
  std::vector<std::string> out;
  char buf[200];
  for (std::size_t k = 0; k < level_.size(); ++k) {
    if (!pe_[k] || std::isnan(level_[k])) continue;
    const bool low = level_[k] < kOnlinePeThreshold;
    if (low == static_cast<bool>(low_[k])) continue;
    low_[k] = low;
    std::snprintf(
        buf, sizeof buf, "t = %.2f s: edge (%d, %d) %s: windowed PE level %.3g (threshold %.3g)", t,
        s_->graph.edge(static_cast<int>(k)).i + 1, s_->graph.edge(static_cast<int>(k)).j + 1,
        low ? "is no longer persistently exciting" : "is persistently exciting again", level_[k],
        kOnlinePeThreshold);
    out.emplace_back(buf);
  }
  bpe_ = online_bpe_level(*s_, mean_);
  if (!std::isnan(bpe_) && (bpe_ < kOnlineBpeThreshold) != bpe_low_) {
    bpe_low_ = !bpe_low_;
    std::snprintf(buf, sizeof buf,
                  "t = %.2f s: the formation %s: online BPE level %.3g (threshold %.3g)", t,
                  bpe_low_ ? "is no longer BPE" : "is BPE again", bpe_, kOnlineBpeThreshold);
    out.emplace_back(buf);
  }
  std::vector<double> row = {t, bpe_};
  row.insert(row.end(), level_.begin(), level_.end());
  rows_.push_back(std::move(row));
  return out;
}

std::string ExcitationHealth::csv() const {
  std::string out = "t,bpe";
  for (int k = 0; k < s_->graph.num_edges(); ++k) {
    out += ",level_" + std::to_string(s_->graph.edge(k).i + 1) + "_" +
           std::to_string(s_->graph.edge(k).j + 1);
  }
  out += '\n';
  char buf[32];
  for (const auto& r : rows_) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (c > 0) out += ',';
      if (std::isnan(r[c])) continue;
      const auto res = std::to_chars(buf, buf + sizeof buf, r[c]);
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
  return out;
}

}  // namespace bpe

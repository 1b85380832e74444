#include "bpe/runtime/fault_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace bpe {

namespace {

// err_p of the reference at time t: the row of the same tick (both runs have the same rate).
const Row* row_at(const std::vector<Row>& rows, std::int64_t tick) {
  if (tick < 0 || rows.empty()) return nullptr;
  // Rows are in tick order and usually complete (row k at index k).
  const auto idx = static_cast<std::size_t>(tick);
  if (idx < rows.size() && rows[idx].tick == tick) return &rows[idx];
  const auto it = std::lower_bound(rows.begin(), rows.end(), tick,
                                   [](const Row& r, std::int64_t k) { return r.tick < k; });
  return it != rows.end() && it->tick == tick ? &*it : nullptr;
}

}  // namespace

std::vector<FaultWindowMetrics> fault_window_metrics(const Scenario& s,
                                                     const std::vector<Row>& rows,
                                                     const std::vector<Row>* reference,
                                                     const std::vector<ProcessEvent>& events,
                                                     double factor) {
  std::vector<FaultWindowMetrics> out;
  if (rows.empty()) return out;
  const double t_end = rows.back().t;
  for (std::size_t f = 0; f < s.faults.size(); ++f) {
    const FaultSpec& spec = s.faults[f];
    FaultWindowMetrics m;
    m.fault = static_cast<int>(f);
    m.kind = to_string(spec.kind);
    m.label = spec.label();
    m.from = spec.from;
    m.until = std::min(spec.until, t_end);
    constexpr double kEps = 1e-9;
    double sum = 0.0;
    std::size_t count = 0;
    const Row* end_row = nullptr;
    for (const Row& r : rows) {
      if (r.t >= spec.from - kEps && r.t < spec.until - kEps) {
        sum += r.err_p * r.err_p;
        ++count;
        m.peak_err_p = std::max(m.peak_err_p, r.err_p);
      }
      if (end_row == nullptr && r.t >= m.until - kEps) end_row = &r;
    }
    if (end_row == nullptr) end_row = &rows.back();
    m.rms_err_p = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
    m.err_p_end = end_row->err_p;
    // Re-convergence: the last row after the window at which err_p is not below factor x the
    // reference; the run re-converged just after it (0 if it never left the band).
    if (reference != nullptr && !reference->empty() && std::isfinite(spec.until) &&
        spec.until < t_end + kEps) {
      bool ever = false, ok = true;
      double last_bad = -1.0;
      for (const Row& r : rows) {
        if (r.t < spec.until - kEps) continue;
        const Row* ref = row_at(*reference, r.tick);
        if (ref == nullptr) continue;
        ever = true;
        if (!(r.err_p < factor * ref->err_p)) last_bad = r.t;
      }
      if (!ever) ok = false;
      if (ok && last_bad >= rows.back().t - kEps) ok = false;  // still out at the end
      if (ok) {
        double next = spec.until;  // the row after the last bad one
        if (last_bad >= 0.0) {
          for (const Row& r : rows) {
            if (r.t > last_bad + kEps) {
              next = r.t;
              break;
            }
          }
        }
        m.reconverge_s = std::max(0.0, next - spec.until);
      }
    } else if (reference != nullptr && !std::isfinite(spec.until)) {
      m.reconverge_s = -1.0;  // lasts to the end: nothing to re-converge from
    }
    if (spec.process_fault()) {
      for (const ProcessEvent& e : events) {
        if (e.agent != spec.agent) continue;
        if (e.lost && m.detect_s < 0.0 && e.t >= spec.from - kEps && e.t <= m.until + kEps) {
          m.detect_s = e.t - spec.from;
        }
        if (!e.lost && m.detect_s >= 0.0 && m.back_t < 0.0 && e.t >= spec.from + m.detect_s) {
          m.back_t = e.t;
        }
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

Scenario without_faults(const Scenario& s) {
  Scenario r = s;
  r.faults.clear();
  return r;
}

}  // namespace bpe

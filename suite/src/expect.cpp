#include "bpe/suite/expect.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace bpe::suite {

namespace {

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

bool is_neighbour(std::int32_t id, int n) { return id >= 0 && id < n; }

/// Delivery over the windows of the loss faults (samples stamped inside them).
std::optional<Delivery> window_delivery(const Scenario& s, const std::vector<LinkCount>& links) {
  double sent = 0.0, delivered = 0.0, expected = 0.0;
  for (std::size_t f = 0; f < s.faults.size(); ++f) {
    const FaultSpec& fault = s.faults[f];
    for (const LinkCount& l : links) {
      if (f >= l.windows.size() || !fault.on_link(l.from, l.to)) continue;
      const double w_sent = static_cast<double>(l.windows[f].sent);
      sent += w_sent;
      delivered += static_cast<double>(l.windows[f].delivered);
      expected += w_sent * (1.0 - s.network.link(l.from, l.to).loss) * (1.0 - fault.p);
    }
  }
  if (sent <= 0.0) return std::nullopt;
  return Delivery{delivered / sent, expected / sent};
}

/// Delivery over the whole run against the base network's loss.
std::optional<Delivery> run_delivery(const Scenario& s, const std::vector<LinkCount>& links) {
  double received = 0.0, delivered = 0.0, expected = 0.0;
  for (const LinkCount& l : links) {
    const double r = static_cast<double>(l.received);
    received += r;
    delivered += static_cast<double>(l.delivered);
    expected += r * (1.0 - s.network.link(l.from, l.to).loss);
  }
  if (received <= 0.0) return std::nullopt;
  return Delivery{delivered / received, expected / received};
}

}  // namespace

bool ends_inside(const FaultSpec& f, const Scenario& s) {
  constexpr double kEps = 1e-9;
  return std::isfinite(f.until) && f.until < s.duration - kEps;
}

std::optional<Delivery> delivery(const Scenario& s, const std::vector<LinkCount>& links) {
  for (const FaultSpec& f : s.faults) {
    if (f.kind != FaultKind::kLoss) return std::nullopt;
  }
  return s.faults.empty() ? run_delivery(s, links) : window_delivery(s, links);
}

std::vector<LinkCount> neighbour_links(const RunSummary& summary, int n) {
  std::vector<LinkCount> out;
  for (const NodeStats& node : summary.nodes) {
    if (!is_neighbour(node.sender, n)) continue;
    for (const LinkStats& l : node.last.links) {
      if (!is_neighbour(l.sender, n)) continue;  // the world's sensing, the central estimator
      out.push_back({l.sender, node.sender, l.received, l.delivered, l.windows});
    }
  }
  return out;
}

Figures compute_figures(const Scenario& s, const std::vector<Row>& rows, double rms_last20,
                        const std::vector<FaultWindowMetrics>& windows,
                        const std::vector<LinkCount>& links) {
  if (rows.empty()) throw std::invalid_argument("the run has no rows");
  Figures f;
  f.final_err_p = rows.back().err_p;
  f.track_p_final = rows.back().track_p;
  f.rms_err_p = rms_last20;
  // The peak is taken from the first fault's start: before it the run only converges from its
  // initial error, which no fault caused.
  double start = s.faults.empty() ? -std::numeric_limits<double>::infinity()
                                  : std::numeric_limits<double>::infinity();
  for (const FaultSpec& fault : s.faults) start = std::min(start, fault.from);
  if (!(start <= rows.back().t)) start = -std::numeric_limits<double>::infinity();
  for (const Row& r : rows) {
    if (r.t >= start) f.peak_err_p = std::max(f.peak_err_p, r.err_p);
  }
  for (const FaultWindowMetrics& w : windows) {
    if (w.fault < 0 || static_cast<std::size_t>(w.fault) >= s.faults.size()) continue;
    const FaultSpec& spec = s.faults[static_cast<std::size_t>(w.fault)];
    // A window that lasts to the end (a crash without restart, a clock error) has nothing to
    // re-converge from: it has no re-convergence time rather than a null one.
    if (ends_inside(spec, s)) f.reconverge_s.push_back(w.reconverge_s);
    if (spec.process_fault()) f.detect_s.push_back(w.detect_s);
  }
  if (const auto d = delivery(s, links)) {
    f.delivery_ratio = d->measured;
    f.delivery_expected = d->expected;
  }
  return f;
}

std::vector<std::string> check(const Expectations& x, const Figures& f) {
  std::vector<std::string> out;
  const auto at_most = [&](const char* name, double value, const std::optional<double>& bound) {
    if (bound && !(value <= *bound)) out.push_back(std::string(name) + " " + fmt(value) + " > " + fmt(*bound));
  };
  at_most("final_err_p", f.final_err_p, x.final_err_p_max);
  at_most("rms_err_p", f.rms_err_p, x.rms_err_p_max);
  at_most("peak_err_p", f.peak_err_p, x.peak_err_p_max);
  at_most("track_p_final", f.track_p_final, x.track_p_final_max);
  // Per window: null (never re-converged / never detected) violates any bound, and so does a
  // bound with nothing to hold it to.
  const auto every = [&](const char* name, const std::vector<double>& values,
                         const std::optional<double>& bound, const char* null_means,
                         const char* none_means) {
    if (!bound) return;
    if (values.empty()) out.push_back(std::string(name) + ": " + none_means);
    for (std::size_t k = 0; k < values.size(); ++k) {
      const std::string item = std::string(name) + "[" + std::to_string(k) + "]";
      if (values[k] < 0.0) {
        out.push_back(item + " null (" + null_means + "), max " + fmt(*bound));
      } else if (values[k] > *bound) {
        out.push_back(item + " " + fmt(values[k]) + " > " + fmt(*bound));
      }
    }
  };
  every("reconverge_s", f.reconverge_s, x.reconverge_s_max, "never re-converged",
        "no fault window was measured");
  every("detect_s", f.detect_s, x.detect_s_max, "never detected",
        "no process fault was measured");
  if (x.delivery_ratio_tol) {
    if (!f.delivery_ratio || !f.delivery_expected) {
      out.push_back("delivery_ratio: not measured (no neighbour link counts)");
    } else if (!(std::abs(*f.delivery_ratio - *f.delivery_expected) <= *x.delivery_ratio_tol)) {
      out.push_back("delivery_ratio " + fmt(*f.delivery_ratio) + " vs " + fmt(*f.delivery_expected) +
                    " configured: off by " + fmt(std::abs(*f.delivery_ratio - *f.delivery_expected)) +
                    " > " + fmt(*x.delivery_ratio_tol));
    }
  }
  return out;
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "pass";
    case Verdict::kFail:
      return "fail";
    case Verdict::kError:
      return "error";
    case Verdict::kExpectedFail:
      return "expected-fail";
    case Verdict::kUnexpectedPass:
      return "unexpected-pass";
    case Verdict::kSkipped:
      return "skipped";
  }
  return "error";
}

Verdict verdict_of(bool expect_fail, const std::vector<std::string>& failed) {
  if (expect_fail) return failed.empty() ? Verdict::kUnexpectedPass : Verdict::kExpectedFail;
  return failed.empty() ? Verdict::kPass : Verdict::kFail;
}

}  // namespace bpe::suite

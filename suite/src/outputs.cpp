// report.json, report.md and report.html of a suite.

#include "bpe/suite/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "bpe/core/markup.hpp"
#include "groups.hpp"

namespace bpe::suite {

namespace detail {

std::vector<Group> group_runs(const std::vector<RunSpec>& runs) {
  std::vector<Group> out;
  std::map<std::tuple<std::size_t, std::size_t, int>, std::size_t> index;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const RunSpec& r = runs[k];
    const auto key = std::make_tuple(r.case_index, r.scenario_index, r.sweep_index);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, out.size()).first;
      out.push_back({r.case_index, r.scenario_index, r.sweep_index, {}});
    }
    out[it->second].runs.push_back(k);
  }
  return out;
}

std::optional<Stat> stat_of(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  return Stat{median, values.back()};
}

std::optional<double> pick(const Figures& f, Figure which) {
  const auto largest = [](const std::vector<double>& v) -> std::optional<double> {
    if (v.empty()) return std::nullopt;
    double m = 0.0;
    for (double x : v) m = std::max(m, x < 0.0 ? std::numeric_limits<double>::infinity() : x);
    return m;
  };
  switch (which) {
    case Figure::kFinal:
      return f.final_err_p;
    case Figure::kRms:
      return f.rms_err_p;
    case Figure::kPeak:
      return f.peak_err_p;
    case Figure::kTrack:
      return f.track_p_final;
    case Figure::kReconverge:
      return largest(f.reconverge_s);
    case Figure::kDetect:
      return largest(f.detect_s);
    case Figure::kDelivery:
      return f.delivery_ratio;
  }
  return std::nullopt;
}

std::vector<double> collect(const SuiteRun& run, const Group& g, Figure which) {
  std::vector<double> out;
  for (std::size_t k : g.runs) {
    const RunRecord& rec = (*run.records)[k];
    if (!rec.figures) continue;
    if (const auto x = pick(*rec.figures, which)) out.push_back(*x);
  }
  return out;
}

std::string fmt(double x) {
  if (std::isinf(x)) return "never";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

std::string cell(const SuiteRun& run, const Group& g, Figure which) {
  const auto s = stat_of(collect(run, g, which));
  if (!s) return "-";
  if (which == Figure::kDelivery) {
    std::vector<double> cfg;
    for (std::size_t k : g.runs) {
      const RunRecord& rec = (*run.records)[k];
      if (rec.figures && rec.figures->delivery_expected)
        cfg.push_back(*rec.figures->delivery_expected);
    }
    const auto c = stat_of(cfg);
    return fmt(s->median) + (c ? " (cfg " + fmt(c->median) + ")" : std::string());
  }
  if (g.runs.size() == 1) return fmt(s->median);
  return fmt(s->median) + " (" + fmt(s->worst) + ")";
}

std::string verdict_counts(const SuiteRun& run, const Group& g) {
  const Verdict order[] = {Verdict::kPass,         Verdict::kFail,           Verdict::kError,
                           Verdict::kExpectedFail, Verdict::kUnexpectedPass, Verdict::kSkipped};
  std::string out;
  for (Verdict v : order) {
    int count = 0;
    for (std::size_t k : g.runs) count += (*run.records)[k].verdict == v ? 1 : 0;
    if (count == 0) continue;
    if (!out.empty()) out += ", ";
    out += std::to_string(count) + " " + to_string(v);
  }
  return out;
}

std::vector<std::size_t> failures(const SuiteRun& run) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < run.records->size(); ++k) {
    const Verdict v = (*run.records)[k].verdict;
    if (is_failure(v) || v == Verdict::kError) out.push_back(k);
  }
  return out;
}

std::string failure_text(const SuiteRun& run, std::size_t k) {
  const RunRecord& rec = (*run.records)[k];
  if (rec.verdict == Verdict::kError) return "error: " + rec.error;
  if (rec.verdict == Verdict::kUnexpectedPass) {
    return "unexpected pass: every expectation held, but the case expects them to fail";
  }
  std::string out;
  for (const std::string& f : rec.failed) out += (out.empty() ? "" : "; ") + f;
  return out;
}

}  // namespace detail

using namespace detail;

namespace {

nlohmann::ordered_json nullable(double x) {
  return x < 0.0 || !std::isfinite(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x);
}

nlohmann::ordered_json figures_json(const Figures& f) {
  nlohmann::ordered_json j;
  j["final_err_p"] = f.final_err_p;
  j["rms_err_p"] = f.rms_err_p;
  j["peak_err_p"] = f.peak_err_p;
  j["track_p_final"] = f.track_p_final;
  nlohmann::ordered_json rec = nlohmann::ordered_json::array(),
                         det = nlohmann::ordered_json::array();
  for (double x : f.reconverge_s) rec.push_back(nullable(x));
  for (double x : f.detect_s) det.push_back(nullable(x));
  j["reconverge_s"] = rec;
  j["detect_s"] = det;
  j["delivery_ratio"] = f.delivery_ratio ? nlohmann::ordered_json(*f.delivery_ratio) : nullptr;
  j["delivery_expected"] =
      f.delivery_expected ? nlohmann::ordered_json(*f.delivery_expected) : nullptr;
  return j;
}

/// Markdown table cells must not contain '|'.
std::string md_cell(std::string s) {
  std::replace(s.begin(), s.end(), '|', '/');
  return s;
}

std::string sweep_label(const SuiteRun& run, const Group& g) {
  if (g.sweep_index < 0) return "";
  const RunSpec& r = (*run.runs)[g.runs.front()];
  return r.sweep_key + " = " + r.sweep_value;
}

bool any_sweep(const SuiteRun& run) {
  for (const CaseSpec& c : run.suite->cases) {
    if (c.sweep) return true;
  }
  return false;
}

/// The files of run k a user opens (its formation page, its recording) that exist, relative to
/// the suite's output folder.
struct Viewable {
  std::string page, bag;  ///< empty when absent
};
Viewable viewable(const SuiteRun& run, std::size_t k) {
  Viewable v;
  if (run.out_dir.empty()) return v;
  const std::string& dir = (*run.runs)[k].dir;
  const std::filesystem::path base = std::filesystem::path(run.out_dir) / dir;
  if (std::filesystem::exists(base / "formation.html")) v.page = dir + "/formation.html";
  if (std::filesystem::exists(base / "run.db3")) v.bag = dir + "/run.db3";
  return v;
}

/// Links to the pages and recordings of a group's runs ("seed 1 (bag) · seed 2"), each made by
/// `link(text, target)` and separated by `sep`; `none` when no run has either.
template <class Link>
std::string outputs_of(const SuiteRun& run, const Group& g, const std::string& sep,
                       const std::string& none, Link link) {
  std::string out;
  for (std::size_t k : g.runs) {
    const Viewable v = viewable(run, k);
    if (v.page.empty() && v.bag.empty()) continue;
    if (!out.empty()) out += sep;
    const std::string seed = "seed " + std::to_string((*run.runs)[k].seed);
    out += v.page.empty() ? seed : link(seed, v.page);
    if (!v.bag.empty()) out += " (" + link("bag", v.bag) + ")";
  }
  return out.empty() ? none : out;
}

std::string md_outputs(const SuiteRun& run, const Group& g) {
  return outputs_of(run, g, " · ", "-", [](const std::string& text, const std::string& to) {
    return "[" + text + "](" + to + ")";
  });
}

std::string html_outputs(const SuiteRun& run, const Group& g) {
  return outputs_of(run, g, " &middot; ", "", [](const std::string& text, const std::string& to) {
    return "<a href=\"" + markup_escape(to) + "\">" + text + "</a>";
  });
}

std::string case_title(const SuiteRun& run, const Group& g) {
  const CaseSpec& c = run.suite->cases[g.case_index];
  return c.name + ((*run.runs)[g.runs.front()].expect_fail ? " (expect_fail)" : "");
}

}  // namespace

Totals totals_of(const std::vector<RunRecord>& records) {
  Totals t;
  for (const RunRecord& r : records) {
    switch (r.verdict) {
      case Verdict::kPass:
        ++t.pass;
        break;
      case Verdict::kFail:
        ++t.fail;
        break;
      case Verdict::kError:
        ++t.error;
        break;
      case Verdict::kExpectedFail:
        ++t.expected_fail;
        break;
      case Verdict::kUnexpectedPass:
        ++t.unexpected_pass;
        break;
      case Verdict::kSkipped:
        ++t.skipped;
        break;
    }
  }
  return t;
}

int exit_code(const Totals& t) {
  if (t.error > 0) return 2;
  return t.fail + t.unexpected_pass > 0 ? 1 : 0;
}

std::string report_json(const SuiteRun& run) {
  const Totals t = totals_of(*run.records);
  nlohmann::ordered_json j;
  j["name"] = run.suite->name;
  j["suite"] = run.suite->path;
  j["mode"] = to_string(run.mode);
  j["started"] = run.started;
  j["seconds"] = run.seconds;
  j["totals"] = {{"pass", t.pass},
                 {"fail", t.fail},
                 {"error", t.error},
                 {"expected_fail", t.expected_fail},
                 {"unexpected_pass", t.unexpected_pass},
                 {"skipped", t.skipped}};
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < run.runs->size(); ++k) {
    const RunSpec& r = (*run.runs)[k];
    const RunRecord& rec = (*run.records)[k];
    nlohmann::ordered_json c;
    c["name"] = run.suite->cases[r.case_index].name;
    c["scenario"] = (*run.bases)[r.scenario_index].name;
    c["seed"] = r.seed;
    c["mode"] = to_string(r.mode);
    c["sweep_key"] =
        r.sweep_key.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.sweep_key);
    c["sweep_value"] = r.sweep_key.empty() ? nlohmann::ordered_json(nullptr)
                                           : nlohmann::ordered_json(r.sweep_value);
    c["verdict"] = to_string(rec.verdict);
    c["figures"] = rec.figures ? figures_json(*rec.figures) : nlohmann::ordered_json(nullptr);
    c["failed_expectations"] = rec.failed;
    if (!rec.error.empty()) c["error"] = rec.error;
    c["dir"] = r.dir;
    const Viewable v = viewable(run, k);
    c["page"] = v.page.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v.page);
    c["recording"] =
        v.bag.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v.bag);
    c["seconds"] = rec.seconds;
    cases.push_back(std::move(c));
  }
  j["cases"] = std::move(cases);
  return j.dump(2) + "\n";
}

std::string report_md(const SuiteRun& run) {
  const Totals t = totals_of(*run.records);
  std::ostringstream md;
  md << "# Suite " << run.suite->name << "\n\n"
     << "Mode " << to_string(run.mode) << ", " << run.runs->size() << " runs, started "
     << run.started << ", " << fmt(run.seconds) << " s. Totals: " << t.pass << " pass, " << t.fail
     << " fail, " << t.error << " error, " << t.expected_fail << " expected-fail, "
     << t.unexpected_pass << " unexpected-pass, " << t.skipped << " skipped.\n\n"
     << "Figures are the median over the seeds, the worst (largest) in parentheses; \"never\": a "
        "fault window never re-converged (or a process fault was never detected).\n\n";
  const bool sweeps = any_sweep(run);
  md << "| case | scenario |" << (sweeps ? " sweep |" : "") << " runs |";
  for (const Column& c : kColumns) md << " " << c.title << " |";
  md << " outputs |\n|---|---|" << (sweeps ? "---|" : "") << "---|";
  for (std::size_t k = 0; k < std::size(kColumns); ++k) md << "---|";
  md << "---|\n";
  for (const Group& g : group_runs(*run.runs)) {
    md << "| " << md_cell(case_title(run, g)) << " | " << (*run.bases)[g.scenario_index].name
       << " |";
    if (sweeps) md << " " << md_cell(sweep_label(run, g)) << " |";
    md << " " << verdict_counts(run, g) << " |";
    for (const Column& c : kColumns) md << " " << cell(run, g, c.figure) << " |";
    md << " " << md_outputs(run, g) << " |\n";
  }
  const std::vector<std::size_t> failed = failures(run);
  md << "\n## Failures\n\n";
  if (failed.empty()) md << "None.\n";
  for (std::size_t k : failed) {
    md << "- `" << (*run.runs)[k].dir << "` (" << to_string((*run.records)[k].verdict)
       << "): " << failure_text(run, k) << "\n";
  }
  return md.str();
}

std::string report_html(const SuiteRun& run, const std::vector<Plot>& plots) {
  const Totals t = totals_of(*run.records);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Suite "
    << markup_escape(run.suite->name) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:1.5em;color:#222}\n"
    << "table{border-collapse:collapse;font-size:0.9em}\n"
    << "th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:left}\n"
    << "th{background:#eee}\ntr.bad td{background:#fde2e1}\n"
    << ".plot{display:inline-block;width:48%;min-width:420px;vertical-align:top}\n"
    << ".plot svg{width:100%;height:auto}\n</style>\n</head>\n<body>\n";
  h << "<h1>Suite " << markup_escape(run.suite->name) << "</h1>\n<p>Mode " << to_string(run.mode)
    << ", " << run.runs->size() << " runs, started " << markup_escape(run.started) << ", "
    << fmt(run.seconds) << " s. Totals: " << t.pass << " pass, " << t.fail << " fail, " << t.error
    << " error, " << t.expected_fail << " expected-fail, " << t.unexpected_pass
    << " unexpected-pass, " << t.skipped
    << " skipped.</p>\n<p>Figures: median over the seeds, the worst (largest) in "
       "parentheses.</p>\n";
  const bool sweeps = any_sweep(run);
  h << "<table>\n<tr><th>case</th><th>scenario</th>" << (sweeps ? "<th>sweep</th>" : "")
    << "<th>runs</th>";
  for (const Column& c : kColumns) h << "<th>" << c.title << "</th>";
  h << "<th>outputs</th></tr>\n";
  for (const Group& g : group_runs(*run.runs)) {
    bool bad = false;
    for (std::size_t k : g.runs) {
      const Verdict v = (*run.records)[k].verdict;
      bad = bad || is_failure(v) || v == Verdict::kError;
    }
    h << "<tr" << (bad ? " class=\"bad\"" : "") << "><td>" << markup_escape(case_title(run, g))
      << "</td><td>" << markup_escape((*run.bases)[g.scenario_index].name) << "</td>";
    if (sweeps) h << "<td>" << markup_escape(sweep_label(run, g)) << "</td>";
    h << "<td>" << verdict_counts(run, g) << "</td>";
    for (const Column& c : kColumns)
      h << "<td>" << markup_escape(cell(run, g, c.figure)) << "</td>";
    h << "<td>" << html_outputs(run, g) << "</td></tr>\n";
  }
  h << "</table>\n<h2>Failures</h2>\n";
  const std::vector<std::size_t> failed = failures(run);
  if (failed.empty()) h << "<p>None.</p>\n";
  if (!failed.empty()) h << "<ul>\n";
  for (std::size_t k : failed) {
    h << "<li><code>" << markup_escape((*run.runs)[k].dir) << "</code> ("
      << to_string((*run.records)[k].verdict) << "): " << markup_escape(failure_text(run, k))
      << "</li>\n";
  }
  if (!failed.empty()) h << "</ul>\n";
  h << "<h2>Plots</h2>\n";
  if (plots.empty()) h << "<p>No plots (see the suite's warnings).</p>\n";
  for (std::size_t k = 0; k < plots.size(); ++k) {
    std::ifstream in(plots[k].svg);
    std::ostringstream svg;
    svg << in.rdbuf();
    // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "p" + std::string.
    std::string prefix = "p";
    prefix += std::to_string(k);
    prefix += '_';
    h << "<div class=\"plot\"><h3>" << markup_escape(plots[k].title) << "</h3>\n"
      << inline_svg(svg.str(), prefix) << "\n</div>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace bpe::suite

// The suite's plots: data files and one gnuplot script for the whole suite, run once (a gnuplot
// per plot would cost more than the runs of a small suite).

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "bpe/suite/outputs.hpp"
#include "groups.hpp"

namespace bpe::suite {

namespace fs = std::filesystem;
using namespace detail;

namespace {

/// A series in SVG costs bytes per point: a plot keeps at most this many.
constexpr std::size_t kMaxPoints = 500;

const char* kTerminal = "set terminal svg size 760,420 font 'Helvetica,12' background rgb 'white'";
const char* kBandColour = "#c6dbef";
const char* kLineColour = "#08519c";
const char* kFaultColour = "#f6d0cc";

std::string gp_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string quote(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

std::string num(double x) {
  if (!std::isfinite(x)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

/// y of the series (t, y) at time t, linear between samples, clamped at the ends.
double value_at(const std::vector<double>& ts, const std::vector<double>& ys, double t) {
  const auto it = std::lower_bound(ts.begin(), ts.end(), t);
  if (it == ts.begin()) return ys.front();
  if (it == ts.end()) return ys.back();
  const std::size_t k = static_cast<std::size_t>(it - ts.begin());
  const double t0 = ts[k - 1], t1 = ts[k];
  const double w = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
  return ys[k - 1] + w * (ys[k] - ys[k - 1]);
}

struct Band {
  std::vector<double> t, median, lo, hi;
};

/// Median and min-max over the runs at the first run's times, then thinned to kMaxPoints
/// buckets: the band keeps each bucket's extremes (a spike stays visible), the median its middle.
Band aggregate(const std::vector<const RunRecord*>& recs) {
  Band full;
  const std::vector<double>& grid = recs.front()->t;
  std::vector<double> v(recs.size());
  for (double t : grid) {
    for (std::size_t j = 0; j < recs.size(); ++j) v[j] = value_at(recs[j]->t, recs[j]->err_p, t);
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    full.t.push_back(t);
    full.median.push_back(n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
    full.lo.push_back(v.front());
    full.hi.push_back(v.back());
  }
  const std::size_t step = (grid.size() + kMaxPoints - 1) / kMaxPoints;
  if (step <= 1) return full;
  Band thin;
  for (std::size_t a = 0; a < grid.size(); a += step) {
    const std::size_t b = std::min(grid.size(), a + step);
    const std::size_t mid = (a + b) / 2;
    thin.t.push_back(full.t[mid]);
    thin.median.push_back(full.median[mid]);
    thin.lo.push_back(*std::min_element(full.lo.begin() + a, full.lo.begin() + b));
    thin.hi.push_back(*std::max_element(full.hi.begin() + a, full.hi.begin() + b));
  }
  return thin;
}

/// The judged runs (with a series) of one case x scenario, per sweep value (one entry without a
/// sweep), in sweep order.
std::vector<std::vector<const RunRecord*>> judged(const SuiteRun& run, std::size_t ci,
                                                  std::size_t si, std::size_t values) {
  std::vector<std::vector<const RunRecord*>> out(values);
  for (std::size_t k = 0; k < run.runs->size(); ++k) {
    const RunSpec& r = (*run.runs)[k];
    const RunRecord& rec = (*run.records)[k];
    if (r.case_index != ci || r.scenario_index != si || !rec.figures || rec.t.empty()) continue;
    out[r.sweep_index < 0 ? 0 : static_cast<std::size_t>(r.sweep_index)].push_back(&rec);
  }
  return out;
}

/// The fault windows of a case on a scenario, clipped to the run, as gnuplot rectangles.
std::string fault_objects(const Scenario& s) {
  std::ostringstream g;
  int id = 1;
  for (const FaultSpec& f : s.faults) {
    const double from = std::max(0.0, f.from);
    const double until = std::min(s.duration, f.until);
    if (!(until > from)) {
      // An instant (crash without a window) still gets a visible line.
      g << "set arrow " << id++ << " from first " << num(from) << ", graph 0 to first "
        << num(from) << ", graph 1 nohead lc rgb '#d62728' lw 1.5 back\n";
      continue;
    }
    g << "set object " << id++ << " rect from first " << num(from) << ", graph 0 to first "
      << num(until) << ", graph 1 behind fc rgb '" << kFaultColour << "' fs solid 0.6 noborder\n";
  }
  return g.str();
}

const Scenario* scenario_of(const SuiteRun& run, std::size_t ci, std::size_t si) {
  for (const RunSpec& r : *run.runs) {
    if (r.case_index == ci && r.scenario_index == si && !r.skipped) return &r.scenario;
  }
  return nullptr;
}

std::string header(const std::string& svg, const std::string& title, const std::string& xlabel) {
  std::ostringstream g;
  g << "reset\n"
    << kTerminal << "\nset output " << gp_string(svg) << "\n"
    << "set title " << gp_string(title) << " noenhanced\n"
    << "set xlabel " << gp_string(xlabel) << " noenhanced\nset ylabel 'err_p' noenhanced\n"
    << "set logscale y\nset format y '10^{%L}'\nset grid\nset key top right\n"
    << "pos(x) = (x > 0 ? x : NaN)\n";
  return g.str();
}

/// err_p against time: one case on one scenario, median and band over seeds (one median per
/// value for a sweep).
std::string time_plot(const SuiteRun& run, const CaseSpec& c, const std::string& scen,
                      const Scenario& s, const std::vector<std::vector<const RunRecord*>>& sets,
                      const fs::path& dir, const std::string& stem) {
  std::ofstream dat(dir / (stem + ".dat"));
  dat << "# t median min max (err_p over seeds)" << (c.sweep ? ", one block per sweep value" : "")
      << "\n";
  std::vector<std::string> titles;
  for (std::size_t v = 0; v < sets.size(); ++v) {
    if (sets[v].empty()) continue;
    const Band b = aggregate(sets[v]);
    for (std::size_t k = 0; k < b.t.size(); ++k) {
      dat << num(b.t[k]) << ' ' << num(b.median[k]) << ' ' << num(b.lo[k]) << ' ' << num(b.hi[k])
          << '\n';
    }
    dat << "\n\n";
    titles.push_back(c.sweep ? c.sweep->key + " = " + c.sweep->values[v].Scalar() : "");
  }
  if (titles.empty()) return "";
  const std::string data = gp_string(stem + ".dat");
  std::ostringstream g;
  g << header(stem + ".svg", c.name + " on " + scen + " (" + std::to_string(run.suite->seeds.size()) +
                                 " seeds)", "t (s)")
    << fault_objects(s) << "plot ";
  if (!c.sweep) {
    g << data << " index 0 using 1:(pos($3)):(pos($4)) with filledcurves fc rgb '" << kBandColour
      << "' title 'min-max over seeds' noenhanced, \\\n  " << data << " index 0 using 1:(pos($2)) with lines lw 2 lc rgb '"
      << kLineColour << "' title 'median' noenhanced";
  } else {
    for (std::size_t k = 0; k < titles.size(); ++k) {
      g << (k ? ", \\\n  " : "") << data << " index " << k << " using 1:(pos($2)) with lines lw 1.5 title "
        << gp_string(titles[k]) << " noenhanced";
    }
  }
  if (!s.faults.empty()) {
    g << ", \\\n  1/0 with boxes fs solid 0.6 fc rgb '" << kFaultColour << "' title 'fault windows' noenhanced";
  }
  g << "\nset output\n";
  return g.str();
}

bool is_number(const std::string& s, double& x) {
  char* end = nullptr;
  x = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(x);
}

/// Final and RMS err_p against the swept value, median and min-max over seeds.
std::string sweep_plot(const CaseSpec& c, const std::string& scen,
                       const std::vector<std::vector<const RunRecord*>>& sets, const fs::path& dir,
                       const std::string& stem) {
  bool numeric = true;
  for (const YAML::Node& v : c.sweep->values) {
    double x = 0.0;
    numeric = numeric && is_number(v.Scalar(), x);
  }
  std::ofstream dat(dir / (stem + ".dat"));
  dat << "# value final_median final_min final_max rms_median rms_min rms_max label\n";
  int rows = 0;
  for (std::size_t v = 0; v < sets.size(); ++v) {
    if (sets[v].empty()) continue;
    std::vector<double> fin, rms;
    for (const RunRecord* r : sets[v]) {
      fin.push_back(r->figures->final_err_p);
      rms.push_back(r->figures->rms_err_p);
    }
    const auto f = *stat_of(fin);
    const auto q = *stat_of(rms);
    double x = static_cast<double>(v);
    if (numeric) is_number(c.sweep->values[v].Scalar(), x);
    dat << num(x) << ' ' << num(f.median) << ' ' << num(*std::min_element(fin.begin(), fin.end()))
        << ' ' << num(f.worst) << ' ' << num(q.median) << ' '
        << num(*std::min_element(rms.begin(), rms.end())) << ' ' << num(q.worst) << ' '
        << c.sweep->values[v].Scalar() << '\n';
    ++rows;
  }
  if (rows == 0) return "";
  const std::string data = gp_string(stem + ".dat");
  const std::string xtic = numeric ? "" : ":xtic(8)";
  std::ostringstream g;
  g << header(stem + ".svg", c.name + " on " + scen + ": err_p against " + c.sweep->key,
              c.sweep->key)
    << "set key top left\nset offsets graph 0.02, graph 0.02, 0, 0\n"
    << "plot " << data << " using 1:(pos($3)):(pos($4)) with filledcurves fc rgb '" << kBandColour
    << "' title 'final err_p min-max' noenhanced, \\\n  " << data << " using 1:(pos($2))" << xtic
    << " with linespoints lw 2 pt 7 lc rgb '" << kLineColour << "' title 'final err_p median' noenhanced, \\\n  "
    << data << " using 1:(pos($6)):(pos($5)):(pos($7)) with yerrorlines lw 1.5 pt 6 dt 2 lc rgb '#e6550d' "
       "title 'rms err_p (last 20%) median, min-max' noenhanced\nset output\n";
  return g.str();
}

/// The gnuplot program: an absolute or relative path as given, else the first one on PATH.
std::optional<fs::path> find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return fs::exists(name) ? std::optional<fs::path>(name) : std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string d;
  while (std::getline(dirs, d, ':')) {
    const fs::path p = fs::path(d.empty() ? "." : d) / name;
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0) return p;
  }
  return std::nullopt;
}

}  // namespace

PlotResult make_plots(const SuiteRun& run, const std::string& out_dir, const std::string& gnuplot) {
  PlotResult result;
  const std::optional<fs::path> program = find_program(gnuplot);
  if (!program) {
    result.warnings.push_back("gnuplot not found (" + gnuplot + "): the reports have no plots");
    return result;
  }
  const fs::path dir = fs::absolute(fs::path(out_dir) / "plots");
  fs::create_directories(dir);
  std::ostringstream script;
  script << "# Generated by bpe-suite: run `gnuplot plots.gp` in this folder to redraw.\n";
  std::vector<Plot> planned;
  const auto& bases = *run.bases;
  for (std::size_t ci = 0; ci < run.suite->cases.size(); ++ci) {
    const CaseSpec& c = run.suite->cases[ci];
    for (std::size_t si = 0; si < bases.size(); ++si) {
      const Scenario* s = scenario_of(run, ci, si);
      if (s == nullptr) continue;  // skipped in this mode
      const auto sets = judged(run, ci, si, c.sweep ? c.sweep->values.size() : 1);
      const std::string stem = c.name + "__" + bases[si].name;
      const std::string t = time_plot(run, c, bases[si].name, *s, sets, dir, stem);
      if (!t.empty()) {
        script << t;
        planned.push_back({ci, si, c.name + " on " + bases[si].name, (dir / (stem + ".svg")).string()});
      }
      if (c.sweep) {
        const std::string w = sweep_plot(c, bases[si].name, sets, dir, stem + "__sweep");
        if (!w.empty()) {
          script << w;
          planned.push_back({ci, si, c.name + " on " + bases[si].name + ": against " + c.sweep->key,
                             (dir / (stem + "__sweep.svg")).string()});
        }
      }
    }
  }
  {
    std::ofstream f(dir / "plots.gp");
    f << script.str();
    if (!f.flush()) throw std::runtime_error("cannot write " + (dir / "plots.gp").string());
  }
  const std::string cmd = "cd " + quote(dir) + " && " + quote(*program) +
                          " plots.gp > gnuplot.log 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    result.warnings.push_back("gnuplot failed (status " + std::to_string(rc) + "), see " +
                              (dir / "gnuplot.log").string());
  }
  for (const Plot& p : planned) {
    if (fs::exists(p.svg)) result.plots.push_back(p);
  }
  std::error_code ec;
  if (rc == 0 && fs::file_size(dir / "gnuplot.log", ec) == 0) fs::remove(dir / "gnuplot.log", ec);
  return result;
}

std::string inline_svg(const std::string& svg_text, const std::string& prefix) {
  const std::size_t start = svg_text.find("<svg");
  std::string text = start == std::string::npos ? svg_text : svg_text.substr(start);
  std::set<std::string> ids;
  const std::regex id_re("\\bid=(['\"])([^'\"]+)\\1");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), id_re); it != std::sregex_iterator();
       ++it) {
    ids.insert((*it)[2].str());
  }
  // id='X' -> id='pK_X'; '#X' in references (href, url(#X)) -> '#pK_X'. Colours (#ffffff) are
  // not ids and stay.
  std::string out;
  out.reserve(text.size() + 64 * ids.size());
  for (std::size_t k = 0; k < text.size();) {
    if (text.compare(k, 4, "id=\"") == 0 || text.compare(k, 4, "id='") == 0) {
      const std::size_t end = text.find(text[k + 3], k + 4);
      if (end != std::string::npos && ids.count(text.substr(k + 4, end - k - 4)) > 0 &&
          (k == 0 || !std::isalnum(static_cast<unsigned char>(text[k - 1])))) {
        out += text.substr(k, 4) + prefix;
        k += 4;
        continue;
      }
    }
    if (text[k] == '#' && k > 0 && (text[k - 1] == '\'' || text[k - 1] == '"' || text[k - 1] == '(')) {
      std::size_t end = k + 1;
      while (end < text.size() && text[end] != '\'' && text[end] != '"' && text[end] != ')') ++end;
      if (ids.count(text.substr(k + 1, end - k - 1)) > 0) {
        out += "#" + prefix;
        ++k;
        continue;
      }
    }
    out += text[k++];
  }
  return out;
}

}  // namespace bpe::suite

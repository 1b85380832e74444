#include "bpe/report/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "bpe/dashboard/page.hpp"

namespace bpe::report {

namespace fs = std::filesystem;

namespace {

// The shortest text that reads back to the same double (std::to_chars): equal runs give equal
// bytes, and a reader (strtod) gets the exact value back.
void append_number(std::string& out, double x) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, res.ptr);
}

// Writes to a temporary name in the same directory, then renames (atomic on POSIX).
void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " +
                             ec.message());
}

const char* time_model_name(TimeModel m) {
  return m == TimeModel::kContinuous ? "continuous" : "sampled";
}

// JSON can hold no infinity or NaN: those become null.
nlohmann::json number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

// Time to reach a fraction of the initial error; null when the run never stays below it.
nlohmann::json settle_time(double t) { return t < 0.0 ? nlohmann::json(nullptr) : number(t); }

std::string quote(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) {
    if (c == '\'') {
      s += "'\\''";
    } else {
      s += c;
    }
  }
  return s + "'";
}

std::string gp_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The fault windows shaded behind every plot (light red), each labelled with its kind.
std::string fault_shading(const Scenario& s) {
  std::ostringstream g;
  int obj = 0;
  for (const FaultSpec& f : s.faults) {
    const double until = std::isfinite(f.until) ? f.until : s.duration;
    if (until <= f.from) continue;
    ++obj;
    g << "set object " << obj << " rect from " << f.from << ", graph 0 to " << until
      << ", graph 1 fc rgb '#f4c7c3' fs solid 0.35 noborder behind\n"
      << "set label " << obj << " " << gp_string(to_string(f.kind)) << " at " << f.from
      << ", graph 0.97 offset 0.3,0 font ',9' noenhanced\n";
  }
  return g.str();
}

// The agents drawn in agents.png (0-based): every agent up to kMaxAgentPanels, else the
// kMaxAgentPanels with the largest final err_p (ties: the lower index), in index order.
std::vector<int> plotted_agents(const std::vector<Row>& rows, int n) {
  std::vector<int> a(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) a[static_cast<std::size_t>(i)] = i;
  if (n <= kMaxAgentPanels || rows.empty()) {
    if (n > kMaxAgentPanels) a.resize(kMaxAgentPanels);
    return a;
  }
  const Row& last = rows.back();
  std::stable_sort(a.begin(), a.end(), [&](int x, int y) {
    return last.err_p_i[static_cast<std::size_t>(x)] > last.err_p_i[static_cast<std::size_t>(y)];
  });
  a.resize(kMaxAgentPanels);
  std::sort(a.begin(), a.end());
  return a;
}

// The columns of one row that a plot uses: t, then the four norms (no agents given) or per
// plotted agent its four.
void plot_values(const Row& r, const std::vector<int>& agents, std::vector<double>& v) {
  if (agents.empty()) {
    v.assign({r.t, r.err_p, r.err_v, r.track_p, r.track_v});
    return;
  }
  v.assign({r.t});
  for (int i : agents) {
    const auto k = static_cast<std::size_t>(i);
    v.insert(v.end(), {r.err_p_i[k], r.err_v_i[k], r.track_p_i[k], r.track_v_i[k]});
  }
}

void append_row(std::string& out, const std::vector<double>& v) {
  for (std::size_t c = 0; c < v.size(); ++c) {
    if (c > 0) out += ',';
    append_number(out, v[c]);
  }
  out += '\n';
}

// The plots' data: the plotted columns of every row when there are at most 2 `buckets` rows;
// otherwise the rows are cut into `buckets` runs of consecutive rows, and each run gives two
// rows, at its first and its last instant, with per column the smallest and the largest positive
// value of the run (the log axis shows only positive values; 0 if the run has none), in the
// order of the run's direction. A run spans less than a pixel of the plots, so the lines cover
// the same pixels as those of every row.
std::string plot_data(const std::vector<Row>& rows, const std::vector<int>& agents,
                      std::size_t buckets) {
  std::string out;
  std::vector<double> v, lo, hi;
  const std::size_t N = rows.size();
  if (N <= 2 * buckets) {
    for (const Row& r : rows) {
      plot_values(r, agents, v);
      append_row(out, v);
    }
    return out;
  }
  std::vector<double> head, tail;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t first = b * N / buckets, last = (b + 1) * N / buckets - 1;
    for (std::size_t k = first; k <= last; ++k) {
      plot_values(rows[k], agents, v);
      if (k == first) {
        lo.assign(v.size(), 0.0);
        hi.assign(v.size(), 0.0);
        head = v;
      }
      for (std::size_t c = 1; c < v.size(); ++c) {
        if (!(v[c] > 0.0) || !std::isfinite(v[c])) continue;
        lo[c] = lo[c] > 0.0 ? std::min(lo[c], v[c]) : v[c];
        hi[c] = std::max(hi[c], v[c]);
      }
    }
    // A falling run goes from its largest to its smallest value, a rising one the other way, so
    // that the line keeps its direction inside the run (no zigzag).
    tail = v;
    for (std::size_t c = 1; c < v.size(); ++c) {
      if (head[c] > tail[c]) std::swap(lo[c], hi[c]);
    }
    lo[0] = rows[first].t;
    hi[0] = rows[last].t;
    append_row(out, lo);
    append_row(out, hi);
  }
  return out;
}

std::string plot_script(const fs::path& dir, const Scenario& s, bool controlled,
                        const std::vector<int>& agents) {
  const std::string csv = gp_string((dir / "plots.csv").string());
  const std::string agents_csv = gp_string((dir / "plots-agents.csv").string());
  std::ostringstream g;
  g << "# Generated by bpe: error norms on a log axis (the paper's Figs. 2-4); fault windows\n"
    << "# shaded. Data: plots.csv (t, the four norms) and plots-agents.csv (t, then per plotted\n"
    << "# agent its four), at most 2 rows per pixel: the smallest and largest value of each run\n"
    << "# of samples (the full series is timeseries.csv). gnuplot plots.gp draws every plot;\n"
    << "# -e \"part='norms'\" (with trajectories.png), -e \"part='agents'\" or -e "
       "\"part='paths'\"\n"
    << "# one part; trajectories.png from trajectories.csv (the sampled positions).\n"
    << "if (!exists('part')) part = 'all'\n"
    << "set datafile separator ','\n"
    << "set logscale y\nset format y '10^{%L}'\nset grid\nset key top right\n"
    << "set xlabel 't (s)'\n"
    << "pos(x) = (x > 0 ? x : NaN)\n"
    << fault_shading(s);
  g << "if (part eq 'all' || part eq 'norms') {\n"
    << "set terminal pngcairo size 1000,600 enhanced\n"
    << "set output " << gp_string((dir / "errors.png").string()) << "\n"
    << "set title " << gp_string(s.name + ": estimation errors") << " noenhanced\n"
    << "plot " << csv << " using 1:(pos($2)) with lines lw 2 title '|{/Symbol d}_p|', \\\n     "
    << csv << " using 1:(pos($3)) with lines lw 2 title '|{/Symbol d}_v|'\n";
  if (controlled) {
    g << "set output " << gp_string((dir / "tracking.png").string()) << "\n"
      << "set title " << gp_string(s.name + ": tracking errors") << " noenhanced\n"
      << "plot " << csv << " using 1:(pos($4)) with lines lw 2 title '|p - p^*|', \\\n     " << csv
      << " using 1:(pos($5)) with lines lw 2 title '|v - v^*|'\n";
  }
  g << "}\nif (part eq 'all' || part eq 'agents') {\n";
  const int shown = static_cast<int>(agents.size());
  const int cols = shown <= 4 ? 2 : 3;
  const int rows = (shown + cols - 1) / cols;
  const std::string title = shown < s.n()
                                ? s.name + ": the " + std::to_string(shown) + " agents of " +
                                      std::to_string(s.n()) + " with the largest final error"
                                : s.name + ": per agent";
  g << "set terminal pngcairo size " << 500 * cols << "," << 350 * rows << " enhanced\n"
    << "set output " << gp_string((dir / "agents.png").string()) << "\n"
    << "set multiplot layout " << rows << "," << cols << " title " << gp_string(title)
    << " noenhanced\n";
  for (int q = 0; q < shown; ++q) {
    const int c = 2 + 4 * q;  // err_p column of the q-th plotted agent (1-based)
    g << "set title 'agent " << agents[static_cast<std::size_t>(q)] + 1 << "'\n"
      << "plot " << agents_csv << " using 1:(pos($" << c
      << ")) with lines title '|{/Symbol d}_p|', " << agents_csv << " using 1:(pos($" << c + 1
      << ")) with lines title '|{/Symbol d}_v|'";
    if (controlled) {
      g << ", " << agents_csv << " using 1:(pos($" << c + 2 << ")) with lines title '|p - p^*|', "
        << agents_csv << " using 1:(pos($" << c + 3 << ")) with lines title '|v - v^*|'";
    }
    g << "\n";
  }
  g << "unset multiplot\nset output\n}\n";
  return g.str();
}

// trajectories.csv: t, then per drawn vehicle its true, estimated and desired position (d
// columns each), one row per sampled instant.
std::string trajectory_csv(const PathRecord& tr, int shown) {
  std::string out = "t";
  const char* axes = "xyz";
  for (int i = 1; i <= shown; ++i) {
    for (const char* what : {"p", "p_hat", "p_star"}) {
      for (int c = 0; c < tr.d; ++c) {
        out += std::string(",") + what + "_" + std::to_string(i) + "_" + axes[c];
      }
    }
  }
  out += '\n';
  std::vector<double> v;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    v.assign({tr.t[k]});
    for (int i = 0; i < shown; ++i) {
      for (const Vec* x : {&tr.p[k], &tr.p_hat[k], &tr.p_star[k]}) {
        for (int c = 0; c < tr.d; ++c) v.push_back((*x)[tr.d * i + c]);
      }
    }
    append_row(out, v);
  }
  return out;
}

// plots-paths.csv, the data of trajectories.png: per drawn vehicle and path kind (true,
// estimated, desired when `controlled`), in the order of the plot, one data set (two blank lines
// apart) of rows x, y[, z] in 7 significant digits (a pixel is about 1/1000 of the plot). Each
// path's plot element reads its own data set (`index`): before, every element read
// trajectories.csv whole (128 to 192 passes over a 5 MB file for 64 vehicles: 2.8 s of gnuplot).
std::string paths_plot_data(const PathRecord& tr, int shown, bool controlled) {
  std::string out;
  char buf[32];
  const int kinds = controlled ? 3 : 2;
  out.reserve(static_cast<std::size_t>(kinds * shown) * tr.t.size() * (11 * tr.d + 1));
  for (int i = 0; i < shown; ++i) {
    for (int w = 0; w < kinds; ++w) {
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        const Vec& x = w == 0 ? tr.p[k] : (w == 1 ? tr.p_hat[k] : tr.p_star[k]);
        for (int c = 0; c < tr.d; ++c) {
          if (c > 0) out += ',';
          const auto res =
              std::to_chars(buf, buf + sizeof buf, x[tr.d * i + c], std::chars_format::general, 7);
          out.append(buf, res.ptr);
        }
        out += '\n';
      }
      out += "\n\n";
    }
  }
  return out;
}

// The part 'paths' of plots.gp: trajectories.png from plots-paths.csv, one colour per vehicle;
// true solid, estimate dashed, desired dotted; 3-D in a perspective view (splot).
std::string trajectory_script(const fs::path& dir, const Scenario& s, int shown, bool controlled) {
  const std::string csv = gp_string((dir / "plots-paths.csv").string());
  const int d = s.d;
  std::ostringstream g;
  g << "if (part eq 'all' || part eq 'norms' || part eq 'paths') {\n"
    << "reset\nset datafile separator ','\nset key outside right top\nset grid\n"
    << "set terminal pngcairo size 1000,800 enhanced\n"
    << "set output " << gp_string((dir / "trajectories.png").string()) << "\n";
  const std::string title = s.name + ": true (solid), estimated (dashed)" +
                            (controlled ? ", desired (dotted)" : "") + " paths" +
                            (shown < s.n() ? " of the first " + std::to_string(shown) + " of " +
                                                 std::to_string(s.n()) + " vehicles"
                                           : "");
  g << "set title " << gp_string(title) << " noenhanced\n";
  if (d == 2) {
    g << "set size ratio -1\nset xlabel 'x'\nset ylabel 'y'\nplot ";
  } else {
    g << "set view 60,30\nset view equal xy\nset xlabel 'x'\nset ylabel 'y'\nset zlabel 'z'\n"
      << "set ticslevel 0\nsplot ";
  }
  const std::string cols = d == 3 ? "1:2:3" : "1:2";
  const int kinds = controlled ? 3 : 2;
  for (int i = 0; i < shown; ++i) {
    for (int w = 0; w < kinds; ++w) {
      const char* dash = w == 0 ? "1" : (w == 1 ? "2" : "3");
      const char* lw = w == 0 ? "2" : "1.5";
      g << (i == 0 && w == 0 ? "" : ", \\\n     ") << csv << " index " << i * kinds + w << " using "
        << cols << " with lines lc " << (i % 8) + 1 << " dt " << dash << " lw " << lw << " title "
        << gp_string(w == 0 ? "vehicle " + std::to_string(i + 1) : "");
    }
  }
  g << "\nset output\n}\n";
  return g.str();
}

}  // namespace

std::string timeseries_csv(const std::vector<Row>& rows, int n, bool held_column,
                           bool agent_columns) {
  if (!agent_columns) n = 0;
  std::string out = "t,err_p,err_v,track_p,track_v";
  for (int i = 1; i <= n; ++i) {
    const std::string k = std::to_string(i);
    out += ",err_p_" + k + ",err_v_" + k + ",track_p_" + k + ",track_v_" + k;
  }
  if (held_column) out += ",held";
  out += '\n';
  out.reserve(out.size() + rows.size() * (5 + 4 * static_cast<std::size_t>(n)) * 24);
  for (const Row& r : rows) {
    append_number(out, r.t);
    for (double x : {r.err_p, r.err_v, r.track_p, r.track_v}) {
      out += ',';
      append_number(out, x);
    }
    for (int i = 0; i < n; ++i) {
      for (double x : {r.err_p_i[i], r.err_v_i[i], r.track_p_i[i], r.track_v_i[i]}) {
        out += ',';
        append_number(out, x);
      }
    }
    if (held_column) {
      out += ',';
      out += std::to_string(r.held);  // appended piece by piece: GCC 12's -Wrestrict false alarm
    }
    out += '\n';
  }
  return out;
}

std::string agents_csv(const std::vector<Row>& rows, int n) {
  std::string out =
      "agent,err_p_final,err_v_final,track_p_final,track_v_final,err_p_max,err_p_rms_last20\n";
  if (rows.empty()) return out;
  // The last 20% of the run's time, as in summary.json's rms_last20.
  const double from = rows.back().t - 0.2 * (rows.back().t - rows.front().t);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Row& last = rows.back();
    double peak = 0.0, sq = 0.0;
    std::size_t count = 0;
    for (const Row& r : rows) {
      const double e = r.err_p_i[k];
      peak = std::max(peak, e);
      if (r.t >= from) {
        sq += e * e;
        ++count;
      }
    }
    out += std::to_string(i + 1);
    for (double x : {last.err_p_i[k], last.err_v_i[k], last.track_p_i[k], last.track_v_i[k], peak,
                     count > 0 ? std::sqrt(sq / static_cast<double>(count)) : 0.0}) {
      out += ',';
      append_number(out, x);
    }
    out += '\n';
  }
  return out;
}

bool has_process_faults(const Scenario& s) {
  return std::any_of(s.faults.begin(), s.faults.end(),
                     [](const FaultSpec& f) { return f.process_fault(); });
}

nlohmann::ordered_json faults_json(const Scenario& s, const RunSummary& summary) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  auto opt_time = [](double x) { return x < 0.0 ? nlohmann::json(nullptr) : number(x); };
  for (const FaultWindowMetrics& m : summary.faults) {
    const FaultSpec& f = s.faults.at(static_cast<std::size_t>(m.fault));
    nlohmann::ordered_json e = {{"fault", m.fault},
                                {"kind", m.kind},
                                {"label", m.label},
                                {"from", number(m.from)},
                                {"until", number(m.until)},
                                {"emulated", f.emulated},
                                {"rms_err_p", number(m.rms_err_p)},
                                {"peak_err_p", number(m.peak_err_p)},
                                {"err_p_end", number(m.err_p_end)},
                                {"reconverge_s", opt_time(m.reconverge_s)}};
    if (f.process_fault()) {
      e["agent"] = f.agent + 1;
      e["detect_s"] = opt_time(m.detect_s);
      e["back_t"] = opt_time(m.back_t);
    }
    out.push_back(std::move(e));
  }
  return out;
}

nlohmann::ordered_json link_windows_json(const Scenario& s, const LinkStats& l) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (std::size_t f = 0; f < l.windows.size() && f < s.faults.size(); ++f) {
    const FaultSpec& spec = s.faults[f];
    out.push_back({{"fault", f},
                   {"kind", to_string(spec.kind)},
                   {"from", number(spec.from)},
                   {"until", number(std::min(spec.until, s.duration))},
                   {"sent", l.windows[f].sent},
                   {"delivered", l.windows[f].delivered}});
  }
  return out;
}

std::string summary_json(const Scenario& s, const RunSummary& summary, const RunInfo& info,
                         const ReportOptions& opt) {
  nlohmann::ordered_json j;
  j["producer"] = opt.producer;
  j["scenario"] = s.name;
  j["source"] = s.source_path;
  j["settings"] = {
      {"seed", s.seed},
      {"time_model", time_model_name(s.time_model)},
      {"rate_hz", s.rate_hz},
      {"noise", s.noise_on},
      {"noise_sigma", s.noise_sigma},
      {"duration", s.duration},
      {"observer", s.observer == ObserverKind::kCentralized ? "centralized" : "decentralized"},
      {"motion", s.motion == MotionKind::kControlled ? "controlled" : "prescribed"}};
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
  for (const MetricSummary& m : summary.metrics) {
    metrics[m.name] = {{"initial", number(m.initial)},
                       {"final", number(m.final)},
                       {"max", number(m.max)},
                       {"t_10pct", settle_time(m.t_10pct)},
                       {"t_1pct", settle_time(m.t_1pct)},
                       {"rms_last20", number(m.rms_last20)}};
  }
  j["metrics"] = metrics;
  if (s.time_model == TimeModel::kContinuous) {
    j["integrator"] = {{"steps", info.integrator.steps},
                       {"rejected", info.integrator.rejected},
                       {"evaluations", info.integrator.evaluations}};
  } else {
    j["bus_samples"] = info.messages;
  }
  if (!summary.nodes.empty()) {
    nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
    for (const NodeStats& n : summary.nodes) {
      const StatusMsg& st = n.last;
      nlohmann::ordered_json links = nlohmann::ordered_json::array();
      for (const LinkStats& l : st.links) {
        links.push_back({{"sender", l.sender},
                         {"received", l.received},
                         {"delivered", l.delivered},
                         {"dropped", l.dropped},
                         {"rejected", l.rejected},
                         {"latency_p50", number(l.latency_p50)},
                         {"latency_p90", number(l.latency_p90)},
                         {"latency_p99", number(l.latency_p99)},
                         {"latency_mean", number(l.latency_mean)},
                         {"aoi_mean", number(l.aoi_mean)},
                         {"duplicates", l.duplicates},
                         {"superseded", l.superseded},
                         {"windows", link_windows_json(s, l)}});
      }
      nodes.push_back({{"sender", n.sender},
                       {"role", n.role},
                       {"tick", st.tick},
                       {"rejected", st.rejected},
                       {"rejected_by_kind", st.rejected_by_kind},
                       {"overruns", st.overruns},
                       {"received", st.received},
                       {"delivered", st.delivered},
                       {"dropped", st.dropped},
                       {"links", links}});
    }
    j["network"] = nodes;
  }
  if (!s.faults.empty()) {
    j["faults"] = faults_json(s, summary);
    nlohmann::ordered_json events = nlohmann::ordered_json::array();
    for (const ProcessEvent& e : summary.events) {
      events.push_back({{"agent", e.agent + 1}, {"event", e.lost ? "lost" : "back"}, {"t", e.t}});
    }
    j["process_events"] = events;
  }
  std::vector<std::string> warnings = s.warnings;
  warnings.insert(warnings.end(), summary.warnings.begin(), summary.warnings.end());
  j["warnings"] = warnings;
  j["resolved_scenario_yaml"] = to_yaml(s);
  return j.dump(2) + "\n";
}

ReportResult write_report(const std::string& dir_name, const Scenario& s,
                          const std::vector<Row>& rows, const RunSummary& summary,
                          const RunInfo& info, const ReportOptions& opt) {
  ReportResult r;
  const fs::path dir = fs::absolute(dir_name);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir.string() + ": " + ec.message());
  const bool agent_columns = s.n() <= opt.agent_columns_up_to;
  write_atomically(dir / "timeseries.csv",
                   timeseries_csv(rows, s.n(), has_process_faults(s), agent_columns));
  r.files.push_back((dir / "timeseries.csv").string());
  if (!agent_columns) {
    write_atomically(dir / "agents.csv", agents_csv(rows, s.n()));
    r.files.push_back((dir / "agents.csv").string());
  }
  write_atomically(dir / "summary.json", summary_json(s, summary, info, opt));
  r.files.push_back((dir / "summary.json").string());
  if (info.trajectory != nullptr) {
    nlohmann::json settings = {{"producer", opt.producer}};
    if (!info.mode.empty()) settings["mode"] = info.mode;
    const nlohmann::json head =
        info.page_head.empty() ? nlohmann::json(nullptr) : nlohmann::json::parse(info.page_head);
    dashboard::write_formation_html((dir / "formation.html").string(), s, rows, *info.trajectory,
                                    summary, settings, head, info.page_scripts);
    r.files.push_back((dir / "formation.html").string());
  }
  if (!opt.plots) return r;
  const int traj_shown = info.trajectory != nullptr && !info.trajectory->t.empty()
                             ? std::min(s.n(), kMaxTrajectoryAgents)
                             : 0;
  const bool controlled = s.motion == MotionKind::kControlled;
  if (traj_shown > 0) {
    write_atomically(dir / "trajectories.csv", trajectory_csv(*info.trajectory, traj_shown));
    r.files.push_back((dir / "trajectories.csv").string());
    write_atomically(dir / "plots-paths.csv",
                     paths_plot_data(*info.trajectory, traj_shown, controlled));
    r.files.push_back((dir / "plots-paths.csv").string());
  }
  const std::vector<int> agents = plotted_agents(rows, s.n());
  write_atomically(dir / "plots.csv", plot_data(rows, {}, kPlotBuckets));
  r.files.push_back((dir / "plots.csv").string());
  write_atomically(dir / "plots-agents.csv", plot_data(rows, agents, kAgentPlotBuckets));
  r.files.push_back((dir / "plots-agents.csv").string());
  write_atomically(dir / "plots.gp",
                   plot_script(dir, s, controlled, agents) +
                       (traj_shown > 0 ? trajectory_script(dir, s, traj_shown, controlled) : ""));
  r.files.push_back((dir / "plots.gp").string());
  // The norms' plots and agents.png by two gnuplot processes side by side (about half the wall
  // time on two cores); the exit status is the first failure's.
  const std::string gp = quote(dir / "plots.gp"), log = quote(dir / "gnuplot.log");
  const std::string cmd = "{ " + opt.gnuplot + " -e \"part='agents'\" " + gp + " 2>&1 & a=$!; " +
                          opt.gnuplot + " -e \"part='norms'\" " + gp + " 2>&1; b=$?; wait $a; " +
                          "a=$?; [ $b -eq 0 ] && exit $a; exit $b; } > " + log;
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    r.warnings.push_back("gnuplot failed (exit " + std::to_string(rc) + "), see " +
                         (dir / "gnuplot.log").string() + "; no plots");
    return r;
  }
  std::error_code rm;
  if (fs::file_size(dir / "gnuplot.log", rm) == 0) fs::remove(dir / "gnuplot.log", rm);
  for (const char* f : {"errors.png", "tracking.png", "agents.png", "trajectories.png"}) {
    if (fs::exists(dir / f)) r.files.push_back((dir / f).string());
  }
  return r;
}

}  // namespace bpe::report

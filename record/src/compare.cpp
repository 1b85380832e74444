#include "bpe/record/compare.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace bpe::record {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(cell);
  return out;
}

CompareMetric summarize(const std::vector<double>& t, const std::vector<double>& x) {
  CompareMetric m;
  if (x.empty()) return m;
  m.initial = x.front();
  m.final = x.back();
  double sum = 0.0;
  std::size_t count = 0;
  const double from = t.front() + 0.8 * (t.back() - t.front());
  for (std::size_t k = 0; k < x.size(); ++k) {
    m.max = std::max(m.max, x[k]);
    if (t[k] >= from) {
      sum += x[k] * x[k];
      ++count;
    }
  }
  m.rms_last20 = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
  return m;
}

std::string quoted(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'')
      o += "''";
    else
      o += c;
  }
  return o + "'";
}

}  // namespace

CompareEntry read_entry(const std::string& dir) {
  const fs::path file = fs::path(dir) / "timeseries.csv";
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ":0: cannot read (not a run directory?)");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(file.string() + ":1: empty file");
  const std::vector<std::string> head = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < head.size(); ++k) col[head[k]] = k;
  for (const char* need : {"t", "err_p", "err_v", "track_p", "track_v"}) {
    if (col.count(need) == 0) {
      throw std::runtime_error(file.string() + ":1: no column '" + need + "'");
    }
  }
  std::vector<double> t, ep, ev, tp, tv;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    auto get = [&](const char* name) {
      const std::size_t c = col[name];
      if (c >= cells.size()) {
        throw std::runtime_error(file.string() + ":" + std::to_string(lineno) + ": missing '" +
                                 name + "'");
      }
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (end == cells[c].c_str()) {
        throw std::runtime_error(file.string() + ":" + std::to_string(lineno) + ": '" + cells[c] +
                                 "' is not a number");
      }
      return v;
    };
    t.push_back(get("t"));
    ep.push_back(get("err_p"));
    ev.push_back(get("err_v"));
    tp.push_back(get("track_p"));
    tv.push_back(get("track_v"));
  }
  if (t.empty()) throw std::runtime_error(file.string() + ":2: no rows");
  CompareEntry e;
  e.dir = dir;
  e.label = fs::path(dir).lexically_normal().filename().string();
  if (e.label.empty()) e.label = fs::path(dir).lexically_normal().parent_path().filename().string();
  e.rows = t.size();
  e.duration = t.back() - t.front();
  e.err_p = summarize(t, ep);
  e.err_v = summarize(t, ev);
  e.track_p = summarize(t, tp);
  e.track_v = summarize(t, tv);
  return e;
}

std::string compare_table(const std::vector<CompareEntry>& entries) {
  std::ostringstream o;
  std::size_t w = 5;
  for (const CompareEntry& e : entries) w = std::max(w, e.label.size());
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-*s %6s %11s %11s %11s %11s %11s %11s\n", static_cast<int>(w),
                "run", "rows", "err_p final", "err_p rms20", "err_p max", "err_v final",
                "track_p fin", "track_p rms");
  o << buf;
  for (const CompareEntry& e : entries) {
    std::snprintf(buf, sizeof buf, "%-*s %6zu %11.4g %11.4g %11.4g %11.4g %11.4g %11.4g\n",
                  static_cast<int>(w), e.label.c_str(), e.rows, e.err_p.final, e.err_p.rms_last20,
                  e.err_p.max, e.err_v.final, e.track_p.final, e.track_p.rms_last20);
    o << buf;
  }
  return o.str();
}

std::vector<std::string> write_compare(const std::string& out,
                                       const std::vector<CompareEntry>& entries) {
  std::vector<std::string> warnings;
  fs::create_directories(out);
  {
    std::ofstream csv(fs::path(out) / "compare.csv");
    csv << "run,dir,rows,err_p_initial,err_p_final,err_p_max,err_p_rms_last20,err_v_final,"
           "err_v_rms_last20,track_p_final,track_p_rms_last20,track_v_final\n";
    for (const CompareEntry& e : entries) {
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "%s,%s,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                    e.label.c_str(), e.dir.c_str(), e.rows, e.err_p.initial, e.err_p.final,
                    e.err_p.max, e.err_p.rms_last20, e.err_v.final, e.err_v.rms_last20,
                    e.track_p.final, e.track_p.rms_last20, e.track_v.final);
      csv << buf;
    }
  }
  const fs::path gp = fs::path(out) / "compare.gp";
  {
    std::ofstream g(gp);
    g << "set terminal pngcairo size 1000,700\nset output "
      << quoted((fs::path(out) / "compare.png").string())
      << "\nset datafile separator ','\nset logscale y\nset grid\nset xlabel 't [s]'\n"
         "set multiplot layout 2,1\n";
    for (const auto& [title, column] : {std::pair{"err_p", 2}, std::pair{"err_v", 3}}) {
      g << "set ylabel '" << title << "'\nplot ";
      for (std::size_t k = 0; k < entries.size(); ++k) {
        g << (k > 0 ? ", " : "")
          << quoted((fs::absolute(entries[k].dir) / "timeseries.csv").string())
          << " every ::1 using 1:" << column << " with lines title " << quoted(entries[k].label);
      }
      g << "\n";
    }
    g << "unset multiplot\n";
  }
  std::string sh = "'";
  for (char c : gp.string()) sh += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const std::string cmd = "gnuplot " + sh + "' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) warnings.push_back("gnuplot failed: no compare.png");
  return warnings;
}

}  // namespace bpe::record

// bpe-suite SUITE.yaml [--out DIR] [--jobs N] [--mode sim|lockstep|realtime] [--case NAME]...
//           [--quiet] [--gnuplot PROGRAM]
// Runs every case of a suite on every scenario and seed, judges each run against the case's
// expectations and writes report.json, report.md, report.html and the plots into DIR (default
// out/suite-<name>). Exit 0: every run passed or failed as expected; 1: one failed; 2: a bad
// suite file or a run that could not be judged.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bpe/scenario/command_line.hpp"
#include "bpe/suite/expect.hpp"
#include "bpe/suite/outputs.hpp"
#include "bpe/suite/runner.hpp"
#include "bpe/suite/runs.hpp"
#include "bpe/suite/suite.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// Progress on stderr: on a terminal one line rewritten with \r; otherwise one line per finished
/// run, at most every 0.5 s (and the last one), so that logs stay short.
class Progress {
 public:
  Progress(std::size_t total, bool quiet)
      : total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), start_(Clock::now()) {}

  void finished(const std::string& label, bpe::suite::Verdict v) {
    ++done_;
    if (bpe::suite::is_failure(v) || v == bpe::suite::Verdict::kError) ++failures_;
    if (quiet_) return;
    const auto now = Clock::now();
    const bool last = done_ == total_;
    if (!last && now - last_ < std::chrono::milliseconds(tty_ ? 100 : 500)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    char head[96];
    std::snprintf(head, sizeof head, "[%zu/%zu] %d failed, %.1f s: ", done_, total_, failures_,
                  elapsed);
    std::string line = head + label + " " + bpe::suite::to_string(v);
    if (tty_) {
      // Pad over the previous line's tail.
      const std::size_t width = line.size();
      if (line.size() < shown_) line.append(shown_ - line.size(), ' ');
      shown_ = width;
      std::fprintf(stderr, "\r%s%s", line.c_str(), last ? "\n" : "");
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }

 private:
  std::size_t total_, done_ = 0, shown_ = 0;
  int failures_ = 0;
  bool quiet_, tty_;
  Clock::time_point start_, last_{};
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

/// Keeps only the cases named by --case (all of them without it).
/// @throws bpe::suite::SuiteError naming a case the suite does not have.
void select_cases(bpe::suite::SuiteSpec& suite, const std::vector<std::string>& only) {
  if (only.empty()) return;
  std::vector<bpe::suite::CaseSpec> kept;
  for (const std::string& name : only) {
    bool found = false;
    for (const bpe::suite::CaseSpec& c : suite.cases) {
      if (c.name != name) continue;
      found = true;
      const bool twice = std::any_of(kept.begin(), kept.end(),
                                     [&](const bpe::suite::CaseSpec& k) { return k.name == name; });
      if (!twice) kept.push_back(c);
    }
    if (!found) {
      std::string names;
      for (const bpe::suite::CaseSpec& c : suite.cases)
        names += (names.empty() ? "" : ", ") + c.name;
      throw bpe::suite::SuiteError(suite.path, 0,
                                   "--case " + name + ": no such case (the cases: " + names + ")");
    }
  }
  // In the suite's order, whatever the order of the options.
  std::vector<bpe::suite::CaseSpec> ordered;
  for (const bpe::suite::CaseSpec& c : suite.cases) {
    if (std::any_of(kept.begin(), kept.end(),
                    [&](const bpe::suite::CaseSpec& k) { return k.name == c.name; })) {
      ordered.push_back(c);
    }
  }
  suite.cases = std::move(ordered);
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bpe-suite: every case of a suite on every scenario and seed, judged against the "
      "case's expectations"};
  bpe::cli::add_version(app, "bpe-suite");
  std::string path, out_dir, mode_word, gnuplot = "gnuplot";
  std::optional<int> jobs;
  std::vector<std::string> only;
  bool quiet = false;
  app.add_option("suite", path, "suite YAML file")->required();
  app.add_option("--out", out_dir, "output directory (default out/suite-<name>)");
  app.add_option("--jobs", jobs,
                 "runs at a time (default: the number of cores; realtime: 1, since real-time "
                 "runs beside each other overrun their ticks)")
      ->check(bpe::cli::positive());
  app.add_option("--mode", mode_word, "sim, lockstep or realtime (default: the suite's, else sim)")
      ->check(CLI::IsMember({"sim", "lockstep", "realtime"}));
  app.add_option("--case", only, "run only this case (repeatable; default: every case)");
  app.add_option("--gnuplot", gnuplot, "gnuplot program (default: gnuplot on PATH)");
  app.add_flag("--quiet", quiet, "no progress lines");
  bool no_pages = false;
  app.add_flag("--no-pages", no_pages,
               "in process: no formation.html per run (faster, smaller; the reports link none)");
  CLI11_PARSE(app, argc, argv);

  bpe::suite::SuiteSpec suite;
  std::vector<bpe::suite::BaseScenario> bases;
  std::vector<bpe::suite::RunSpec> runs;
  bpe::suite::Mode mode = bpe::suite::Mode::kSim;
  try {
    suite = bpe::suite::load_suite(path);
    if (!mode_word.empty()) {
      mode = *bpe::suite::parse_mode(mode_word);
    } else if (suite.mode) {
      mode = *suite.mode;
    }
    select_cases(suite, only);
    bases = bpe::suite::load_scenarios(suite);
    runs = bpe::suite::expand(suite, bases, mode);
  } catch (const bpe::suite::SuiteError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  for (const auto& b : bases) {
    for (const std::string& w : b.parsed.warnings) {
      std::fprintf(stderr, "warning: %s: %s\n", b.name.c_str(), w.c_str());
    }
  }

  bpe::suite::RunnerOptions opt;
  opt.mode = mode;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  opt.jobs = jobs.value_or(mode == bpe::suite::Mode::kRealtime ? 1 : cores);
  opt.out_dir = out_dir.empty() ? "out/suite-" + suite.name : out_dir;
  opt.reconverge_factor = suite.reconverge_factor;
  opt.pages = !no_pages;
  if (mode != bpe::suite::Mode::kSim) {
    const fs::path launcher = self_dir() / "bpe-launch";
    if (!fs::exists(launcher)) {
      std::fprintf(stderr, "bpe-suite: %s not found (mode %s runs bpe-launch next to bpe-suite)\n",
                   launcher.c_str(), bpe::suite::to_string(mode));
      return 2;
    }
    opt.launcher = launcher.string();
  }

  std::size_t to_run = 0;
  for (const auto& r : runs) to_run += r.skipped ? 0 : 1;
  if (!quiet) {
    std::fprintf(stderr,
                 "bpe-suite: %s, %zu cases x %zu scenarios x %zu seeds = %zu runs (%zu "
                 "skipped in %s), %d at a time, into %s\n",
                 suite.name.c_str(), suite.cases.size(), bases.size(), suite.seeds.size(),
                 runs.size(), runs.size() - to_run, bpe::suite::to_string(mode), opt.jobs,
                 opt.out_dir.c_str());
  }

  Progress progress(runs.size(), quiet);
  bpe::suite::SuiteRun report;
  report.started = utc_now();
  const auto t0 = Clock::now();
  std::vector<bpe::suite::RunRecord> records;
  try {
    fs::create_directories(opt.out_dir);
    records = bpe::suite::run_suite(bases, runs, opt,
                                    [&](std::size_t k, const bpe::suite::RunRecord& rec) {
                                      progress.finished(runs[k].dir, rec.verdict);
                                    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bpe-suite: %s\n", e.what());
    return 2;
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  report.suite = &suite;
  report.bases = &bases;
  report.runs = &runs;
  report.records = &records;
  report.mode = mode;
  report.out_dir = opt.out_dir;

  const fs::path out = opt.out_dir;
  try {
    write_text(out / "report.json", bpe::suite::report_json(report));
    write_text(out / "report.md", bpe::suite::report_md(report));
    const bpe::suite::PlotResult plots = bpe::suite::make_plots(report, out.string(), gnuplot);
    for (const std::string& w : plots.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    write_text(out / "report.html", bpe::suite::report_html(report, plots.plots));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bpe-suite: %s\n", e.what());
    return 2;
  }

  const bpe::suite::Totals t = bpe::suite::totals_of(records);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& rec = records[k];
    if (rec.verdict == bpe::suite::Verdict::kError) {
      std::fprintf(stderr, "error: %s: %s\n", runs[k].dir.c_str(), rec.error.c_str());
    }
  }
  std::printf(
      "%s: %d pass, %d fail, %d error, %d expected-fail, %d unexpected-pass, %d skipped "
      "in %.1f s\nreports in %s (report.md, report.html, report.json)\n",
      suite.name.c_str(), t.pass, t.fail, t.error, t.expected_fail, t.unexpected_pass, t.skipped,
      report.seconds, out.c_str());
  return bpe::suite::exit_code(t);
}

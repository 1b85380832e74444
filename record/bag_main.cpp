// bpe-bag: what `./bpe bag info`, `./bpe replay` and `./bpe compare` run.
//   bpe-bag info RUN.db3
//   bpe-bag replay RUN.db3 [--observer centralized|decentralized] [--set key=value ...] [--out DIR]
//                          [--link-model]
//   bpe-bag compare DIR1 DIR2 ... [--out DIR]
//   bpe-bag play RUN.db3 [--rate X] [--topics a,b] [--domain D] [--partition P]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include "bpe/dds/error.hpp"
#include "bpe/record/bag.hpp"
#include "bpe/record/compare.hpp"
#include "bpe/record/play.hpp"
#include "bpe/record/replay.hpp"
#include "bpe/report/report.hpp"
#include "bpe/scenario/command_line.hpp"

namespace {

namespace fs = std::filesystem;

int info(const std::string& path) {
  const bpe::record::BagInfo i = bpe::record::bag_info(path);
  std::fputs(bpe::record::format_info(i).c_str(), stdout);
  return 0;
}

int replay(const std::string& path, const std::string& observer,
           const std::vector<std::string>& sets, std::string out, bool quiet, bool link_model) {
  bpe::record::ReplayOptions o;
  o.observer = observer;
  o.link_model = link_model;
  for (const std::string& kv : sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--set '" + kv + "': expected key=value (observer.edge.kappa=2)");
    }
    o.set.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  const bpe::record::BagReader bag(path);
  const bpe::record::ReplayResult r = bpe::record::replay(bag, o);
  if (r.first_tick > 0) {
    std::fprintf(stderr,
                 "warning: %s: the first recorded estimate of %s is of tick %lld (it joined late, "
                 "or the recorder missed the run's first ticks); its replayed node starts there, "
                 "from its initial estimate\n",
                 path.c_str(), r.first_late.c_str(), static_cast<long long>(r.first_tick));
  }
  if (!r.fallback.empty()) {
    std::fprintf(stderr,
                 "warning: %s: %s; the neighbour traffic and the sensing's arrival come from the "
                 "scenario's link model, not from the run's timing\n",
                 path.c_str(), r.fallback.c_str());
  }
  if (out.empty()) out = (fs::path(path).parent_path() / "replay").string();
  bpe::report::ReportOptions ro;
  ro.producer = "bpe replay";
  bpe::report::RunInfo info;
  info.messages = r.result.messages;
  const bpe::report::ReportResult files =
      bpe::report::write_report(out, r.scenario, r.result.rows, r.result.summary, info, ro);
  for (const std::string& w : files.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!quiet) {
    std::printf(
        "replay of %s (%s recording, %s observer): %llu sensing, %llu truth and %llu command "
        "samples, %lld (agent, tick) without recorded sensing\n",
        path.c_str(), r.mode.c_str(),
        r.scenario.observer == bpe::ObserverKind::kCentralized ? "centralized" : "decentralized",
        static_cast<unsigned long long>(r.sensing), static_cast<unsigned long long>(r.truth),
        static_cast<unsigned long long>(r.commands), static_cast<long long>(r.missing_sensing));
    if (r.timing == "recorded") {
      std::printf(
          "  timing: the run's (%llu node ticks; %llu newest samples a node had that the "
          "recording misses)\n",
          static_cast<unsigned long long>(r.node_ticks),
          static_cast<unsigned long long>(r.unrecorded));
    } else {
      std::printf("  timing: %s\n", r.timing.c_str());
    }
    for (const auto& x : r.result.summary.metrics) {
      if (x.initial == 0.0 && x.final == 0.0) continue;
      std::printf("  %-8s initial %.4g  final %.4g  rms(last 20%%) %.4g\n", x.name.c_str(),
                  x.initial, x.final, x.rms_last20);
    }
  }
  std::printf("outputs in %s\n", out.c_str());
  return 0;
}

int compare(const std::vector<std::string>& dirs, std::string out) {
  std::vector<bpe::record::CompareEntry> entries;
  for (const std::string& d : dirs) entries.push_back(bpe::record::read_entry(d));
  // Labels: the directory names, made unique with their parent's.
  for (std::size_t a = 0; a < entries.size(); ++a) {
    for (std::size_t b = a + 1; b < entries.size(); ++b) {
      if (entries[a].label == entries[b].label) {
        for (std::size_t c : {a, b}) {
          const fs::path p = fs::path(entries[c].dir).lexically_normal();
          entries[c].label = (p.parent_path().filename() / p.filename()).string();
        }
      }
    }
  }
  std::fputs(bpe::record::compare_table(entries).c_str(), stdout);
  if (out.empty()) out = "out/compare";
  for (const std::string& w : bpe::record::write_compare(out, entries)) {
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  }
  std::printf("outputs in %s (compare.csv, compare.png)\n", out.c_str());
  return 0;
}

int play(const std::string& path, bpe::record::PlayOptions o,
         const std::vector<std::string>& topics, const std::string& copies) {
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    throw std::invalid_argument(
        "CYCLONEDDS_URI is not set: bag play publishes like the run's processes (e.g. "
        "CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/loopback.xml)");
  }
  for (const std::string& t : topics) {
    int k = bpe::record::topic_index(t);
    if (k < 0) k = bpe::record::topic_index("bpe_" + t);
    if (k < 0)
      throw std::invalid_argument("--topics: no topic '" + t +
                                  "' (sensing, estimate, command, truth, clock, status)");
    o.topics.push_back(k);
  }
  const bpe::record::BagReader bag(path);
  o.record_copies = copies.empty() ? bag.meta("mode") == "lockstep" : copies == "on";
  const bpe::record::PlayResult r = bpe::record::play(bag, o);
  std::printf("played %llu samples in %.3f s into domain %d, partition %s\n",
              static_cast<unsigned long long>(r.written), r.wall_s, o.domain,
              (o.partition.empty() ? bag.meta("partition") : o.partition).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bpe-bag: recordings of bpe runs (info, replay) and run comparison"};
  bpe::cli::add_version(app, "bpe-bag");
  app.require_subcommand(1);
  std::string path, observer, out;
  std::vector<std::string> sets, dirs;
  bool quiet = false;
  CLI::App* info_cmd = app.add_subcommand("info", "topics, counts, duration, senders, gaps");
  info_cmd->add_option("recording", path, "run.db3")->required();
  CLI::App* replay_cmd =
      app.add_subcommand("replay", "the recorded sensing into observers in process");
  replay_cmd->add_option("recording", path, "run.db3")->required();
  replay_cmd->add_option("--observer", observer, "centralized | decentralized (default: recorded)")
      ->check(CLI::IsMember({"centralized", "decentralized"}));
  replay_cmd->add_option("--set", sets, "scenario key=value (dotted key, YAML value); repeatable");
  replay_cmd->add_option("--out", out, "output directory (default: replay/ beside the recording)");
  replay_cmd->add_flag("--quiet", quiet, "only the output directory");
  bool link_model = false;
  replay_cmd->add_flag("--link-model", link_model,
                       "real-time recordings: the neighbour traffic and the sensing's arrival "
                       "from the scenario's link model, not the run's recorded timing");
  CLI::App* compare_cmd = app.add_subcommand("compare", "error metrics of runs side by side");
  compare_cmd->add_option("dirs", dirs, "run or replay directories (with timeseries.csv)")
      ->required()
      ->expected(1, -1);
  compare_cmd->add_option("--out", out,
                          "where compare.csv and compare.png go (default out/compare)");
  bpe::record::PlayOptions po;
  std::vector<std::string> topics;
  std::string copies;
  CLI::App* play_cmd = app.add_subcommand("play", "republish the recorded samples into DDS");
  play_cmd->add_option("recording", path, "run.db3")->required();
  play_cmd
      ->add_option("--rate", po.rate, "pace: 1 as recorded, 2 twice as fast, 0 as fast as possible")
      ->check(CLI::NonNegativeNumber);
  play_cmd->add_option("--topics", topics, "only these topics (sensing, estimate, ...)")
      ->delimiter(',');
  play_cmd->add_option("--domain", po.domain, "DDS domain id")->check(CLI::Range(0, 230));
  play_cmd->add_option("--partition", po.partition, "DDS partition (default: the recorded one)");
  play_cmd
      ->add_option("--record-copies", copies,
                   "also write the estimates into P.record.<i> (a lockstep monitor reads "
                   "them; default: on for a lockstep recording)")
      ->check(CLI::IsMember({"on", "off"}));
  play_cmd->add_option("--wait", po.wait_s, "seconds to wait for a reader before playing")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    if (*info_cmd) return info(path);
    if (*replay_cmd) return replay(path, observer, sets, out, quiet, link_model);
    if (*compare_cmd) return compare(dirs, out);
    if (*play_cmd) return play(path, po, topics, copies);
  } catch (const bpe::dds::DdsError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  } catch (const bpe::record::BagError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const bpe::ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 2;
}

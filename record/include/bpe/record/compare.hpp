#pragma once
// `./bpe compare DIR1 DIR2 ...`: the error metrics of several runs or replays side by side (from
// their timeseries.csv), as a table and as overlaid plots (gnuplot).

#include <string>
#include <vector>

namespace bpe::record {

struct CompareMetric {
  double initial = 0.0, final = 0.0, max = 0.0, rms_last20 = 0.0;
};
struct CompareEntry {
  std::string dir;
  std::string label;  ///< the directory's last component (made unique)
  std::size_t rows = 0;
  double duration = 0.0;
  CompareMetric err_p, err_v, track_p, track_v;
};

/// Reads DIR/timeseries.csv. @throws std::runtime_error "FILE:LINE: problem".
CompareEntry read_entry(const std::string& dir);
/// The table `./bpe compare` prints.
std::string compare_table(const std::vector<CompareEntry>& entries);
/// Writes OUT/compare.csv (the table), OUT/compare.gp and, if gnuplot runs, OUT/compare.png
/// (err_p and err_v of every entry, overlaid, log axis). Returns the warnings (gnuplot missing).
std::vector<std::string> write_compare(const std::string& out,
                                       const std::vector<CompareEntry>& entries);

}  // namespace bpe::record

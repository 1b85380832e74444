#include "bpe/scenario/analysis_cache.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <system_error>
#include <vector>

#include "bpe/core/geometry.hpp"

namespace bpe {

namespace {

// "bpeanly" and the format version: a file of another format or version is not an entry.
constexpr std::uint64_t kMagic = 0x796c6e6165706200ULL | kAnalysisCacheVersion;
// Header: magic, key, n, m, d, dt, window, bpe_level; then m PE levels and the checksum.
constexpr std::size_t kHeaderWords = 8;

// A 64-bit hash of 64-bit words (MurmurHash3's mixing): not cryptographic, a guard against
// accidental equality of keys and against damaged files.
class Hasher {
 public:
  void add(std::uint64_t w) {
    w *= 0x87c37b91114253d5ULL;
    w = std::rotl(w, 31);
    w *= 0x4cf5ad432745937fULL;
    h_ ^= w;
    h_ = std::rotl(h_, 27) * 5 + 0x52dce729;
    ++words_;
  }
  void add(double x) { add(std::bit_cast<std::uint64_t>(x)); }
  std::uint64_t value() const {
    std::uint64_t h = h_ ^ words_;
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return h;
  }

 private:
  std::uint64_t h_ = 0x9e3779b97f4a7c15ULL;
  std::uint64_t words_ = 0;
};

std::uint64_t checksum(const std::vector<std::uint64_t>& words, std::size_t count) {
  Hasher h;
  for (std::size_t k = 0; k < count; ++k) h.add(words[k]);
  return h.value();
}

bool level_ok(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

}  // namespace

std::filesystem::path default_analysis_cache_dir() {
  if (const char* dir = std::getenv("BPE_ANALYSIS_CACHE")) {
    const std::string d = dir;
    if (d.empty() || d == "off") return {};
    return d;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg == '/') {
    return std::filesystem::path(xdg) / "bpe" / "analysis";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::filesystem::path(home) / ".cache" / "bpe" / "analysis";
  }
  return {};
}

std::uint64_t analysis_key(const Scenario& s, const MotionSamples& motion) {
  Hasher h;
  h.add(kMagic);
  h.add(static_cast<std::uint64_t>(s.d));
  h.add(static_cast<std::uint64_t>(s.n()));
  h.add(static_cast<std::uint64_t>(s.graph.num_edges()));
  for (const Edge& e : s.graph.edges()) {
    h.add((static_cast<std::uint64_t>(e.i) << 32) | static_cast<std::uint32_t>(e.j));
  }
  h.add(motion.dt);
  h.add(motion.window);
  h.add(static_cast<std::uint64_t>(motion.p.size()));
  for (const Vec& p : motion.p) {
    for (Eigen::Index k = 0; k < p.size(); ++k) h.add(p[k]);
  }
  return h.value();
}

std::filesystem::path analysis_cache_file(const std::filesystem::path& dir, std::uint64_t key) {
  char name[24];
  std::snprintf(name, sizeof name, "%016llx.bin", static_cast<unsigned long long>(key));
  return dir / name;
}

std::optional<MotionAnalysis> read_analysis_cache(const std::filesystem::path& file,
                                                  std::uint64_t key, const Scenario& s,
                                                  const MotionSamples& motion,
                                                  std::string& problem) {
  problem.clear();
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto m = static_cast<std::size_t>(s.graph.num_edges());
  const std::size_t words = kHeaderWords + m + 1;
  if (bytes.size() != words * sizeof(std::uint64_t)) {
    problem = "size " + std::to_string(bytes.size()) + " bytes, expected " +
              std::to_string(words * sizeof(std::uint64_t)) + " (truncated or not an entry)";
    return std::nullopt;
  }
  std::vector<std::uint64_t> w(words);
  std::memcpy(w.data(), bytes.data(), bytes.size());
  if (w[0] != kMagic) {
    problem = "not an analysis of this version (bad magic)";
    return std::nullopt;
  }
  if (checksum(w, words - 1) != w[words - 1]) {
    problem = "bad checksum (damaged)";
    return std::nullopt;
  }
  const auto as_double = [&](std::size_t k) { return std::bit_cast<double>(w[k]); };
  if (w[1] != key || w[2] != static_cast<std::uint64_t>(s.n()) || w[3] != m ||
      w[4] != static_cast<std::uint64_t>(s.d) || as_double(5) != motion.dt ||
      as_double(6) != motion.window) {
    problem = "the entry is of another motion";
    return std::nullopt;
  }
  MotionAnalysis a;
  a.dt = motion.dt;
  a.window = motion.window;
  a.bpe_level = as_double(7);
  if (!std::isnan(a.bpe_level) && !level_ok(a.bpe_level)) {
    problem = "bpe_level out of [0, 1]";
    return std::nullopt;
  }
  a.pe_level.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    a.pe_level[k] = as_double(kHeaderWords + k);
    if (!level_ok(a.pe_level[k])) {
      problem = "a PE level out of [0, 1]";
      return std::nullopt;
    }
  }
  a.lemma3_min_pe_edges = lemma3_min_pe_edges(s.n(), static_cast<int>(m), s.d);
  return a;
}

bool write_analysis_cache(const std::filesystem::path& file, std::uint64_t key, const Scenario& s,
                          const MotionAnalysis& a) {
  const std::size_t m = a.pe_level.size();
  if (m != static_cast<std::size_t>(s.graph.num_edges())) return false;
  std::vector<std::uint64_t> w;
  w.reserve(kHeaderWords + m + 1);
  w.push_back(kMagic);
  w.push_back(key);
  w.push_back(static_cast<std::uint64_t>(s.n()));
  w.push_back(m);
  w.push_back(static_cast<std::uint64_t>(s.d));
  w.push_back(std::bit_cast<std::uint64_t>(a.dt));
  w.push_back(std::bit_cast<std::uint64_t>(a.window));
  w.push_back(std::bit_cast<std::uint64_t>(a.bpe_level));
  for (double x : a.pe_level) w.push_back(std::bit_cast<std::uint64_t>(x));
  w.push_back(checksum(w, w.size()));

  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  if (ec) return false;
  // A name of this writer's own: processes of one run (or threads of one process) may write the
  // same entry at once.
  static std::atomic<std::uint64_t> writes{0};
  std::filesystem::path tmp = file;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(writes++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out.write(reinterpret_cast<const char*>(w.data()),
              static_cast<std::streamsize>(w.size() * sizeof(std::uint64_t)));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

MotionAnalysis analyze_motion_cached(const Scenario& s, bool formation,
                                     const std::filesystem::path& dir,
                                     std::vector<std::string>& warnings) {
  MotionSamples motion = sample_motion(s);
  if (dir.empty()) return analyze_samples(s, motion, formation);
  const std::uint64_t key = analysis_key(s, motion);
  const std::filesystem::path file = analysis_cache_file(dir, key);
  std::string problem;
  if (std::optional<MotionAnalysis> hit = read_analysis_cache(file, key, s, motion, problem)) {
    if (!formation) {
      hit->bpe_level = std::numeric_limits<double>::quiet_NaN();
      return *hit;
    }
    if (!std::isnan(hit->bpe_level)) return *hit;
  } else if (!problem.empty()) {
    warnings.push_back("the cached motion analysis " + file.string() + " is ignored (" + problem +
                       "); computed again");
  }
  MotionAnalysis a = analyze_samples(s, motion, formation);
  write_analysis_cache(file, key, s, a);
  return a;
}

}  // namespace bpe

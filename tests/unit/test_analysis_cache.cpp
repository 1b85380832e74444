// The cache of motion analyses (bpe/scenario/analysis_cache.hpp): a hit gives the analysis that
// analyze_motion computes, bit for bit, and is read from the file (not recomputed); a change of the
// motion misses; a truncated, damaged or foreign file is ignored with a warning and replaced, never
// trusted; a load without the formation's bpe_level neither gets one nor is served an entry that
// lacks it when it needs it.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>

#include "bpe/scenario/analysis_cache.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string paper_text() {
  const char* env = std::getenv("BPE_SOURCE_DIR");
  const fs::path dir = env != nullptr ? fs::path(env) : fs::path(BPE_SOURCE_DIR_DEFAULT);
  return read_text(dir / "scenarios" / "paper-closed-loop.yaml");
}

class AnalysisCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bpe-analysis-cache-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  LoadOptions options(bool formation = true) const {
    LoadOptions o;
    o.formation_analysis = formation;
    o.analysis_cache = dir_;
    o.analysis_cache_min_agents = 1;  // the paper's 4 vehicles go through the cache too
    return o;
  }
  Scenario load(const std::string& text, bool formation = true) const {
    return parse_scenario(text, "paper.yaml", options(formation));
  }
  fs::path entry_of(const Scenario& s) const {
    return analysis_cache_file(dir_, analysis_key(s, sample_motion(s)));
  }
  std::size_t entries() const {
    if (!fs::exists(dir_)) return 0;
    return static_cast<std::size_t>(
        std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  fs::path dir_;
};

void expect_same(const MotionAnalysis& a, const MotionAnalysis& b) {
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.window, b.window);
  EXPECT_EQ(a.pe_level, b.pe_level);  // bit for bit
  if (std::isnan(b.bpe_level)) {
    EXPECT_TRUE(std::isnan(a.bpe_level));
  } else {
    EXPECT_EQ(a.bpe_level, b.bpe_level);
  }
  EXPECT_EQ(a.lemma3_min_pe_edges, b.lemma3_min_pe_edges);
}

TEST_F(AnalysisCache, AHitGivesTheIdenticalAnalysisReadFromTheFile) {
  const std::string text = paper_text();
  const Scenario first = load(text);
  const MotionAnalysis oracle = analyze_motion(first);
  expect_same(first.analysis, oracle);
  ASSERT_TRUE(fs::exists(entry_of(first)));
  EXPECT_EQ(entries(), 1u);

  const Scenario second = load(text);
  expect_same(second.analysis, oracle);
  EXPECT_TRUE(second.warnings.empty());

  // The second load read the entry: an entry of other (valid) values is what a load returns.
  MotionAnalysis planted = oracle;
  planted.pe_level[0] = 0.5;
  planted.bpe_level = 0.25;
  ASSERT_TRUE(write_analysis_cache(entry_of(first), analysis_key(first, sample_motion(first)),
                                   first, planted));
  const Scenario third = load(text);
  EXPECT_EQ(third.analysis.pe_level[0], 0.5);
  EXPECT_EQ(third.analysis.bpe_level, 0.25);
}

TEST_F(AnalysisCache, AChangedMotionMissesAndAChangeOutsideTheMotionHits) {
  const std::string text = paper_text();
  const Scenario base = load(text);
  std::string moved = text;
  const std::string from = "constant: [0, 0, 0]";
  ASSERT_NE(moved.find(from), std::string::npos);
  moved.replace(moved.find(from), from.size(), "constant: [0, 0, 0.5]");
  const Scenario changed = load(moved);
  EXPECT_NE(entry_of(changed), entry_of(base));
  EXPECT_EQ(entries(), 2u);
  expect_same(changed.analysis, analyze_motion(changed));
  EXPECT_NE(changed.analysis.pe_level, base.analysis.pe_level);

  std::string reseeded = text;
  ASSERT_NE(reseeded.find("seed: 1"), std::string::npos);
  reseeded.replace(reseeded.find("seed: 1"), 7, "seed: 7");
  const Scenario other_seed = load(reseeded);
  EXPECT_EQ(entry_of(other_seed), entry_of(base));
  EXPECT_EQ(entries(), 2u);
}

TEST_F(AnalysisCache, ATruncatedDamagedOrForeignFileIsIgnoredWithAWarning) {
  const std::string text = paper_text();
  const Scenario first = load(text);
  const MotionAnalysis oracle = analyze_motion(first);
  const fs::path file = entry_of(first);
  const std::string good = read_text(file);
  ASSERT_FALSE(good.empty());

  const auto with_bytes = [&](const std::string& bytes) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
    return load(text);
  };
  std::string damaged = good;
  damaged[8 * 8] ^= 0x01;  // the first PE level's lowest bit: valid-looking, wrong checksum
  std::string foreign = good;
  foreign[0] ^= 0x40;  // the magic (another format or version)
  for (const auto& [what, bytes, reason] :
       {std::tuple{"truncated", good.substr(0, good.size() - 5), "size"},
        std::tuple{"empty", std::string(), "size"}, std::tuple{"damaged", damaged, "checksum"},
        std::tuple{"foreign", foreign, "magic"}}) {
    SCOPED_TRACE(what);
    const Scenario s = with_bytes(bytes);
    expect_same(s.analysis, oracle);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("is ignored"), std::string::npos) << s.warnings[0];
    EXPECT_NE(s.warnings[0].find(reason), std::string::npos) << s.warnings[0];
    EXPECT_NE(s.warnings[0].find(file.string()), std::string::npos) << s.warnings[0];
    EXPECT_EQ(read_text(file), good);  // written again
    EXPECT_TRUE(load(text).warnings.empty());
  }
}

TEST_F(AnalysisCache, AnEntryOfAnotherMotionUnderTheSameNameIsNotTrusted) {
  const std::string text = paper_text();
  const Scenario first = load(text);
  // A valid entry written for another key, placed under this motion's name.
  MotionAnalysis planted = first.analysis;
  ASSERT_TRUE(write_analysis_cache(entry_of(first), 12345, first, planted));
  const Scenario s = load(text);
  expect_same(s.analysis, analyze_motion(first));
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("another motion"), std::string::npos) << s.warnings[0];
}

TEST_F(AnalysisCache, AVehicleLoadGetsNoBpeLevelAndItsEntryDoesNotServeAFullLoad) {
  const std::string text = paper_text();
  const Scenario vehicle = load(text, false);
  EXPECT_TRUE(std::isnan(vehicle.analysis.bpe_level));
  expect_same(vehicle.analysis, analyze_motion(vehicle, false));
  // The entry has per-edge levels only: a full load computes bpe_level and completes the entry.
  const Scenario full = load(text);
  expect_same(full.analysis, analyze_motion(full));
  EXPECT_FALSE(std::isnan(full.analysis.bpe_level));
  // A complete entry serves a vehicle load without handing it the bpe_level.
  EXPECT_TRUE(std::isnan(load(text, false).analysis.bpe_level));
  EXPECT_EQ(entries(), 1u);
}

TEST_F(AnalysisCache, SmallFormationsAndAnEmptyDirectoryBypassIt) {
  const std::string text = paper_text();
  LoadOptions o = options();
  o.analysis_cache_min_agents = 5;  // 4 vehicles: below
  expect_same(parse_scenario(text, "paper.yaml", o).analysis,
              analyze_motion(parse_scenario(text, "paper.yaml", o)));
  o.analysis_cache_min_agents = 1;
  o.analysis_cache = fs::path();  // no cache
  parse_scenario(text, "paper.yaml", o);
  EXPECT_EQ(entries(), 0u);
}

TEST(AnalysisCacheDir, EnvironmentChoosesTheDirectory) {
  const char* saved = std::getenv("BPE_ANALYSIS_CACHE");
  const std::string keep = saved != nullptr ? saved : "";
  ::setenv("BPE_ANALYSIS_CACHE", "/some/dir", 1);
  EXPECT_EQ(default_analysis_cache_dir(), fs::path("/some/dir"));
  ::setenv("BPE_ANALYSIS_CACHE", "off", 1);
  EXPECT_TRUE(default_analysis_cache_dir().empty());
  ::setenv("BPE_ANALYSIS_CACHE", "", 1);
  EXPECT_TRUE(default_analysis_cache_dir().empty());
  ::unsetenv("BPE_ANALYSIS_CACHE");
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const bool had_xdg = xdg != nullptr;
  const std::string keep_xdg = had_xdg ? xdg : "";
  ::setenv("XDG_CACHE_HOME", "/xdg", 1);
  EXPECT_EQ(default_analysis_cache_dir(), fs::path("/xdg/bpe/analysis"));
  ::unsetenv("XDG_CACHE_HOME");
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    EXPECT_EQ(default_analysis_cache_dir(), fs::path(home) / ".cache" / "bpe" / "analysis");
  }
  if (had_xdg) ::setenv("XDG_CACHE_HOME", keep_xdg.c_str(), 1);
  if (saved != nullptr) ::setenv("BPE_ANALYSIS_CACHE", keep.c_str(), 1);
}

}  // namespace
}  // namespace bpe

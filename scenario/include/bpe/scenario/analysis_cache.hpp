#pragma once
// The cache of motion analyses (scenarios/README.md, "The analysis cache"): the BPE analysis of a
// scenario's motion (analyze_motion: the per-edge PE levels and the formation's bpe_level) is
// stored in one small file per analysed motion, so that the processes of a run, and the runs of
// the same formation, compute it once.
//
// The key of an entry is a 64-bit hash of exactly what the analysis depends on: the format's
// version (kAnalysisCacheVersion, raised whenever the analysis or the file changes), d, the graph
// (n and the edge list), the analysis step and window, and the bits of every sampled position
// (sample_motion). A changed scenario that changes any of them has another key, so a stale entry
// is never read; a changed scenario that does not (a gain, a fault, the seed) keeps it, as its
// analysis is the same. An entry is read only if its size, its header (key, n, m, d, step,
// window), its checksum and its values are right; anything else is a warning and a
// recomputation, never a trusted value.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "bpe/scenario/scenario.hpp"

namespace bpe {

/// Raised whenever analyze_samples or the file layout changes: old entries then miss.
inline constexpr std::uint64_t kAnalysisCacheVersion = 1;

/// The cache's directory: $BPE_ANALYSIS_CACHE if set (empty or "off": no cache), else
/// $XDG_CACHE_HOME/bpe/analysis, else $HOME/.cache/bpe/analysis; an empty path when none is set.
std::filesystem::path default_analysis_cache_dir();

/// The key of the analysis of `motion` (sample_motion(s)) of scenario `s`.
std::uint64_t analysis_key(const Scenario& s, const MotionSamples& motion);

/// The file of `key` in `dir`: DIR/<key, 16 hex digits>.bin.
std::filesystem::path analysis_cache_file(const std::filesystem::path& dir, std::uint64_t key);

/// Reads an entry. nullopt with `problem` empty: there is none; nullopt with `problem` set: the
/// file is there but is not a valid entry of this analysis (what is wrong with it).
std::optional<MotionAnalysis> read_analysis_cache(const std::filesystem::path& file,
                                                  std::uint64_t key, const Scenario& s,
                                                  const MotionSamples& motion,
                                                  std::string& problem);

/// Writes an entry (to a temporary file renamed into place: readers never see half a file).
/// false if it could not be written (a read-only cache is not an error of the run).
bool write_analysis_cache(const std::filesystem::path& file, std::uint64_t key, const Scenario& s,
                          const MotionAnalysis& a);

/// analyze_motion through the cache in `dir` (empty: no cache). A problem with an entry adds a
/// warning to `warnings` and the analysis is computed (and written) again. Without `formation`
/// bpe_level is NaN whatever the entry holds; an entry without bpe_level does not serve a load
/// that needs it.
MotionAnalysis analyze_motion_cached(const Scenario& s, bool formation,
                                     const std::filesystem::path& dir,
                                     std::vector<std::string>& warnings);

}  // namespace bpe

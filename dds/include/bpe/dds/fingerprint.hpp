#pragma once
// The run fingerprint: a hash of what makes two processes part of the same run. Every process
// announces it in its StatusMsg; a process with another fingerprint is refused by the others
// (docs/architecture.md, "Run fingerprint"). Also used by bpe-launch, which links no DDS.

#include <cstdint>
#include <string>
#include <string_view>

#include "bpe/scenario/scenario.hpp"

namespace bpe::dds {

/// 64-bit FNV-1a of `text`.
std::uint64_t fnv1a64(std::string_view text);

/// The fingerprint of a run: FNV-1a of the resolved scenario (to_yaml, after the command line's
/// --rate/--noise/--seed/--duration overrides; it holds the rate, noise, seed, duration, fault
/// schedule and time model) and the mode ("lockstep" | "realtime"). The file the scenario came
/// from is left out: the same scenario in another file or directory gives the same fingerprint.
/// Never 0 (0 is what a process that announces none sends).
std::uint64_t run_fingerprint(const Scenario& resolved, std::string_view mode);

/// "3f2a...": 16 hex digits.
std::string fingerprint_hex(std::uint64_t fp);

}  // namespace bpe::dds

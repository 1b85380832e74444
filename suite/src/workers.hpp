#pragma once
// Internal to the runner: in-process runs on a pool of forked worker processes. The simulator
// stops the process (abort) when a run breaks one of its invariants, e.g. a diverged run whose
// samples turn non-finite; a worker that dies that way costs one run (an `error` verdict with the
// simulator's message) instead of the whole suite. Each worker is a fork of the runner, so it
// has every scenario and reference run in memory and runs bpe::simulate exactly as a thread would.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "bpe/suite/runner.hpp"

namespace bpe::suite::detail {

/// Runs job(k) for every k of `todo` in `jobs` worker processes forked from this one (which must
/// have no other threads running). The worker's stderr goes to log_path(k) while it runs k.
/// done(k, record) is called here, in the parent, as each run finishes; a worker that dies
/// gives an error record naming how it died and the tail of its log, and is replaced.
void run_in_workers(const std::vector<std::size_t>& todo, int jobs,
                    const std::function<RunRecord(std::size_t)>& job,
                    const std::function<std::string(std::size_t)>& log_path,
                    const std::function<void(std::size_t, RunRecord&&)>& done);

/// A record as the text a worker sends back, and back.
std::string to_wire(const RunRecord& r);
RunRecord from_wire(const std::string& text);

}  // namespace bpe::suite::detail

#pragma once
// `./bpe bag play`: republishes the samples of a recording into a DDS domain and partition, in
// the partitions the run used (dds_bus.hpp), at the recorded pace (reception times, scaled by
// 1 / rate) or as fast as possible, so that a monitor, or a vehicle process under test, started
// against the recording sees the same inputs.

#include <cstdint>
#include <string>
#include <vector>

#include "bpe/record/bag.hpp"

namespace bpe::record {

struct PlayOptions {
  int domain = 0;
  std::string partition;    ///< "" : the recorded one
  double rate = 1.0;        ///< 1: recorded pace; 2: twice as fast; 0: as fast as possible
  std::vector<int> topics;  ///< topic indices (empty: every topic)
  /// Also write the estimates into the "P.record.<agent>" partitions, which a lockstep monitor
  /// reads (dds_bus.hpp, batch_records). Default: when the recording is of a lockstep run.
  bool record_copies = false;
  /// Seconds to wait for a first matched reader before playing.
  double wait_s = 5.0;
};

struct PlayResult {
  std::uint64_t written = 0;
  double wall_s = 0.0;
};

/// Needs CYCLONEDDS_URI like every process. @throws BagError, bpe::dds::DdsError.
PlayResult play(const BagReader& bag, const PlayOptions& options);

}  // namespace bpe::record

#pragma once
// The recording of a run ("bag"): every sample of every topic, serialized as Cyclone DDS gave it
// (CDR with its 4-byte encapsulation header), in an SQLite database (docs/recording.md has the
// schema). BagWriter is what bpe-record stores with; BagReader opens a recording, checks it and
// decodes its samples; bag_info() is `./bpe bag info`.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "bpe/runtime/messages.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace bpe::record {

/// The recording format's version (metadata key format_version).
inline constexpr int kFormatVersion = 1;

/// A run's message, as decoded from a stored sample.
using AnyMsg = std::variant<SensingMsg, EstimateMsg, CommandMsg, TruthMsg, ClockMsg, StatusMsg>;

/// The topics, in bpe::dds::TopicKind order (the variant's order too).
inline constexpr int kTopics = 6;
/// "bpe_sensing", ... (the DDS topic names).
const char* topic_name(int topic);
/// The topic index of a DDS topic name, or -1.
int topic_index(const std::string& name);

/// A recording that cannot be read: "FILE: problem" in what().
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Decodes one stored sample (CDR with its encapsulation header) of `topic`. Checks the
/// encapsulation, the CDR stream against the type (Cyclone's normalizer: a truncated or corrupt
/// sample is refused, never read past its end) and the IDL bounds. nullopt with `error` set on
/// failure.
std::optional<AnyMsg> decode(int topic, const std::uint8_t* data, std::size_t size,
                             std::string* error = nullptr);
/// Serializes `m` as Cyclone does (native byte order, the type's XCDR version, header included).
std::vector<std::uint8_t> encode(const AnyMsg& m);
/// The topic index of a message.
inline int topic_of(const AnyMsg& m) { return static_cast<int>(m.index()); }
/// The header, agent (-1 if the type has none) and tick (-1 if none) of a message.
const Header& header_of(const AnyMsg& m);
std::int32_t agent_of(const AnyMsg& m);
std::int64_t tick_of(const AnyMsg& m);

/// One stored sample.
struct StoredSample {
  int topic = -1;
  std::int64_t source_ns = 0;     ///< DDS source timestamp (the writer's clock), ns since 1970
  std::int64_t reception_ns = 0;  ///< the recorder's clock when it took the sample
  std::vector<std::uint8_t> data;
};

/// Writes a recording: WAL journal, samples in batched transactions (commit()).
class BagWriter {
 public:
  /// Creates `path` (replacing a file of that name, its -wal and -shm) with the schema.
  /// @throws BagError.
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Sets a metadata key (stored with the next commit). @throws BagError.
  void set_meta(const std::string& key, const std::string& value);
  /// Adds a sample to the open batch (opens one if needed). `header` columns come from the
  /// decoded message; nullptr (undecodable) leaves them NULL. Returns false if SQLite refused
  /// the row (counted in failed()).
  bool add(const StoredSample& s, const AnyMsg* decoded);
  /// Commits the open batch. Returns false if SQLite refused (the batch's samples are counted in
  /// failed()).
  bool commit();
  std::uint64_t stored() const { return stored_; }
  std::uint64_t failed() const { return failed_; }
  std::uint64_t batches() const { return batches_; }
  std::size_t pending() const { return pending_; }
  const std::string& path() const { return path_; }

 private:
  void exec(const char* sql);
  void begin();
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  sqlite3_stmt* meta_ = nullptr;
  bool open_ = false;
  std::size_t pending_ = 0;
  std::uint64_t stored_ = 0, failed_ = 0, batches_ = 0;
};

/// A stored sample with its columns.
struct BagRow {
  std::int64_t id = 0;
  int topic = -1;
  std::optional<std::int32_t> sender, agent;
  std::optional<std::uint32_t> incarnation;
  std::optional<std::uint64_t> seq;
  std::optional<std::int64_t> tick;
  std::int64_t source_ns = 0, reception_ns = 0;
  std::vector<std::uint8_t> data;
};

/// Reads a recording (read only). The constructor checks that the file is an SQLite database
/// with this format's tables (integrity_check included): a truncated or corrupt file is a
/// BagError saying so.
class BagReader {
 public:
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::map<std::string, std::string>& meta() const { return meta_; }
  /// A metadata value, or "" if absent.
  std::string meta(const std::string& key) const;
  /// Every sample of the topics in `topics` (all if empty), in id (storage) order.
  std::vector<BagRow> rows(const std::vector<int>& topics = {}) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  std::map<std::string, std::string> meta_;
};

/// `bag info`: per topic counts, duration, senders, gaps.
struct SenderInfo {
  std::int32_t sender = -1;
  std::uint32_t incarnations = 0;
  std::uint64_t samples = 0;
  std::uint64_t seq_gaps = 0;   ///< seq numbers missing between consecutive samples
  std::uint64_t tick_gaps = 0;  ///< ticks missing between the first and last tick (per agent)
};
struct TopicInfo {
  std::string name;
  std::uint64_t samples = 0;
  std::uint64_t bytes = 0;
  std::uint64_t undecodable = 0;
  std::vector<SenderInfo> senders;
};
struct BagInfo {
  std::string path;
  std::uint64_t file_bytes = 0;
  std::uint64_t samples = 0;
  double duration_s = 0.0;  ///< first to last reception
  std::int64_t first_tick = -1, last_tick = -1;
  std::vector<TopicInfo> topics;
  std::map<std::string, std::string> meta;
};
/// @throws BagError.
BagInfo bag_info(const std::string& path);
/// The text `./bpe bag info` prints.
std::string format_info(const BagInfo& info);

}  // namespace bpe::record

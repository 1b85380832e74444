#include "bpe/record/bag.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

namespace bpe::record {
namespace {

namespace fs = std::filesystem;

const char* kSchema = R"sql(
CREATE TABLE metadata(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, type TEXT NOT NULL,
                    serialization_format TEXT NOT NULL);
CREATE TABLE samples(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL REFERENCES topics(id),
                     sender INTEGER, incarnation INTEGER, seq INTEGER, agent INTEGER, tick INTEGER,
                     source_ns INTEGER NOT NULL, reception_ns INTEGER NOT NULL,
                     data BLOB NOT NULL);
)sql";

const char* kTypes[kTopics] = {"bpe_idl::SensingMsg", "bpe_idl::EstimateMsg", "bpe_idl::CommandMsg",
                               "bpe_idl::TruthMsg",   "bpe_idl::ClockMsg",    "bpe_idl::StatusMsg"};

std::string sqlite_error(sqlite3* db) { return db != nullptr ? sqlite3_errmsg(db) : "no memory"; }

}  // namespace

// ---------------------------------------------------------------- writer

BagWriter::BagWriter(const std::string& path) : path_(path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string e = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(path + ": cannot create the recording: " + e);
  }
  exec("PRAGMA journal_mode=WAL");
  // A commit is durable against a killed process (the WAL is written at commit); NORMAL leaves
  // out the fsync that only a power loss needs.
  exec("PRAGMA synchronous=NORMAL");
  exec("BEGIN");
  exec(kSchema);
  for (int k = 0; k < kTopics; ++k) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "INSERT INTO topics(id, name, type, serialization_format) VALUES(%d, '%s', "
                  "'%s', 'cdr')",
                  k, topic_name(k), kTypes[k]);
    exec(buf);
  }
  exec("COMMIT");
  if (sqlite3_prepare_v2(db_,
                         "INSERT INTO samples(topic_id, sender, incarnation, seq, agent, tick, "
                         "source_ns, reception_ns, data) VALUES(?,?,?,?,?,?,?,?,?)",
                         -1, &insert_, nullptr) != SQLITE_OK ||
      sqlite3_prepare_v2(db_, "INSERT OR REPLACE INTO metadata(key, value) VALUES(?, ?)", -1,
                         &meta_, nullptr) != SQLITE_OK) {
    throw BagError(path + ": " + sqlite_error(db_));
  }
  set_meta("format_version", std::to_string(kFormatVersion));
  commit();
}

BagWriter::~BagWriter() {
  if (open_) commit();
  sqlite3_finalize(insert_);
  sqlite3_finalize(meta_);
  if (db_ != nullptr) {
    // One self-contained file from here on (no -wal beside it).
    sqlite3_exec(db_, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr);
    sqlite3_exec(db_, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
    sqlite3_close(db_);
  }
}

void BagWriter::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string e = err != nullptr ? err : sqlite_error(db_);
    sqlite3_free(err);
    throw BagError(path_ + ": " + e);
  }
}

void BagWriter::begin() {
  if (open_) return;
  exec("BEGIN");
  open_ = true;
}

void BagWriter::set_meta(const std::string& key, const std::string& value) {
  begin();
  sqlite3_bind_text(meta_, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(meta_, 2, value.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(meta_);
  sqlite3_reset(meta_);
  if (rc != SQLITE_DONE) throw BagError(path_ + ": metadata " + key + ": " + sqlite_error(db_));
}

bool BagWriter::add(const StoredSample& s, const AnyMsg* m) {
  try {
    begin();
  } catch (const BagError&) {
    ++failed_;
    return false;
  }
  sqlite3_stmt* q = insert_;
  sqlite3_bind_int(q, 1, s.topic);
  if (m != nullptr) {
    const Header& h = header_of(*m);
    sqlite3_bind_int(q, 2, h.sender);
    sqlite3_bind_int64(q, 3, h.incarnation);
    sqlite3_bind_int64(q, 4, static_cast<sqlite3_int64>(h.seq));
    const std::int32_t agent = agent_of(*m);
    if (agent >= 0 || std::holds_alternative<SensingMsg>(*m) ||
        std::holds_alternative<EstimateMsg>(*m) || std::holds_alternative<CommandMsg>(*m)) {
      sqlite3_bind_int(q, 5, agent);
    } else {
      sqlite3_bind_null(q, 5);
    }
    sqlite3_bind_int64(q, 6, tick_of(*m));
  } else {
    for (int k = 2; k <= 6; ++k) sqlite3_bind_null(q, k);
  }
  sqlite3_bind_int64(q, 7, s.source_ns);
  sqlite3_bind_int64(q, 8, s.reception_ns);
  sqlite3_bind_blob(q, 9, s.data.data(), static_cast<int>(s.data.size()), SQLITE_STATIC);
  const int rc = sqlite3_step(q);
  sqlite3_reset(q);
  sqlite3_clear_bindings(q);
  if (rc != SQLITE_DONE) {
    ++failed_;
    return false;
  }
  ++pending_;
  return true;
}

bool BagWriter::commit() {
  if (!open_) return true;
  open_ = false;
  if (sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    failed_ += pending_;
    pending_ = 0;
    return false;
  }
  stored_ += pending_;
  pending_ = 0;
  ++batches_;
  return true;
}

// ---------------------------------------------------------------- reader

BagReader::BagReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw BagError(path + ": no such recording");
  {
    char magic[16] = {};
    std::ifstream f(path, std::ios::binary);
    f.read(magic, sizeof magic);
    if (f.gcount() < static_cast<std::streamsize>(sizeof magic) ||
        std::memcmp(magic, "SQLite format 3", 16) != 0) {
      throw BagError(path + ": not a recording (not an SQLite database" +
                     std::string(f.gcount() == 0 ? ": empty file" : "") + ")");
    }
  }
  // Read-write (never created) when possible: a recording whose recorder was killed still has its
  // write-ahead log beside it, which SQLite then folds in.
  const bool writable = access(path.c_str(), W_OK) == 0;
  if (sqlite3_open_v2(path.c_str(), &db_, writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY,
                      nullptr) != SQLITE_OK) {
    const std::string e = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(path + ": cannot open the recording: " + e);
  }
  auto corrupt = [&](const std::string& what) {
    const std::string e = path + ": the recording is corrupt or truncated (" + what + ")";
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(e);
  };
  std::string check;
  char* err = nullptr;
  const int rc = sqlite3_exec(
      db_, "PRAGMA quick_check",
      [](void* out, int, char** v, char**) {
        auto& s = *static_cast<std::string*>(out);
        if (!s.empty()) s += "; ";
        s += v[0] != nullptr ? v[0] : "";
        return 0;
      },
      &check, &err);
  if (rc != SQLITE_OK) {
    const std::string e = err != nullptr ? err : sqlite_error(db_);
    sqlite3_free(err);
    corrupt(e);
  }
  if (check != "ok") corrupt(check.size() > 300 ? check.substr(0, 300) + "..." : check);
  sqlite3_stmt* q = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT key, value FROM metadata", -1, &q, nullptr) != SQLITE_OK) {
    const std::string e = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(path + ": not a bpe recording (" + e + ")");
  }
  while (sqlite3_step(q) == SQLITE_ROW) {
    meta_[reinterpret_cast<const char*>(sqlite3_column_text(q, 0))] =
        reinterpret_cast<const char*>(sqlite3_column_text(q, 1));
  }
  sqlite3_finalize(q);
  const std::string v = meta("format_version");
  if (v != std::to_string(kFormatVersion)) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(path + ": recording format version '" + v + "' (this program reads " +
                   std::to_string(kFormatVersion) + ")");
  }
}

BagReader::~BagReader() {
  if (db_ != nullptr) sqlite3_close(db_);
}

std::string BagReader::meta(const std::string& key) const {
  auto it = meta_.find(key);
  return it == meta_.end() ? std::string() : it->second;
}

std::vector<BagRow> BagReader::rows(const std::vector<int>& topics) const {
  std::string sql =
      "SELECT id, topic_id, sender, incarnation, seq, agent, tick, source_ns, reception_ns, data "
      "FROM samples";
  if (!topics.empty()) {
    sql += " WHERE topic_id IN (";
    for (std::size_t k = 0; k < topics.size(); ++k) {
      if (k > 0) sql += ',';
      sql += std::to_string(topics[k]);
    }
    sql += ")";
  }
  sql += " ORDER BY id";
  sqlite3_stmt* q = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &q, nullptr) != SQLITE_OK) {
    throw BagError(path_ + ": not a bpe recording (" + sqlite_error(db_) + ")");
  }
  std::vector<BagRow> out;
  int rc = 0;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    BagRow r;
    r.id = sqlite3_column_int64(q, 0);
    r.topic = sqlite3_column_int(q, 1);
    if (sqlite3_column_type(q, 2) != SQLITE_NULL) r.sender = sqlite3_column_int(q, 2);
    if (sqlite3_column_type(q, 3) != SQLITE_NULL)
      r.incarnation = static_cast<std::uint32_t>(sqlite3_column_int64(q, 3));
    if (sqlite3_column_type(q, 4) != SQLITE_NULL)
      r.seq = static_cast<std::uint64_t>(sqlite3_column_int64(q, 4));
    if (sqlite3_column_type(q, 5) != SQLITE_NULL) r.agent = sqlite3_column_int(q, 5);
    if (sqlite3_column_type(q, 6) != SQLITE_NULL) r.tick = sqlite3_column_int64(q, 6);
    r.source_ns = sqlite3_column_int64(q, 7);
    r.reception_ns = sqlite3_column_int64(q, 8);
    const auto* b = static_cast<const std::uint8_t*>(sqlite3_column_blob(q, 9));
    r.data.assign(b, b + sqlite3_column_bytes(q, 9));
    out.push_back(std::move(r));
  }
  const std::string e = rc == SQLITE_DONE ? "" : sqlite_error(db_);
  sqlite3_finalize(q);
  if (!e.empty()) throw BagError(path_ + ": the recording is corrupt or truncated (" + e + ")");
  return out;
}

// ---------------------------------------------------------------- info

BagInfo bag_info(const std::string& path) {
  BagReader r(path);
  BagInfo info;
  info.path = path;
  info.meta = r.meta();
  const std::vector<BagRow> rows = r.rows();
  std::error_code ec;
  info.file_bytes = fs::file_size(path, ec);  // after the reader folded in a killed writer's log
  if (fs::exists(path + "-wal", ec)) info.file_bytes += fs::file_size(path + "-wal", ec);
  info.samples = rows.size();
  info.topics.resize(kTopics);
  for (int k = 0; k < kTopics; ++k) info.topics[k].name = topic_name(k);
  std::int64_t first = 0, last = 0;
  // Per topic and sender: incarnations and their seqs; per topic, sender and agent: ticks.
  std::map<std::tuple<int, std::int32_t, std::uint32_t>, std::set<std::uint64_t>> seqs;
  std::map<std::tuple<int, std::int32_t, std::int32_t>, std::set<std::int64_t>> ticks;
  std::map<std::pair<int, std::int32_t>, SenderInfo> senders;
  for (const BagRow& b : rows) {
    if (b.topic < 0 || b.topic >= kTopics) continue;
    first = first == 0 ? b.reception_ns : std::min(first, b.reception_ns);
    last = std::max(last, b.reception_ns);
    TopicInfo& t = info.topics[b.topic];
    ++t.samples;
    t.bytes += b.data.size();
    if (!b.sender) {
      ++t.undecodable;
      continue;
    }
    SenderInfo& s = senders[{b.topic, *b.sender}];
    s.sender = *b.sender;
    ++s.samples;
    seqs[{b.topic, *b.sender, b.incarnation.value_or(0)}].insert(b.seq.value_or(0));
    if (b.tick && b.topic != 5 && b.topic != 4) {
      ticks[{b.topic, *b.sender, b.agent.value_or(-1)}].insert(*b.tick);
      info.first_tick = info.first_tick < 0 ? *b.tick : std::min(info.first_tick, *b.tick);
      info.last_tick = std::max(info.last_tick, *b.tick);
    }
  }
  info.duration_s = rows.empty() ? 0.0 : 1e-9 * static_cast<double>(last - first);
  for (const auto& [key, set] : seqs) {
    SenderInfo& s = senders[{std::get<0>(key), std::get<1>(key)}];
    ++s.incarnations;
    s.seq_gaps += (*set.rbegin() - *set.begin() + 1) - set.size();
  }
  for (const auto& [key, set] : ticks) {
    SenderInfo& s = senders[{std::get<0>(key), std::get<1>(key)}];
    s.tick_gaps += static_cast<std::uint64_t>(*set.rbegin() - *set.begin() + 1) - set.size();
  }
  for (auto& [key, s] : senders) info.topics[key.first].senders.push_back(s);
  return info;
}

namespace {
std::string sender_name(std::int32_t id) {
  if (id == kWorldId) return "world";
  if (id == kMonitorId) return "monitor";
  if (id == kEstimatorId) return "estimator";
  if (id == kLauncherId) return "launcher";
  return "agent " + std::to_string(id + 1);
}
}  // namespace

std::string format_info(const BagInfo& info) {
  std::ostringstream o;
  auto meta = [&](const char* k) {
    auto it = info.meta.find(k);
    return it == info.meta.end() ? std::string("?") : it->second;
  };
  char buf[512];
  o << "recording:  " << info.path << " (" << info.file_bytes << " bytes, format "
    << meta("format_version") << ")\n";
  o << "run:        " << meta("scenario_name") << ", " << meta("mode") << ", " << meta("n")
    << " agents at " << meta("rate_hz") << " Hz, fingerprint " << meta("fingerprint")
    << ", partition " << meta("partition") << ", domain " << meta("domain") << "\n";
  std::snprintf(buf, sizeof buf, "duration:   %.3f s (reception), ticks %lld..%lld\n",
                info.duration_s, static_cast<long long>(info.first_tick),
                static_cast<long long>(info.last_tick));
  o << buf;
  o << "samples:    " << info.samples << " stored";
  if (info.meta.count("failed") != 0) {
    o << ", " << meta("failed") << " not stored, " << meta("dds_lost") << " lost by DDS, "
      << meta("dds_rejected") << " rejected by DDS";
  }
  o << "\n";
  if (meta("complete") != "1") {
    o << "state:      INCOMPLETE: the recorder did not finish (killed?); this is the recording up "
         "to its last committed batch\n";
  }
  o << "topics:\n";
  for (const TopicInfo& t : info.topics) {
    if (t.samples == 0) continue;
    std::snprintf(
        buf, sizeof buf, "  %-13s %9llu samples %11llu bytes%s\n", t.name.c_str(),
        static_cast<unsigned long long>(t.samples), static_cast<unsigned long long>(t.bytes),
        t.undecodable > 0 ? ("  (" + std::to_string(t.undecodable) + " undecodable)").c_str() : "");
    o << buf;
    // A lockstep world publishes its clock every few ticks only (its seq counts every tick).
    const bool sparse = t.name == "bpe_clock" && meta("mode") == "lockstep";
    for (const SenderInfo& s : t.senders) {
      std::snprintf(buf, sizeof buf, "    %-12s %9llu samples, %u incarnation(s)%s%s\n",
                    sender_name(s.sender).c_str(), static_cast<unsigned long long>(s.samples),
                    s.incarnations,
                    sparse ? "" : (", seq gaps " + std::to_string(s.seq_gaps)).c_str(),
                    t.name == "bpe_status" || t.name == "bpe_clock"
                        ? ""
                        : (", tick gaps " + std::to_string(s.tick_gaps)).c_str());
      o << buf;
    }
  }
  return o.str();
}

}  // namespace bpe::record

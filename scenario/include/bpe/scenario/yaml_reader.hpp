#pragma once
// Checked reading of YAML documents, shared by the scenario loader and the suite loader: every
// problem is an error at the line of the offending key or value (yaml-cpp marks are 0-based;
// messages are 1-based), unknown and repeated keys included.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "bpe/core/types.hpp"

namespace bpe::yaml {

/// 1-based line of a node, 0 when it has none.
int line_of(const YAML::Node& node);
/// How a node is shown in messages: 'scalar', a list, a map, nothing.
std::string shown(const YAML::Node& node);
std::string join(const std::vector<std::string>& items, std::string_view sep);
/// FILE:LINE, or FILE alone when the line is unknown (0), as error messages begin.
std::string location(const std::string& file, int line);

/// One key and its value in a checked map.
struct Entry {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
  std::string path;  ///< dotted path used in messages, e.g. observer.edge.kappa
  int line() const {
    return value.IsNull() || line_of(value) == 0 ? line_of(key_node) : line_of(value);
  }
};

class MapView;

/// Typed, checked access to YAML nodes; every failure throws through the reader's thrower, which
/// makes the loader's own error type (ScenarioError, SuiteError) from file, line and reason.
class Reader {
 public:
  using Thrower = void (*)(const std::string& file, int line, const std::string& what);

  /// `document` names the top-level map in messages ("the scenario", "the suite").
  Reader(std::string file, Thrower thrower, std::string document)
      : file_(std::move(file)), thrower_(thrower), document_(std::move(document)) {}

  [[noreturn]] void fail(int line, const std::string& what) const;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    fail(line_of(at), what);
  }
  [[noreturn]] void fail(const Entry& at, const std::string& what) const { fail(at.line(), what); }

  /// Parses `text`; syntax errors and an empty document (`empty` says what is empty) fail.
  YAML::Node parse(const std::string& text, const std::string& empty) const;

  MapView map(const Entry& e, std::vector<std::string> allowed) const;
  MapView map(const Entry& e, std::initializer_list<std::string_view> allowed) const;

  const YAML::Node& sequence(const Entry& e) const;
  std::string string(const Entry& e) const;

  double number(const YAML::Node& node, const std::string& path, int fallback_line) const;
  double number(const Entry& e) const { return number(e.value, e.path, e.line()); }
  double positive(const Entry& e) const;
  double non_negative(const Entry& e) const;
  double probability(const Entry& e) const;

  /// A decimal integer.
  long long integer(const YAML::Node& node, const std::string& path, int fallback_line) const;
  long long integer(const Entry& e) const { return integer(e.value, e.path, e.line()); }
  /// A seed: a decimal integer in 0..2^64-1.
  std::uint64_t seed(const YAML::Node& node, const std::string& path, int fallback_line) const;
  bool boolean(const Entry& e) const;

  /// A list of exactly d numbers.
  Vec vector(const YAML::Node& node, const std::string& path, int fallback_line, int d) const;
  Vec vector(const Entry& e, int d) const { return vector(e.value, e.path, e.line(), d); }

  /// One of the given words.
  std::string choice(const Entry& e, std::initializer_list<std::string_view> words) const;

  /// The node's line, or `fallback` when it has none.
  static int line_or(const YAML::Node& node, int fallback) {
    const int l = line_of(node);
    return l > 0 ? l : fallback;
  }
  const std::string& file() const { return file_; }
  const std::string& document() const { return document_; }

 private:
  std::string file_;
  Thrower thrower_;
  std::string document_;
};

/// A map whose keys have been checked against the allowed ones (unknown and repeated keys are
/// errors), with lookups by key.
class MapView {
 public:
  /// `name` names the map in messages (default: its path, or the reader's document at the top).
  MapView(const Reader& reader, const YAML::Node& node, std::string path,
          std::vector<std::string> allowed, std::string name = {});

  const Entry* find(std::string_view key) const {
    for (const Entry& e : entries_) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
  const Entry& require(std::string_view key) const;
  const std::vector<Entry>& entries() const { return entries_; }
  int line() const { return line_of(node_); }
  const std::string& path() const { return path_; }
  std::string where() const {
    if (!where_.empty()) return where_;
    return path_.empty() ? reader_.document() : path_;
  }

 private:
  const Reader& reader_;
  YAML::Node node_;
  std::string path_;
  std::string where_;
  std::vector<Entry> entries_;
};

/// Sets the dotted key a.b.c of a scenario's (or any) YAML document `root` to a clone of
/// `value`, creating the maps on the way (the suites' `set:` and `./bpe replay --set`).
/// @throws std::invalid_argument for an empty part of the key, or naming the part of the key
/// that is not a map.
void set_dotted(YAML::Node& root, const std::string& key, const YAML::Node& value);

/// The whole text of a file; throws through `thrower` with `what` when it cannot be read.
std::string read_text(const std::string& path, Reader::Thrower thrower, const std::string& what);

}  // namespace bpe::yaml

#include "bpe/scenario/yaml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bpe::yaml {

int line_of(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

std::string shown(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (k > 0) out += sep;
    out += items[k];
  }
  return out;
}

std::string location(const std::string& file, int line) {
  std::string out = file;
  if (line > 0) {
    out += ':';
    out += std::to_string(line);
  }
  return out;
}

void Reader::fail(int line, const std::string& what) const {
  thrower_(file_, line, what);
  std::abort();  // a thrower always throws
}

YAML::Node Reader::parse(const std::string& text, const std::string& empty) const {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& ex) {
    fail(ex.mark.is_null() ? 0 : ex.mark.line + 1, "YAML syntax error: " + ex.msg);
  }
  if (!root.IsDefined() || root.IsNull()) fail(0, empty);
  return root;
}

MapView Reader::map(const Entry& e, std::vector<std::string> allowed) const {
  if (!e.value.IsMap()) fail(e, e.path + " must be a map, got " + shown(e.value));
  return MapView(*this, e.value, e.path, std::move(allowed));
}

MapView Reader::map(const Entry& e, std::initializer_list<std::string_view> allowed) const {
  return map(e, std::vector<std::string>(allowed.begin(), allowed.end()));
}

const YAML::Node& Reader::sequence(const Entry& e) const {
  if (!e.value.IsSequence()) fail(e, e.path + " must be a list, got " + shown(e.value));
  return e.value;
}

std::string Reader::string(const Entry& e) const {
  if (!e.value.IsScalar()) fail(e, e.path + " must be a string, got " + shown(e.value));
  return e.value.Scalar();
}

double Reader::number(const YAML::Node& node, const std::string& path, int fallback_line) const {
  double x = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, x)) {
    fail(line_or(node, fallback_line), path + " must be a number, got " + shown(node));
  }
  if (!std::isfinite(x)) {
    fail(line_or(node, fallback_line), path + " must be a finite number, got " + shown(node));
  }
  return x;
}

double Reader::positive(const Entry& e) const {
  const double x = number(e);
  if (!(x > 0.0)) fail(e, e.path + " must be positive, got " + e.value.Scalar());
  return x;
}

double Reader::non_negative(const Entry& e) const {
  const double x = number(e);
  if (x < 0.0) fail(e, e.path + " must be >= 0, got " + e.value.Scalar());
  return x;
}

double Reader::probability(const Entry& e) const {
  const double x = number(e);
  if (x < 0.0 || x > 1.0) fail(e, e.path + " must be in [0, 1], got " + e.value.Scalar());
  return x;
}

long long Reader::integer(const YAML::Node& node, const std::string& path,
                          int fallback_line) const {
  long long x = 0;
  bool ok = node.IsScalar();
  if (ok) {
    const std::string& text = node.Scalar();
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
    ok = ec == std::errc() && end == text.data() + text.size() && !text.empty();
  }
  if (!ok) fail(line_or(node, fallback_line), path + " must be an integer, got " + shown(node));
  return x;
}

std::uint64_t Reader::seed(const YAML::Node& node, const std::string& path,
                           int fallback_line) const {
  std::uint64_t x = 0;
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    fail(line_or(node, fallback_line),
         path + " must be an integer in 0..2^64-1, got " + shown(node));
  }
  return x;
}

bool Reader::boolean(const Entry& e) const {
  bool b = false;
  if (!e.value.IsScalar() || !YAML::convert<bool>::decode(e.value, b)) {
    fail(e, e.path + " must be true or false, got " + shown(e.value));
  }
  return b;
}

Vec Reader::vector(const YAML::Node& node, const std::string& path, int fallback_line,
                   int d) const {
  const int line = line_or(node, fallback_line);
  if (!node.IsSequence()) {
    fail(line, path + " must be a list of " + std::to_string(d) + " numbers (dimension " +
                   std::to_string(d) + "), got " + shown(node));
  }
  if (static_cast<int>(node.size()) != d) {
    fail(line, path + " has " + std::to_string(node.size()) + " components, expected " +
                   std::to_string(d) + " (dimension " + std::to_string(d) + ")");
  }
  Vec v(d);
  for (int c = 0; c < d; ++c) v(c) = number(node[c], path + "[" + std::to_string(c) + "]", line);
  return v;
}

std::string Reader::choice(const Entry& e, std::initializer_list<std::string_view> words) const {
  std::vector<std::string> names(words.begin(), words.end());
  if (e.value.IsScalar()) {
    const std::string& text = e.value.Scalar();
    if (std::find(names.begin(), names.end(), text) != names.end()) return text;
  }
  fail(e, e.path + " must be one of " + join(names, ", ") + "; got " + shown(e.value));
}

MapView::MapView(const Reader& reader, const YAML::Node& node, std::string path,
                 std::vector<std::string> allowed, std::string name)
    : reader_(reader), node_(node), path_(std::move(path)), where_(std::move(name)) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key_node = it->first;
    if (!key_node.IsScalar()) reader_.fail(key_node, "keys of " + where() + " must be words");
    const std::string key = key_node.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      reader_.fail(key_node, "unknown key '" + key + "' in " + where() +
                                 "; allowed keys: " + join(allowed, ", "));
    }
    if (const Entry* first = find(key)) {
      reader_.fail(key_node, "key '" + key + "' repeated in " + where() + " (first at line " +
                                 std::to_string(line_of(first->key_node)) + ")");
    }
    entries_.push_back({key, key_node, it->second, path_.empty() ? key : path_ + "." + key});
  }
}

const Entry& MapView::require(std::string_view key) const {
  const Entry* e = find(key);
  if (e == nullptr) {
    reader_.fail(line(), "missing required key '" + std::string(key) + "' in " + where());
  }
  return *e;
}

std::string read_text(const std::string& path, Reader::Thrower thrower, const std::string& what) {
  std::ifstream in(path);
  if (!in) {
    thrower(path, 0, what);
    std::abort();
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void set_dotted(YAML::Node& root, const std::string& key, const YAML::Node& value) {
  YAML::Node cur = root;  // shares root's referent; reset() moves it down the tree
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw std::invalid_argument("'" + key + "' is not a dotted key");
    if (dot == std::string::npos) {
      cur[part] = YAML::Clone(value);
      return;
    }
    const YAML::Node& view = cur;
    const YAML::Node child = view[part];
    if (!child || child.IsNull()) {
      cur[part] = YAML::Node(YAML::NodeType::Map);
    } else if (!child.IsMap()) {
      throw std::invalid_argument("'" + key.substr(0, dot) + "' is not a map in the scenario, " +
                                  "so '" + key + "' cannot be set");
    }
    YAML::Node next = cur[part];
    cur.reset(next);
    start = dot + 1;
  }
}

}  // namespace bpe::yaml

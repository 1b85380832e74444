#include "bpe/dds/fingerprint.hpp"

#include <cstdio>

namespace bpe::dds {

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t run_fingerprint(const Scenario& resolved, std::string_view mode) {
  Scenario s = resolved;
  s.source_path.clear();
  std::string text = to_yaml(s);
  text += "mode: ";
  text += mode;
  text += "\n";
  const std::uint64_t h = fnv1a64(text);
  return h == 0 ? 1 : h;
}

std::string fingerprint_hex(std::uint64_t fp) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fp));
  return buf;
}

}  // namespace bpe::dds

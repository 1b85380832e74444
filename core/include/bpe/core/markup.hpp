#pragma once
// Text into XML or HTML (element content and double-quoted attribute values): the one escape of
// the project, used by the DDS Security configuration (dds/src/security.cpp) and the suites'
// HTML report (suite/src/outputs.cpp). Header only.

#include <string>

namespace bpe {

/// `s` with &, <, > and " replaced by their entities.
inline std::string markup_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace bpe

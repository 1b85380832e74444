#pragma once
// The one choke point for Cyclone DDS C return codes: a negative dds_return_t (or entity handle)
// becomes a DdsError carrying dds_strretcode(-rc) and what was being done.

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace bpe::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(std::string_view what, dds_return_t rc);
  /// The (negative) Cyclone return code.
  dds_return_t code() const { return rc_; }

 private:
  dds_return_t rc_;
};

/// Returns rc when it is >= 0 (a count or an entity handle).
/// @throws DdsError "<what>: <dds_strretcode(-rc)>" when rc < 0.
inline dds_return_t check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

/// Text of a Cyclone return code, for logs.
std::string retcode_text(dds_return_t rc);

}  // namespace bpe::dds

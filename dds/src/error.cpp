#include "bpe/dds/error.hpp"

namespace bpe::dds {

std::string retcode_text(dds_return_t rc) {
  const char* text = dds_strretcode(rc < 0 ? -rc : rc);
  return text != nullptr ? text : "unknown return code";
}

DdsError::DdsError(std::string_view what, dds_return_t rc)
    : std::runtime_error(std::string(what) + ": " + retcode_text(rc)), rc_(rc) {}

}  // namespace bpe::dds

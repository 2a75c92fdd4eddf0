// A check every reader of JSON input makes first. nlohmann::json reads a NUL byte as the end of
// its input, so `{"a": 1}\0{"b": 2}` would be accepted as `{"a": 1}` and the rest dropped
// without a word; JSON text cannot hold a raw NUL, so one is an error at its offset.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace coplan {

// The offset of the first NUL byte of `text`, or std::string_view::npos.
inline std::size_t json_nul_offset(std::string_view text) {
  return text.find('\0');
}

inline std::string json_nul_message() {
  return "a NUL byte (\\0) is not allowed in JSON text (is the file binary or corrupt?)";
}

}  // namespace coplan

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

// The 1-based line and column (in characters of UTF-8 text) of byte `offset` of `text`.
struct TextPosition {
  std::size_t line = 1, column = 1;
};
inline TextPosition text_position(std::string_view text, std::size_t offset) {
  TextPosition at;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++at.line, at.column = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++at.column;
    }
  }
  return at;
}

inline std::string json_nul_message() {
  return "a NUL byte (\\0) is not allowed in JSON text (is the file binary or corrupt?)";
}

}  // namespace coplan

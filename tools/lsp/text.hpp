// Text helpers of the language server: LSP positions (0-based line, UTF-16 column) over UTF-8
// text, file URIs, and identifier characters.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace coplan::lsp {

struct Position {
  uint32_t line = 0;
  uint32_t character = 0;  // UTF-16 code units
};

// Byte offset of an LSP position; positions past a line's end clamp to the end of that line, and
// a column inside a surrogate pair moves to the end of the character.
std::size_t offset_at(std::string_view text, Position p);
// LSP position of a byte offset.
Position position_at(std::string_view text, std::size_t offset);
// Replaces text[begin, end) by `with`.
void replace(std::string& text, std::size_t begin, std::size_t end, std::string_view with);

// file:///a%20b.task <-> /a b.task; other schemes are kept as they are.
std::string uri_to_path(std::string_view uri);
std::string path_to_uri(std::string_view path);
// An absolute, normalised path (symbolic links resolved where they exist).
std::string canonical_path(const std::string& path);

bool is_identifier_byte(unsigned char c);  // ASCII alnum, '_' or any non-ASCII byte
// Whether a name can be used as an identifier (not empty, not a reserved or keyword word).
bool is_valid_name(std::string_view name);
bool is_keyword(std::string_view word);

}  // namespace coplan::lsp

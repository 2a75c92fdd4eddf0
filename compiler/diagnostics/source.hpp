// Source files and positions. Offsets are bytes; lines and columns shown to people are 1-based
// and count characters (Unicode code points); LSP positions count UTF-16 code units.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coplan {

struct SourceRange {
  uint32_t file = 0;
  uint32_t begin = 0;
  uint32_t end = 0;
};

struct SourceLocation {
  uint32_t line = 1;    // 1-based
  uint32_t column = 1;  // 1-based, in code points
};

struct SourceFile {
  std::string path;
  std::string text;
  std::vector<uint32_t> line_starts;  // byte offset of each line's first byte
};

class SourceManager {
 public:
  // Adds a file; returns its id. Paths are kept as given.
  uint32_t add(std::string path, std::string text);
  const SourceFile& file(uint32_t id) const { return files_.at(id); }
  std::size_t size() const { return files_.size(); }
  std::optional<uint32_t> find(std::string_view path) const;

  SourceLocation location(uint32_t file, uint32_t offset) const;
  // 0-based line and UTF-16 column, as the Language Server Protocol counts them.
  std::pair<uint32_t, uint32_t> lsp_position(uint32_t file, uint32_t offset) const;
  uint32_t offset_of_lsp(uint32_t file, uint32_t line, uint32_t utf16_column) const;
  std::string_view line_text(uint32_t file, uint32_t line) const;  // 1-based line, no newline
  // The end of the range with trailing white space and comments removed.
  uint32_t significant_end(const SourceRange& range) const;

 private:
  std::deque<SourceFile> files_;
};

// Builds the line-start table of a text.
std::vector<uint32_t> compute_line_starts(std::string_view text);
// Returns the byte offset of the first invalid UTF-8 sequence, or nullopt when valid.
std::optional<std::size_t> find_invalid_utf8(std::string_view text);

}  // namespace coplan

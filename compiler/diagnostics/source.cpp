#include "compiler/diagnostics/source.hpp"

#include <algorithm>
#include <cstring>

namespace coplan {

std::vector<uint32_t> compute_line_starts(std::string_view text) {
  std::vector<uint32_t> starts{0};
  const char* begin = text.data();
  const char* end = begin + text.size();
  for (const char* p = begin; p < end;) {
    const auto* nl =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!nl) break;
    p = nl + 1;
    starts.push_back(static_cast<uint32_t>(p - begin));
  }
  return starts;
}

namespace {

// Whether the eight bytes at `s` are all ASCII.
bool ascii8(const unsigned char* s) {
  uint64_t word;
  std::memcpy(&word, s, sizeof word);
  return (word & 0x8080808080808080ull) == 0;
}

}  // namespace

std::optional<std::size_t> find_invalid_utf8(std::string_view text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    if (i + 8 <= n && ascii8(s + i)) {
      i += 8;
      continue;
    }
    unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    uint32_t min = 0;
    if ((c & 0xE0) == 0xC0) {
      len = 2, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, min = 0x10000;
    } else {
      return i;
    }
    if (i + len > n) return i;
    uint32_t cp = c & (0xFF >> (len + 1));
    for (std::size_t k = 1; k < len; ++k) {
      if ((s[i + k] & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (s[i + k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += len;
  }
  return std::nullopt;
}

uint32_t SourceManager::add(std::string path, std::string text) {
  SourceFile f;
  f.path = std::move(path);
  f.line_starts = compute_line_starts(text);
  f.text = std::move(text);
  files_.push_back(std::move(f));
  return static_cast<uint32_t>(files_.size() - 1);
}

std::optional<uint32_t> SourceManager::find(std::string_view path) const {
  for (std::size_t i = 0; i < files_.size(); ++i) {
    if (files_[i].path == path) return static_cast<uint32_t>(i);
  }
  return std::nullopt;
}

namespace {

uint32_t line_index(const SourceFile& f, uint32_t offset) {
  auto it = std::upper_bound(f.line_starts.begin(), f.line_starts.end(), offset);
  return static_cast<uint32_t>(it - f.line_starts.begin() - 1);
}

bool is_continuation(char c) {
  return (static_cast<unsigned char>(c) & 0xC0) == 0x80;
}

}  // namespace

SourceLocation SourceManager::location(uint32_t file_id, uint32_t offset) const {
  const SourceFile& f = file(file_id);
  offset = std::min<uint32_t>(offset, static_cast<uint32_t>(f.text.size()));
  uint32_t line = line_index(f, offset);
  uint32_t column = 1;
  for (uint32_t i = f.line_starts[line]; i < offset; ++i) {
    if (!is_continuation(f.text[i])) ++column;
  }
  return {line + 1, column};
}

std::pair<uint32_t, uint32_t> SourceManager::lsp_position(uint32_t file_id, uint32_t offset) const {
  const SourceFile& f = file(file_id);
  offset = std::min<uint32_t>(offset, static_cast<uint32_t>(f.text.size()));
  uint32_t line = line_index(f, offset);
  uint32_t units = 0;
  for (uint32_t i = f.line_starts[line]; i < offset; ++i) {
    auto c = static_cast<unsigned char>(f.text[i]);
    if (is_continuation(f.text[i])) continue;
    units += (c >= 0xF0) ? 2 : 1;
  }
  return {line, units};
}

uint32_t SourceManager::offset_of_lsp(uint32_t file_id, uint32_t line,
                                      uint32_t utf16_column) const {
  const SourceFile& f = file(file_id);
  if (line >= f.line_starts.size()) return static_cast<uint32_t>(f.text.size());
  uint32_t i = f.line_starts[line];
  uint32_t units = 0;
  while (i < f.text.size() && f.text[i] != '\n' && units < utf16_column) {
    auto c = static_cast<unsigned char>(f.text[i]);
    units += (c >= 0xF0) ? 2 : 1;
    ++i;
    while (i < f.text.size() && is_continuation(f.text[i])) ++i;
  }
  return i;
}

std::string_view SourceManager::line_text(uint32_t file_id, uint32_t line) const {
  const SourceFile& f = file(file_id);
  if (line == 0 || line > f.line_starts.size()) return {};
  uint32_t begin = f.line_starts[line - 1];
  uint32_t end =
      line < f.line_starts.size() ? f.line_starts[line] : static_cast<uint32_t>(f.text.size());
  std::string_view s(f.text.data() + begin, end - begin);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

uint32_t SourceManager::significant_end(const SourceRange& range) const {
  const std::string& t = file(range.file).text;
  uint32_t end = std::min<uint32_t>(range.end, static_cast<uint32_t>(t.size()));
  uint32_t last = range.begin;
  // Walk forward so that comment starts and string contents are recognised.
  for (uint32_t i = range.begin; i < end;) {
    char c = t[i];
    if (c == '/' && i + 1 < end && t[i + 1] == '/') {
      while (i < end && t[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < end && t[i + 1] == '*') {
      auto close = t.find("*/", i + 2);
      i = close == std::string::npos || close + 2 > end ? end : static_cast<uint32_t>(close + 2);
    } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
    } else if (c == '"') {
      ++i;
      while (i < end && t[i] != '"' && t[i] != '\n') i += (t[i] == '\\') ? 2 : 1;
      i = std::min(end, i + 1);
      last = i;
    } else {
      last = ++i;
    }
  }
  return std::max(last, range.begin);
}

}  // namespace coplan

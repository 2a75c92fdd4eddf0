#include "tools/lsp/text.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>

namespace coplan::lsp {

namespace {

bool is_continuation(unsigned char c) {
  return (c & 0xC0) == 0x80;
}

// UTF-16 units of the character whose lead byte is c.
uint32_t units_of(unsigned char c) {
  return c >= 0xF0 ? 2 : 1;
}

std::size_t line_start(std::string_view text, uint32_t line) {
  std::size_t pos = 0;
  for (uint32_t l = 0; l < line; ++l) {
    auto nl = text.find('\n', pos);
    if (nl == std::string_view::npos) return std::string_view::npos;
    pos = nl + 1;
  }
  return pos;
}

constexpr std::string_view kKeywords[] = {
    "import",    "domain",        "type",      "kind",     "object",
    "agent",     "can",           "predicate", "state",    "operator",
    "by",        "pre",           "effect",    "duration", "attempts",
    "variant",   "given",         "among",     "task",     "choose",
    "threshold", "method",        "for",       "case",     "vars",
    "do",        "parallel",      "sequence",  "bn",       "node",
    "cpt",       "probabilities", "counts",    "problem",  "init",
    "tasks",     "not",           "and",       "or",       "forall",
    "exists",    "true",          "false",     "when"};

}  // namespace

std::size_t offset_at(std::string_view text, Position p) {
  std::size_t i = line_start(text, p.line);
  if (i == std::string_view::npos) return text.size();
  uint32_t units = 0;
  while (i < text.size() && text[i] != '\n' && units < p.character) {
    units += units_of(static_cast<unsigned char>(text[i]));
    ++i;
    while (i < text.size() && is_continuation(static_cast<unsigned char>(text[i]))) ++i;
  }
  // Do not split a "\r\n" line end.
  if (i < text.size() && text[i] == '\n' && i > 0 && text[i - 1] == '\r' && units < p.character) {
    --i;
  }
  return i;
}

Position position_at(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  Position p;
  std::size_t start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      start = i + 1;
    }
  }
  for (std::size_t i = start; i < offset; ++i) {
    auto c = static_cast<unsigned char>(text[i]);
    if (!is_continuation(c)) p.character += units_of(c);
  }
  return p;
}

void replace(std::string& text, std::size_t begin, std::size_t end, std::string_view with) {
  begin = std::min(begin, text.size());
  end = std::clamp(end, begin, text.size());
  text.replace(begin, end - begin, with);
}

std::string uri_to_path(std::string_view uri) {
  constexpr std::string_view kFile = "file://";
  if (uri.substr(0, kFile.size()) != kFile) return std::string(uri);
  std::string_view rest = uri.substr(kFile.size());
  if (auto slash = rest.find('/'); slash != 0) rest = slash == rest.npos ? "" : rest.substr(slash);
  std::string out;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (rest[i] == '%' && i + 2 < rest.size()) {
      auto hex = std::string(rest.substr(i + 1, 2));
      if (hex.size() == 2 && std::isxdigit(static_cast<unsigned char>(hex[0])) &&
          std::isxdigit(static_cast<unsigned char>(hex[1]))) {
        out += static_cast<char>(std::stoi(hex, nullptr, 16));
        i += 2;
        continue;
      }
    }
    out += rest[i];
  }
  return out;
}

std::string path_to_uri(std::string_view path) {
  if (path.find("://") != std::string_view::npos || path.rfind("untitled:", 0) == 0) {
    return std::string(path);
  }
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out = "file://";
  for (unsigned char c : path) {
    if (std::isalnum(c) ||
        std::string_view("-._~/").find(static_cast<char>(c)) != std::string_view::npos) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

std::string canonical_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path abs = fs::absolute(path, ec);
  if (ec) return path;
  fs::path p = fs::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal().string() : p.string();
}

bool is_identifier_byte(unsigned char c) {
  return std::isalnum(c) || c == '_' || c >= 0x80;
}

bool is_keyword(std::string_view word) {
  return std::find(std::begin(kKeywords), std::end(kKeywords), word) != std::end(kKeywords);
}

bool is_valid_name(std::string_view name) {
  if (name.empty() || is_keyword(name)) return false;
  if (std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return is_identifier_byte(static_cast<unsigned char>(c)); });
}

}  // namespace coplan::lsp

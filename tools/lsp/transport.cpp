#include "tools/lsp/transport.hpp"

#include <charconv>

namespace coplan::lsp {

namespace {

constexpr std::size_t kMaxBody = 1u << 30;

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  std::size_t b = s.find_first_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b);
}

std::optional<std::string> read_delimited(std::istream& in) {
  std::string body, line;
  bool any = false;
  while (std::getline(in, line)) {
    any = true;
    std::string t = trim(line);
    if (t == "---") {
      if (body.find_first_not_of(" \t\r\n") != std::string::npos) return body;
      body.clear();
      continue;
    }
    if (!t.empty() && t[0] == '#') continue;  // comments in transcripts
    body += line;
    body += '\n';
  }
  if (!any || body.find_first_not_of(" \t\r\n") == std::string::npos) return std::nullopt;
  return body;
}

// Reads header lines up to the blank line; returns the Content-Length or -1.
long long read_headers(std::istream& in, bool& eof) {
  std::string line;
  long long length = -1;
  bool seen = false;
  while (std::getline(in, line)) {
    seen = true;
    std::string t = trim(line);
    if (t.empty()) {
      if (length >= 0) return length;
      continue;
    }
    constexpr std::string_view kName = "content-length:";
    std::string lower = t.substr(0, kName.size());
    for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower != kName) continue;
    std::string value = trim(t.substr(kName.size()));
    long long n = -1;
    auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
    length = (ec == std::errc() && p == value.data() + value.size()) ? n : -2;
  }
  eof = !seen || length < 0;
  return length;
}

std::optional<std::string> read_standard(std::istream& in) {
  bool eof = false;
  long long length = read_headers(in, eof);
  if (eof && length == -1) return std::nullopt;
  if (length < 0 || static_cast<std::size_t>(length) > kMaxBody) return std::string();
  std::string body(static_cast<std::size_t>(length), '\0');
  in.read(body.data(), length);
  body.resize(static_cast<std::size_t>(in.gcount()));
  if (body.empty() && length > 0) return std::nullopt;
  return body;
}

}  // namespace

std::optional<std::string> read_message(std::istream& in, InputStyle style) {
  return style == InputStyle::Delimited ? read_delimited(in) : read_standard(in);
}

void write_message(std::ostream& out, const std::string& body, InputStyle style) {
  if (style == InputStyle::Delimited) {
    out << body << "\n---\n";
  } else {
    out << "Content-Length: " << body.size() << "\r\n\r\n" << body;
  }
  out.flush();
}

}  // namespace coplan::lsp

#include "tools/lsp/transport.hpp"

#include <algorithm>
#include <string_view>
#include <vector>

namespace coplan::lsp {

namespace {

using nlohmann::json;

constexpr std::size_t kHeadScan = 64 << 10;  // bytes of a discarded body searched for its id
constexpr std::size_t kChunk = 64 << 10;     // bytes read at a time
constexpr std::string_view kContentLength = "content-length:";

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

// The characters of an HTTP header name (RFC 9110 "tchar").
bool is_token_char(char c) {
  if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
  return std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

// A piece of client input for a message: at most 40 characters, control bytes escaped.
std::string shown(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
    auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (s.size() > 40) out += "...";
  return out;
}

// A Content-Length value: decimal digits only, at most 18 of them.
std::optional<std::uint64_t> parse_length(std::string_view v) {
  if (v.empty() || v.size() > 18) return std::nullopt;
  std::uint64_t n = 0;
  for (char c : v) {
    if (c < '0' || c > '9') return std::nullopt;
    n = n * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return n;
}

// Finds the top-level "id", "method", "result" and "error" keys of a JSON-RPC object in a text
// that may be cut anywhere; stops at the cut.
class HeadScanner : public nlohmann::json_sax<json> {
 public:
  explicit HeadScanner(Frame& frame) : frame_(frame) {}

  bool null() override { return value(nullptr); }
  bool boolean(bool) override { return value(json()); }
  bool number_integer(number_integer_t v) override { return value(v); }
  bool number_unsigned(number_unsigned_t v) override { return value(v); }
  bool number_float(number_float_t, const string_t&) override { return value(json()); }
  bool string(string_t& s) override {
    if (depth_ == 1 && key_ == Key::method) frame_.method = s;
    return value(s);
  }
  bool binary(binary_t&) override { return value(json()); }
  bool start_object(std::size_t) override {
    key_ = Key::other;
    ++depth_;
    return true;
  }
  bool end_object() override {
    --depth_;
    return depth_ > 0;
  }
  bool start_array(std::size_t) override {
    key_ = Key::other;
    ++depth_;
    return depth_ > 1;  // a batch is not one message
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool key(string_t& k) override {
    if (depth_ != 1) return true;
    key_ = k == "id" ? Key::id : k == "method" ? Key::method : Key::other;
    if (k == "result" || k == "error") frame_.response = true;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  enum class Key { other, id, method };
  bool value(json v) {
    if (depth_ == 1 && key_ == Key::id && (v.is_null() || v.is_number_integer() || v.is_string()))
      frame_.id = std::move(v);
    key_ = Key::other;
    return true;
  }

  Frame& frame_;
  int depth_ = 0;
  Key key_ = Key::other;
};

}  // namespace

void scan_message_head(std::string_view head, Frame& frame) {
  HeadScanner scanner(frame);
  json::sax_parse(head, &scanner, json::input_format_t::json, false);
}

MessageReader::MessageReader(std::istream& in, InputStyle style, std::size_t max_body)
    : buf_(in.rdbuf()), style_(style), max_body_(max_body) {}

std::optional<Frame> MessageReader::next() {
  return style_ == InputStyle::Delimited ? next_delimited() : next_standard();
}

int MessageReader::get() {
  if (pending_at_ < pending_.size()) return static_cast<unsigned char>(pending_[pending_at_++]);
  if (!pending_.empty()) {
    pending_.clear();
    pending_at_ = 0;
  }
  if (!buf_) return -1;
  auto c = buf_->sbumpc();
  if (std::char_traits<char>::eq_int_type(c, std::char_traits<char>::eof())) return -1;
  return static_cast<unsigned char>(std::char_traits<char>::to_char_type(c));
}

std::size_t MessageReader::take(char* out, std::size_t n) {
  std::size_t got = 0;
  while (got < n && pending_at_ < pending_.size()) out[got++] = pending_[pending_at_++];
  if (got < n && buf_) got += static_cast<std::size_t>(buf_->sgetn(out + got, n - got));
  return got;
}

bool MessageReader::resynchronise() {
  // 'c' occurs only at the start of the pattern, so a mismatch restarts the match at this byte.
  std::size_t matched = 0;
  for (;;) {
    int c = get();
    if (c < 0) return false;
    char ch = lower(static_cast<char>(c));
    if (ch == kContentLength[matched]) {
      if (++matched == kContentLength.size()) return true;
    } else {
      matched = ch == kContentLength[0] ? 1 : 0;
    }
  }
}

std::optional<Frame> MessageReader::next_standard() {
  std::string block;  // the raw header block, scanned again when it is bad
  bool name_read = false;
  if (resync_) {
    if (!resynchronise()) return std::nullopt;
    resync_ = false;
    name_read = true;
    block = "Content-Length:";
  }
  std::optional<std::uint64_t> length;
  std::string problem;
  bool seen_field = name_read;
  std::string line = block;
  std::size_t line_start = 0;  // where `line` begins in `block`
  for (;;) {
    int c = get();
    if (c < 0) return std::nullopt;  // the input ended inside a header block
    block += static_cast<char>(c);
    if (block.size() > kMaxHeaderBytes) {
      problem = "a header block longer than " + std::to_string(kMaxHeaderBytes) + " bytes";
      break;
    }
    if (c != '\n') {
      line += static_cast<char>(c);
      continue;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      if (!seen_field) {  // blank lines between messages
        block.clear();
        continue;
      }
      if (!length) {
        problem = "a header block without Content-Length";
        line_start = 0;  // a header may be hidden in any of its fields
      }
      break;
    }
    seen_field = true;
    std::size_t colon = line.find(':');
    std::string_view name = std::string_view(line).substr(0, colon);
    if (colon == std::string::npos || name.empty() ||
        !std::all_of(name.begin(), name.end(), is_token_char)) {
      problem = "'" + shown(line) + "' is not a header field (Name: value)";
      break;
    }
    if (iequals(name, "content-length")) {
      std::string_view value = trim(std::string_view(line).substr(colon + 1));
      auto n = parse_length(value);
      if (!n) {
        problem = "Content-Length '" + shown(value) + "' is not a number of bytes";
        break;
      }
      if (length && *length != *n) {
        problem = "two Content-Length headers that differ";
        break;
      }
      length = n;
    }
    // Other fields (Content-Type) are accepted and not needed: the body is always UTF-8 JSON.
    line.clear();
    line_start = block.size();
  }
  if (problem.empty()) return read_body(*length);
  // A valid header may start inside the line that made the block bad (a body glued to it): scan
  // again from that line's second byte. The good fields before it are not scanned again, so a
  // Content-Length once read is never used twice.
  pending_ = block.substr(std::min(block.size(), line_start + 1)) + pending_.substr(pending_at_);
  pending_at_ = 0;
  resync_ = true;
  Frame frame;
  frame.kind = Frame::Kind::bad_header;
  frame.problem = "bad message header: " + problem + "; skipped to the next Content-Length header";
  return frame;
}

std::optional<Frame> MessageReader::read_body(std::uint64_t length) {
  Frame frame;
  if (length <= max_body_) {
    // Grown as the bytes arrive, never allocated from the declared length alone.
    std::string& body = frame.body;
    while (body.size() < length) {
      std::size_t n =
          static_cast<std::size_t>(std::min<std::uint64_t>(length - body.size(), 1 << 20));
      std::size_t old = body.size();
      body.resize(old + n);
      std::size_t got = take(body.data() + old, n);
      body.resize(old + got);
      if (got < n) return std::nullopt;  // the input ended inside the body
    }
    return frame;
  }
  std::string head;
  std::vector<char> chunk(kChunk);
  for (std::uint64_t left = length; left > 0;) {
    std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, kChunk));
    std::size_t got = take(chunk.data(), n);
    if (head.size() < kHeadScan) head.append(chunk.data(), std::min(got, kHeadScan - head.size()));
    if (got < n) return std::nullopt;
    left -= got;
  }
  frame.kind = Frame::Kind::too_large;
  scan_message_head(head, frame);
  frame.problem = "a message of " + std::to_string(length) + " bytes is over the limit of " +
                  std::to_string(max_body_) + " bytes and was discarded";
  return frame;
}

std::optional<Frame> MessageReader::next_delimited() {
  Frame frame;
  std::string& body = frame.body;
  std::string head;  // the start of a body over the limit
  std::uint64_t total = 0;
  bool over = false;
  auto done = [&]() -> std::optional<Frame> {
    if (over) {
      Frame big;
      big.kind = Frame::Kind::too_large;
      scan_message_head(head, big);
      big.problem = "a message of " + std::to_string(total) + " bytes is over the limit of " +
                    std::to_string(max_body_) + " bytes and was discarded";
      return big;
    }
    return std::move(frame);
  };
  std::string line;
  for (;;) {
    line.clear();
    bool any = false, cut = false;
    int c;
    while ((c = get()) >= 0 && c != '\n') {
      any = true;
      if (line.size() <= max_body_) {
        line += static_cast<char>(c);
      } else {
        cut = true;
        ++total;
      }
    }
    if (c < 0 && !any) break;
    std::string_view t = trim(line);
    if (!cut && t == "---") {
      if (over || body.find_first_not_of(" \t\r\n") != std::string::npos) return done();
      body.clear();
      total = 0;
      continue;
    }
    if (!cut && !t.empty() && t[0] == '#') continue;  // comments in transcripts
    total += line.size() + 1;
    if (!over && (cut || body.size() + line.size() + 1 > max_body_)) {
      over = true;
      head = body.substr(0, kHeadScan);
      body.clear();
      body.shrink_to_fit();
    }
    if (over) {
      if (head.size() < kHeadScan) head.append(line, 0, kHeadScan - head.size());
      continue;
    }
    body += line;
    body += '\n';
  }
  if (!over && body.find_first_not_of(" \t\r\n") == std::string::npos) return std::nullopt;
  return done();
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

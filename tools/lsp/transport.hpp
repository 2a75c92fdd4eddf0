// Message framing of JSON-RPC over a stream: the standard LSP base protocol (Content-Length
// headers) or, for transcript tests, messages separated by lines holding `---`.
//
// The reader never trusts the client: header lines and header blocks are bounded, a body is
// allocated as its bytes arrive (never from the Content-Length alone), a body larger than the
// limit is read and thrown away in chunks, and after a bad header block the reader looks for the
// next `Content-Length:` header and carries on from there. Bad input becomes a Frame that says
// what was wrong; the server answers it and keeps serving.
#pragma once

#include <cstddef>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

namespace coplan::lsp {

enum class InputStyle { Standard, Delimited };

// The largest message body read (64 MiB): a document of 64 MiB is far beyond what the editor
// and the front end handle interactively.
inline constexpr std::size_t kMaxMessageBytes = std::size_t{64} << 20;
// The largest header block (all header lines of one message together).
inline constexpr std::size_t kMaxHeaderBytes = 8192;

struct Frame {
  enum class Kind {
    message,     // `body` is the message
    bad_header,  // the header block was malformed; `problem` says how
    too_large,   // the body was over the limit and was discarded
  };
  Kind kind = Kind::message;
  std::string body;
  std::string problem;
  // too_large: the "id" and "method" found at the start of the discarded body (null / empty when
  // none were), and whether it looked like a response ("result" or "error" before the cut).
  nlohmann::json id;
  std::string method;
  bool response = false;
};

class MessageReader {
 public:
  MessageReader(std::istream& in, InputStyle style, std::size_t max_body = kMaxMessageBytes);
  // The next frame, or nullopt at the end of the input (also inside a truncated message).
  std::optional<Frame> next();

 private:
  int get();                                   // the next byte, or -1 at the end
  std::size_t take(char* out, std::size_t n);  // up to n bytes; fewer only at the end
  std::optional<Frame> next_standard();
  std::optional<Frame> next_delimited();
  // Reads a body of `length` bytes: whole when within the limit, else discarded.
  std::optional<Frame> read_body(std::uint64_t length);
  // Moves to just after the next "Content-Length:" (any case); false at the end of the input.
  bool resynchronise();

  std::streambuf* buf_;
  InputStyle style_;
  std::size_t max_body_;
  std::string pending_;  // bytes given back for scanning again after a bad header block
  std::size_t pending_at_ = 0;
  bool resync_ = false;  // the last header block was bad: look for the next Content-Length
};

// Writes one message: with a Content-Length header, or followed by a `---` line.
void write_message(std::ostream& out, const std::string& body, InputStyle style);

// Reads the "id", "method" and response keys of a JSON-RPC object from the start of its text,
// which may be cut anywhere.
void scan_message_head(std::string_view head, Frame& frame);

}  // namespace coplan::lsp

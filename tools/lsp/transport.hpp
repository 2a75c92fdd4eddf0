// Message framing of JSON-RPC over a stream: the standard LSP base protocol (Content-Length
// headers) or, for transcript tests, messages separated by lines holding `---`.
#pragma once

#include <istream>
#include <optional>
#include <ostream>
#include <string>

namespace coplan::lsp {

enum class InputStyle { Standard, Delimited };

// The next message body, or nullopt at the end of the input. A header block without a valid
// Content-Length yields an empty body (answered as a parse error).
std::optional<std::string> read_message(std::istream& in, InputStyle style);
void write_message(std::ostream& out, const std::string& body, InputStyle style);

}  // namespace coplan::lsp

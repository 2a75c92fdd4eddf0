// Checked JSON input files (fault scripts, scenes, the simulated person's model files): one
// parser, one error type and one message format for every reader. A reader walks the parsed
// value, checks each object's keys against the keys it knows (`check_keys`) and the type and range
// of each value, and throws InputError with the JSON location of the problem
// ("failures[0].attempts"). read_json_input turns that into "FILE:LINE:COL: LOCATION: PROBLEM",
// with the line and column of the location in the text.
#pragma once

#include <cstddef>
#include <functional>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace coplan::backends {

// An error in a checked input file: `where` is the JSON location ("parts[2].slots.table", "" for
// the whole file), `what` what is wrong and how to fix it.
struct InputError : std::runtime_error {
  InputError(const std::string& where, const std::string& what);
  std::string where, what;
  std::optional<std::size_t> offset;  // byte offset, when known without a location (syntax)
};

struct TextPos {
  int line = 1, col = 1;  // from 1; columns count bytes
};

// Line and column of a byte offset in `text`.
TextPos text_position(std::string_view text, std::size_t offset);

// A parsed JSON text (comments allowed) that knows where each value is: for an object member the
// position of its key, for an array element the position of the element.
class JsonInput {
 public:
  // Throws InputError("", "not valid JSON: ...") with its offset for a syntax error, and for a
  // key that appears twice in one object (the second would silently win).
  explicit JsonInput(std::string_view text);
  const nlohmann::json& root() const { return root_; }
  // The position of `where` ("failures[0].reason"), or of its nearest enclosing location that is
  // in the text; the start of the value for "".
  TextPos locate(std::string_view where) const;
  // Every location in the text with its position.
  std::map<std::string, TextPos> positions() const;

 private:
  nlohmann::json root_;
  std::string text_;
  std::map<std::string, std::size_t, std::less<>> offsets_;
};

// JSON location of an object member and an array element: member("", "sim") == "sim",
// member("sim", "broken") == "sim.broken", element("parts", 2) == "parts[2]".
std::string member(const std::string& at, std::string_view key);
std::string element(const std::string& at, std::size_t index);

// Throws InputError when `j` is not an object, or for its first key not in `known`, naming the
// closest known key ("unknown key 'failure'; did you mean 'failures'?") and listing the others.
void check_keys(const nlohmann::json& j, const std::string& at,
                std::initializer_list<std::string_view> known);

// The candidate closest to `word` by edit distance when it is close enough to be a likely typo
// (at most a third of the word's length, at least 1), else "".
std::string closest(std::string_view word, const std::vector<std::string>& candidates);
// "; did you mean 'X'?" for closest(), or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

// Typed values: each throws InputError(member(at, key), ...) naming what was expected.
// `fallback` is returned when the key is absent.
double finite_number(const nlohmann::json& j, std::string_view key, const std::string& at,
                     double fallback);
double non_negative(const nlohmann::json& j, std::string_view key, const std::string& at,
                    double fallback);
double fraction(const nlohmann::json& j, std::string_view key, const std::string& at,
                double fallback);  // 0..1
std::string string_value(const nlohmann::json& j, std::string_view key, const std::string& at,
                         std::optional<std::string> fallback = std::nullopt);
bool bool_value(const nlohmann::json& j, std::string_view key, const std::string& at,
                bool fallback);
// A whole number >= `min` (and <= 1'000'000).
int whole_number(const nlohmann::json& j, std::string_view key, const std::string& at, int min,
                 int fallback);
// The value at `key`, which must be an array (an empty one when absent).
const nlohmann::json& array_value(const nlohmann::json& j, std::string_view key,
                                  const std::string& at);
// A list of whole numbers >= 1 (attempt numbers).
std::vector<int> attempt_list(const nlohmann::json& j, std::string_view key, const std::string& at);

// Parses `text` and runs `read` on it. On an InputError, sets `error` to
// "FILE:LINE:COL: error: LOCATION: PROBLEM" (or "LOCATION: PROBLEM" when `file` is "", for a text
// that did not come from a file) and returns false. `kind` names the whole file in messages ("fault
// script", "scene"); a type error of the JSON library is reported as one.
bool read_json_input(std::string_view text, const std::string& file, std::string_view kind,
                     const std::function<void(const JsonInput&)>& read, std::string& error);

// The message for an error at `pos` (see read_json_input).
std::string format_input_error(const std::string& file, std::string_view kind, TextPos pos,
                               const InputError& e);

}  // namespace coplan::backends

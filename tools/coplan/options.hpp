// Small helpers for parsing subcommand options: `--name=value` and `--name value` forms.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/coplan/command.hpp"

namespace coplan::cli {

class OptionParser {
 public:
  explicit OptionParser(Args args) : args_(args.begin(), args.end()) {}

  // Returns true and removes the flag when present.
  bool flag(const std::string& name);
  // Returns the value of `--name=value` or `--name value`; sets error() when the value is missing.
  std::optional<std::string> value(const std::string& name);
  // What is left: positional arguments. Fails (error()) on unknown options, suggesting the
  // closest of the options asked for with flag() and value() so far.
  std::vector<std::string> positional();
  const std::string& error() const { return error_; }

 private:
  std::vector<std::string> args_;
  std::vector<std::string> known_;  // every option asked for
  std::string error_;
};

// A number option: `text` must be a whole decimal number (digits, a point, an exponent; no
// trailing characters) from `lo` to `hi`. Otherwise sets `error` naming the option and the range.
bool parse_number_in_range(const std::string& option, const std::string& text, double lo, double hi,
                           const std::string& unit, double& out, std::string& error);

// A whole-number option: `text` must be decimal digits only, from `lo` to `hi`. Otherwise sets
// `error` naming the option and the range.
bool parse_whole_in_range(const std::string& option, const std::string& text, std::uint64_t lo,
                          std::uint64_t hi, std::uint64_t& out, std::string& error);

// --time-limit SECONDS, the planner's limit on the time of a search: a number from
// kMinTimeLimit to kMaxTimeLimit seconds. `text` empty (not given) leaves `out` alone.
inline constexpr double kMinTimeLimit = 0.001;
inline constexpr double kMaxTimeLimit = 1e7;
bool parse_time_limit(const std::optional<std::string>& text, double& out, std::string& error);

// A limit such as --max-depth: `text` must be a whole number above 0 (no trailing characters).
bool parse_positive_whole(const std::string& text, long long& out);

// `-` as a FILE is standard input. Commands that take it replace it in their arguments by this
// marker, which no file name given on a command line can be, before parsing the options.
inline constexpr std::string_view kStdin{"\0-", 2};
std::vector<std::string> mark_stdin(Args args);
// What is wrong with the use of standard input among `files` (marked) and `--stdin-filename`
// (given more than once, a name without a `-`, an empty name); "" when nothing is.
std::string stdin_usage_error(const std::vector<std::string>& files,
                              const std::optional<std::string>& stdin_name);

// Standard input, up to `limit` bytes; nullopt with `error` set when larger or unreadable.
std::optional<std::string> read_stdin(std::size_t limit, std::string& error);

}  // namespace coplan::cli

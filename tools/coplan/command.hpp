// Subcommand registry of the `coplan` executable. Each cmd_*.cpp defines one command with
// COPLAN_COMMAND; main() dispatches on the first argument. The registry is also what `coplan
// help CMD`, `coplan completions` and the man pages are generated from.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace coplan::cli {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitErrors = 1;    // the input has errors (or warnings under --werror)
inline constexpr int kExitUsage = 2;     // bad command line, missing or unreadable files
inline constexpr int kExitInternal = 3;  // a failure of coplan itself (an uncaught exception)

using Args = std::span<const std::string>;

// One option of a command, for its help, completions and man page.
struct OptionInfo {
  std::string_view name;   // "--format", "-o"
  std::string_view value;  // "" for a flag; "text|json|sarif" (choices) or "FILE" (a metavariable)
  std::string_view help;   // one line
};

struct ExitInfo {
  int code;
  std::string_view meaning;
};

struct Command {
  std::string_view name;
  std::string_view summary;
  std::string_view usage;
  int (*run)(Args args);
  // Options and exit codes. A command that lists no options has those its usage line names;
  // one that lists no exit codes has the shared ones (default_exit_codes()).
  std::span<const OptionInfo> options = {};
  std::span<const ExitInfo> exits = {};
};

std::vector<Command>& command_registry();
const Command* find_command(std::string_view name);
// The options of a command: its table, or else those named in its usage line.
std::vector<OptionInfo> command_options(const Command& command);
std::span<const ExitInfo> command_exit_codes(const Command& command);
std::span<const ExitInfo> default_exit_codes();

struct CommandRegistrar {
  explicit CommandRegistrar(Command command) { command_registry().push_back(command); }
};

// Prints "coplan NAME: message" and the usage line to stderr; returns kExitUsage.
int usage_error(const Command& command, std::string_view message);

// Edit distance (Levenshtein, with a swap of two neighbours as one edit), for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `word`, when it is close enough to be a likely misspelling.
std::string_view closest_match(std::string_view word, std::span<const std::string_view> candidates);

}  // namespace coplan::cli

#define COPLAN_CONCAT_INNER(a, b) a##b
#define COPLAN_CONCAT(a, b) COPLAN_CONCAT_INNER(a, b)
// COPLAN_COMMAND(name, summary, usage, run[, options[, exit codes]])
#define COPLAN_COMMAND(name, summary, usage, ...)             \
  static const ::coplan::cli::CommandRegistrar COPLAN_CONCAT( \
      coplan_command_, __LINE__)(::coplan::cli::Command{name, summary, usage, __VA_ARGS__})

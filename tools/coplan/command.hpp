// Subcommand registry of the `coplan` executable. Each cmd_*.cpp defines one command with
// COPLAN_COMMAND; main() dispatches on the first argument.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace coplan::cli {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitErrors = 1;  // the input has errors (or warnings under --werror)
inline constexpr int kExitUsage = 2;   // bad command line, missing or unreadable files

using Args = std::span<const std::string>;

struct Command {
  std::string_view name;
  std::string_view summary;
  std::string_view usage;
  int (*run)(Args args);
};

std::vector<Command>& command_registry();

struct CommandRegistrar {
  explicit CommandRegistrar(Command command) { command_registry().push_back(command); }
};

// Prints "coplan NAME: message" and the usage line to stderr; returns kExitUsage.
int usage_error(const Command& command, std::string_view message);

}  // namespace coplan::cli

#define COPLAN_CONCAT_INNER(a, b) a##b
#define COPLAN_CONCAT(a, b) COPLAN_CONCAT_INNER(a, b)
#define COPLAN_COMMAND(name, summary, usage, fn)                                \
  static const ::coplan::cli::CommandRegistrar COPLAN_CONCAT(coplan_command_, __LINE__)( \
      ::coplan::cli::Command{name, summary, usage, fn})

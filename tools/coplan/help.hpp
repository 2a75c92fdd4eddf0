// Help text generated from the command table: the overview, one command's options and exit
// codes, and man pages in roff.
#pragma once

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "tools/coplan/command.hpp"

namespace coplan::cli {

inline constexpr std::string_view kVersion = "0.1.0";

std::vector<Command> sorted_commands();  // by name
// The command (or "help") whose name is closest to a mistyped one, or "".
std::string_view suggest_command(std::string_view word);
// "--format=text|json|sarif", "-o FILE", "--werror".
std::string option_synopsis(const OptionInfo& option);
void print_overview(std::ostream& out);
// Usage, summary, one line per option and the exit codes.
void print_command_help(const Command& command, std::ostream& out);
// coplan(1) when `command` is null, else coplan-NAME(1).
std::string man_page(const Command* command, std::string_view version);
// Writes coplan.1 and coplan-NAME.1 for every command into `dir`; returns "" or an error.
std::string write_man_pages(const std::string& dir, std::string_view version);

}  // namespace coplan::cli

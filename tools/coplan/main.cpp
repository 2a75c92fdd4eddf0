// Entry point of `coplan`: dispatches to the registered subcommands.
#include <algorithm>
#include <iostream>

#include "tools/coplan/command.hpp"

namespace coplan::cli {

std::vector<Command>& command_registry() {
  static std::vector<Command> commands;
  return commands;
}

int usage_error(const Command& command, std::string_view message) {
  std::cerr << "coplan " << command.name << ": " << message << "\nusage: " << command.usage << "\n";
  return kExitUsage;
}

namespace {

void print_help(std::ostream& out) {
  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  out << "coplan: plan and run human-robot collaborative assembly\n\nusage: coplan COMMAND [ARGS...]\n\n"
         "commands:\n";
  for (const Command& c : commands) {
    out << "  " << c.name << std::string(c.name.size() < 10 ? 10 - c.name.size() : 1, ' ') << c.summary
        << "\n";
  }
  out << "\n`coplan COMMAND --help` shows a command's usage.\n";
}

}  // namespace
}  // namespace coplan::cli

int main(int argc, char** argv) {
  using namespace coplan::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help(args.empty() ? std::cerr : std::cout);
    return args.empty() ? kExitUsage : kExitOk;
  }
  if (args[0] == "--version") {
    std::cout << "coplan 0.1.0\n";
    return kExitOk;
  }
  for (const Command& c : command_registry()) {
    if (c.name != args[0]) continue;
    Args rest(args.data() + 1, args.size() - 1);
    if (!rest.empty() && (rest[0] == "--help" || rest[0] == "-h")) {
      std::cout << "usage: " << c.usage << "\n";
      return kExitOk;
    }
    try {
      return c.run(rest);
    } catch (const std::exception& e) {
      std::cerr << "coplan " << c.name << ": internal error: " << e.what() << "\n";
      return 3;
    }
  }
  std::cerr << "coplan: unknown command '" << args[0] << "'\n";
  print_help(std::cerr);
  return kExitUsage;
}

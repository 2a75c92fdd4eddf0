// Entry point of `coplan`: dispatches to the registered subcommands.
#include <iostream>

#include "tools/coplan/command.hpp"
#include "tools/coplan/help.hpp"

namespace coplan::cli {

std::vector<Command>& command_registry() {
  static std::vector<Command> commands;
  return commands;
}

int usage_error(const Command& command, std::string_view message) {
  std::cerr << "coplan " << command.name << ": " << message << "\nusage: " << command.usage
            << "\n`coplan help " << command.name << "` lists its options\n";
  return kExitUsage;
}

namespace {

constexpr std::string_view kMainUsage = "coplan COMMAND [ARGS...] | coplan help [COMMAND]";

int unknown_command(std::string_view name) {
  std::cerr << "coplan: unknown command '" << name << "'";
  if (auto s = suggest_command(name); !s.empty()) std::cerr << "; did you mean `" << s << "`?";
  std::cerr << "\nusage: " << kMainUsage << "\n`coplan help` lists the commands\n";
  return kExitUsage;
}

// `coplan help [COMMAND]`; `coplan help --man DIR` writes the man pages.
int run_help(Args args) {
  if (args.empty()) {
    print_overview(std::cout);
    return kExitOk;
  }
  if (args[0] == "--man") {
    if (args.size() != 2) {
      std::cerr << "coplan help: --man takes the directory to write the pages to\n";
      return kExitUsage;
    }
    if (auto e = write_man_pages(args[1], kVersion); !e.empty()) {
      std::cerr << "coplan help: " << e << "\n";
      return kExitUsage;
    }
    return kExitOk;
  }
  if (args.size() > 1) {
    std::cerr << "coplan help: give one command\nusage: " << kMainUsage << "\n";
    return kExitUsage;
  }
  if (const Command* c = find_command(args[0])) {
    print_command_help(*c, std::cout);
    return kExitOk;
  }
  return unknown_command(args[0]);
}

}  // namespace
}  // namespace coplan::cli

int main(int argc, char** argv) {
  using namespace coplan::cli;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_overview(std::cerr);
    return kExitUsage;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    print_overview(std::cout);
    return kExitOk;
  }
  if (args[0] == "--version") {
    std::cout << "coplan " << kVersion << "\n";
    return kExitOk;
  }
  Args rest(args.data() + 1, args.size() - 1);
  if (args[0] == "help") return run_help(rest);
  const Command* c = find_command(args[0]);
  if (!c) {
    if (args[0].size() > 1 && args[0][0] == '-') {
      std::cerr << "coplan: unknown option '" << args[0] << "'";
      if (auto s = closest_match(args[0], std::vector<std::string_view>{"--help", "--version"});
          !s.empty()) {
        std::cerr << "; did you mean `" << s << "`?";
      }
      std::cerr << "\nusage: coplan COMMAND [ARGS...]\n`coplan help` lists the commands\n";
      return kExitUsage;
    }
    return unknown_command(args[0]);
  }
  for (const auto& a : rest) {
    if (a == "--") break;
    if (a == "--help" || a == "-h") {
      print_command_help(*c, std::cout);
      return kExitOk;
    }
  }
  try {
    return c->run(rest);
  } catch (const std::exception& e) {
    std::cerr << "coplan " << c->name << ": internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

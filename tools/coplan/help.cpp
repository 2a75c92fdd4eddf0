// The command table read back: finding commands, their options and exit codes, "did you mean"
// suggestions, `coplan help CMD` and the man pages.
#include "tools/coplan/help.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "compiler/support/file_io.hpp"

namespace coplan::cli {

namespace {

constexpr ExitInfo kDefaultExits[] = {
    {kExitOk, "success"},
    {kExitErrors, "the input has errors"},
    {kExitUsage, "usage error: an unknown option, a missing argument or an unreadable file"},
    {kExitInternal, "internal error of coplan"},
};

bool option_start(std::string_view usage, std::size_t i) {
  if (usage[i] != '-') return false;
  if (i + 1 >= usage.size() ||
      !(std::isalpha(static_cast<unsigned char>(usage[i + 1])) || usage[i + 1] == '-')) {
    return false;
  }
  return i == 0 || usage[i - 1] == ' ' || usage[i - 1] == '[' || usage[i - 1] == '|' ||
         usage[i - 1] == '(';
}

}  // namespace

const Command* find_command(std::string_view name) {
  for (const Command& c : command_registry()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::vector<Command> sorted_commands() {
  auto commands = command_registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  return commands;
}

std::vector<OptionInfo> command_options(const Command& command) {
  if (!command.options.empty()) return {command.options.begin(), command.options.end()};
  // Options named in the usage line: `--name`, `--name=VALUE`, `--name VALUE` or `-o FILE`.
  std::vector<OptionInfo> out;
  std::string_view u = command.usage;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!option_start(u, i)) continue;
    std::size_t end = i + 1;
    while (end < u.size() && (std::isalnum(static_cast<unsigned char>(u[end])) || u[end] == '-')) {
      ++end;
    }
    std::string_view name = u.substr(i, end - i);
    std::string_view value;
    if (end < u.size() && (u[end] == '=' || u[end] == ' ')) {
      std::size_t v = end + 1;
      std::size_t stop = v;
      while (stop < u.size() && u[stop] != ']' && u[stop] != ' ' && u[stop] != '\n') ++stop;
      std::string_view word = u.substr(v, stop - v);
      bool bracketed = stop < u.size() && u[stop] == ']';
      bool looks_like_value =
          !word.empty() && word[0] != '-' && word[0] != '|' && word[0] != '[' && word[0] != '(' &&
          (u[end] == '=' || bracketed || std::isupper(static_cast<unsigned char>(word[0])));
      if (looks_like_value) value = word;
    }
    bool seen =
        std::any_of(out.begin(), out.end(), [&](const OptionInfo& o) { return o.name == name; });
    if (!seen && name != "--help") out.push_back({name, value, ""});
    i = end - 1;
  }
  return out;
}

std::span<const ExitInfo> default_exit_codes() {
  return kDefaultExits;
}

std::span<const ExitInfo> command_exit_codes(const Command& command) {
  return command.exits.empty() ? default_exit_codes() : command.exits;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Insertions, deletions, substitutions and swaps of two neighbours ("chekc"), one each.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string_view closest_match(std::string_view word,
                               std::span<const std::string_view> candidates) {
  std::string_view best;
  std::size_t best_distance = 0;
  for (std::string_view c : candidates) {
    std::size_t d = edit_distance(word, c);
    if (best.empty() || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  // Close enough: at most a third of the word's length wrong (and at least one edit allowed).
  std::size_t limit = std::max<std::size_t>(1, std::max(word.size(), best.size()) / 3);
  if (best.empty() || best_distance > limit) return {};
  return best;
}

std::string_view suggest_command(std::string_view word) {
  std::vector<std::string_view> names;
  for (const Command& c : command_registry()) names.push_back(c.name);
  names.push_back("help");
  return closest_match(word, names);
}

std::string option_synopsis(const OptionInfo& o) {
  if (o.value.empty()) return std::string(o.name);
  return std::string(o.name) + (o.name.rfind("--", 0) == 0 ? "=" : " ") + std::string(o.value);
}

void print_command_help(const Command& c, std::ostream& out) {
  out << "usage: " << c.usage << "\n\n" << c.summary << "\n";
  auto options = command_options(c);
  options.push_back({"--help", "", "print this help and exit"});
  std::size_t width = 0;
  for (const auto& o : options) width = std::max(width, option_synopsis(o).size());
  out << "\noptions:\n";
  for (const auto& o : options) {
    std::string left = option_synopsis(o);
    out << "  " << left;
    if (!o.help.empty()) out << std::string(width - left.size() + 2, ' ') << o.help;
    out << "\n";
  }
  out << "\nexit status:\n";
  for (const auto& e : command_exit_codes(c)) out << "  " << e.code << "  " << e.meaning << "\n";
}

void print_overview(std::ostream& out) {
  out << "coplan: plan and run human-robot collaborative assembly\n\n"
         "usage: coplan COMMAND [ARGS...]\n\ncommands:\n";
  for (const Command& c : sorted_commands()) {
    out << "  " << c.name << std::string(c.name.size() < 12 ? 12 - c.name.size() : 1, ' ')
        << c.summary << "\n";
  }
  out << "\n`coplan help COMMAND` or `coplan COMMAND --help` shows a command's options.\n";
}

namespace {

// Text for roff: backslashes and hyphens escaped, no line starting with a control character.
std::string roff(std::string_view text) {
  std::string out;
  for (char ch : text) {
    if (ch == '\\') {
      out += "\\e";
    } else if (ch == '-') {
      out += "\\-";
    } else {
      out += ch;
    }
  }
  std::string safe;
  std::istringstream lines(out);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    if (!first) safe += '\n';
    first = false;
    if (!line.empty() && (line[0] == '.' || line[0] == '\'')) safe += "\\&";
    safe += line;
  }
  return safe;
}

std::string upper(std::string_view s) {
  std::string out(s);
  for (auto& ch : out) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

std::string man_page(const Command* c, std::string_view version) {
  std::ostringstream out;
  std::string name = c ? "coplan-" + std::string(c->name) : "coplan";
  out << ".TH " << upper(name) << " 1 \"\" \"coplan " << version << "\" \"Coplan Manual\"\n";
  out << ".SH NAME\n"
      << roff(name) << " \\- "
      << roff(c ? c->summary : "plan and run human-robot collaborative assembly") << "\n";
  out << ".SH SYNOPSIS\n.nf\n" << roff(c ? c->usage : "coplan COMMAND [ARGS...]") << "\n.fi\n";
  if (c) {
    out << ".SH OPTIONS\n";
    auto options = command_options(*c);
    options.push_back({"--help", "", "print the command's options and exit codes"});
    for (const auto& o : options) {
      out << ".TP\n.B " << roff(option_synopsis(o)) << "\n"
          << roff(o.help.empty() ? "" : o.help) << "\n";
    }
  } else {
    out << ".SH COMMANDS\n";
    for (const Command& command : sorted_commands()) {
      out << ".TP\n.B " << roff(command.name) << "\n"
          << roff(command.summary) << " (coplan\\-" << roff(command.name) << "(1))\n";
    }
  }
  out << ".SH EXIT STATUS\n";
  for (const auto& e : c ? command_exit_codes(*c) : default_exit_codes()) {
    out << ".TP\n.B " << e.code << "\n" << roff(e.meaning) << "\n";
  }
  out << ".SH ENVIRONMENT\n.TP\n.B COPLAN_STDLIB\n"
         "the standard library directory (default: share/coplan/stdlib of the installation)\n"
         ".TP\n.B NO_COLOR\nwhen set and not empty, no colours unless \\-\\-color=always\n";
  out << ".SH SEE ALSO\n";
  if (c) {
    out << ".BR coplan (1)\n";
  } else {
    bool first = true;
    for (const Command& command : sorted_commands()) {
      out << (first ? "" : ",\n") << ".BR coplan\\-" << roff(command.name) << " (1)";
      first = false;
    }
    out << "\n";
  }
  return out.str();
}

std::string write_man_pages(const std::string& dir, std::string_view version) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create " + dir + ": " + ec.message();
  if (auto e = write_file_atomic(dir + "/coplan.1", man_page(nullptr, version)); !e.empty())
    return e;
  for (const Command& c : command_registry()) {
    std::string path = dir + "/coplan-" + std::string(c.name) + ".1";
    if (auto e = write_file_atomic(path, man_page(&c, version)); !e.empty()) return e;
  }
  return "";
}

}  // namespace coplan::cli

// `coplan explain CODE`: the long explanation of a diagnostic code.
#include <iostream>

#include "compiler/diagnostics/codes.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan explain CODE | coplan explain --list";

constexpr OptionInfo kOptions[] = {
    {"--list", "", "list every code with its title"},
};

constexpr ExitInfo kExits[] = {
    {kExitOk, "the page (or the list) was printed"},
    {kExitUsage, "no code, more than one, or a code that does not exist"},
};

int run_explain(Args args) {
  const Command self{"explain", "", kUsage, nullptr};
  if (args.size() == 1 && args[0] == "--list") {
    for (const auto& c : all_diagnostic_codes()) std::cout << c.code << "  " << c.title << "\n";
    return kExitOk;
  }
  if (args.size() != 1) return usage_error(self, "give exactly one code, such as E0102");
  std::string code = args[0];
  for (auto& ch : code) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  auto info = find_diagnostic_code(code);
  if (!info) {
    std::vector<std::string_view> codes;
    for (const auto& c : all_diagnostic_codes()) codes.push_back(c.code);
    std::cerr << "coplan explain: unknown code '" << args[0] << "'";
    if (auto s = closest_match(code, codes); !s.empty()) std::cerr << "; did you mean " << s << "?";
    std::cerr << "\n`coplan explain --list` lists the codes\n";
    return kExitUsage;
  }
  std::string_view text = diagnostic_explanation(code);
  if (text.empty()) {
    std::cout << code << ": " << info->title << "\n";
  } else {
    std::cout << text;
  }
  return kExitOk;
}

COPLAN_COMMAND("explain", "explain a diagnostic code", kUsage, run_explain, kOptions, kExits);

}  // namespace
}  // namespace coplan::cli

// `coplan explain CODE`: the long explanation of a diagnostic code.
#include <iostream>

#include "compiler/diagnostics/codes.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan explain CODE | coplan explain --list";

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
    std::cerr << "coplan explain: unknown code '" << args[0]
              << "'; `coplan explain --list` lists them\n";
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

COPLAN_COMMAND("explain", "explain a diagnostic code", kUsage, run_explain);

}  // namespace
}  // namespace coplan::cli

// `coplan check`: the linter. Parses and checks task files with their imports.
#include <unistd.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage =
    "coplan check [--format=text|json|sarif] [--werror] [--no-lints] [--color=auto|always|never] "
    "FILE...";

int run_check(Args args);
const Command kCheck{"check", "", kUsage, nullptr};

int run_check(Args args) {
  OptionParser opts(args);
  bool werror = opts.flag("--werror");
  bool no_lints = opts.flag("--no-lints");
  std::string format = opts.value("--format").value_or("text");
  std::string color = opts.value("--color").value_or("auto");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kCheck, opts.error());
  if (files.empty()) return usage_error(kCheck, "no input files");
  if (format != "text" && format != "json" && format != "sarif") {
    return usage_error(kCheck, "unknown format '" + format + "' (use text, json or sarif)");
  }
  if (color != "auto" && color != "always" && color != "never") {
    return usage_error(kCheck, "unknown color mode '" + color + "'");
  }
  FrontEndOptions options;
  options.lints = !no_lints;
  FrontEndResult result = run_front_end(files, options);
  if (werror) result.diagnostics.promote_warnings();
  const auto& sm = result.program->sources;
  if (format == "json") {
    std::cout << diagnostics_to_json(sm, result.diagnostics).dump(2) << "\n";
  } else if (format == "sarif") {
    std::cout << diagnostics_to_sarif(sm, result.diagnostics).dump(2) << "\n";
  } else {
    TextStyle style{color == "always" || (color == "auto" && isatty(STDERR_FILENO))};
    render_text(sm, result.diagnostics, std::cerr, style);
    std::size_t e = result.diagnostics.error_count(), w = result.diagnostics.warning_count();
    if (e || w) {
      std::cerr << e << " error" << (e == 1 ? "" : "s") << ", " << w << " warning"
                << (w == 1 ? "" : "s") << "\n";
    }
  }
  if (result.io_error) return kExitUsage;
  return result.diagnostics.has_errors() ? kExitErrors : kExitOk;
}

COPLAN_COMMAND("check", "check task files and report diagnostics (the linter)", kUsage, run_check);

}  // namespace
}  // namespace coplan::cli

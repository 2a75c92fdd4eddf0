// `coplan check`: the linter. Checks each task file given with the modules it imports.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/support/file_reader.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage =
    "coplan check [--format=text|json|sarif] [--werror] [--no-lints] [--color=auto|always|never] "
    "[--stdin-filename=NAME] FILE... (- reads standard input)";

constexpr OptionInfo kOptions[] = {
    {"--format", "text|json|sarif", "diagnostics as text (standard error), JSON or SARIF 2.1.0"},
    {"--werror", "", "treat warnings as errors"},
    {"--no-lints", "", "skip the lint pass (every W code)"},
    {"--color", "auto|always|never",
     "colour the text; auto: on a terminal, unless NO_COLOR is set or TERM=dumb"},
    {"--stdin-filename", "NAME", "the name diagnostics give standard input (FILE -)"},
};

constexpr ExitInfo kExits[] = {
    {kExitOk, "no errors (warnings allowed, unless --werror)"},
    {kExitErrors, "at least one error, or a warning with --werror"},
    {kExitUsage, "usage error, or a file given that cannot be read"},
    {kExitInternal, "internal error of coplan"},
};

int run_check(Args args);
const Command kCheck{"check", "", kUsage, nullptr};

bool color_wanted(const std::string& mode) {
  if (mode == "always") return true;
  if (mode == "never") return false;
  if (const char* no = std::getenv("NO_COLOR"); no && *no) return false;
  if (const char* term = std::getenv("TERM"); term && std::string_view(term) == "dumb") {
    return false;
  }
  return isatty(STDERR_FILENO) != 0;
}

int run_check(Args args) {
  // `-` is standard input: a file, not an option. It stands in the file list as a marker
  // that no file name given on a command line can be.
  OptionParser opts(mark_stdin(args));
  bool werror = opts.flag("--werror");
  bool no_lints = opts.flag("--no-lints");
  std::string format = opts.value("--format").value_or("text");
  std::string color = opts.value("--color").value_or("auto");
  auto stdin_name = opts.value("--stdin-filename");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kCheck, opts.error());
  if (files.empty()) return usage_error(kCheck, "no input files");
  if (format != "text" && format != "json" && format != "sarif") {
    return usage_error(kCheck, "unknown format '" + format + "' (use text, json or sarif)");
  }
  if (color != "auto" && color != "always" && color != "never") {
    return usage_error(kCheck, "unknown color mode '" + color + "' (use auto, always or never)");
  }
  if (std::string e = stdin_usage_error(files, stdin_name); !e.empty())
    return usage_error(kCheck, e);

  FrontEndOptions options;
  options.lints = !no_lints;
  std::vector<RootInput> roots;
  for (const auto& f : files) {
    if (f != kStdin) {
      roots.push_back({f, std::nullopt});
      continue;
    }
    std::string error;
    auto text = read_stdin(options.load.max_file_bytes, error);
    if (!text) {
      std::cerr << "coplan check: " << error << "\n";
      return kExitUsage;
    }
    roots.push_back({stdin_name.value_or("<stdin>"), std::move(*text)});
  }
  SarifInvocation invocation;
  invocation.start_time_utc = sarif_time_now();
  FrontEndResult result = run_front_end_per_root(std::move(roots), options);
  if (werror) result.diagnostics.promote_warnings();
  int status = result.io_error                   ? kExitUsage
               : result.diagnostics.has_errors() ? kExitErrors
                                                 : kExitOk;
  const auto& sm = result.program->sources;
  if (format == "json") {
    std::cout << diagnostics_to_json(sm, result.diagnostics).dump(2) << "\n";
  } else if (format == "sarif") {
    invocation.arguments = {"coplan", "check"};
    invocation.arguments.insert(invocation.arguments.end(), args.begin(), args.end());
    invocation.exit_code = status;
    invocation.end_time_utc = sarif_time_now();
    std::error_code ec;
    invocation.working_directory = std::filesystem::current_path(ec).string();
    std::cout << diagnostics_to_sarif(sm, result.diagnostics, &invocation).dump(2) << "\n";
  } else {
    TextStyle style{color_wanted(color)};
    render_text(sm, result.diagnostics, std::cerr, style);
    std::size_t e = result.diagnostics.error_count(), w = result.diagnostics.warning_count();
    if (e || w) {
      std::cerr << e << " error" << (e == 1 ? "" : "s") << ", " << w << " warning"
                << (w == 1 ? "" : "s") << "\n";
    }
  }
  return status;
}

COPLAN_COMMAND("check", "check task files and report diagnostics (the linter)", kUsage, run_check,
               kOptions, kExits);

}  // namespace
}  // namespace coplan::cli

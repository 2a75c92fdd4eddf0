// `coplan fmt`: rewrites task files in the canonical layout (atomically), or checks them.
#include <iostream>

#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/loader.hpp"
#include "compiler/format/formatter.hpp"
#include "compiler/parser/parser.hpp"
#include "compiler/support/file_io.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan fmt [--check | --stdout] FILE...";

int run_fmt(Args args) {
  const Command self{"fmt", "", kUsage, nullptr};
  OptionParser opts(args);
  bool check = opts.flag("--check");
  bool to_stdout = opts.flag("--stdout");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(self, opts.error());
  if (files.empty()) return usage_error(self, "no input files");
  if (check && to_stdout) return usage_error(self, "--check and --stdout exclude each other");
  int status = kExitOk;
  for (const auto& path : files) {
    Program program;
    DiagnosticSink sink;
    LoadOptions load;
    load.follow_imports = false;
    Loader loader(program, sink, load);
    if (!loader.load_root(path)) {
      render_text(program.sources, sink, std::cerr);
      status = kExitUsage;
      continue;
    }
    const ast::Module& module = program.modules[program.roots.back()];
    const std::string& text = program.sources.file(module.file).text;
    bool own_errors = false;
    for (const auto& d : sink.diagnostics()) own_errors |= d.range.file == module.file;
    if (own_errors) {
      sink.sort();
      for (const auto& d : sink.diagnostics()) {
        if (d.range.file == module.file) render_text(program.sources, d, std::cerr);
      }
      std::cerr << "coplan fmt: not formatting '" << path << "': fix the syntax errors first\n";
      status = std::max(status, kExitErrors);
      continue;
    }
    std::string formatted = format_module(module, text);
    if (to_stdout) {
      std::cout << formatted;
    } else if (check) {
      if (formatted != text) {
        std::cout << path << ": not formatted\n";
        status = std::max(status, kExitErrors);
      }
    } else if (formatted != text) {
      // Atomic, through symbolic links, keeping the file's mode (compiler/support/file_io.hpp).
      if (std::string error = write_file_atomic(path, formatted); !error.empty()) {
        std::cerr << "coplan fmt: " << error << "\n";
        status = kExitUsage;
      }
    }
  }
  return status;
}

COPLAN_COMMAND("fmt", "format task files canonically (keeps comments)", kUsage, run_fmt);

}  // namespace
}  // namespace coplan::cli

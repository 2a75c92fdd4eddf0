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

constexpr std::string_view kUsage =
    "coplan fmt [--check | --stdout] [--stdin-filename=NAME] FILE... (- reads standard input "
    "and writes standard output)";

constexpr OptionInfo kOptions[] = {
    {"--check", "", "write nothing; list the files that are not formatted (exit 1 if any)"},
    {"--stdout", "", "write the formatted text to standard output instead of the files"},
    {"--stdin-filename", "NAME", "the name diagnostics give standard input (FILE -)"},
};

int run_fmt(Args args) {
  const Command self{"fmt", "", kUsage, nullptr};
  OptionParser opts(mark_stdin(args));
  bool check = opts.flag("--check");
  bool to_stdout = opts.flag("--stdout");
  auto stdin_name = opts.value("--stdin-filename");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(self, opts.error());
  if (files.empty()) return usage_error(self, "no input files");
  if (check && to_stdout) return usage_error(self, "--check and --stdout exclude each other");
  if (std::string e = stdin_usage_error(files, stdin_name); !e.empty()) return usage_error(self, e);
  int status = kExitOk;
  for (const auto& file : files) {
    Program program;
    DiagnosticSink sink;
    LoadOptions load;
    load.follow_imports = false;
    Loader loader(program, sink, load);
    const bool from_stdin = file == kStdin;
    const std::string path = from_stdin ? stdin_name.value_or("<stdin>") : file;
    if (from_stdin) {
      std::string error;
      auto text = read_stdin(load.max_file_bytes, error);
      if (!text) {
        std::cerr << "coplan fmt: " << error << "\n";
        status = kExitUsage;
        continue;
      }
      loader.load_text(path, std::move(*text));
    } else if (!loader.load_root(path)) {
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
      // A filter (an editor's formatprg, a pipeline) gets its text back unchanged, not nothing.
      if (from_stdin && !check) std::cout << text;
      status = std::max(status, kExitErrors);
      continue;
    }
    std::string formatted = format_module(module, text);
    if (to_stdout || (from_stdin && !check)) {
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

constexpr ExitInfo kExits[] = {
    {0, "formatted (with --check: every file is formatted)"},
    {1, "a file has syntax errors, or with --check is not formatted"},
    {2, "usage error, or a file that cannot be read or written"},
};

COPLAN_COMMAND("fmt", "format task files canonically (keeps comments)", kUsage, run_fmt, kOptions,
               kExits);

}  // namespace
}  // namespace coplan::cli

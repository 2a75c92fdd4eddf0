// `coplan dump-ast`: the parsed AST in its stable text form, for debugging and golden tests.
#include <fstream>
#include <iostream>

#include "compiler/ast/dump.hpp"
#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/loader.hpp"
#include "compiler/parser/parser.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan dump-ast FILE...";

int run_dump_ast(Args args) {
  OptionParser opts(args);
  auto files = opts.positional();
  const Command self{"dump-ast", "", kUsage, nullptr};
  if (!opts.error().empty()) return usage_error(self, opts.error());
  if (files.empty()) return usage_error(self, "no input files");
  int status = kExitOk;
  for (const auto& f : files) {
    Program program;
    DiagnosticSink sink;
    LoadOptions load;
    load.follow_imports = false;
    Loader loader(program, sink, load);
    if (!loader.load_root(f)) {
      render_text(program.sources, sink, std::cerr);
      status = kExitUsage;
      continue;
    }
    const ast::Module& m = program.modules[program.roots.back()];
    ast::dump(program.sources, m, std::cout);
    if (sink.has_errors()) {
      sink.sort();
      render_text(program.sources, sink, std::cerr);
      if (status == kExitOk) status = kExitErrors;
    }
  }
  return status;
}

COPLAN_COMMAND("dump-ast", "print the syntax tree of task files", kUsage, run_dump_ast);

}  // namespace
}  // namespace coplan::cli

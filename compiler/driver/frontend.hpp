// The front end as one call: load the files and their imports, parse, analyse. Exceptions stay
// inside the phases; callers get the program, the model and the diagnostics.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/driver/loader.hpp"
#include "compiler/sema/model.hpp"

namespace coplan {

struct FrontEndOptions {
  LoadOptions load;  // its parse.threads is replaced by `threads`
  bool lints = true;
  int threads = 0;  // for parsing large files and checking many declarations; 0: one per core
};

struct FrontEndResult {
  std::unique_ptr<Program> program = std::make_unique<Program>();
  sema::Model model;
  DiagnosticSink diagnostics;
  bool io_error = false;  // a root file could not be read at all
};

FrontEndResult run_front_end(const std::vector<std::string>& paths,
                             const FrontEndOptions& options = {});
// The linter's front end: every root is checked on its own with the modules it imports, as
// if it were the only file given, except that a root imported by another root is checked as
// part of that one's program (a problem file and its domain belong together). Modules are
// loaded and parsed once for all roots, and a diagnostic reported from several roots' programs
// (in a shared module) is reported once. `result.model` stays empty.
struct RootInput {
  std::string path;                 // as given; for a text, the name diagnostics show
  std::optional<std::string> text;  // set: this text instead of the file (standard input)
};
FrontEndResult run_front_end_per_root(std::vector<RootInput> roots,
                                      const FrontEndOptions& options = {});
// Front end over in-memory texts (path, text), for editors and tests. The texts are moved into
// the program: pass temporaries (or std::move) to avoid copying large ones.
FrontEndResult run_front_end_texts(std::vector<std::pair<std::string, std::string>> files,
                                   const FrontEndOptions& options = {});

}  // namespace coplan

// The front end as one call: load the files and their imports, parse, analyse. Exceptions stay
// inside the phases; callers get the program, the model and the diagnostics.
#pragma once

#include <memory>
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
// Front end over in-memory texts (path, text), for editors and tests. The texts are moved into
// the program: pass temporaries (or std::move) to avoid copying large ones.
FrontEndResult run_front_end_texts(std::vector<std::pair<std::string, std::string>> files,
                                   const FrontEndOptions& options = {});

}  // namespace coplan

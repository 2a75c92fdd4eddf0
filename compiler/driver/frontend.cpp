#include "compiler/driver/frontend.hpp"

namespace coplan {

namespace {

LoadOptions load_options(const FrontEndOptions& options) {
  LoadOptions load = options.load;
  load.parse.threads = options.threads;
  return load;
}

void analyse(FrontEndResult& r, const FrontEndOptions& options) {
  sema::AnalyzeOptions analyze;
  analyze.lints = options.lints;
  analyze.threads = options.threads;
  r.model = sema::analyze(*r.program, r.diagnostics, analyze);
  r.diagnostics.sort();
}

}  // namespace

FrontEndResult run_front_end(const std::vector<std::string>& paths,
                             const FrontEndOptions& options) {
  FrontEndResult r;
  Loader loader(*r.program, r.diagnostics, load_options(options));
  for (const auto& p : paths) {
    if (!loader.load_root(p)) r.io_error = true;
  }
  loader.finish();
  analyse(r, options);
  return r;
}

FrontEndResult run_front_end_texts(std::vector<std::pair<std::string, std::string>> files,
                                   const FrontEndOptions& options) {
  FrontEndResult r;
  Loader loader(*r.program, r.diagnostics, load_options(options));
  for (auto& [path, text] : files) loader.load_text(path, std::move(text));
  loader.finish();
  analyse(r, options);
  return r;
}

}  // namespace coplan

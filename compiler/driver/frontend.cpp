#include "compiler/driver/frontend.hpp"

namespace coplan {

namespace {

void analyse(FrontEndResult& r, const FrontEndOptions& options) {
  r.model = sema::analyze(*r.program, r.diagnostics, sema::AnalyzeOptions{options.lints});
  r.diagnostics.sort();
}

}  // namespace

FrontEndResult run_front_end(const std::vector<std::string>& paths,
                             const FrontEndOptions& options) {
  FrontEndResult r;
  Loader loader(*r.program, r.diagnostics, options.load);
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
  Loader loader(*r.program, r.diagnostics, options.load);
  for (auto& [path, text] : files) loader.load_text(path, std::move(text));
  loader.finish();
  analyse(r, options);
  return r;
}

}  // namespace coplan

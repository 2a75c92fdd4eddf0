#include "tools/coplan/hddl_input.hpp"

#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "compiler/diagnostics/render.hpp"
#include "runtime/planner/progress.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == suffix;
}

}  // namespace

bool is_hddl_input(const std::vector<std::string>& files) {
  return std::any_of(files.begin(), files.end(),
                     [](const std::string& f) { return ends_with(f, ".hddl"); });
}

std::string translated_name(const std::string& problem_path) {
  return problem_path + ".task";
}

std::optional<hddl::ImportResult> import_hddl(const std::string& domain, const std::string& problem,
                                              int& exit_code) {
  hddl::ImportResult r = hddl::import_files(domain, problem);
  r.diagnostics.sort();
  render_text(r.sources, r.diagnostics, std::cerr, TextStyle{isatty(STDERR_FILENO) != 0});
  if (r.io_error) {
    exit_code = kExitUsage;
    return std::nullopt;
  }
  if (!r.translation || r.diagnostics.has_errors()) {
    exit_code = kExitErrors;
    return std::nullopt;
  }
  exit_code = kExitOk;
  return r;
}

std::optional<HddlPlan> run_hddl_planning(const Command& command, OptionParser& opts,
                                          int& exit_code) {
  planner::PlanOptions options;
  std::optional<std::string> depth = opts.value("--max-depth");
  std::string steps = opts.value("--max-steps").value_or("10000000");
  std::optional<std::string> time_limit = opts.value("--time-limit");
  const bool quiet = opts.flag("--quiet");
  auto files = opts.positional();
  exit_code = kExitUsage;
  if (!opts.error().empty()) return usage_error(command, opts.error()), std::nullopt;
  if (std::string bad; !parse_time_limit(time_limit, options.time_limit, bad))
    return usage_error(command, bad), std::nullopt;
  if (files.size() != 2) {
    return usage_error(command, "HDDL input is DOMAIN.hddl and PROBLEM.hddl"), std::nullopt;
  }
  long long d = 0, s = 0;
  if ((depth && !parse_positive_whole(*depth, d)) || !parse_positive_whole(steps, s)) {
    return usage_error(command, "--max-depth and --max-steps take positive whole numbers"),
           std::nullopt;
  }
  options.max_depth = static_cast<int>(std::min<long long>(d, 100'000'000));  // 0: by size
  options.max_steps = s;
  auto input = import_hddl(files[0], files[1], exit_code);
  if (!input) return std::nullopt;
  planner::ProgressLine line(std::cerr, planner::show_progress(isatty(STDERR_FILENO), quiet));
  options.progress = [&](const planner::SearchProgress& p) { line(p); };
  auto result =
      planner::compile_texts({{translated_name(files[1]), input->translation->text}}, options);
  result.front.diagnostics.sort();
  render_text(result.front.program->sources, result.front.diagnostics, std::cerr,
              TextStyle{isatty(STDERR_FILENO) != 0});
  exit_code = kExitErrors;
  if (!result.graph) return std::nullopt;
  exit_code = kExitOk;
  return HddlPlan{std::move(*input), std::move(*result.graph)};
}

}  // namespace coplan::cli

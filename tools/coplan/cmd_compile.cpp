// `coplan compile`: plans a problem and writes the plan graph (JSON) for the runtime.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "compiler/diagnostics/render.hpp"
#include "compiler/support/file_io.hpp"
#include "runtime/planner/lower.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/progress.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

// Shared with `coplan plan`: the planning options, the pipeline and its diagnostics. Returns
// the graph, or nullopt with `exit_code` set.
std::optional<ir::PlanGraph> run_planning(const Command& command, OptionParser& opts,
                                          int& exit_code);

namespace {

const bool kTaskLoader = (planner::register_task_network_loader(), true);

constexpr std::string_view kUsage =
    "coplan compile [DOMAIN.task] PROBLEM.task -o PLAN.json [--ambiguity ask|best|fail] "
    "[--problem NAME] [--max-depth N] [--max-steps N] [--time-limit SECONDS] [--models DIR] "
    "[--plans N] [--quiet]";

int run_compile(Args args);
const Command kCompile{"compile", "", kUsage, nullptr};

int run_compile(Args args) {
  OptionParser opts(args);
  std::optional<std::string> out = opts.value("-o");
  if (!out) out = opts.value("--output");
  int exit_code = kExitOk;
  auto graph = run_planning(kCompile, opts, exit_code);
  if (!graph) return exit_code;
  std::string text = ir::write_plan_graph(*graph);
  if (!out || *out == "-") {
    std::cout << text;
    return kExitOk;
  }
  // Atomic, so a failed or interrupted write never leaves a truncated plan for the runtime.
  if (std::string error = write_file_atomic(*out, text); !error.empty()) {
    std::cerr << "coplan compile: " << error << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

COPLAN_COMMAND("compile", "plan a problem and write its plan graph (JSON)", kUsage, run_compile);

}  // namespace

std::optional<ir::PlanGraph> run_planning(const Command& command, OptionParser& opts,
                                          int& exit_code) {
  (void)kTaskLoader;
  planner::PlanOptions options;
  std::string ambiguity = opts.value("--ambiguity").value_or("ask");
  options.problem = opts.value("--problem").value_or("");
  options.models_dir = opts.value("--models").value_or("");
  if (!options.models_dir.empty() && !std::filesystem::is_directory(options.models_dir)) {
    exit_code = kExitUsage;
    usage_error(command, "--models " + options.models_dir + " is not a directory");
    return std::nullopt;
  }
  std::optional<std::string> depth = opts.value("--max-depth");
  std::string steps = opts.value("--max-steps").value_or("10000000");
  std::string plans = opts.value("--plans").value_or("1");
  std::optional<std::string> time_limit = opts.value("--time-limit");
  const bool quiet = opts.flag("--quiet");
  auto files = opts.positional();
  exit_code = kExitUsage;
  if (!opts.error().empty()) return usage_error(command, opts.error()), std::nullopt;
  if (std::string bad; !parse_time_limit(time_limit, options.time_limit, bad))
    return usage_error(command, bad), std::nullopt;
  if (files.empty() || files.size() > 2) {
    return usage_error(command, "give PROBLEM.task, or DOMAIN.task and PROBLEM.task"), std::nullopt;
  }
  auto policy = planner::parse_ambiguity(ambiguity);
  if (!policy) return usage_error(command, "--ambiguity must be ask, best or fail"), std::nullopt;
  options.ambiguity = *policy;
  long long d = 0, s = 0, n = 0;
  if ((depth && !parse_positive_whole(*depth, d)) || !parse_positive_whole(steps, s) ||
      !parse_positive_whole(plans, n)) {
    return usage_error(command, "--max-depth, --max-steps and --plans take positive whole numbers"),
           std::nullopt;
  }
  options.plans = static_cast<int>(std::min<long long>(n, 1'000'000));
  options.max_depth = static_cast<int>(std::min<long long>(d, 100'000'000));  // 0: by size
  options.max_steps = s;
  // A long search shows how far it has got on a terminal (erased when it ends).
  planner::ProgressLine line(std::cerr, planner::show_progress(isatty(STDERR_FILENO), quiet));
  options.progress = [&](const planner::SearchProgress& p) { line(p); };
  auto result = planner::compile_files(files, options);
  result.front.diagnostics.sort();
  render_text(result.front.program->sources, result.front.diagnostics, std::cerr,
              TextStyle{isatty(STDERR_FILENO) != 0});
  if (result.front.io_error) return std::nullopt;
  exit_code = kExitErrors;
  if (!result.graph) return std::nullopt;
  exit_code = kExitOk;
  return std::move(result.graph);
}

}  // namespace coplan::cli

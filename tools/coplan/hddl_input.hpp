// HDDL input for the commands: `coplan import-hddl`, `coplan plan DOMAIN.hddl PROBLEM.hddl` and
// `coplan verify` read and translate the two files here, and print their diagnostics the way
// every other command does.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "compiler/hddl/translate.hpp"
#include "compiler/ir/plan_graph.hpp"
#include "runtime/planner/planner.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

// True when the files given are HDDL (one of them ends in .hddl).
bool is_hddl_input(const std::vector<std::string>& files);

// Reads and translates DOMAIN.hddl and PROBLEM.hddl; prints the diagnostics to stderr. Nullopt
// with `exit_code` set (1 errors in the input, 2 unreadable files) when there is no translation.
std::optional<hddl::ImportResult> import_hddl(const std::string& domain, const std::string& problem,
                                              int& exit_code);

// The name the translated text is known by in diagnostics: PROBLEM.hddl.task.
std::string translated_name(const std::string& problem_path);

// `coplan plan` on HDDL input: the planning options as `coplan plan` reads them, the import,
// the planner on the translated text. Nullopt with `exit_code` set.
struct HddlPlan {
  hddl::ImportResult input;
  ir::PlanGraph graph;
};
std::optional<HddlPlan> run_hddl_planning(const Command& command, OptionParser& opts,
                                          int& exit_code);

}  // namespace coplan::cli

// The IPC 2020 hierarchical plan format: `==>`, the primitive actions numbered in their order,
// `root` with the ids of the initial network's tasks, one line per decomposed task
// (`ID TASK ARGS -> METHOD SUBTASK-IDS`) and `<==`. Written from a plan graph of a translated
// HDDL problem, in the HDDL names.
#pragma once

#include <string>

#include "compiler/hddl/ast.hpp"
#include "compiler/hddl/translate.hpp"
#include "compiler/ir/plan_graph.hpp"

namespace coplan::hddl {

// The plan in the IPC format; empty with `error` set when the graph is not the plan of this
// translation (a task without a method, a name the translation did not make).
std::string write_ipc_plan(const ir::PlanGraph& graph, const Translation& translation,
                           const Domain& domain, const Problem& problem, std::string& error);

}  // namespace coplan::hddl

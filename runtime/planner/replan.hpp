// Re-planning at run time (docs/runtime.md): one ground task decomposed again from the live
// world state, with the operator instances or variants that failed excluded and the outcomes
// the person gave at ask points fixed, so that the search finds another way to do the task.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/planner/domain.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/search.hpp"

namespace coplan::planner {

struct ReplanQuery {
  // The live world state; predicates not listed are false, state variables without a value.
  // Values "false" and "none" mean the same.
  std::vector<ir::FactValue> state;
  std::string task;  // ground task call, e.g. "bring(RL)"
  SearchHooks hooks;
};

// Plans `query.task` in `domain` from `query.state` (the domain's initial state and root are
// swapped for the time of the call). The fragment's node paths start at the
// task ("bring(RL)", "bring_by_arm"). Failures are reported into `sink` (E0601..E0605); a task,
// fact or value that the domain does not know is reported as E0605 without a source range.
std::optional<ir::PlanGraph> replan(Domain& domain, const ReplanQuery& query,
                                    const PlanOptions& options, DiagnosticSink& sink);

// Front end and lowering of task files (a problem file, or a domain and a problem) into the
// domain that replan() works on; nullptr after an error (diagnostics in `front`).
struct LoweredFiles {
  FrontEndResult front;
  std::unique_ptr<Domain> domain;
};
LoweredFiles lower_files(const std::vector<std::string>& paths, const PlanOptions& options = {});

}  // namespace coplan::planner

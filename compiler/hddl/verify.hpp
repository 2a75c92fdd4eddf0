// An independent check of a hierarchical plan in the IPC 2020 format against an HDDL domain and
// problem. It shares nothing with the planner or the translation: it reads the plan, simulates
// the state over the HDDL syntax tree and checks that every action is applicable in order,
// every decomposition is an instance of a method of its task with its subtasks in the method's
// order, the actions are the leaves of the decomposition in their order, the root is the initial
// task network, and the goal holds at the end. Rules in docs/hddl.md, "Verifying plans".
#pragma once

#include "compiler/diagnostics/diagnostic.hpp"
#include "compiler/hddl/ast.hpp"

namespace coplan::hddl {

struct VerifyResult {
  bool valid = false;
  int actions = 0;  // primitive actions in the plan
  int tasks = 0;    // decomposed tasks
};

// Checks the plan in file `plan` of `sources`. A malformed plan is E0908, a plan that does not
// verify E0909, each at the plan line concerned; the first failure is reported.
VerifyResult verify_plan(const Domain& domain, const Problem& problem, const SourceManager& sources,
                         uint32_t plan, DiagnosticSink& sink);

}  // namespace coplan::hddl

// Compact text of a plan-graph action for test assertions: "op(arg1,arg2)".
#pragma once

#include <string>

#include "compiler/ir/plan_graph.hpp"

namespace coplan::testing_plan {

inline std::string action_text(const ir::PlanNode& n) {
  std::string s = n.op + "(";
  for (std::size_t i = 0; i < n.params.size(); ++i) {
    if (i) s += ",";
    s += n.params[i].second;
  }
  return s + ")";
}

}  // namespace coplan::testing_plan

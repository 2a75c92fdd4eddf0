// The planner refuses a plan the plan-file reader would refuse (E0608): each duration of the task
// file is in range, but the plan's work (duration × attempts over its actions) is not.
#include <gtest/gtest.h>

#include <string>

#include "compiler/ir/limits.hpp"
#include "runtime/planner/planner.hpp"

namespace coplan::planner {
namespace {

// `parts` parts soaked one after another by one arm, each for the longest duration with the
// most attempts.
std::string soak_domain(int parts) {
  std::string objects, tasks;
  for (int i = 0; i < parts; ++i) {
    objects += (i ? ", p" : "p") + std::to_string(i);
    tasks += "    soak(arm, p" + std::to_string(i) + ");\n";
  }
  return "domain bath;\nkind Agent;\nkind Arm : Agent;\ntype Part;\nobject " + objects +
         " : Part;\nagent arm : Arm;\npredicate soaked(p: Part);\n"
         "operator soak(a: Arm, p: Part) by a {\n  effect {\n    soaked(p);\n  }\n"
         "  duration 10000000;\n  attempts 1000;\n}\n"
         "problem tub for bath {\n  tasks {\n" +
         tasks + "  }\n}\n";
}

TEST(PlannerNumbers, APlanOfTooMuchWorkIsE0608) {
  auto r = compile_texts({{"bath.task", soak_domain(101)}});
  EXPECT_FALSE(r.graph);
  ASSERT_EQ(r.front.diagnostics.diagnostics().size(), 1u);
  const Diagnostic& d = r.front.diagnostics.diagnostics()[0];
  EXPECT_EQ(d.code, "E0608");
  EXPECT_EQ(d.message,
            "the plan cannot be run: nodes: the plan's work (the sum of duration × attempts) is "
            "1010000000000 s, more than the largest, 1e12 s");
  EXPECT_GT(d.range.end, d.range.begin);  // the problem
}

TEST(PlannerNumbers, APlanAtTheBoundIsPlanned) {
  auto r = compile_texts({{"bath.task", soak_domain(100)}});
  ASSERT_TRUE(r.graph) << (r.front.diagnostics.diagnostics().empty()
                               ? std::string()
                               : r.front.diagnostics.diagnostics()[0].message);
  EXPECT_EQ(r.graph->makespan, 100 * ir::kMaxDurationSeconds);
  EXPECT_EQ(r.graph->parallelism, 1);
}

}  // namespace
}  // namespace coplan::planner

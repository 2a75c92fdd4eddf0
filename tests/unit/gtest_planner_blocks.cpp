// The blocks world (domains/blocks, Gupta–Nau near-optimal stacking): the Sussman anomaly, and
// random towers whose plans are replayed fact by fact from the initial state to the goal.
#include <gtest/gtest.h>

#include <map>

#include "bench/task_generator.hpp"
#include "runtime/planner/planner.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::planner {
namespace {

using testing_plan::action_text;

const std::string kBlocks = std::string(COPLAN_SOURCE_DIR) + "/domains/blocks/";

// Replays the plan in node order on the ground facts: every precondition the planner recorded
// must hold when its action runs. Returns the final state (fact -> value).
std::map<std::string, std::string> replay(const ir::PlanGraph& g) {
  std::map<std::string, std::string> state;
  for (const auto& f : g.initial_state) state[f.fact] = f.value;
  for (const auto& n : g.nodes) {
    for (const auto& p : n.pre) {
      auto it = state.find(p.fact);
      const std::string now =
          it != state.end() ? it->second : (p.value == "false" ? "false" : "none");
      EXPECT_EQ(now, p.value) << action_text(n) << " needs " << p.fact;
    }
    for (const auto& e : n.effects) state[e.fact] = e.value;
  }
  return state;
}

TEST(PlannerBlocks, SussmanAnomalyInThreeMoves) {
  auto r = compile_files({kBlocks + "sussman.task"});
  for (const auto& d : r.front.diagnostics.diagnostics()) ADD_FAILURE() << d.message;
  ASSERT_TRUE(r.graph);
  ASSERT_EQ(r.graph->nodes.size(), 3u);
  EXPECT_EQ(action_text(r.graph->nodes[0]), "move(hand,c,table)");
  EXPECT_EQ(action_text(r.graph->nodes[1]), "move(hand,b,c)");
  EXPECT_EQ(action_text(r.graph->nodes[2]), "move(hand,a,b)");
  auto state = replay(*r.graph);
  EXPECT_EQ(state["pos(a)"], "b");
  EXPECT_EQ(state["pos(b)"], "c");
}

TEST(PlannerBlocks, RandomTowersReachTheGoalInAtMostTwoMovesPerBlock) {
  for (int n : {5, 19, 60}) {
    SCOPED_TRACE(std::to_string(n) + " blocks");
    std::string text = bench::generate_blocks_problem(n, kBlocks + "blocks.task");
    auto r = compile_texts({{"random_blocks.task", text}});
    for (const auto& d : r.front.diagnostics.diagnostics()) ADD_FAILURE() << d.message;
    ASSERT_TRUE(r.graph);
    EXPECT_LE(r.graph->nodes.size(), static_cast<std::size_t>(2 * n));
    auto state = replay(*r.graph);
    for (const auto& f : r.graph->initial_state) {
      if (f.fact.rfind("goal(", 0) != 0) continue;
      const std::string block = f.fact.substr(5, f.fact.size() - 6);
      EXPECT_EQ(state["pos(" + block + ")"], f.value) << block;
    }
  }
}

}  // namespace
}  // namespace coplan::planner

// Re-planning one task from a live state (runtime/planner/replan.hpp): exclusions of failed
// operator instances and variants, outcomes fixed by answers, another arm when the first is
// busy, and clear errors for tasks and facts the domain does not know.
#include <gtest/gtest.h>

#include <algorithm>

#include "runtime/planner/replan.hpp"

namespace coplan::planner {
namespace {

const std::string kReplanStool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/test2_case2.task";

class PlannerReplan : public ::testing::Test {
 protected:
  void SetUp() override {
    files_ = lower_files({kReplanStool});
    ASSERT_TRUE(files_.domain);
    auto compiled = compile_files({kReplanStool});
    ASSERT_TRUE(compiled.graph);
    initial_ = compiled.graph->initial_state;
  }
  // The initial state with `fact` set to `value` (added when absent).
  std::vector<ir::FactValue> with(std::vector<ir::FactValue> state, const std::string& fact,
                                  const std::string& value) {
    auto it = std::find_if(state.begin(), state.end(),
                           [&](const ir::FactValue& f) { return f.fact == fact; });
    if (it == state.end()) {
      state.push_back({fact, value});
    } else {
      it->value = value;
    }
    return state;
  }
  std::optional<ir::PlanGraph> run(ReplanQuery q) {
    sink_.clear();
    return replan(*files_.domain, q, {}, sink_);
  }
  static std::vector<std::string> labels(const ir::PlanGraph& g) {
    std::vector<std::string> out;
    for (const auto& n : g.nodes) {
      std::string s = n.op + "(";
      for (std::size_t i = 0; i < n.params.size(); ++i) {
        s += (i ? ", " : "") + n.params[i].second;
      }
      out.push_back(s + ")");
    }
    return out;
  }
  LoweredFiles files_;
  std::vector<ir::FactValue> initial_;
  DiagnosticSink sink_;
};

TEST_F(PlannerReplan, PlansTheTaskFromTheGivenState) {
  auto g = run({initial_, "bring(RL)", {}});
  ASSERT_TRUE(g);
  EXPECT_EQ(labels(*g),
            (std::vector<std::string>{"get(left_arm, RL)", "pass(left_arm, human, RL)"}));
  ASSERT_TRUE(g->nodes[0].variant);
  EXPECT_EQ(g->nodes[0].variant->value, "GrabRight");  // the robot model's favourite
  EXPECT_EQ(ir::path_of(*g, g->nodes[0].parent).front(), "bring(RL)");
  EXPECT_EQ(g->edges.size(), 1u);
}

TEST_F(PlannerReplan, AnExcludedVariantGivesTheNextBestOne) {
  ReplanQuery q{initial_, "bring(RL)", {}};
  q.hooks.exclude.push_back({"get(left_arm, RL)", "GrabRight"});
  auto g = run(q);
  ASSERT_TRUE(g);
  EXPECT_EQ(labels(*g)[0], "get(left_arm, RL)");
  // The RL, Got row of the shipped data: GrabRight 31, GrabCenter 12, GrabLeft 4.
  EXPECT_EQ(g->nodes[0].variant->value, "GrabCenter");
  q.hooks.exclude.push_back({"get(left_arm, RL)", "GrabCenter"});
  g = run(q);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->nodes[0].variant->value, "GrabLeft");
}

TEST_F(PlannerReplan, AnExcludedInstanceLeavesNoWayWhenOnlyThatArmReaches) {
  ReplanQuery q{initial_, "bring(RL)", {}};
  q.hooks.exclude.push_back({"get(left_arm, RL)", ""});
  EXPECT_FALSE(run(q));
  ASSERT_FALSE(sink_.diagnostics().empty());
  EXPECT_EQ(sink_.diagnostics().front().code, "E0601");
}

TEST_F(PlannerReplan, TheOtherArmWhenTheFirstIsBusy) {
  auto state = with(initial_, "position(RL)", "workspace");
  state = with(state, "hand_empty(left_arm)", "false");
  ReplanQuery q{state, "bring(RL)", {}};
  q.hooks.outcomes["bring(RL)"] = "Support";  // the model would let the person take it
  auto g = run(q);
  ASSERT_TRUE(g);
  EXPECT_EQ(labels(*g),
            (std::vector<std::string>{"get(right_arm, RL)", "pass(right_arm, human, RL)"}));
}

TEST_F(PlannerReplan, AnAnswerFixesTheOutcome) {
  auto state = with(initial_, "position(RL)", "workspace");
  auto g = run({state, "bring(RL)", {}});
  ASSERT_TRUE(g);
  EXPECT_EQ(labels(*g), (std::vector<std::string>{"take(human, RL)"}));
  ReplanQuery q{state, "bring(RL)", {}};
  q.hooks.outcomes["bring(RL)"] = "Support";
  g = run(q);
  ASSERT_TRUE(g);
  EXPECT_EQ(labels(*g)[0], "get(left_arm, RL)");
  EXPECT_TRUE(g->ask_points.empty());
}

TEST_F(PlannerReplan, UnknownTaskAndFactAreReported) {
  EXPECT_FALSE(run({initial_, "fly(RL)", {}}));
  ASSERT_FALSE(sink_.diagnostics().empty());
  EXPECT_NE(sink_.diagnostics().front().message.find("unknown task 'fly(RL)'"), std::string::npos);
  EXPECT_FALSE(run({with(initial_, "glued(RL)", "true"), "bring(RL)", {}}));
  EXPECT_NE(sink_.diagnostics().front().message.find("unknown fact 'glued(RL)'"),
            std::string::npos);
}

TEST_F(PlannerReplan, TheDomainIsLeftAsItWas) {
  std::size_t init = files_.domain->init.size();
  ASSERT_TRUE(run({with(initial_, "position(RL)", "workspace"), "bring(RL)", {}}));
  EXPECT_EQ(files_.domain->init.size(), init);
  EXPECT_EQ(files_.domain->root.kind, Step::Kind::Sequence);
}

}  // namespace
}  // namespace coplan::planner

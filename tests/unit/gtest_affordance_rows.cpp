// Every row of the paper's two affordance networks decides something in the stool plans: the
// human model's Mounted rows whether the frame is held while the person mounts the parts, the
// robot model's HandedOver rows the way an arm hands a part to the other.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "runtime/planner/planner.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::planner::affordance_rows {
namespace {

using testing_plan::action_text;

namespace fs = std::filesystem;
const std::string kStool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A problem where the frame lies in the person's workspace and the other parts on the table.
const char* kFrameInWorkspace = R"(import "stool.task";

problem frame_in_workspace for stool {
  init {
    position(CF) = workspace;
    position(LL) = table;
    position(RL) = table;
    position(TO) = table;
    loose(CF);
    loose(LL);
    loose(RL);
    loose(TO);
  }
  tasks {
    assemble_stool(CF, LL, RL, TO);
  }
}
)";

// A copy of the stool domain with the table rows that start with each `first` ("CF, HandedOver")
// given the counts `second` ("1, 1, 1, 12, 4, 1, 1"), and a problem: a file of domains/stool
// or the text of one.
std::string copy_with(const std::vector<std::pair<std::string, std::string>>& edits,
                      const std::string& problem_file, const std::string& problem_text = {}) {
  static int n = 0;
  fs::path dir = fs::temp_directory_path() /
                 ("coplan_rows_" + std::to_string(::getpid()) + "_" + std::to_string(++n));
  fs::create_directories(dir);
  std::string domain = read(kStool + "stool.task");
  for (const auto& [row, counts] : edits) {
    auto at = domain.find("\n  " + row + ":");
    EXPECT_NE(at, std::string::npos) << row;
    if (at == std::string::npos) continue;
    at += 3 + row.size() + 1;
    domain.replace(at, domain.find(';', at) - at, " " + counts);
  }
  std::ofstream(dir / "stool.task") << domain;
  std::ofstream(dir / problem_file)
      << (problem_text.empty() ? read(kStool + problem_file) : problem_text);
  return (dir / problem_file).string();
}

ir::PlanGraph plan_of(const std::string& path) {
  auto r = compile_files({path}, {});
  for (const auto& d : r.front.diagnostics.diagnostics())
    ADD_FAILURE() << d.code << " " << d.message;
  EXPECT_TRUE(r.graph.has_value());
  fs::remove_all(fs::path(path).parent_path());
  return r.graph ? *r.graph : ir::PlanGraph{};
}

std::vector<std::string> actions(const ir::PlanGraph& g) {
  std::vector<std::string> out;
  for (const auto& n : g.nodes) out.push_back(action_text(n));
  return out;
}

bool has(const ir::PlanGraph& g, const std::string& prefix) {
  auto a = actions(g);
  return std::any_of(a.begin(), a.end(),
                     [&](const std::string& s) { return s.rfind(prefix, 0) == 0; });
}

const ir::PlanNode* node(const ir::PlanGraph& g, const std::string& action) {
  for (const auto& n : g.nodes) {
    if (action_text(n) == action) return &n;
  }
  ADD_FAILURE() << "no action " << action;
  return nullptr;
}

TEST(AffordanceRows, TheMountedRowHoldsAFrameInTheWorkspace) {
  // Support for CF, workspace, Mounted: the frame is held while the legs are mounted, although
  // the person would get it themselves (Act for CF, workspace, Got).
  auto g = plan_of(copy_with({{"CF, workspace, Mounted", "6, 35"}, {"CF, workspace, Got", "49, 2"}},
                             "frame.task", kFrameInWorkspace));
  EXPECT_TRUE(has(g, "hold(")) << testing::PrintToString(actions(g));
  EXPECT_FALSE(has(g, "take(human,CF)"));
  EXPECT_TRUE(has(g, "release("));
}

TEST(AffordanceRows, AnActMountedRowLeavesTheFrameToThePerson) {
  auto g =
      plan_of(copy_with({{"CF, workspace, Mounted", "35, 6"}}, "frame.task", kFrameInWorkspace));
  EXPECT_FALSE(has(g, "hold(")) << testing::PrintToString(actions(g));
  EXPECT_FALSE(has(g, "release("));
  // The Got row decides how the frame reaches the person: they take it themselves.
  EXPECT_TRUE(has(g, "take(human,CF)"));
  EXPECT_TRUE(has(g, "orient(human,CF)"));
}

TEST(AffordanceRows, TheMountedRowDecidesTheHoldInTestOneCaseOne) {
  auto held = plan_of(copy_with({{"CF, table, Mounted", "7, 44"}}, "test1_case1.task"));
  EXPECT_TRUE(has(held, "hold(right_arm,CF)"));
  // The frame on the table, but this person does not want it held: the arm passes it to them
  // (Support for CF, table, Got) and nothing holds it.
  auto g = plan_of(copy_with({{"CF, table, Mounted", "44, 7"}}, "test1_case1.task"));
  EXPECT_FALSE(has(g, "hold(")) << testing::PrintToString(actions(g));
  EXPECT_TRUE(has(g, "pass(left_arm,human,CF)"));
}

TEST(AffordanceRows, TheHandedOverRowsChooseTheHandOverVariant) {
  auto base = plan_of(copy_with({{"CF, HandedOver", "1, 1, 1, 12, 4, 1, 1"}}, "test1_case1.task"));
  const ir::PlanNode* h = node(base, "hand_over(left_arm,right_arm,CF)");
  ASSERT_NE(h, nullptr);
  ASSERT_TRUE(h->variant.has_value());
  EXPECT_EQ(h->variant->network, "Robot");
  EXPECT_EQ(h->variant->value, "PassLeft");
  EXPECT_NEAR(h->variant->posterior.at("PassLeft"), 12.0 / 21.0, 1e-9);  // 12 of the row's 21
  auto flipped =
      plan_of(copy_with({{"CF, HandedOver", "1, 1, 1, 4, 12, 1, 1"}}, "test1_case1.task"));
  const ir::PlanNode* f = node(flipped, "hand_over(left_arm,right_arm,CF)");
  ASSERT_NE(f, nullptr);
  ASSERT_TRUE(f->variant.has_value());
  EXPECT_EQ(f->variant->value, "PassRight");
  // Only that variant changes.
  ASSERT_EQ(actions(base), actions(flipped));
  for (std::size_t i = 0; i < base.nodes.size(); ++i) {
    if (&base.nodes[i] == h || !base.nodes[i].variant) continue;
    EXPECT_EQ(base.nodes[i].variant->value, flipped.nodes[i].variant->value);
  }
}

}  // namespace
}  // namespace coplan::planner::affordance_rows

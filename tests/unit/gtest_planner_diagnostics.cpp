// Planning diagnostics that depend on the state a plan reaches (E0605) or on which problem is
// asked for (E0606); the other planning codes are covered by the search and golden tests.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "compiler/diagnostics/codes.hpp"
#include "runtime/planner/planner.hpp"

namespace planner_diagnostics_test {

const char* kDomain = R"task(domain tiny;
import "std/baxter";
import "std/human";
object CF : Part;
task bring(p: Part)
  choose Human.Action given ObjectId = p, ObjectPosition = position(p), Effect = Got;
method bring_self for bring(p) case Act {
  vars h: Person;
  do {
    take(h, p);
  }
}
method bring_by_arm for bring(p) case Support {
  vars a: Arm, h: Person;
  do {
    get(a, p);
    pass(a, h, p);
  }
}
cpt Human.ObjectId probabilities { 1; }
cpt Human.ObjectPosition probabilities { 0.5, 0.5; }
cpt Human.Effect probabilities { 0.5, 0.5; }
cpt Human.Action counts {
  CF, workspace, Got: 9, 1;
  CF, workspace, Mounted: 9, 1;
  CF, table, Got: 1, 9;
  CF, table, Mounted: 1, 9;
}
cpt Robot.ObjectId probabilities { 1; }
cpt Robot.Effect probabilities { 0.25, 0.25, 0.25, 0.25; }
cpt Robot.Action counts {
  CF, Got: 1, 1, 1, 1, 1, 1, 1;
  CF, Passed: 1, 1, 1, 1, 1, 1, 1;
  CF, HandedOver: 1, 1, 1, 1, 1, 1, 1;
  CF, Held: 1, 1, 1, 1, 1, 1, 1;
}
)task";

std::string problem(const std::string& name, const std::string& init) {
  return "import \"tiny.task\";\nproblem " + name + " for tiny {\n  init {\n" + init +
         "  }\n  tasks {\n    bring(CF);\n  }\n}\n";
}

// Writes the files into a fresh folder (imports are resolved on disk) and compiles them.
coplan::planner::CompileResult compile(
    const std::vector<std::pair<std::string, std::string>>& files,
    const coplan::planner::PlanOptions& options = {}) {
  namespace fs = std::filesystem;
  static int counter = 0;
  fs::path dir =
      fs::temp_directory_path() / ("coplan-planner-diagnostics-" + std::to_string(::getpid()) +
                                   "-" + std::to_string(counter++));
  fs::create_directories(dir);
  std::vector<std::string> paths;
  for (const auto& [name, text] : files) {
    std::ofstream(dir / name) << text;
    if (name != "tiny.task") paths.push_back((dir / name).string());
  }
  if (paths.empty()) paths.push_back((dir / "tiny.task").string());
  auto result = coplan::planner::compile_files(paths, options);
  fs::remove_all(dir);
  return result;
}

std::vector<std::string> codes(const coplan::planner::CompileResult& r) {
  std::vector<std::string> out;
  for (const auto& d : r.front.diagnostics.diagnostics()) out.push_back(d.code);
  return out;
}

TEST(PlannerDiagnostics, PlansWhenTheEvidenceHasAValue) {
  auto r = compile({{"tiny.task", kDomain},
                    {"p.task", problem("p", "    loose(CF);\n    position(CF) = table;\n")}});
  ASSERT_TRUE(r.graph) << ::testing::PrintToString(codes(r));
  EXPECT_TRUE(codes(r).empty());
}

TEST(PlannerDiagnostics, EvidenceWithoutAValueIsE0605) {
  auto r = compile({{"tiny.task", kDomain}, {"p.task", problem("p", "    loose(CF);\n")}});
  EXPECT_FALSE(r.graph);
  auto c = codes(r);
  EXPECT_NE(std::find(c.begin(), c.end(), "E0605"), c.end()) << ::testing::PrintToString(c);
}

TEST(PlannerDiagnostics, NoProblemIsE0606) {
  auto r = compile({{"tiny.task", kDomain}});
  EXPECT_FALSE(r.graph);
  EXPECT_EQ(codes(r), std::vector<std::string>{"E0606"});
}

TEST(PlannerDiagnostics, TwoProblemsWithoutAChoiceIsE0606) {
  std::string init = "    loose(CF);\n    position(CF) = table;\n";
  auto r = compile(
      {{"tiny.task", kDomain}, {"a.task", problem("a", init)}, {"b.task", problem("b", init)}});
  EXPECT_FALSE(r.graph);
  EXPECT_EQ(codes(r), std::vector<std::string>{"E0606"});
  coplan::planner::PlanOptions pick;
  pick.problem = "b";
  auto chosen = compile(
      {{"tiny.task", kDomain}, {"a.task", problem("a", init)}, {"b.task", problem("b", init)}},
      pick);
  EXPECT_TRUE(chosen.graph);
}

TEST(PlannerDiagnostics, PlanningCodesAreMarked) {
  EXPECT_TRUE(coplan::is_planning_code("E0601"));
  EXPECT_TRUE(coplan::is_planning_code("E0606"));
  EXPECT_FALSE(coplan::is_planning_code("E0501"));
}

}  // namespace planner_diagnostics_test

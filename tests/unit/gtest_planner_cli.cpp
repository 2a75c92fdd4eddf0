// `coplan compile`, `coplan plan` and `coplan graph` end to end: the paper's stool case, the
// readable table, JSON and Graphviz outputs, and clear failures with their exit codes.
#include <nlohmann/json.hpp>

#include "tests/support/cli_fixture.hpp"

namespace coplan::testing_cli {
namespace {

const std::string kGolden = std::string(COPLAN_SOURCE_DIR) + "/tests/golden/compile/";

using PlannerCli = CliTest;

TEST_F(PlannerCli, CompileWritesAValidPlanGraph) {
  fs::path out = dir_ / "plan.json";
  Result r = coplan("compile " + kStool + "test1_case1.task -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  auto j = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(j["format"], "coplan-plan-graph");
  EXPECT_EQ(j["problem"], "test1_case1");
  EXPECT_EQ(j["nodes"].size(), 14u);
  // No temporary file is left beside the output (out, err and stdin are the fixture's).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    files += name != "out" && name != "err" && name != "stdin";
  }
  EXPECT_EQ(files, 1);
}

TEST_F(PlannerCli, CompileToStdoutEqualsPlanJson) {
  Result compiled = coplan("compile " + kStool + "stool.task " + kStool + "test1_case2.task");
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  Result planned = coplan("plan " + kStool + "test1_case2.task --format json");
  ASSERT_EQ(planned.status, 0) << planned.err;
  EXPECT_EQ(compiled.out, planned.out);
  EXPECT_EQ(nlohmann::json::parse(planned.out)["problem"], "test1_case2");
}

TEST_F(PlannerCli, PlanTableNamesAgentsActionsVariantsAndDependencies) {
  Result r = coplan("plan " + kStool + "test1_case1.task");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("step  agent", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("depends on"), std::string::npos);
  EXPECT_NE(r.out.find("hold(right_arm, CF)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("HoldSide"), std::string::npos);
  EXPECT_NE(r.out.find("mount(human, LL, CF)"), std::string::npos);
  EXPECT_NE(r.out.find("makespan "), std::string::npos);
}

TEST_F(PlannerCli, GraphDrawsOneSwimLanePerAgent) {
  fs::path plan = dir_ / "plan.json";
  ASSERT_EQ(coplan("compile " + kStool + "test1_case1.task -o " + plan.string()).status, 0);
  Result r = coplan("graph " + plan.string() + " --format dot");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("digraph plan {", 0), 0u);
  EXPECT_NE(r.out.find("label=\"left_arm (Arm)\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("label=\"right_arm (Arm)\""), std::string::npos);
  EXPECT_NE(r.out.find("label=\"human (Person)\""), std::string::npos);
  EXPECT_NE(r.out.find("n0 -> n1"), std::string::npos);
}

TEST_F(PlannerCli, NoDecompositionIsADiagnosticAndNoOutputFile) {
  fs::path out = dir_ / "plan.json";
  Result r = coplan("compile " + kGolden + "depot_no_method.task -o " + out.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("depot_no_method.task:9:5: error[E0601]: no way to do task deliver(b1)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("note: method 'by_any'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(PlannerCli, FailedCompileKeepsThePreviousPlan) {
  fs::path out = file("plan.json", "previous\n");
  EXPECT_EQ(coplan("compile " + kGolden + "depot_no_method.task -o " + out.string()).status, 1);
  EXPECT_EQ(slurp(out), "previous\n");
}

TEST_F(PlannerCli, UsageAndInputErrorsExitTwo) {
  Result missing = coplan("compile " + (dir_ / "missing.task").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("cannot read"), std::string::npos) << missing.err;

  Result policy = coplan("plan " + kStool + "test1_case1.task --ambiguity maybe");
  EXPECT_EQ(policy.status, 2);
  EXPECT_NE(policy.err.find("--ambiguity must be ask, best or fail"), std::string::npos);

  Result unwritable =
      coplan("compile " + kStool + "test1_case1.task -o " + (dir_ / "no/such/dir/p.json").string());
  EXPECT_EQ(unwritable.status, 2);
  EXPECT_NE(unwritable.err.find("cannot write"), std::string::npos) << unwritable.err;

  Result format = coplan("plan " + kStool + "test1_case1.task --format yaml");
  EXPECT_EQ(format.status, 2);
}

// The paper's cell, where both arms reach the parts' table.
std::string paper_cell_problem() {
  std::string text = slurp(kStool + "test1_case1.task");
  text.replace(text.find("import \"stool.task\";"), 20, "import \"" + kStool + "stool.task\";");
  text.insert(text.find("    loose(TO);\n"), "    reaches(right_arm, table);\n");
  return text;
}

TEST_F(PlannerCli, PlansNComparesPlansInPlanAndRun) {
  fs::path problem = file("cell.task", paper_cell_problem());
  Result first = coplan("plan " + problem.string());
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_NE(first.out.find("hold(left_arm, CF)"), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("get(right_arm, LL)"), std::string::npos) << first.out;
  Result best = coplan("plan " + problem.string() + " --plans 100");
  ASSERT_EQ(best.status, 0) << best.err;
  EXPECT_NE(best.out.find("makespan"), std::string::npos) << best.out;
  EXPECT_EQ(coplan("plan " + problem.string() + " --plans 0").status, 2);
  // Executed in the simulator's version of that cell.
  fs::path scene = file("scene.json", R"json({"sim": {"scene": "stool_paper"}})json");
  Result run = coplan("run " + problem.string() + " --backend sim --quiet --plans 100 --faults " +
                      scene.string());
  EXPECT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("status: completed"), std::string::npos) << run.out;
  EXPECT_EQ(coplan("run " + problem.string() + " --backend sim --plans x").status, 2);
}

TEST_F(PlannerCli, GraphRejectsACorruptPlanWithItsLocation) {
  fs::path plan = dir_ / "plan.json";
  ASSERT_EQ(coplan("compile " + kStool + "test1_case1.task -o " + plan.string()).status, 0);
  auto j = nlohmann::json::parse(slurp(plan));
  j["nodes"][3]["duration"] = "long";
  spit(plan, j.dump());
  Result r = coplan("graph " + plan.string() + " --format dot");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("nodes[3].duration"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");

  Result truncated = coplan("graph " + file("cut.json", slurp(plan).substr(0, 40)).string());
  EXPECT_NE(truncated.status, 0);
  EXPECT_NE(truncated.err.find("cut.json"), std::string::npos) << truncated.err;
}

}  // namespace
}  // namespace coplan::testing_cli

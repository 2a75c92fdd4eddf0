// The paper's four cases (Sec. IV-E) planned from domains/stool and executed by the executor on
// the simulator under the virtual clock.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/sim/backend.hpp"

namespace coplan::sim {
namespace {

const std::string kSource = COPLAN_SOURCE_DIR;

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

exec::Plan plan_of(const std::string& problem) {
  auto r = planner::compile_files({kSource + "/domains/stool/" + problem});
  EXPECT_TRUE(r.graph);
  std::string error;
  auto plan = exec::parse_plan(r.graph ? ir::write_plan_graph(*r.graph) : "{}", error);
  EXPECT_TRUE(plan) << error;
  return plan ? *plan : exec::Plan{};
}

struct Episode {
  exec::RunResult result;
  std::string trace;
};

Episode run_case(const std::string& problem, const std::string& faults_file = "") {
  std::string faults =
      faults_file.empty() ? "" : file_text(kSource + "/tests/scenario/" + faults_file);
  std::string error;
  auto backend = make_sim_backend(faults, 1, error);
  EXPECT_TRUE(backend) << error;
  exec::Plan plan = plan_of(problem);
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  EXPECT_EQ(backend->open(loop, plan), "");
  exec::Trace trace;
  exec::Executor executor(plan, *backend, loop, trace, exec::ExecutorOptions{});
  Episode e{executor.run(), trace.text()};
  backend->close();
  return e;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(SimScenario, Test1CaseOneRobotBringsEverythingAndHoldsTheFrame) {
  Episode e = run_case("test1_case1.task");
  EXPECT_EQ(e.result.status, exec::RunStatus::completed) << e.result.report;
  EXPECT_EQ(count(e.trace, "\"operator_succeeded\""), 14);
  EXPECT_EQ(count(e.trace, "\"label\":\"hold(right_arm, CF)\""), 2);  // started, succeeded
  EXPECT_EQ(count(e.trace, "\"event\":\"operator_failed\""), 0);
  EXPECT_GT(e.result.summary.makespan, 0);
}

TEST(SimScenario, Test1CaseTwoHumanTakesTheLegsHimself) {
  Episode e = run_case("test1_case2.task");
  EXPECT_EQ(e.result.status, exec::RunStatus::completed) << e.result.report;
  EXPECT_NE(e.trace.find("take(human, LL)"), std::string::npos);
  EXPECT_NE(e.trace.find("take(human, RL)"), std::string::npos);
  EXPECT_EQ(e.trace.find("get(left_arm, LL)"), std::string::npos);
}

TEST(SimScenario, Test2CaseOneBrokenFrameIsTakenAgain) {
  Episode e = run_case("test2_case1.task", "case2_broken_frame.json");
  EXPECT_EQ(e.result.status, exec::RunStatus::completed) << e.result.report << "\n" << e.trace;
  EXPECT_NE(e.trace.find("\"event\":\"error_button\",\"agent\":\"left_arm\""), std::string::npos)
      << e.trace;
  EXPECT_GE(count(e.trace, "\"operator_succeeded\",\"op\":0,"), 2) << e.trace;
}

TEST(SimScenario, Test2CaseTwoVacuumDropFailsAfterThreeAttempts) {
  Episode e = run_case("test2_case2.task", "case2_vacuum_drop.json");
  EXPECT_EQ(e.result.status, exec::RunStatus::failed) << e.trace;
  EXPECT_NE(e.result.report.find("get(left_arm, RL)"), std::string::npos) << e.result.report;
  EXPECT_EQ(count(e.trace, "\"event\":\"error_button\""), 3) << e.trace;
}

}  // namespace
}  // namespace coplan::sim

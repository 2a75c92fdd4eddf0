// The process backend against a small scripted robot (tests/data/executor/fake_robot.sh).
#include <gtest/gtest.h>

#include "runtime/backends/fault_script.hpp"
#include "runtime/backends/process.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"

namespace coplan::backends {
namespace {

exec::Plan small_plan() {
  exec::PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("get", {"left_arm"}, {"CF"}, 0.01, {}, {"holding(left_arm, CF)"});
  b.op("get", {"right_arm"}, {"LL"}, 0.01);
  b.op("hold", {"left_arm"}, {"CF"}, 0.01, {"holding(left_arm, CF)"});
  return b.build();
}

exec::RunResult run_with(const std::string& mode, std::string& trace_text) {
  exec::EventLoop loop(exec::ClockMode::real_time);
  exec::Plan plan = small_plan();
  ProcessBackend backend(std::string(COPLAN_SOURCE_DIR) + "/tests/data/executor/fake_robot.sh " +
                         mode);
  EXPECT_EQ(backend.open(loop, plan), "");
  exec::Trace trace;
  exec::ExecutorOptions options;
  options.min_timeout = 5'000'000;
  exec::Executor executor(plan, backend, loop, trace, options);
  exec::RunResult r = executor.run();
  backend.close();
  trace_text = trace.text();
  return r;
}

TEST(BackendProcess, RunsAPlan) {
  std::string trace;
  exec::RunResult r = run_with("ok", trace);
  EXPECT_EQ(r.status, exec::RunStatus::completed) << r.report;
  EXPECT_EQ(r.summary.operators_done, 3);
}

TEST(BackendProcess, DyingProcessFailsOperatorsWithBackendLost) {
  std::string trace;
  exec::RunResult r = run_with("crash", trace);
  EXPECT_EQ(r.status, exec::RunStatus::failed);
  EXPECT_NE(trace.find("\"backend_lost\""), std::string::npos) << trace;
  EXPECT_NE(trace.find("process backend: the process exited with status 3"), std::string::npos)
      << trace;
}

TEST(BackendProcess, MalformedMessageIsAClearFailure) {
  std::string trace;
  exec::RunResult r = run_with("garbage", trace);
  EXPECT_EQ(r.status, exec::RunStatus::failed);
  EXPECT_NE(trace.find("malformed"), std::string::npos) << trace;
  EXPECT_NE(trace.find("this is not json"), std::string::npos);
}

TEST(BackendProcess, UnknownOperatorFailsWithItsReason) {
  std::string trace;
  exec::RunResult r = run_with("unknown", trace);
  EXPECT_EQ(r.status, exec::RunStatus::failed);
  EXPECT_NE(r.report.find("unknown-operator"), std::string::npos) << r.report;
}

TEST(BackendFaultScript, ReportsWhereItIsWrong) {
  std::string error;
  EXPECT_FALSE(parse_fault_script(R"({"failures":[{"reason":"x"}]})", error));
  EXPECT_EQ(error, "failures[0]: missing 'operator'");
  EXPECT_FALSE(parse_fault_script(R"({"late_errors":[{"agent":"left_arm"}]})", error));
  EXPECT_EQ(error, "late_errors[0]: needs 'at' or 'on_start'");
  EXPECT_FALSE(parse_fault_script("{", error));
  EXPECT_TRUE(
      parse_fault_script(R"J({"durations":{"get":2},"answers":{"bring(LL)":"Act"}})J", error));
}

TEST(BackendFaultScript, StoolScriptsParse) {
  std::string error;
  for (const char* f : {"test2_case1.json", "test2_case2.json"}) {
    EXPECT_TRUE(
        load_fault_script(std::string(COPLAN_SOURCE_DIR) + "/domains/stool/faults/" + f, error))
        << error;
  }
}

}  // namespace
}  // namespace coplan::backends

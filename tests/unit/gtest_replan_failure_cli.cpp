// A re-planning that finds no other way says why: the live log's line and the trace's
// `replan_failed` event carry the planner's reason with its deepest failure, not only the task.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace replan_failure_cli_test {

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;

class ReplanFailure : public coplan::testing_cli::CliTest {};

TEST_F(ReplanFailure, TheLogAndTheTraceSayWhyThereIsNoOtherWay) {
  // Neither arm can reach the left leg: after the first arm is excluded and the second one
  // fails too, bring(LL) has no way left.
  std::string faults = file("f.json", R"J({"failures": [
      {"operator": "get(left_arm, LL)", "reason": "ik-failed"},
      {"operator": "get(right_arm, LL)", "reason": "ik-failed"}]})J")
                           .string();
  std::string trace = (dir_ / "t.jsonl").string();
  Result r = coplan("run " + kSource + "/domains/stool/test1_case1.task --on-exhausted replan" +
                    " --faults " + faults + " --trace " + trace);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("no other way to do get(left_arm, LL): bring(LL): no way to do task "
                       "bring(LL); the deepest failure"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("excluded after failing at run time"), std::string::npos) << r.out;
  std::istringstream in(slurp(trace));
  int failed = 0;
  for (std::string line; std::getline(in, line);) {
    json j = json::parse(line);
    if (j["event"] != "replan_failed") continue;
    ++failed;
    EXPECT_NE(j.value("why", "").find("no way to do task bring(LL)"), std::string::npos) << line;
  }
  EXPECT_EQ(failed, 1);
  EXPECT_EQ(coplan("replay " + trace).status, 0);
}

}  // namespace replan_failure_cli_test

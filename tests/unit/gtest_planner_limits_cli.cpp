// The planner's --time-limit on plan, compile, run and HDDL input (checked like the other time
// options, exit 2 when bad), and the progress line, which never reaches a pipe.
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace coplan::testing_cli {
namespace {

const std::string kRooms = std::string(COPLAN_SOURCE_DIR) + "/tests/data/hddl/rooms/";

using PlannerLimitsCli = CliTest;

// A search that only a limit stops: 100^4 bindings of a precondition that never holds.
std::string endless() {
  std::string s =
      "domain endless;\nimport \"std/agents\";\ntype Obj;\nkind Bot : Agent;\nagent bot : Bot;\n"
      "predicate rel(a: Obj, b: Obj, c: Obj, d: Obj);\npredicate did(x: Obj);\n"
      "operator act(r: Bot, x: Obj) by r {\n  effect {\n    did(x);\n  }\n}\n"
      "task go();\nmethod m for go() {\n  vars a: Obj, b: Obj, c: Obj, d: Obj;\n"
      "  pre rel(a, b, c, d);\n  do {\n    act(bot, a);\n  }\n}\n"
      "problem p for endless {\n";
  for (int i = 0; i < 100; ++i) s += "  object o" + std::to_string(i) + " : Obj;\n";
  return s + "  tasks {\n    go();\n  }\n}\n";
}

TEST_F(PlannerLimitsCli, BadTimeLimitsAreRefusedWithExit2) {
  const std::string task = kStool + "test1_case1.task";
  for (const std::string bad : {"0", "-1", "abc", "1e8", "inf", "nan", "5s", ""}) {
    for (const std::string cmd : {"plan " + task, "compile " + task + " -o -"}) {
      Result r = coplan(cmd + " --time-limit '" + bad + "'");
      EXPECT_EQ(r.status, 2) << cmd << " --time-limit '" << bad << "'\n" << r.err;
      EXPECT_NE(r.err.find("--time-limit takes seconds from 0.001 to 10000000"), std::string::npos)
          << r.err;
    }
  }
  Result run = coplan("run " + task + " --backend sim --time-limit 0");
  EXPECT_EQ(run.status, 2) << run.err;
  Result hddl = coplan("plan " + kRooms + "domain.hddl " + kRooms + "p01.hddl --time-limit -3");
  EXPECT_EQ(hddl.status, 2) << hddl.err;
  Result missing = coplan("plan " + task + " --time-limit");
  EXPECT_EQ(missing.status, 2) << missing.err;
}

TEST_F(PlannerLimitsCli, TimeLimitIsRefusedWhereNothingIsPlanned) {
  Result compiled =
      coplan("compile " + kStool + "test1_case1.task -o " + (dir_ / "p.json").string());
  ASSERT_EQ(compiled.status, 0) << compiled.err;
  Result r = coplan("run " + (dir_ / "p.json").string() + " --time-limit 5");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--time-limit bounds the planner's search"), std::string::npos) << r.err;
}

TEST_F(PlannerLimitsCli, GoodTimeLimitsPlanEverywhere) {
  const std::string task = kStool + "test1_case1.task";
  EXPECT_EQ(coplan("plan " + task + " --time-limit 30").status, 0);
  EXPECT_EQ(coplan("plan " + task + " --time-limit=0.5 --quiet").status, 0);
  EXPECT_EQ(coplan("compile " + task + " -o - --time-limit 30").status, 0);
  Result run = coplan("run " + task + " --backend sim --time-limit 30 --quiet");
  EXPECT_EQ(run.status, 0) << run.err;
  Result hddl = coplan("plan " + kRooms + "domain.hddl " + kRooms + "p01.hddl --time-limit 30");
  EXPECT_EQ(hddl.status, 0) << hddl.err;
}

TEST_F(PlannerLimitsCli, TimeLimitStopsASearchWithE0603AndNoProgressReachesAPipe) {
  // Longer than the progress line's delay of a second, with stderr a file.
  fs::path task = file("endless.task", endless());
  Result r = coplan("plan " + task.string() + " --time-limit 1.5 --max-steps 1000000000000");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("error[E0603]: search stopped at the time limit of 1.5 s, after "),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("searching:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  EXPECT_EQ(r.err.find("\x1b["), std::string::npos);
}

}  // namespace
}  // namespace coplan::testing_cli

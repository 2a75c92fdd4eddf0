// `coplan run` with fault scripts as checked input (errors at FILE:LINE:COL and exit code 2,
// entries that never fired named in the summary) and the inputs a run depended on: recorded with
// a digest in the trace header, and named by `coplan replay` when one changed since the run.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "runtime/executor/trace.hpp"
#include "tests/support/cli_fixture.hpp"

namespace run_inputs_cli_test {

namespace fs = std::filesystem;
using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kPaperPlan = kSource + "/tests/data/executor/stool_test2_case1.json";
const std::string kCase1Task = kSource + "/domains/stool/test2_case1.task";
const std::string kCase1Faults = kSource + "/domains/stool/faults/test2_case1_press.json";

class RunInputs : public coplan::testing_cli::CliTest {
 protected:
  std::string path(const std::string& name) { return (dir_ / name).string(); }
  json header(const std::string& trace) {
    std::istringstream in(slurp(trace));
    std::string first;
    std::getline(in, first);
    return json::parse(first);
  }
};

TEST(RunInputDigest, IsSixtyFourBitFnv1a) {
  EXPECT_EQ(coplan::exec::fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(coplan::exec::fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(coplan::exec::fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(coplan::exec::content_digest("a"), "fnv1a64:af63dc4c8601ec8c");
}

TEST_F(RunInputs, ABadFaultScriptStopsTheRunWithItsLocation) {
  std::string bad = kSource + "/tests/data/fault_scripts/bad/unknown_top_key.json";
  Result r = coplan("run " + kPaperPlan + " --faults " + bad);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find(bad + ":2:3: error: failure: unknown key 'failure'; did you mean "
                             "'failures'?"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find("status:"), std::string::npos) << "the run must not start";
}

TEST_F(RunInputs, TheOldTestTwoScriptNamesAnOperatorThePlannersPlanLacks) {
  // A script written for the Test 1 cell (the left arm takes the legs): in Test 2 CASE I's cell
  // the right arm takes them, so it would never fire and the run would report no failure.
  std::string old = file("old.json", R"J({"late_errors": [
  {"on_start": "get(left_arm, LL)", "delay": 1.0, "agent": "left_arm", "operator": "get(left_arm, CF)"}]})J")
                        .string();
  Result r = coplan("run " + kCase1Task + " --faults " + old);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.err.find(old + ":2:4: error: late_errors[0].on_start: no operator of the plan is "
                             "get(left_arm, LL); did you mean 'get(right_arm, LL)'?"),
            std::string::npos)
      << r.err;
}

TEST_F(RunInputs, TheShippedTestTwoCaseOneFiresWithThePlannersPlan) {
  Result r = coplan("run " + kCase1Task + " --faults " + kCase1Faults + " --quiet");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  // The press is a late failure of the frame's get: what relied on it is taken back.
  EXPECT_TRUE(std::regex_search(r.out, std::regex("failures: 1, retractions: [1-9]"))) << r.out;
  EXPECT_NE(r.out.find("fault script: 1 entry, all fired"), std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
}

TEST_F(RunInputs, EntriesThatNeverFiredAreInTheSummary) {
  std::string f = file("late.json",
                       "{\n  \"late_errors\": [{\"at\": 900, \"agent\": \"left_arm\"}],\n"
                       "  \"durations\": {\"get\": 2}\n}\n")
                      .string();
  Result r = coplan("run " + kPaperPlan + " --faults " + f + " --quiet");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("fault script: 1 of 2 entries never fired:\n  " + f +
                       ":2:19: late_errors[0]: due at 900 s, after the run ended at"),
            std::string::npos)
      << r.out;
}

TEST_F(RunInputs, ALabelARePlanMayAddIsAWarningAndTheSummarySaysItNeverFired) {
  std::string f = file("replan.json",
                       R"J({"failures": [{"operator": "get(right_arm, RL)", "attempts": [1]}]})J")
                      .string();
  std::string task = kSource + "/domains/stool/test2_case2.task";
  Result r = coplan("run " + task + " --faults " + f + " --on-exhausted replan --quiet");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find(f + ":1:16: warning: failures[0].operator: no operator of the plan is "
                           "get(right_arm, RL); it can only match if a re-plan adds it"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("failures[0]: get(right_arm, RL) never started"), std::string::npos)
      << r.out;
  // Without a re-plan it could never match: an error.
  r = coplan("run " + task + " --faults " + f + " --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("error: failures[0].operator"), std::string::npos) << r.err;
}

TEST_F(RunInputs, TheHeaderRecordsEveryInputWithADigest) {
  fs::copy_file(kSource + "/stdlib/scenes/stool_paper.json", dir_ / "scene.json");
  std::string f = file("f.json", R"J({"sim": {"scene": ")J" + path("scene.json") +
                                     R"J(", "broken": ["CF"], "notice_delay": 5}})J")
                      .string();
  Result r = coplan("run " + kCase1Task + " --backend sim --faults " + f + " --quiet --trace " +
                    path("t.jsonl"));
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  json h = header(path("t.jsonl"));
  ASSERT_TRUE(h.contains("inputs")) << h.dump();
  std::map<std::string, std::string> by_path;
  for (const json& i : h["inputs"]) {
    EXPECT_TRUE(
        std::regex_match(i["digest"].get<std::string>(), std::regex("fnv1a64:[0-9a-f]{16}")))
        << i.dump();
    by_path[i["path"].get<std::string>()] = i["role"].get<std::string>();
  }
  EXPECT_EQ(by_path[fs::canonical(kCase1Task).string()], "task");
  EXPECT_EQ(by_path[fs::canonical(kSource + "/domains/stool/stool.task").string()], "task");
  EXPECT_EQ(by_path[fs::absolute(f).lexically_normal().string()], "fault script");
  EXPECT_EQ(by_path[path("scene.json")], "scene");
  Result replay = coplan("replay " + path("t.jsonl"));
  EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
}

TEST_F(RunInputs, ReplayNamesTheSceneThatChangedAndRefuses) {
  fs::copy_file(kSource + "/stdlib/scenes/stool_paper.json", dir_ / "scene.json");
  std::string f = file("f.json", R"J({"sim": {"scene": ")J" + path("scene.json") +
                                     R"J(", "broken": ["CF"], "notice_delay": 5}})J")
                      .string();
  ASSERT_EQ(coplan("run " + kCase1Task + " --backend sim --faults " + f + " --quiet --trace " +
                   path("t.jsonl"))
                .status,
            0);
  std::string used = coplan::exec::content_digest(slurp(dir_ / "scene.json"));
  std::string scene = slurp(dir_ / "scene.json");
  std::size_t at = scene.find("\"orient\": 4.0");
  ASSERT_NE(at, std::string::npos);
  scene.replace(at, 13, "\"orient\": 6.0");
  coplan::testing_cli::spit(dir_ / "scene.json", scene);
  std::string now = coplan::exec::content_digest(scene);
  std::string changed = "replay: scene " + path("scene.json") +
                        " changed since the run (digest now " + now + "); the run used " + used;
  Result r = coplan("replay " + path("t.jsonl"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(changed), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 input of the run changed; not replaying"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  // Replayed anyway, the divergence comes with the input that explains it.
  r = coplan("replay " + path("t.jsonl") + " --allow-changed");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(": first divergence"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(changed), std::string::npos) << r.out;
}

TEST_F(RunInputs, ReplayNamesALearnedModelThatAppearedSinceTheRun) {
  fs::create_directories(dir_ / "models");
  ASSERT_EQ(coplan("run " + kPaperPlan + " --quiet --models " + path("models") + " --trace " +
                   path("t.jsonl"))
                .status,
            0);
  ASSERT_EQ(coplan("replay " + path("t.jsonl")).status, 0);
  coplan::testing_cli::spit(dir_ / "models" / "human.json", "{}");
  Result r = coplan("replay " + path("t.jsonl"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(
      r.err.find("replay: model " + path("models/human.json") + " exists now (digest fnv1a64:"),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("a run saves what it learns under --models"), std::string::npos) << r.err;
}

}  // namespace run_inputs_cli_test

// `coplan run` and `coplan replay` end to end: exit codes 0 / 1 / 2, bad plan files, unknown
// backends, --on-exhausted replan with and without task files, the live log and --quiet,
// replay of unchanged and edited traces, the terminal human with piped input, and SIGINT.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "tests/support/cli_fixture.hpp"

namespace run_cli_test {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kPlan = kSource + "/tests/data/executor/stool_test2_case2.json";
const std::string kStoolTask = kSource + "/domains/stool/test2_case2.task";
const std::string kFaults = kSource + "/domains/stool/faults/test2_case2.json";
const std::string kGrabRight = kSource + "/domains/stool/faults/test2_case2_grab_right.json";

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A plan graph for the terminal tests: the arm gets the frame (0.2 s), then the person takes a
// leg (asked: Act or Support) and mounts it.
std::string small_plan() {
  auto node = [](int id, const std::string& op, const std::string& agent,
                 std::vector<std::string> params, json pre, json effects, json path) {
    json p = json::array();
    for (std::size_t i = 0; i < params.size(); ++i) {
      p.push_back({{"name", "p" + std::to_string(i)}, {"value", params[i]}});
    }
    return json{{"id", id},    {"operator", op},     {"agents", {agent}},
                {"params", p}, {"duration", 0.2},    {"attempts", 3},
                {"pre", pre},  {"effects", effects}, {"path", path}};
  };
  auto fact = [](const std::string& f, const std::string& v) {
    return json{{"fact", f}, {"value", v}};
  };
  json g = {{"format", "coplan-plan-graph"},
            {"version", 1},
            {"domain", "small"},
            {"problem", "p"},
            {"agents",
             {{{"name", "left_arm"}, {"kind", "Arm"}, {"busy", 0.2}},
              {{"name", "human"}, {"kind", "Person"}, {"busy", 0.4}}}},
            {"initial_state", json::array()},
            {"nodes",
             {node(0, "get", "left_arm", {"left_arm", "CF"}, json::array(),
                   {fact("holding(left_arm, CF)", "true")}, {"assemble", "m"}),
              node(1, "take", "human", {"human", "LL"}, json::array(),
                   {fact("has(human, LL)", "true")}, {"assemble", "m", "bring(LL)", "bring_self"}),
              node(2, "mount", "human", {"human", "LL"},
                   {fact("has(human, LL)", "true"), fact("holding(left_arm, CF)", "true")},
                   {fact("mounted(LL)", "true")}, {"assemble", "m"})}},
            {"edges",
             {{{"from", 0}, {"to", 2}, {"kinds", {"causal"}}},
              {{"from", 1}, {"to", 2}, {"kinds", {"sequence"}}}}},
            {"ask_points",
             {{{"task", "bring(LL)"},
               {"network", "Human"},
               {"node", "Action"},
               {"chosen", "Act"},
               {"threshold", 0.6},
               {"candidates", {{"Act", 0.55}, {"Support", 0.45}}},
               {"path", {"assemble", "m"}}}}},
            {"makespan", 0.4},
            {"critical_path", {1, 2}},
            {"parallelism", 1.5}};
  return g.dump(2);
}

// The shared CLI fixture, with paths as strings for building command lines.
class RunCli : public coplan::testing_cli::CliTest {
 protected:
  std::string file(const std::string& name, const std::string& text) {
    return CliTest::file(name, text).string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
};

// ---- exit codes and errors -------------------------------------------------------------------

TEST_F(RunCli, CompletedRunExitsZeroWithTheSummary) {
  Result r = coplan("run " + kPlan);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\nstatus: completed\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("retractions: 0"), std::string::npos);
}

TEST_F(RunCli, FailedPlanExitsOneWithTheReport) {
  Result r = coplan("run " + kPlan + " --faults " + kFaults);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.out.find("status: failed"), std::string::npos);
  EXPECT_NE(r.out.find("failed 3 of 3 attempts"), std::string::npos) << r.out;
}

TEST_F(RunCli, LiveLogIsPrintedUnlessQuiet) {
  Result loud = coplan("run " + kPlan + " --faults " + kFaults);
  EXPECT_NE(loud.out.find("get(left_arm, RL): FAILED (grasp-lost), 3 of 3 attempts"),
            std::string::npos)
      << loud.out;
  EXPECT_NE(loud.out.find("[    0.000] right_arm           get(right_arm, CF): started, attempt 1"),
            std::string::npos)
      << loud.out;
  Result quiet = coplan("run " + kPlan + " --faults " + kFaults + " --quiet");
  EXPECT_EQ(quiet.status, 1);
  EXPECT_EQ(quiet.out.find("started, attempt"), std::string::npos) << quiet.out;
  EXPECT_EQ(quiet.out.rfind("status: failed", 0), 0u) << quiet.out;
  EXPECT_NE(quiet.out.find("failed 3 of 3 attempts"), std::string::npos);
}

TEST_F(RunCli, NotJsonIsAUsageErrorWithItsLocation) {
  Result r =
      coplan("run " + file("bad.json", "{\n  \"format\": \"coplan-plan-graph\",\n  oops\n}\n"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3, column 3"), std::string::npos) << r.err;
}

TEST_F(RunCli, BadFieldIsReportedAtItsJsonLocation) {
  json g = json::parse(slurp(kPlan));
  g["nodes"][2]["duration"] = "long";
  Result r = coplan("run " + file("bad.json", g.dump()));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nodes[2].duration: expected a number"), std::string::npos) << r.err;
  g = json::parse(slurp(kPlan));
  g["nodes"][1]["agents"] = {"octopus"};
  r = coplan("run " + file("bad2.json", g.dump()));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nodes[1].agents: unknown agent 'octopus'"), std::string::npos) << r.err;
}

TEST_F(RunCli, UnreadablePlanAndUnknownBackendAreUsageErrors) {
  Result r = coplan("run " + path("missing.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cannot read"), std::string::npos) << r.err;
  r = coplan("run " + kPlan + " --backend warp");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown backend 'warp'"), std::string::npos) << r.err;
  r = coplan("run " + kPlan + " --human robot");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown --human 'robot'"), std::string::npos) << r.err;
}

TEST_F(RunCli, ReplanWithAPlanFileAsksForTheTaskFiles) {
  Result r = coplan("run " + kPlan + " --on-exhausted replan");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("pass the task files"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(RunCli, ReplanWithTaskFilesCompletesTheStool) {
  Result without = coplan("run " + kStoolTask + " --faults " + kGrabRight);
  EXPECT_EQ(without.status, 1) << without.err;
  EXPECT_NE(without.out.find("failed 3 of 3 attempts"), std::string::npos);
  Result r = coplan("run " + kStoolTask + " --faults " + kGrabRight +
                    " --on-exhausted replan --trace " + path("t.jsonl"));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("status: completed"), std::string::npos);
  EXPECT_NE(r.out.find("replans: 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("re-planned bring(RL)"), std::string::npos) << r.out;
  Result replay = coplan("replay " + path("t.jsonl"));
  EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
  EXPECT_NE(replay.out.find("identical"), std::string::npos);
}

// ---- replay ----------------------------------------------------------------------------------

TEST_F(RunCli, ReplayOfAnUnchangedTraceSucceeds) {
  ASSERT_EQ(coplan("run " + kPlan + " --faults " + kFaults + " --trace " + path("t.jsonl")).status,
            1);
  Result r = coplan("replay " + path("t.jsonl"));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("identical"), std::string::npos) << r.out;
}

TEST_F(RunCli, ReplayOfAnEditedTraceNamesTheFirstDivergentLine) {
  ASSERT_EQ(coplan("run " + kPlan + " --trace " + path("t.jsonl")).status, 0);
  auto lines = lines_of(slurp(path("t.jsonl")));
  ASSERT_GT(lines.size(), 12u);
  json j = json::parse(lines[9]);
  j["t"] = 99.5;
  lines[9] = j.dump();
  std::string edited;
  for (const auto& l : lines) edited += l + "\n";
  file("edited.jsonl", edited);
  Result r = coplan("replay " + path("edited.jsonl"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(path("edited.jsonl") + ":10: first divergence"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("recorded: " + lines[9]), std::string::npos);
  // A trace that is not one.
  r = coplan("replay " + file("junk.jsonl", "hello\n"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(":1: the first line is not a run header"), std::string::npos) << r.err;
}

// ---- the terminal human ----------------------------------------------------------------------

TEST_F(RunCli, TerminalHumanConfirmsActionsAndAnswersFromPipedInput) {
  std::string plan = file("small.json", small_plan());
  Result r = coplan("run " + plan + " --human terminal --trace " + path("t.jsonl"), "Act\n\n\n");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("> question: bring(LL)? type Act / Support"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("> please take(human, LL)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("> please mount(human, LL)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("status: completed"), std::string::npos);
  std::string trace = slurp(path("t.jsonl"));
  EXPECT_NE(trace.find(R"j("event":"answer","task":"bring(LL)","value":"Act","as_planned":true)j"),
            std::string::npos)
      << trace;
}

TEST_F(RunCli, TerminalHumanFailureErrorButtonAndOtherAnswer) {
  std::string plan = file("small.json", small_plan());
  // Support differs from the plan (no task files: the plan's choice stands); the first take
  // fails, the second is done; l reports the left arm.
  Result r =
      coplan("run " + plan + " --human terminal --trace " + path("t.jsonl"), "Support\nf\nl\n\n\n");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  std::string trace = slurp(path("t.jsonl"));
  EXPECT_NE(trace.find(R"("reason":"human-failed")"), std::string::npos) << trace;
  EXPECT_NE(trace.find(R"("event":"error_button","agent":"left_arm")"), std::string::npos);
  EXPECT_NE(trace.find(R"("as_planned":false)"), std::string::npos);
  EXPECT_NE(r.out.find("status: completed"), std::string::npos) << r.out;
}

TEST_F(RunCli, TerminalAnswerOtherThanThePlansReplans) {
  Result r = coplan("run " + kSource + "/tests/data/executor/ask_point.task --human terminal",
                    "Support\n");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("re-planned bring(P) (answer Support): 1 dropped, 1 added"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("fetch(arm, P): done"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("replans: 1"), std::string::npos);
}

TEST_F(RunCli, TerminalHumanEndOfInputStopsTheRunCleanly) {
  std::string plan = file("small.json", small_plan());
  auto start = std::chrono::steady_clock::now();
  Result r = coplan("run " + plan + " --human terminal --trace " + path("t.jsonl"), "Act\n");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  EXPECT_EQ(r.status, 130) << r.out << r.err;
  EXPECT_NE(r.out.find("end of input on the terminal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("status: interrupted"), std::string::npos);
  auto lines = lines_of(slurp(path("t.jsonl")));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(json::parse(lines.back())["status"], "interrupted");
}

TEST_F(RunCli, TerminalHumanNeedsTheRealClock) {
  Result r = coplan("run " + kPlan + " --human terminal --clock virtual");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--human terminal needs the real clock"), std::string::npos) << r.err;
}

// ---- SIGINT ----------------------------------------------------------------------------------

TEST_F(RunCli, SigintStopsTheRunAndWritesACompleteTrace) {
  std::string trace = path("t.jsonl");
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int out = ::open(path("out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(out, 2);
    execl(COPLAN_BINARY, COPLAN_BINARY, "run", kPlan.c_str(), "--clock", "real", "--trace",
          trace.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the first operator (get, 6 s nominal) has started, as the live log shows.
  for (int i = 0; i < 200 && slurp(path("out")).find("started, attempt 1") == std::string::npos;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(path("out"));
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(path("out"));
  auto lines = lines_of(slurp(trace));
  ASSERT_GE(lines.size(), 4u);
  for (const auto& l : lines) EXPECT_TRUE(json::accept(l)) << l;
  EXPECT_EQ(json::parse(lines.front())["event"], "run");
  bool stop = false, cancelled = false;
  for (const auto& l : lines) {
    stop |= json::parse(l)["event"] == "stop_requested";
    cancelled |= json::parse(l)["event"] == "operator_cancelled";
  }
  EXPECT_TRUE(stop);
  EXPECT_TRUE(cancelled);
  json last = json::parse(lines.back());
  EXPECT_EQ(last["event"], "summary");
  EXPECT_EQ(last["status"], "interrupted");
  EXPECT_NE(slurp(path("out")).find("status: interrupted"), std::string::npos);
}

}  // namespace run_cli_test

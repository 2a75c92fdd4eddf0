// Re-planning while the plan runs: ask points answered differently from the plan (with a fake
// replanner), and the planner-backed replanner on the stool (Test 2 CASE II: the vacuum loses
// the right leg; with --on-exhausted replan the arm grabs it another way and the assembly
// completes). Also the live log's readable lines.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/planner/planner.hpp"

#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/live_log.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "runtime/session/replanner.hpp"
#include "runtime/session/session.hpp"

namespace coplan::exec {
namespace {

using nlohmann::json;

std::vector<json> events_of(const std::string& trace, const std::string& kind) {
  std::vector<json> out;
  std::istringstream in(trace);
  for (std::string l; std::getline(in, l);) {
    json j = json::parse(l);
    if (j["event"] == kind) out.push_back(j);
  }
  return out;
}

// Answers replace the asked task's operators with those of the answered outcome.
class AnswerReplanner : public Replanner {
 public:
  std::optional<Replacement> replan(const ReplanRequest& request) override {
    ++calls;
    last_reason = request.reason;
    last_outcome = request.outcome;
    last_subtask = request.subtask;
    Replacement r;
    r.task = request.subtask.back();
    for (int p : request.pending) {
      const auto& path = request.plan.ops[static_cast<std::size_t>(p)].path;
      if (std::find(path.begin(), path.end(), r.task) != path.end()) r.drop.push_back(p);
    }
    Operator get =
        make_operator(request.plan, "get", {"left_arm"}, {"LL"}, 2, {}, {"holding(left_arm, LL)"});
    Operator pass = make_operator(request.plan, "pass", {"left_arm"}, {"LL"}, 1,
                                  {"holding(left_arm, LL)"}, {"has(human, LL)"});
    get.path = pass.path = {"assemble", "m", "bring(LL)", "bring_by_arm"};
    r.add = {get, pass};
    return r;
  }
  int calls = 0;
  std::string last_reason, last_outcome;
  std::vector<std::string> last_subtask;
};

Plan ask_plan() {
  PlanBuilder b;
  b.agent("left_arm").agent("human", "human");
  b.op("take", {"human"}, {"LL"}, 2, {}, {"has(human, LL)"});
  b.op("mount", {"human"}, {"LL"}, 3, {"has(human, LL)"}, {"mounted(LL)"});
  b.path(0, {"assemble", "m", "bring(LL)", "bring_self"});
  b.path(1, {"assemble", "m"});
  b.ask("bring(LL)", "Act");
  b.plan().asks[0].path = {"assemble", "m"};
  b.plan().asks[0].candidates = {{"Act", 0.55}, {"Support", 0.45}};
  return b.build();
}

struct ReplanRun {
  RunResult result;
  std::string trace;
};

ReplanRun run_with(const Plan& plan, const std::string& script, Replanner* replanner) {
  std::string error;
  auto parsed = backends::parse_fault_script(script, error);
  EXPECT_TRUE(parsed) << error;
  EventLoop loop(ClockMode::virtual_time);
  backends::ScriptedBackend backend(*parsed, 1);
  EXPECT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, {});
  executor.set_replanner(replanner);
  ReplanRun out;
  out.result = executor.run();
  out.trace = trace.text();
  return out;
}

TEST(ExecutorReplan, AnAnswerOtherThanThePlansReplansTheTask) {
  AnswerReplanner replanner;
  ReplanRun run = run_with(ask_plan(), R"J({"answers":{"bring(LL)":"Support"}})J", &replanner);
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(replanner.calls, 1);
  EXPECT_EQ(replanner.last_reason, "answer");
  EXPECT_EQ(replanner.last_outcome, "Support");
  EXPECT_EQ(replanner.last_subtask, (std::vector<std::string>{"assemble", "m", "bring(LL)"}));
  EXPECT_EQ(run.result.summary.replans, 1);
  // take(LL) is dropped; the arm brings the leg and the person mounts it.
  auto dropped = events_of(run.trace, "operator_dropped");
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0]["label"], "take(LL)");
  std::vector<std::string> done;
  for (const json& e : events_of(run.trace, "operator_succeeded")) done.push_back(e["label"]);
  EXPECT_EQ(done, (std::vector<std::string>{"get(LL)", "pass(LL)", "mount(LL)"}));
}

TEST(ExecutorReplan, AnAnswerAsPlannedDoesNotReplan) {
  AnswerReplanner replanner;
  ReplanRun run = run_with(ask_plan(), R"J({"answers":{"bring(LL)":"Act"}})J", &replanner);
  ASSERT_EQ(run.result.status, RunStatus::completed);
  EXPECT_EQ(replanner.calls, 0);
  EXPECT_EQ(events_of(run.trace, "operator_succeeded")[0]["label"], "take(LL)");
}

TEST(ExecutorReplan, WithoutAReplannerTheAnswerKeepsThePlansChoice) {
  ReplanRun run = run_with(ask_plan(), R"J({"answers":{"bring(LL)":"Support"}})J", nullptr);
  ASSERT_EQ(run.result.status, RunStatus::completed);
  EXPECT_EQ(run.result.summary.replans, 0);
  auto notes = events_of(run.trace, "note");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0]["text"].get<std::string>().find("keeps the plan's choice"), std::string::npos);
}

// ---- the planner behind the executor, on the stool -------------------------------------------

const std::string kStoolDir = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

session::RunConfig stool_config(bool replan) {
  session::RunConfig c;
  auto compiled = planner::compile_files({kStoolDir + "test2_case2.task"});
  EXPECT_TRUE(compiled.graph);
  if (compiled.graph) c.plan_text = ir::write_plan_graph(*compiled.graph);
  c.faults_text = read(kStoolDir + "faults/test2_case2_grab_right.json");
  c.task_files = {kStoolDir + "test2_case2.task"};
  if (replan) c.options.on_exhausted = OnExhausted::replan;
  return c;
}

std::vector<std::string> started_gets_of_rl(const std::string& trace) {
  std::vector<std::string> out;
  for (const json& e : events_of(trace, "operator_started")) {
    if (e["label"] == "get(left_arm, RL)") out.push_back(e.value("variant", ""));
  }
  return out;
}

TEST(ExecutorReplan, StoolWithoutReplanningFailsAfterThreeAttempts) {
  auto r = session::run_session(stool_config(false));
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.run.status, RunStatus::failed);
  EXPECT_NE(r.run.report.find("failed 3 of 3 attempts"), std::string::npos) << r.run.report;
  EXPECT_EQ(started_gets_of_rl(r.trace),
            (std::vector<std::string>{"GrabRight", "GrabRight", "GrabRight"}));
}

TEST(ExecutorReplan, StoolReplansTheRightLegAndCompletes) {
  auto r = session::run_session(stool_config(true));
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.run.status, RunStatus::completed) << r.run.report;
  EXPECT_EQ(r.run.summary.replans, 1);
  EXPECT_EQ(r.run.summary.failures, 3);
  // Three grabs at the right end, then the planner's next best variant.
  EXPECT_EQ(started_gets_of_rl(r.trace),
            (std::vector<std::string>{"GrabRight", "GrabRight", "GrabRight", "GrabCenter"}));
  auto replanned = events_of(r.trace, "replanned");
  ASSERT_EQ(replanned.size(), 1u);
  EXPECT_EQ(replanned[0]["task"], "bring(RL)");
  EXPECT_EQ(replanned[0]["reason"], "grasp-lost");
  // The old pass of the leg is dropped; nothing the other arm did was cancelled.
  auto dropped = events_of(r.trace, "operator_dropped");
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0]["label"], "pass(left_arm, human, RL)");
  EXPECT_TRUE(events_of(r.trace, "operator_cancelled").empty());
  std::size_t mounted = 0;
  for (const json& e : events_of(r.trace, "operator_succeeded")) {
    mounted += e["label"].get<std::string>().rfind("mount(", 0) == 0;
  }
  EXPECT_EQ(mounted, 3u);
}

TEST(ExecutorReplan, AReplannedRunReplaysByteForByte) {
  auto config = stool_config(true);
  auto first = session::run_session(config);
  std::string error;
  auto again = session::config_from_line(first.trace.substr(0, first.trace.find('\n')), error);
  ASSERT_TRUE(again) << error;
  EXPECT_EQ(again->task_files, config.task_files);
  auto second = session::run_session(*again);
  EXPECT_EQ(first.trace, second.trace);
}

TEST(ExecutorReplan, APlannerReplansTheAskedTaskWithTheAnswer) {
  std::string task = std::string(COPLAN_SOURCE_DIR) + "/tests/data/executor/ask_point.task";
  auto compiled = planner::compile_files({task});
  ASSERT_TRUE(compiled.graph);
  ASSERT_EQ(compiled.graph->ask_points.size(), 1u);
  session::RunConfig c;
  c.plan_text = ir::write_plan_graph(*compiled.graph);
  c.faults_text = R"J({"answers":{"bring(P)":"Support"}})J";
  c.task_files = {task};
  auto r = session::run_session(c);
  ASSERT_EQ(r.error, "");
  ASSERT_EQ(r.run.status, RunStatus::completed) << r.run.report;
  EXPECT_EQ(r.run.summary.replans, 1);
  auto replanned = events_of(r.trace, "replanned");
  ASSERT_EQ(replanned.size(), 1u);
  EXPECT_EQ(replanned[0]["reason"], "answer Support");
  EXPECT_EQ(events_of(r.trace, "operator_dropped")[0]["label"], "take(human, P)");
  auto done = events_of(r.trace, "operator_succeeded");
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0]["label"], "fetch(arm, P)");
}

TEST(ExecutorReplan, BrokenTaskFilesAreReportedBeforeTheRun) {
  auto config = stool_config(true);
  config.task_files = {kStoolDir + "no_such_file.task"};
  auto r = session::run_session(config);
  EXPECT_NE(r.error.find("cannot load the task files for re-planning"), std::string::npos)
      << r.error;
}

// ---- a fragment must fit the rest of the plan ---------------------------------------------

// The left arm gets the frame and hands it to the right arm, which holds it; then the left arm
// gets the leg. The hand-over (op 1) was exhausted; ops 0 (get, retracted), 2 (hold) and 3 are
// pending, and the re-planned task covers 0..2.
Plan hand_over_plan() {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.init("hand_empty(left_arm)").init("hand_empty(right_arm)");
  b.op("get", {"left_arm"}, {"left_arm", "CF"}, 2, {"hand_empty(left_arm)"},
       {"holding(left_arm, CF)", "!hand_empty(left_arm)"});
  b.op("hand_over", {"left_arm", "right_arm"}, {"left_arm", "right_arm", "CF"}, 2,
       {"holding(left_arm, CF)"},
       {"holding(right_arm, CF)", "!holding(left_arm, CF)", "hand_empty(left_arm)",
        "!hand_empty(right_arm)"});
  b.op("hold", {"right_arm"}, {"right_arm", "CF"}, 1, {"holding(right_arm, CF)"}, {"held(CF)"});
  b.op("get", {"left_arm"}, {"left_arm", "LL"}, 2, {"hand_empty(left_arm)", "held(CF)"},
       {"holding(left_arm, LL)", "!hand_empty(left_arm)"});
  return b.build();
}

std::vector<int> initial_state(const Plan& plan) {
  std::vector<int> s(plan.facts.size(), plan.false_value());
  for (const Atom& a : plan.initial) s[static_cast<std::size_t>(a.fact)] = a.value;
  return s;
}

TEST(ReplanFit, AFragmentThatKeepsTheArmTheRestNeedsDoesNotFit) {
  Plan plan = hand_over_plan();
  Replacement r;
  r.drop = {0, 2};
  Operator get =
      make_operator(plan, "get", {"left_arm"}, {"left_arm", "CF"}, 2, {"hand_empty(left_arm)"},
                    {"holding(left_arm, CF)", "!hand_empty(left_arm)"});
  Operator hold = make_operator(plan, "hold", {"left_arm"}, {"left_arm", "CF"}, 1,
                                {"holding(left_arm, CF)"}, {"held(CF)"});
  hold.deps = {static_cast<int>(plan.ops.size())};
  r.add = {get, hold};
  EXPECT_EQ(session::stuck_after(plan, initial_state(plan), {0, 2, 3}, r),
            "get(left_arm, LL) waits for hand_empty(left_arm)=true");
}

TEST(ReplanFit, AFragmentThatLeavesTheWorldAsPlannedFits) {
  Plan plan = hand_over_plan();
  Replacement r;
  r.drop = {0, 2};
  r.add = {plan.ops[0], plan.ops[1], plan.ops[2]};
  for (Operator& o : r.add) o.deps.clear();
  EXPECT_EQ(session::stuck_after(plan, initial_state(plan), {0, 2, 3}, r), "");
}

TEST(ReplanFit, AnOperatorWaitingForAnArmAnEarlierOneKeepsIsStuck) {
  // The first operator in the list waits for a fact nothing makes and claims the left arm, so
  // the get behind it can never start either: the executor's rule, not just preconditions.
  Plan plan = hand_over_plan();
  Replacement r;
  r.drop = {0, 1, 2};
  r.add = {make_operator(plan, "wave", {"left_arm"}, {"left_arm"}, 1, {"waved(right_arm)"}, {})};
  EXPECT_EQ(session::stuck_after(plan, initial_state(plan), {0, 1, 2, 3}, r),
            "wave(left_arm) waits for waved(right_arm)=true");
}

// ---- live log --------------------------------------------------------------------------------

TEST(LiveLog, OneReadableLinePerEvent) {
  LiveLog log(std::cout);
  EXPECT_EQ(
      log.format(
          R"J({"t":1.5,"event":"operator_started","op":3,"label":"get(left_arm, RL)","agents":["left_arm"],"attempt":2,"variant":"GrabRight"})J"),
      "[    1.500] left_arm            get(left_arm, RL) [GrabRight]: started, attempt 2");
  EXPECT_EQ(
      log.format(
          R"J({"t":3,"event":"operator_failed","op":3,"label":"get(left_arm, RL)","attempt":2,"reason":"grasp-lost","failures":2,"max_attempts":3})J"),
      "[    3.000] left_arm            get(left_arm, RL) [GrabRight]: FAILED (grasp-lost), 2 of 3 "
      "attempts");
  EXPECT_EQ(
      log.format(
          R"J({"t":4,"event":"ask","task":"bring(LL)","network":"Human","node":"Action","chosen":"Act"})J"),
      "[    4.000] human               ask: bring(LL)? (Human.Action, planned Act)");
  EXPECT_EQ(log.format(R"J({"t":4,"event":"agent_busy","agent":"left_arm","op":3})J"), "");
  EXPECT_EQ(log.format("not json"), "");
}

TEST(LiveLog, SessionPrintsTheRunAsItGoes) {
  std::ostringstream out;
  auto r = session::run_session(stool_config(true), nullptr, {}, {}, &out);
  ASSERT_EQ(r.run.status, RunStatus::completed);
  std::string text = out.str();
  EXPECT_NE(text.find("get(left_arm, RL) [GrabRight]: FAILED (grasp-lost), 3 of 3 attempts"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("re-planned bring(RL) (grasp-lost): 1 dropped, 2 added"), std::string::npos)
      << text;
  EXPECT_NE(text.find("run completed"), std::string::npos);
}

}  // namespace
}  // namespace coplan::exec

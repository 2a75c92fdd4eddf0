// The controller of concurrent execution (Fig. 3): dispatch, agents, retries, late failures,
// replanning, timeouts, ask points, preference feedback and determinism.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "runtime/backends/scripted.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/bn/paper_models.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"

namespace coplan::exec {
namespace {

using nlohmann::json;

struct Outcome {
  RunResult result;
  std::string trace;
  std::vector<json> events;

  std::vector<json> of(const std::string& kind) const {
    std::vector<json> out;
    for (const json& e : events) {
      if (e["event"] == kind) out.push_back(e);
    }
    return out;
  }
  // Index of the first event of `kind` for operator `op` (and attempt, if > 0); -1 if none.
  int index(const std::string& kind, int op, int attempt = 0) const {
    for (std::size_t i = 0; i < events.size(); ++i) {
      const json& e = events[i];
      if (e["event"] == kind && e.value("op", -2) == op &&
          (attempt == 0 || e.value("attempt", 0) == attempt)) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }
  int count(const std::string& kind, int op) const {
    int n = 0;
    for (const json& e : events) n += e["event"] == kind && e.value("op", -2) == op;
    return n;
  }
  double time(const std::string& kind, int op, int attempt = 0) const {
    int i = index(kind, op, attempt);
    return i < 0 ? -1 : events[static_cast<std::size_t>(i)]["t"].get<double>();
  }
};

Outcome execute(const Plan& plan, const std::string& script_text = "{}",
                ExecutorOptions options = {}, Replanner* replanner = nullptr,
                PreferenceLearner* prefs = nullptr, std::uint64_t seed = 1) {
  std::string error;
  auto script = backends::parse_fault_script(script_text, error);
  EXPECT_TRUE(script) << error;
  EventLoop loop(ClockMode::virtual_time);
  backends::ScriptedBackend backend(*script, seed);
  EXPECT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, options);
  executor.set_replanner(replanner);
  executor.set_preferences(prefs);
  Outcome run;
  run.result = executor.run();
  run.trace = trace.text();
  std::istringstream in(run.trace);
  for (std::string l; std::getline(in, l);) run.events.push_back(json::parse(l));
  return run;
}

// Left arm gets a part and holds it; the right arm brings two parts to the human.
Plan two_arm_plan() {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.op("get", {"left_arm"}, {"CF"}, 3, {}, {"holding(left_arm, CF)"});
  b.op("get", {"right_arm"}, {"LL"}, 3, {}, {"holding(right_arm, LL)"});
  b.op("hold", {"left_arm"}, {"CF"}, 2, {"holding(left_arm, CF)"}, {"held(CF)"});
  b.op("pass", {"right_arm", "human"}, {"LL"}, 2, {"holding(right_arm, LL)"},
       {"!holding(right_arm, LL)", "has(human, LL)"});
  b.op("mount", {"human"}, {"LL", "CF"}, 4, {"has(human, LL)", "held(CF)"}, {"mounted(LL)"});
  return b.build();
}

TEST(ExecutorController, RunsEveryOperatorAndAppliesEffects) {
  Outcome run = execute(two_arm_plan());
  EXPECT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(run.of("operator_succeeded").size(), 5u);
  EXPECT_EQ(run.result.summary.operators_done, 5);
  EXPECT_EQ(run.result.summary.attempts, 5);
  EXPECT_EQ(run.result.summary.makespan, 9'000'000);  // 3 + 2 + 4 on the critical path
  EXPECT_EQ(run.events.back()["event"], "summary");
}

TEST(ExecutorController, TwoArmsRunConcurrently) {
  Outcome run = execute(two_arm_plan());
  double left_start = run.time("operator_started", 0), left_end = run.time("operator_succeeded", 0);
  double right_start = run.time("operator_started", 1);
  double right_end = run.time("operator_succeeded", 1);
  EXPECT_LT(left_start, right_end);
  EXPECT_LT(right_start, left_end);
}

TEST(ExecutorController, CoordinatesByPreconditions) {
  Outcome run = execute(two_arm_plan());
  // mount(LL, CF) needs held(CF) (left arm) and has(human, LL) (right arm hand-over to human).
  EXPECT_GE(run.time("operator_started", 4), run.time("operator_succeeded", 2));
  EXPECT_GE(run.time("operator_started", 4), run.time("operator_succeeded", 3));
  EXPECT_GE(run.time("operator_started", 2), run.time("operator_succeeded", 0));
}

TEST(ExecutorController, MultiAgentOperatorOccupiesBothAgents) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("get", {"left_arm"}, {"CF"}, 1, {}, {"holding(left_arm, CF)"});
  b.op("sweep", {"right_arm"}, {}, 5, {}, {"swept"});
  b.op("hand_over", {"left_arm", "right_arm"}, {"CF"}, 2, {"holding(left_arm, CF)"},
       {"holding(right_arm, CF)", "!holding(left_arm, CF)"});
  b.op("wave", {"left_arm"}, {}, 1);
  Outcome run = execute(b.build());
  ASSERT_EQ(run.result.status, RunStatus::completed);
  EXPECT_EQ(run.time("operator_started", 2), 5);  // waits for the right arm to be free
  EXPECT_EQ(run.time("operator_started", 3), 7);  // the left arm keeps its order
}

TEST(ExecutorController, FailedOperatorIsRescheduledAtTheTop) {
  PlanBuilder b;
  b.agent("left_arm");
  b.op("a", {"left_arm"}, {}, 1);
  b.op("b", {"left_arm"}, {}, 1);
  b.op("c", {"left_arm"}, {}, 1);
  Outcome run = execute(b.build(),
                        R"J({"failures":[{"operator":"b","attempts":[1],"reason":"ik-failed"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed);
  int failed = run.index("operator_failed", 1);
  int resched = run.index("operator_rescheduled", 1);
  int second = run.index("operator_started", 1, 2);
  ASSERT_GE(failed, 0);
  EXPECT_LT(failed, resched);
  EXPECT_LT(resched, second);
  EXPECT_LT(second, run.index("operator_started", 2));
  EXPECT_EQ(run.events[static_cast<std::size_t>(failed)]["reason"], "ik-failed");
  EXPECT_EQ(run.events[static_cast<std::size_t>(resched)]["position"], 0);
}

TEST(ExecutorController, ThirdFailureFailsThePlanWithAReport) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("get", {"left_arm"}, {"RL"}, 2, {}, {"holding(left_arm, RL)"});
  b.op("pass", {"left_arm"}, {"RL"}, 2, {"holding(left_arm, RL)"});
  Outcome run = execute(b.build(), R"J({"failures":[{"operator":"get","reason":"grasp-lost"}]})J");
  EXPECT_EQ(run.result.status, RunStatus::failed);
  EXPECT_EQ(run.count("operator_started", 0), 3);
  EXPECT_EQ(run.count("operator_started", 1), 0);
  EXPECT_EQ(run.result.report,
            "operator 0 get(RL) on left_arm failed 3 of 3 attempts (grasp-lost, grasp-lost, "
            "grasp-lost)");
  EXPECT_EQ(run.of("plan_failed").size(), 1u);
}

TEST(ExecutorController, AttemptLimitIsConfigurable) {
  PlanBuilder b;
  b.agent("left_arm");
  b.op("get", {"left_arm"}, {"RL"}, 1);
  ExecutorOptions options;
  options.max_attempts = 5;
  Outcome run =
      execute(b.build(), R"J({"failures":[{"operator":"get","attempts":[1,2,3,4]}]})J", options);
  EXPECT_EQ(run.result.status, RunStatus::completed);
  EXPECT_EQ(run.count("operator_started", 0), 5);
}

TEST(ExecutorController, BlockedPlanFailsInsteadOfHanging) {
  PlanBuilder b;
  b.agent("left_arm");
  b.op("pass", {"left_arm"}, {"TO"}, 1, {"holding(left_arm, TO)"});
  Outcome run = execute(b.build());
  EXPECT_EQ(run.result.status, RunStatus::failed);
  EXPECT_NE(run.result.report.find("holding(left_arm, TO)=true (is false)"), std::string::npos)
      << run.result.report;
}

TEST(ExecutorController, HangingOperatorTimesOut) {
  PlanBuilder b;
  b.agent("left_arm");
  b.op("get", {"left_arm"}, {"CF"}, 1);
  ExecutorOptions options;
  options.timeout_factor = 2;
  options.min_timeout = 0;
  Outcome run = execute(b.build(), R"J({"hangs":[{"operator":"get","attempts":[1]}]})J", options);
  ASSERT_EQ(run.result.status, RunStatus::completed);
  int failed = run.index("operator_failed", 0);
  ASSERT_GE(failed, 0);
  EXPECT_EQ(run.events[static_cast<std::size_t>(failed)]["reason"], "timeout");
  EXPECT_EQ(run.events[static_cast<std::size_t>(failed)]["t"], 2);
  Outcome always = execute(b.build(), R"J({"hangs":[{"operator":"get"}]})J", options);
  EXPECT_EQ(always.result.status, RunStatus::failed);
  EXPECT_NE(always.result.report.find("(timeout, timeout, timeout)"), std::string::npos);
}

TEST(ExecutorController, ErrorButtonFailsTheRunningOperator) {
  Outcome run = execute(two_arm_plan(), R"J({"late_errors":[{"at":1,"agent":"left_arm"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed);
  int failed = run.index("operator_failed", 0);
  ASSERT_GE(failed, 0);
  EXPECT_EQ(run.events[static_cast<std::size_t>(failed)]["reason"], "human-error");
  EXPECT_EQ(run.count("operator_started", 0), 2);
}

// Late failure (Test 2 CASE I): get(CF) succeeded, the human reports it wrong while the right
// arm is taking the left leg. The right arm finishes; get(CF) and what relied on it run again.
TEST(ExecutorController, LateFailureRetractsEffectsAndDependents) {
  std::string script =
      R"J({"late_errors":[{"on_start":"get(LL)","delay":1,"agent":"left_arm","operator":"get(CF)"}],
          "durations":{"get(LL)":3}})J";
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.op("get", {"left_arm"}, {"CF"}, 2, {}, {"holding(left_arm, CF)"});
  b.op("hold", {"left_arm"}, {"CF"}, 1, {"holding(left_arm, CF)"}, {"held(CF)"});
  b.op("get", {"right_arm"}, {"LL"}, 3, {"held(CF)"}, {"holding(right_arm, LL)"});
  b.op("get", {"right_arm"}, {"RL"}, 3, {}, {"holding(right_arm, RL)"});
  Outcome run = execute(b.build(), script);
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  // get(LL) started at 3, error at 4: get(CF) and hold(CF) retracted, the world goes back.
  EXPECT_EQ(run.count("operator_retracted", 0), 1);
  EXPECT_EQ(run.count("operator_retracted", 1), 1);
  bool reverted = false;
  for (const json& e : run.of("world")) {
    reverted |= e["fact"] == "held(CF)" && e["value"] == "false" && e.contains("retracted_by");
  }
  EXPECT_TRUE(reverted);
  // get(LL) relied on held(CF): it finishes, is held back, and runs again after the frame.
  EXPECT_EQ(run.count("operator_started", 2), 2);
  EXPECT_EQ(run.count("operator_retracted", 2), 1);
  EXPECT_GT(run.time("operator_started", 0, 2), 4 - 1e-9);
  EXPECT_GE(run.time("operator_started", 2, 2), run.time("operator_succeeded", 1, 2));
  EXPECT_EQ(run.of("operator_cancelled").size(), 0u);
}

TEST(ExecutorController, IndependentOperatorUnderWayIsKept) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("get", {"left_arm"}, {"CF"}, 2, {}, {"holding(left_arm, CF)"});
  b.op("get", {"right_arm"}, {"LL"}, 5, {}, {"holding(right_arm, LL)"});
  b.op("hold", {"left_arm"}, {"CF"}, 1, {"holding(left_arm, CF)"}, {"held(CF)"});
  Outcome run = execute(
      b.build(), R"J({"late_errors":[{"at":3.5,"operator":"get(CF)","agent":"left_arm"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed);
  EXPECT_EQ(run.count("operator_started", 1), 1);
  EXPECT_EQ(run.count("operator_retracted", 1), 0);
  EXPECT_EQ(run.count("operator_started", 0), 2);
  EXPECT_EQ(run.count("operator_started", 2), 2);
}

// A chain over two arms with a long independent human operator, so that every position of the
// chain can be reported wrong after it succeeded.
TEST(ExecutorController, LateFailureAtEveryPosition) {
  constexpr int kChain = 6;
  for (int k = 0; k < kChain; ++k) {
    PlanBuilder b;
    b.agent("left_arm").agent("right_arm").agent("human", "human");
    b.op("wait", {"human"}, {}, 100);
    for (int i = 0; i < kChain; ++i) {
      std::vector<std::string> pre;
      if (i > 0) pre.push_back("step(" + std::to_string(i - 1) + ")");
      b.op("step", {i % 2 ? "right_arm" : "left_arm"}, {std::to_string(i)}, 2, pre,
           {"step(" + std::to_string(i) + ")"});
    }
    std::string label = "step(" + std::to_string(k) + ")";
    std::string script = "{\"late_errors\":[{\"on_start\":\"" + label +
                         "\",\"delay\":2.5,\"operator\":\"" + label + "\"}]}";
    Outcome run = execute(b.build(), script);
    ASSERT_EQ(run.result.status, RunStatus::completed) << "position " << k << run.result.report;
    int id = k + 1;
    EXPECT_EQ(run.count("operator_succeeded", id), 2) << "position " << k;
    for (int later = id + 1; later <= kChain; ++later) {
      EXPECT_LE(run.count("operator_succeeded", later), 2) << "position " << k;
      EXPECT_GT(run.time("operator_started", later, run.count("operator_started", later)),
                run.time("operator_started", id, 2))
          << "position " << k << " op " << later;
    }
    for (int before = 1; before < id; ++before) {
      EXPECT_EQ(run.count("operator_started", before), 1) << "position " << k;
    }
  }
}

class FakeReplanner : public Replanner {
 public:
  std::optional<Replacement> replan(const ReplanRequest& request) override {
    ++calls;
    failed = request.failed;
    subtask = request.subtask;
    Replacement r;
    r.add.push_back(make_operator(request.plan, "fetch", {"right_arm"}, {"RL"}, 2, {},
                                  {"holding(right_arm, RL)"}));
    r.add.push_back(make_operator(request.plan, "pass", {"right_arm"}, {"RL"}, 1,
                                  {"holding(right_arm, RL)"}, {"has(human, RL)"}));
    for (int p : request.pending) {
      const auto& path = request.plan.ops[static_cast<std::size_t>(p)].path;
      if (path.size() >= request.subtask.size() &&
          std::equal(request.subtask.begin(), request.subtask.end(), path.begin())) {
        r.drop.push_back(p);
      }
    }
    return r;
  }
  int calls = 0;
  int failed = -1;
  std::vector<std::string> subtask;
};

TEST(ExecutorController, ExhaustedOperatorIsReplanned) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.op("get", {"left_arm"}, {"RL"}, 2, {}, {"holding(left_arm, RL)"});
  b.op("pass", {"left_arm"}, {"RL"}, 1, {"holding(left_arm, RL)"}, {"has(human, RL)"});
  b.op("hold", {"right_arm"}, {"CF"}, 20, {}, {"held(CF)"});
  b.op("mount", {"human"}, {"RL"}, 2, {"has(human, RL)"}, {"mounted(RL)"});
  b.path(0, {"bring(RL)", "bring_by_arm", "get"}).path(1, {"bring(RL)", "bring_by_arm", "pass"});
  ExecutorOptions options;
  options.on_exhausted = OnExhausted::replan;
  FakeReplanner fake;
  Outcome run =
      execute(b.build(), R"J({"failures":[{"operator":"get(RL)","reason":"grasp-lost"}]})J",
              options, &fake);
  EXPECT_EQ(fake.calls, 1);
  EXPECT_EQ(fake.failed, 0);
  // The right arm is busy holding: the new get(RL) waits for it; nothing was cancelled.
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(run.of("replanned").size(), 1u);
  EXPECT_EQ(run.count("operator_dropped", 1), 1);
  EXPECT_EQ(run.count("operator_started", 1), 0);
  EXPECT_EQ(run.count("operator_succeeded", 2), 1);
  EXPECT_EQ(run.count("operator_succeeded", 3), 1);
  EXPECT_EQ(run.of("operator_cancelled").size(), 0u);
  EXPECT_EQ(run.result.summary.replans, 1);
}

TEST(ExecutorController, WithoutReplannerExhaustionFails) {
  PlanBuilder b;
  b.agent("left_arm");
  b.op("get", {"left_arm"}, {"RL"}, 2);
  ExecutorOptions options;
  options.on_exhausted = OnExhausted::replan;
  Outcome run = execute(b.build(), R"J({"failures":[{"operator":"get"}]})J", options);
  EXPECT_EQ(run.result.status, RunStatus::failed);
}

TEST(ExecutorController, AskPointWaitsForTheAnswer) {
  PlanBuilder b;
  b.agent("left_arm").agent("human", "human");
  b.op("take", {"human"}, {"LL"}, 2);
  b.op("wave", {"left_arm"}, {}, 1);
  b.path(0, {"bring(LL)", "bring_self", "take"});
  b.ask("bring(LL)", "Act");
  Outcome run = execute(b.build(), R"J({"answers":{"bring(LL)":"Support"},"answer_delay":1.5})J");
  ASSERT_EQ(run.result.status, RunStatus::completed);
  ASSERT_EQ(run.of("ask").size(), 1u);
  auto answers = run.of("answer");
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0]["value"], "Support");
  EXPECT_EQ(answers[0]["as_planned"], false);
  EXPECT_EQ(run.time("operator_started", 0), 1.5);
  EXPECT_EQ(run.time("operator_started", 1), 0);
}

TEST(ExecutorController, PreferenceFeedbackUpdatesAndSavesTheModel) {
  auto path = std::filesystem::temp_directory_path() / "coplan_exec_robot_model.json";
  std::filesystem::remove(path);
  PreferenceLearner prefs;
  prefs.add(bn::robot_affordance_model(), path.string());
  PlanBuilder b;
  b.agent("left_arm");
  b.op("hold", {"left_arm"}, {"CF"}, 2);
  std::string script = R"J({"feedback":[{"at":1,"network":"robot","node":"Action",
      "given":{"ObjectId":"CF","Effect":"Held"},"preferred":"HoldCenter"}]})J";
  Outcome run = execute(b.build(), script, {}, nullptr, &prefs);
  ASSERT_EQ(run.of("feedback").size(), 1u);
  auto updates = run.of("bn_update");
  ASSERT_EQ(updates.size(), 1u);
  EXPECT_EQ(updates[0]["saved"], true) << updates[0].dump();
  ASSERT_TRUE(std::filesystem::exists(path));
  bn::Network fresh = bn::robot_affordance_model();
  bn::Network before = fresh;
  ASSERT_TRUE(bn::load_model(fresh, path.string()).ok());
  int node = *fresh.node_id("Action");
  int row = updates[0]["row"].get<int>();
  int center = *fresh.value_index(node, "HoldCenter");
  EXPECT_GT(fresh.probability(node, row, center), before.probability(node, row, center));
  std::filesystem::remove(path);
}

TEST(ExecutorController, VirtualRunsAreByteIdentical) {
  std::string script = R"J({"jitter":0.3,"failures":[{"operator":"pass","attempts":[1]}]})J";
  Outcome a = execute(two_arm_plan(), script, {}, nullptr, nullptr, 42);
  Outcome b = execute(two_arm_plan(), script, {}, nullptr, nullptr, 42);
  Outcome c = execute(two_arm_plan(), script, {}, nullptr, nullptr, 43);
  EXPECT_EQ(a.trace, b.trace);
  EXPECT_NE(a.trace, c.trace);
}

TEST(ExecutorController, StopCancelsRunningOperators) {
  EventLoop loop(ClockMode::virtual_time);
  Plan plan = two_arm_plan();
  backends::ScriptedBackend backend({}, 1);
  ASSERT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, {});
  executor.stop();
  RunResult r = executor.run();
  EXPECT_EQ(r.status, RunStatus::interrupted);
  EXPECT_EQ(backend.cancelled(), 2);
  EXPECT_NE(trace.text().find("\"operator_cancelled\""), std::string::npos);
}

TEST(ExecutorController, RealClockRunsShortPlans) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("a", {"left_arm"}, {}, 0.01, {}, {"x"});
  b.op("b", {"right_arm"}, {}, 0.01, {"x"});
  EventLoop loop(ClockMode::real_time);
  Plan plan = b.build();
  backends::ScriptedBackend backend({}, 1);
  ASSERT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, {});
  RunResult r = executor.run();
  EXPECT_EQ(r.status, RunStatus::completed);
  EXPECT_GE(r.summary.makespan, 20'000);
}

}  // namespace
}  // namespace coplan::exec

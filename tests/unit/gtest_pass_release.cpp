// The force-based release: a pass is a joint operation of an arm and the person that completes
// on the person's pull (a `force` event "release" on the arm). The arm waits at the pass pose;
// a part never taken fails the pass as `not-taken`; a release on an arm that is not passing or
// holds nothing completes nothing and is traced as ignored. Checked with the scripted backend,
// the simulator, the terminal human (piped input), fault-script checks and the stool on the
// simulator from the command line.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "runtime/backends/fault_script.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "runtime/sim/backend.hpp"
#include "tests/support/cli_fixture.hpp"

namespace coplan::exec {
namespace {

using nlohmann::json;

struct Traced {
  RunResult result;
  std::vector<json> events;

  std::vector<json> of(const std::string& kind) const {
    std::vector<json> out;
    for (const json& e : events) {
      if (e["event"] == kind) out.push_back(e);
    }
    return out;
  }
  // The first line of `kind` for operator `op` (and attempt, when > 0); null when none.
  json first(const std::string& kind, int op, int attempt = 0) const {
    for (const json& e : events) {
      if (e["event"] == kind && e.value("op", -2) == op &&
          (attempt == 0 || e.value("attempt", 0) == attempt)) {
        return e;
      }
    }
    return nullptr;
  }
};

Traced collect(RunResult result, const Trace& trace) {
  Traced run;
  run.result = std::move(result);
  std::istringstream in(trace.text());
  for (std::string l; std::getline(in, l);) run.events.push_back(json::parse(l));
  return run;
}

Traced scripted(const Plan& plan, const std::string& script_text, ExecutorOptions options = {},
                std::uint64_t seed = 1) {
  std::string error;
  auto script = backends::parse_fault_script(script_text, error);
  EXPECT_TRUE(script) << error;
  EventLoop loop(ClockMode::virtual_time);
  backends::ScriptedBackend backend(script ? *script : backends::FaultScript{}, seed);
  EXPECT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, options);
  RunResult result = executor.run();
  return collect(std::move(result), trace);
}

// The arm gets the frame (3 s) and passes it to the person (2 s to the pass pose), who mounts
// it (4 s); the right arm meanwhile does something else (1 s).
struct PassPlan {
  Plan plan;
  int get = -1, pass = -1, mount = -1, other = -1;
};

PassPlan pass_plan() {
  PassPlan p;
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  p.get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 3, {}, {"holding(left_arm, CF)"});
  p.other = b.op("wave", {"right_arm"}, {"right_arm"}, 1);
  p.pass = b.op("pass", {"left_arm", "human"}, {"left_arm", "human", "CF"}, 2,
                {"holding(left_arm, CF)"}, {"!holding(left_arm, CF)", "has(human, CF)"});
  p.mount = b.op("mount", {"human"}, {"human", "CF"}, 4, {"has(human, CF)"}, {"mounted(CF)"});
  p.plan = b.build();
  return p;
}

TEST(PassRelease, AJointOperationWithThePersonCompletesOnRelease) {
  PassPlan p = pass_plan();
  EXPECT_TRUE(completes_on_release(p.plan, p.plan.ops[static_cast<std::size_t>(p.pass)]));
  EXPECT_FALSE(completes_on_release(p.plan, p.plan.ops[static_cast<std::size_t>(p.get)]));
  EXPECT_FALSE(completes_on_release(p.plan, p.plan.ops[static_cast<std::size_t>(p.mount)]));
  EXPECT_EQ(release_arm(p.plan, p.plan.ops[static_cast<std::size_t>(p.pass)]),
            p.plan.find_agent("left_arm"));
}

TEST(PassRelease, ScriptedPersonPullsWhenTheArmArrives) {
  PassPlan p = pass_plan();
  Traced run = scripted(p.plan, "{}");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  json pull = run.first("force", p.pass);
  ASSERT_FALSE(pull.is_null());
  EXPECT_EQ(pull["agent"], "left_arm");
  EXPECT_EQ(pull["pattern"], "release");
  EXPECT_FALSE(pull.contains("ignored")) << pull;
  EXPECT_EQ(pull["t"], 5.0);  // 3 s get, 2 s to the pass pose
  EXPECT_EQ(run.first("operator_succeeded", p.pass)["t"], 5.0);
  EXPECT_EQ(run.result.summary.makespan, 9'000'000);
}

TEST(PassRelease, APassWaitsForTheRelease) {
  PassPlan p = pass_plan();
  // The person pulls 5 s after the pass starts: the arm is there after 2 s and waits (its
  // timeout is 6 s).
  Traced run =
      scripted(p.plan, R"J({"force": [{"on_start": "pass(left_arm, human, CF)", "delay": 5}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(run.first("operator_started", p.pass)["t"], 3.0);
  EXPECT_EQ(run.first("force", p.pass)["t"], 8.0);
  EXPECT_EQ(run.first("operator_succeeded", p.pass)["t"], 8.0);
  EXPECT_EQ(run.of("force").size(), 1u);  // only the script's pull, not the scripted person's
  // The person is busy in the pass, so the mount follows it.
  EXPECT_EQ(run.first("agent_busy", p.pass)["agent"], "left_arm");
  bool human_busy = false;
  for (const json& e : run.of("agent_busy")) {
    human_busy |= e["agent"] == "human" && e["op"] == p.pass;
  }
  EXPECT_TRUE(human_busy);
  EXPECT_EQ(run.first("operator_started", p.mount)["t"], 8.0);
}

TEST(PassRelease, AReleaseBeforeTheArmArrivesOpensWhenItIsThere) {
  PassPlan p = pass_plan();
  Traced run =
      scripted(p.plan, R"J({"force": [{"on_start": "pass(left_arm, human, CF)", "delay": 0.5}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(run.first("force", p.pass)["t"], 3.5);
  EXPECT_EQ(run.first("operator_succeeded", p.pass)["t"], 5.0);
}

TEST(PassRelease, NeverTakenTimesOutAsNotTakenAndIsRetried) {
  PassPlan p = pass_plan();
  Traced run = scripted(
      p.plan, R"J({"force": [{"on_start": "pass(left_arm, human, CF)", "never": true}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  json failed = run.first("operator_failed", p.pass, 1);
  ASSERT_FALSE(failed.is_null());
  EXPECT_EQ(failed["reason"], "not-taken");
  EXPECT_EQ(failed["t"], 3.0 + 6.0);  // timeout: 2 s x 3
  EXPECT_FALSE(run.first("operator_succeeded", p.pass, 2).is_null());
  EXPECT_EQ(run.of("force").size(), 1u);  // the second attempt's pull
}

TEST(PassRelease, NeverTakenExhaustsTheAttempts) {
  PassPlan p = pass_plan();
  Traced run = scripted(p.plan, R"J({"force": [
      {"on_start": "pass(left_arm, human, CF)", "never": true},
      {"on_start": "pass(left_arm, human, CF)", "on_attempt": 2, "never": true},
      {"on_start": "pass(left_arm, human, CF)", "on_attempt": 3, "never": true}]})J");
  EXPECT_EQ(run.result.status, RunStatus::failed);
  EXPECT_NE(run.result.report.find("pass(left_arm, human, CF) on left_arm+human failed 3 of 3 "
                                   "attempts (not-taken, not-taken, not-taken)"),
            std::string::npos)
      << run.result.report;
}

TEST(PassRelease, AReleaseOnAnArmThatIsNotPassingCompletesNothing) {
  PassPlan p = pass_plan();
  Traced run = scripted(p.plan, R"J({"force": [{"at": 1, "agent": "left_arm"},
                                           {"at": 2, "agent": "right_arm"},
                                           {"at": 4, "agent": "left_arm", "pattern": "push"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  std::vector<json> force = run.of("force");
  ASSERT_EQ(force.size(), 4u);
  EXPECT_EQ(force[0]["ignored"], "left_arm is not passing a part (it runs get(left_arm, CF))");
  EXPECT_EQ(force[1]["ignored"], "right_arm is not passing a part (it is idle)");
  EXPECT_EQ(force[2]["ignored"], "no operator waits for the pattern 'push'");
  EXPECT_FALSE(force[3].contains("ignored"));
  EXPECT_EQ(force[3]["op"], p.pass);
  EXPECT_EQ(run.first("operator_succeeded", p.get)["t"], 3.0);  // not ended by the pull
}

TEST(PassRelease, AReleaseOnAnEmptyGripperCompletesNothing) {
  // The right arm knocks the frame out of the left gripper while the left arm passes it: the
  // backend's world has the gripper empty when the person pulls.
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  int get = b.op("get", {"left_arm"}, {"left_arm", "CF"}, 1, {}, {"holding(left_arm, CF)"});
  b.op("knock", {"right_arm"}, {"right_arm"}, 2, {}, {"!holding(left_arm, CF)"});
  int pass = b.op("pass", {"left_arm", "human"}, {"left_arm", "human", "CF"}, 4,
                  {"holding(left_arm, CF)"}, {"!holding(left_arm, CF)", "has(human, CF)"});
  (void)get;
  ExecutorOptions o;
  o.max_attempts = 1;
  Traced run = scripted(
      b.build(), R"J({"force": [{"on_start": "pass(left_arm, human, CF)", "delay": 3}]})J", o);
  json pull = run.first("force", pass);
  ASSERT_FALSE(pull.is_null());
  EXPECT_EQ(pull["ignored"], "left_arm holds nothing to pass (holding(left_arm, CF) is false)");
  EXPECT_TRUE(run.first("operator_succeeded", pass).is_null());
  EXPECT_EQ(run.first("operator_failed", pass)["reason"], "not-taken");
  EXPECT_EQ(run.result.status, RunStatus::failed);
}

// Over generated force scripts (pulls at random times on random arms, on the pass's start with
// random delays, never-taken attempts), on a plan with two passes: the run ends; a pass succeeds
// only after a release on its arm was accepted in that attempt, no earlier than that release and
// no earlier than the arm's arrival; an accepted release names the pass running on its arm; a
// pass that fails without a scripted failure fails as not taken, and only in an attempt whose
// pull never came.
TEST(PassRelease, RandomizedForceScriptsKeepTheReleaseRules) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.op("get", {"left_arm"}, {"left_arm", "LL"}, 3, {}, {"holding(left_arm, LL)"});
  b.op("get", {"right_arm"}, {"right_arm", "RL"}, 2, {}, {"holding(right_arm, RL)"});
  int pass_l = b.op("pass", {"left_arm", "human"}, {"left_arm", "human", "LL"}, 2,
                    {"holding(left_arm, LL)"}, {"!holding(left_arm, LL)", "has(human, LL)"});
  int pass_r = b.op("pass", {"right_arm", "human"}, {"right_arm", "human", "RL"}, 3,
                    {"holding(right_arm, RL)"}, {"!holding(right_arm, RL)", "has(human, RL)"});
  b.op("mount", {"human"}, {"human", "LL"}, 4, {"has(human, LL)"}, {"mounted(LL)"});
  b.op("mount", {"human"}, {"human", "RL"}, 4, {"has(human, RL)"}, {"mounted(RL)"});
  Plan plan = b.build();
  const char* labels[] = {"pass(left_arm, human, LL)", "pass(right_arm, human, RL)"};
  const char* arms[] = {"left_arm", "right_arm"};
  std::mt19937_64 rng(20261217);
  int completed = 0, failed = 0, ignored = 0, not_taken = 0;
  for (int c = 0; c < 300; ++c) {
    auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); };
    json force = json::array();
    std::set<std::pair<std::string, int>> nevers, pulls;
    std::set<std::string> tugged;  // arms with a pull at a fixed time
    for (int k = pick(6); k > 0; --k) {
      json e;
      if (pick(2) == 0) {
        e["at"] = pick(300) / 10.0;
        e["agent"] = arms[pick(2)];
        tugged.insert(e["agent"].get<std::string>());
        if (pick(8) == 0) e["pattern"] = "push";
      } else {
        std::string label = labels[pick(2)];
        int attempt = 1 + pick(3);
        e["on_start"] = label;
        if (attempt > 1) e["on_attempt"] = attempt;
        if (pick(3) == 0) {
          e["never"] = true;
          nevers.insert({label, attempt});
        } else {
          e["delay"] = pick(120) / 10.0;
          pulls.insert({label, attempt});
        }
      }
      force.push_back(e);
    }
    json script = {{"force", force}};
    if (pick(4) == 0) script["jitter"] = 0.2;
    Traced run = scripted(plan, script.dump(), {}, static_cast<std::uint64_t>(c) + 1);
    SCOPED_TRACE("case " + std::to_string(c) + ": " + script.dump());
    ASSERT_NE(run.result.status, RunStatus::interrupted);
    (run.result.status == RunStatus::completed ? completed : failed)++;
    std::map<int, int> attempt_of;     // running attempt per operator
    std::map<int, double> started_at;  // its start
    std::map<int, bool> released;      // a release was accepted in the running attempt
    std::map<int, std::set<int>> accepted_attempts;
    for (const json& e : run.events) {
      std::string kind = e["event"];
      int op = e.value("op", -1);
      double t = e.value("t", 0.0);
      if (kind == "operator_started") {
        attempt_of[op] = e["attempt"];
        started_at[op] = t;
        released[op] = false;
      } else if (kind == "force" && e.contains("ignored")) {
        ++ignored;
      } else if (kind == "force") {
        ASSERT_TRUE(op == pass_l || op == pass_r) << e;
        ASSERT_EQ(e["agent"], op == pass_l ? "left_arm" : "right_arm") << e;
        ASSERT_FALSE(released[op]) << "two accepted releases in one attempt: " << e;
        released[op] = true;
        accepted_attempts[op].insert(attempt_of[op]);
      } else if (kind == "operator_succeeded" && (op == pass_l || op == pass_r)) {
        ASSERT_TRUE(released[op]) << "a pass succeeded without the person's release: " << e;
        ASSERT_GE(t + 1e-9, started_at[op]) << e;
      } else if (kind == "operator_failed" && (op == pass_l || op == pass_r)) {
        ASSERT_EQ(e["reason"], "not-taken") << e;
        ASSERT_FALSE(released[op]) << e;
        ++not_taken;
      }
    }
    // An attempt the script says is never taken is never released, unless another entry pulls.
    for (const auto& [label, attempt] : nevers) {
      int op = label == labels[0] ? pass_l : pass_r;
      if (pulls.count({label, attempt}) || tugged.count(op == pass_l ? arms[0] : arms[1])) continue;
      ASSERT_EQ(accepted_attempts[op].count(attempt), 0u) << label << " attempt " << attempt;
    }
  }
  EXPECT_GT(completed, 0);
  EXPECT_GT(ignored, 0);
  EXPECT_GT(not_taken, 0);
}

// --- fault scripts ---------------------------------------------------------------------------

std::string script_error(const std::string& text) {
  std::string error;
  auto s = backends::parse_fault_script(text, error, "f.json");
  return s ? "" : error;
}

TEST(PassReleaseScript, ForceEntriesAreChecked) {
  EXPECT_EQ(script_error(R"J({"force": [{"on_start": "pass", "never": true}]})J"), "");
  EXPECT_EQ(script_error(R"J({"force": [{"on_start": "pass", "delay": 2}]})J"), "");
  EXPECT_NE(script_error(R"J({"force": [{"at": 3, "never": true, "agent": "left_arm"}]})J")
                .find("f.json:1:"),
            std::string::npos);
  EXPECT_NE(script_error(R"J({"force": [{"at": 3, "never": true, "agent": "left_arm"}]})J")
                .find("force[0].never: 'never' says the person does not take the part of a pass"),
            std::string::npos);
  EXPECT_NE(script_error(R"J({"force": [{"on_start": "pass", "never": true, "delay": 1}]})J")
                .find("force[0].delay: a pull that never comes has no delay"),
            std::string::npos);
  EXPECT_NE(script_error(R"J({"force": [{"on_start": "pass", "never": "yes"}]})J")
                .find("force[0].never: expected true or false"),
            std::string::npos);
  EXPECT_NE(script_error(R"J({"force": [{"at": 3}]})J").find("force[0]"), std::string::npos);
  EXPECT_NE(script_error(R"J({"force": [{"on_start": "pass", "nevr": true}]})J")
                .find("did you mean 'never'"),
            std::string::npos);
}

TEST(PassReleaseScript, APullWithoutAnArmMustBeOnAPass) {
  PassPlan p = pass_plan();
  std::string error;
  auto s = backends::parse_fault_script(
      R"J({"force": [{"on_start": "get(left_arm, CF)", "never": true},
                    {"on_start": "get(left_arm, CF)", "delay": 1},
                    {"on_start": "get(left_arm, CF)", "delay": 1, "agent": "left_arm"},
                    {"on_start": "pass", "never": true}]})J",
      error);
  ASSERT_TRUE(s) << error;
  std::vector<backends::ScriptIssue> issues = backends::check_fault_script(*s, p.plan, nullptr);
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].where, "force[0].on_start");
  EXPECT_NE(issues[0].message.find("the person takes a part only in a pass"), std::string::npos);
  EXPECT_EQ(issues[1].where, "force[1].on_start");
  EXPECT_NE(issues[1].message.find("name the arm in 'agent'"), std::string::npos);
}

// --- the simulator -----------------------------------------------------------------------------

const std::string kSource = COPLAN_SOURCE_DIR;

Traced simulated(const Plan& plan, const std::string& faults_text, sim::Scene* scene_out = nullptr,
                 double reach = -1) {
  std::string error;
  auto faults = sim::parse_sim_faults(faults_text, error);
  EXPECT_TRUE(faults) << error;
  auto scene = sim::load_scene(kSource + "/stdlib/scenes/stool.json", error);
  EXPECT_TRUE(scene) << error;
  if (reach >= 0) scene->human.reach = reach;
  if (scene_out) *scene_out = *scene;
  EventLoop loop(ClockMode::virtual_time);
  sim::SimBackend backend(*scene, *faults, 1);
  EXPECT_EQ(backend.open(loop, plan), "");
  Trace trace;
  ExecutorOptions o;
  o.max_attempts = 1;
  Executor executor(plan, backend, loop, trace, o);
  RunResult result = executor.run();
  return collect(std::move(result), trace);
}

Plan sim_pass_plan() {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.init("position(CF)=table");
  b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6, {}, {"holding(left_arm, CF)"});
  b.op("pass", {"left_arm", "human"}, {"left_arm", "human", "CF"}, 5, {"holding(left_arm, CF)"},
       {"!holding(left_arm, CF)", "has(human, CF)"});
  return b.build();
}

TEST(PassReleaseSim, ThePersonPullsPullDelayAfterTheArmArrives) {
  sim::Scene scene;
  Traced run = simulated(sim_pass_plan(), "{}", &scene);
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  json pull = run.first("force", 1);
  ASSERT_FALSE(pull.is_null());
  EXPECT_FALSE(pull.contains("ignored")) << pull;
  double started = run.first("operator_started", 1)["t"];
  double pulled = pull["t"];
  double done = run.first("operator_succeeded", 1)["t"];
  EXPECT_GT(pulled - started, scene.human.pull_delay);  // the arm moved first
  EXPECT_NEAR(done - pulled, 0.3, 1e-6);                // the vacuum gripper opens
}

TEST(PassReleaseSim, APassOutOfThePersonsReachIsNeverTaken) {
  Traced run = simulated(sim_pass_plan(), "{}", nullptr, 0.2);
  EXPECT_EQ(run.result.status, RunStatus::failed);
  EXPECT_TRUE(run.of("force").empty());
  EXPECT_EQ(run.first("operator_failed", 1)["reason"], "not-taken");
}

TEST(PassReleaseSim, AfterAVacuumDropNobodyPullsAndAPullIsIgnored) {
  // The vacuum opens unnoticed 0.5 s into the pass: the person does not pull an empty gripper,
  // and a scripted tug 1.5 s in (before the person's button, which ends this
  // one-attempt run) is ignored.
  Traced quiet = simulated(sim_pass_plan(), R"J({"sim": {"vacuum_open": [{"arm": "left_arm",
      "on_start": "pass", "delay": 0.5, "detected": false}]}})J");
  EXPECT_TRUE(quiet.first("operator_succeeded", 1).is_null());
  for (const json& f : quiet.of("force")) EXPECT_TRUE(f.contains("ignored")) << f;
  Traced tug = simulated(sim_pass_plan(), R"J({"force": [{"on_start": "pass", "delay": 1.5}],
      "sim": {"vacuum_open": [{"arm": "left_arm", "on_start": "pass", "delay": 0.5,
      "detected": false}]}})J");
  json pull = tug.first("force", 1);
  ASSERT_FALSE(pull.is_null());
  EXPECT_EQ(pull["ignored"], "left_arm holds nothing to pass (CF fell from its gripper)");
  EXPECT_TRUE(tug.first("operator_succeeded", 1).is_null());
}

TEST(PassReleaseSim, NeverTakenInTheScriptTimesOut) {
  Traced run = simulated(sim_pass_plan(), R"J({"force": [{"on_start": "pass", "never": true}]})J");
  EXPECT_TRUE(run.of("force").empty());
  EXPECT_EQ(run.first("operator_failed", 1)["reason"], "not-taken");
}

}  // namespace
}  // namespace coplan::exec

// --- from the command line ---------------------------------------------------------------------

namespace pass_release_cli {

using coplan::testing_cli::Result;
using coplan::testing_cli::slurp;
using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;

class PassReleaseCli : public coplan::testing_cli::CliTest {
 protected:
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
};

std::vector<json> trace_lines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(json::parse(l));
  return out;
}

// The arm gets the frame, passes it to the person (a joint operation) and the person mounts it.
std::string pass_plan_graph() {
  auto fact = [](const std::string& f, const std::string& v) {
    return json{{"fact", f}, {"value", v}};
  };
  auto node = [](int id, const std::string& op, json agents, std::vector<std::string> params,
                 json pre, json effects) {
    json p = json::array();
    for (std::size_t i = 0; i < params.size(); ++i) {
      p.push_back({{"name", "p" + std::to_string(i)}, {"value", params[i]}});
    }
    return json{{"id", id},    {"operator", op},     {"agents", agents},
                {"params", p}, {"duration", 0.2},    {"attempts", 3},
                {"pre", pre},  {"effects", effects}, {"path", {"assemble", "m"}}};
  };
  json g = {{"format", "coplan-plan-graph"},
            {"version", 1},
            {"domain", "small"},
            {"problem", "p"},
            {"agents",
             {{{"name", "left_arm"}, {"kind", "Arm"}, {"busy", 0.4}},
              {{"name", "human"}, {"kind", "Person"}, {"busy", 0.4}}}},
            {"initial_state", json::array()},
            {"nodes",
             {node(0, "get", {"left_arm"}, {"left_arm", "LL"}, json::array(),
                   {fact("holding(left_arm, LL)", "true")}),
              node(1, "pass", {"left_arm", "human"}, {"left_arm", "human", "LL"},
                   {fact("holding(left_arm, LL)", "true")},
                   {fact("holding(left_arm, LL)", "false"), fact("has(human, LL)", "true")}),
              node(2, "mount", {"human"}, {"human", "LL"}, {fact("has(human, LL)", "true")},
                   {fact("mounted(LL)", "true")})}},
            {"edges",
             {{{"from", 0}, {"to", 1}, {"kinds", {"causal"}}},
              {{"from", 1}, {"to", 2}, {"kinds", {"causal"}}}}},
            {"ask_points", json::array()},
            {"makespan", 0.6},
            {"critical_path", {0, 1, 2}},
            {"parallelism", 1.0}};
  return g.dump(2);
}

TEST_F(PassReleaseCli, TerminalHumanTakesThePartAndSendsTheRelease) {
  std::string plan = file("pass.json", pass_plan_graph()).string();
  std::string trace = path("t.jsonl");
  Result r = coplan("run " + plan + " --human terminal --trace " + trace, "\n\n");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("> take LL from left_arm? [enter when taken]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("> please mount(human, LL)"), std::string::npos) << r.out;
  std::vector<json> lines = trace_lines(slurp(trace));
  int pull = -1, passed = -1;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i]["event"] == "force") {
      EXPECT_FALSE(lines[i].contains("ignored")) << lines[i];
      EXPECT_EQ(lines[i]["op"], 1);
      pull = static_cast<int>(i);
    }
    if (lines[i]["event"] == "operator_succeeded" && lines[i]["op"] == 1) {
      passed = static_cast<int>(i);
    }
  }
  ASSERT_GE(pull, 0) << slurp(trace);
  EXPECT_GT(passed, pull);
}

TEST_F(PassReleaseCli, TerminalHumanWhoNeverTakesThePartStopsTheRun) {
  std::string plan = file("pass.json", pass_plan_graph()).string();
  Result r = coplan("run " + plan + " --human terminal --trace " + path("t.jsonl"), "f\n");
  EXPECT_EQ(r.status, 130) << r.out << r.err;
  EXPECT_NE(r.out.find("a passed part is taken by pulling it"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(path("t.jsonl")).find(R"("event":"operator_succeeded","op":1)"),
            std::string::npos);
}

// The stool of Test 1 CASE I on the simulator: each of the three passes ends at the person's
// release, with the person busy in it.
TEST_F(PassReleaseCli, StoolOnTheSimulatorEndsEachPassAtItsRelease) {
  std::string trace = path("t.jsonl");
  Result r = coplan("run " + kSource +
                    "/domains/stool/test1_case1.task --backend sim --quiet "
                    "--trace " +
                    trace);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  std::vector<json> lines = trace_lines(slurp(trace));
  std::map<int, double> pulled;
  std::set<int> passes;
  int checked = 0;
  for (const json& e : lines) {
    if (e["event"] == "operator_started" && e["label"].get<std::string>().starts_with("pass(")) {
      passes.insert(e["op"].get<int>());
      EXPECT_EQ(e["agents"], json::array({"left_arm", "human"})) << e;
    }
    if (e["event"] == "force") {
      ASSERT_FALSE(e.contains("ignored")) << e;
      pulled[e["op"].get<int>()] = e["t"].get<double>();
    }
    if (e["event"] == "operator_succeeded" && passes.count(e["op"].get<int>())) {
      int op = e["op"];
      ASSERT_TRUE(pulled.count(op)) << "pass " << op << " ended without a release";
      EXPECT_NEAR(e["t"].get<double>() - pulled[op], 0.3, 1e-6) << e;  // the gripper opens
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3);
  EXPECT_EQ(passes.size(), 3u);
}

}  // namespace pass_release_cli

// The executor under faults (docs/runtime.md, "Late failures" and "Faults and agreement"): a
// retraction never blocks the plan, the backend's world and the executor's agree after it,
// presses that name only an arm are attributed by the part it holds, a lost backend is the run's
// failure, and re-planning starts from the state with running operators' effects assumed.
//
// FaultInvariants runs generated fault scripts (grasp and IK failures, hangs, broken parts, late
// presses naming an operator or only an arm, at random moments) on the four stool problems, on
// the scripted and the simulator backends, with and without re-planning; on the test domains
// (tests/data/domains: the six-part chair, the kitting cell with two rovers and a person) on
// the scripted backend; and on the process backend, played by this test program itself (run
// with COPLAN_FAULT_ROBOT=SPEC, see fault_robot_main), which can also crash or write garbage at
// a scripted moment. It checks: the run ends; a completed run leaves the backend's world at the
// goal (every mounted part mounted, every fitted item fitted, nothing in a gripper or in the
// person's hands) and equal to the executor's; a failed run names an operator whose attempts
// were all spent on injected faults, or the lost backend that was injected; equal seeds give
// equal traces (virtual clock). COPLAN_FAULT_CASES=N runs N cases of each campaign instead of
// the suite's few hundred; cases that broke an invariant are kept, shrunk (shrink_faults) to
// minimal fault scripts, under tests/data/executor/faults/ and replayed by FaultRegressions.
#include "tests/support/fault_campaign.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/replan.hpp"
#include "runtime/session/replanner.hpp"
#include "runtime/session/session.hpp"
#include "runtime/sim/backend.hpp"

namespace coplan::exec::fault_tests {
namespace {

using fault_campaign::Case;
using fault_campaign::case_of;
using fault_campaign::check;
using fault_campaign::FaultRun;
using fault_campaign::file_text;
using fault_campaign::generate;
using fault_campaign::generate_domain;
using fault_campaign::generate_process;
using fault_campaign::injected_of;
using fault_campaign::kSource;
using fault_campaign::run_and_check;
using fault_campaign::run_case;
using fault_campaign::run_cases;
using fault_campaign::setup_of;
using fault_campaign::shrink_faults;
using fault_campaign::signature;
using fault_campaign::Tally;
using nlohmann::json;

// --- the reported reproductions ------------------------------------------------------------

const char* kPressDuringMount =
    R"J({"late_errors":[{"on_start":"mount(human, LL, CF)","delay":1.0,"agent":"left_arm",
                         "operator":"get(left_arm, CF)"}]})J";

TEST(ExecutorFaults, LateErrorDuringADependentOperationIsRedone) {
  for (const std::string backend : {"scripted", "sim"}) {
    FaultRun run = run_case("test1_case1.task", backend, false, kPressDuringMount, 1);
    EXPECT_EQ(run.result.status, RunStatus::completed) << backend << ": " << run.result.report;
    EXPECT_EQ(check(run, {}, backend), "") << backend;
    EXPECT_GE(run.result.summary.retractions, 8) << backend;
  }
}

TEST(ExecutorFaults, PlainLateErrorIsRedoneOnTheSimulator) {
  // get(CF) reported wrong while the left leg is passed: the simulator puts the frame back on
  // its table when the executor retracts the get, so the second get finds it.
  FaultRun run = run_case(
      "test1_case1.task", "sim", false,
      R"J({"late_errors":[{"on_start":"pass(left_arm, human, LL)","delay":1.0,"agent":"left_arm",
                           "operator":"get(left_arm, CF)"}]})J",
      1);
  EXPECT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(check(run, {}, "sim"), "");
  EXPECT_EQ(run.trace.find("part-not-found"), std::string::npos);
}

std::vector<json> events_of(const std::string& trace, const std::string& kind) {
  std::vector<json> out;
  std::istringstream in(trace);
  for (std::string l; std::getline(in, l);) {
    json j = json::parse(l);
    if (j.value("event", "") == kind) out.push_back(j);
  }
  return out;
}

struct Scripted {
  RunResult result;
  std::string trace;
  std::vector<int> backend_world, executor_world;
};

Scripted run_scripted(const Plan& plan, const std::string& script_text,
                      ExecutorOptions options = {}, Replanner* replanner = nullptr) {
  std::string error;
  auto script = backends::parse_fault_script(script_text, error);
  EXPECT_TRUE(script) << error;
  EventLoop loop(ClockMode::virtual_time);
  backends::ScriptedBackend backend(*script, 1);
  EXPECT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, options);
  executor.set_replanner(replanner);
  Scripted out{executor.run(), "", {}, {}};
  out.trace = trace.text();
  out.executor_world = executor.state();
  out.backend_world = backend.world();
  out.backend_world.resize(out.executor_world.size(), 0);
  return out;
}

// The left arm gets the frame and hands it to the right arm, which holds it; the person works
// on it for a long time.
Plan held_frame_plan() {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.init("hand_empty(left_arm)");
  b.op("get", {"left_arm"}, {"CF"}, 2, {"hand_empty(left_arm)"},
       {"holding(left_arm, CF)", "!hand_empty(left_arm)"});
  b.op("hand_over", {"left_arm", "right_arm"}, {"CF"}, 2, {"holding(left_arm, CF)"},
       {"holding(right_arm, CF)", "!holding(left_arm, CF)", "hand_empty(left_arm)"});
  b.op("hold", {"right_arm"}, {"CF"}, 1, {"holding(right_arm, CF)"}, {"held(CF)"});
  b.op("orient", {"human"}, {"CF"}, 20, {"held(CF)"}, {"oriented(CF)"});
  return b.build();
}

int starts_of(const std::string& trace, int op) {
  int n = 0;
  for (const json& e : events_of(trace, "operator_started")) n += e["op"] == op;
  return n;
}

TEST(ExecutorFaults, BarePressOnAnArmHoldingAPartRetractsTheGraspThatTookIt) {
  // At 6 s the right arm holds the frame and is idle (hold ended at 5 s); the press names only
  // the arm. The frame is what is wrong: the get that grasped it goes again, not the hold.
  Scripted run =
      run_scripted(held_frame_plan(), R"J({"late_errors":[{"at":6,"agent":"right_arm"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  auto presses = events_of(run.trace, "error_button");
  ASSERT_EQ(presses.size(), 1u);
  EXPECT_EQ(presses[0]["op"], 0);
  EXPECT_EQ(starts_of(run.trace, 0), 2);
  EXPECT_EQ(run.backend_world, run.executor_world);
}

TEST(ExecutorFaults, BarePressOnAnEmptyIdleArmRetractsItsLastOperator) {
  // At 6 s the left arm is idle and empty: its last operator, the hand-over, goes again (with
  // the hold and the orient that relied on it), and the get stands.
  Scripted run =
      run_scripted(held_frame_plan(), R"J({"late_errors":[{"at":6,"agent":"left_arm"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  auto presses = events_of(run.trace, "error_button");
  ASSERT_EQ(presses.size(), 1u);
  EXPECT_EQ(presses[0]["op"], 1);
  EXPECT_EQ(starts_of(run.trace, 0), 1);
  EXPECT_EQ(run.backend_world, run.executor_world);
}

TEST(ExecutorFaults, TaintedOperatorThatTimesOutWaitsForWhatItReliedOn) {
  // The hand-over hangs; while it runs the get it relied on is reported wrong. When the
  // hand-over times out it goes back behind the get, not before it (which would claim the left
  // arm for an operator that waits on the get: a deadlock).
  ExecutorOptions options;
  options.min_timeout = 0;
  Scripted run = run_scripted(held_frame_plan(),
                              R"J({"hangs":[{"operator":"hand_over","attempts":[1]}],
           "late_errors":[{"on_start":"hand_over","delay":1,"agent":"left_arm","operator":"0"}]})J",
                              options);
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_EQ(starts_of(run.trace, 1), 2);
  EXPECT_EQ(run.backend_world, run.executor_world);
}

TEST(ExecutorFaults, HeldBackSuccessIsUndoneInTheBackend) {
  // The hold finishes after the get it relied on was retracted: its success is held back, the
  // executor tells the backend, and both worlds agree at the end.
  Scripted run = run_scripted(
      held_frame_plan(),
      R"J({"late_errors":[{"on_start":"hold","delay":0.5,"agent":"left_arm","operator":"0"}]})J");
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  EXPECT_GE(events_of(run.trace, "backend_retract").size(), 2u);
  EXPECT_EQ(starts_of(run.trace, 2), 2);
  EXPECT_EQ(run.backend_world, run.executor_world);
}

// A backend whose channel breaks while the hand-over runs.
class LostBackend : public backends::ScriptedBackend {
 public:
  LostBackend() : ScriptedBackend({}, 1) {}
  std::string name() const override { return "robot"; }
  std::string open(EventLoop& loop, const Plan& plan) override {
    loop_ = &loop;
    return ScriptedBackend::open(loop, plan);
  }
  void start(const Operator& op, int attempt) override {
    if (op.id == 1) {
      loop_->post_after(500'000, backend_lost("robot: message 8: malformed"));
      return;
    }
    ScriptedBackend::start(op, attempt);
  }

 private:
  EventLoop* loop_ = nullptr;
};

TEST(ExecutorFaults, LostBackendIsTheRunsFailureAndSpendsNoAttempt) {
  Plan plan = held_frame_plan();
  EventLoop loop(ClockMode::virtual_time);
  LostBackend backend;
  ASSERT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, {});
  RunResult r = executor.run();
  EXPECT_EQ(r.status, RunStatus::failed);
  EXPECT_EQ(r.report, "backend lost (robot): robot: message 8: malformed");
  EXPECT_EQ(r.summary.failures, 0);
  EXPECT_EQ(r.summary.attempts, 2);
  EXPECT_EQ(trace.text().find("operator_failed"), std::string::npos);
}

TEST(ExecutorFaults, SimulatorKillButtonIsTheRunsFailure) {
  FaultRun run = run_case("test1_case1.task", "sim", false, R"J({"sim":{"kill":{"at":5}}})J", 1);
  EXPECT_EQ(run.result.status, RunStatus::failed);
  EXPECT_EQ(run.result.report, "backend lost (sim): sim: kill button pressed");
  EXPECT_EQ(run.result.summary.failures, 0);
}

class StateReplanner : public Replanner {
 public:
  std::optional<Replacement> replan(const ReplanRequest& request) override {
    state = request.state;
    running = request.running;
    Replacement r;
    r.task = "again";
    r.add.push_back(make_operator(request.plan, "fetch", {"right_arm"}, {"RL"}, 1, {}, {}));
    return r;
  }
  std::vector<int> state, running;
};

TEST(ExecutorFaults, ReplanningAssumesTheEffectsOfRunningOperators) {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  b.op("hold", {"left_arm"}, {"CF"}, 20, {}, {"held(CF)"});
  b.op("get", {"right_arm"}, {"RL"}, 1, {}, {"holding(right_arm, RL)"});
  Plan plan = b.build();
  int held = -1;
  for (std::size_t f = 0; f < plan.facts.size(); ++f) {
    if (plan.facts[f] == "held(CF)") held = static_cast<int>(f);
  }
  ASSERT_GE(held, 0);
  ExecutorOptions options;
  options.on_exhausted = OnExhausted::replan;
  StateReplanner replanner;
  Scripted run = run_scripted(plan, R"J({"failures":[{"operator":"get","reason":"ik-failed"}]})J",
                              options, &replanner);
  ASSERT_EQ(run.result.status, RunStatus::completed) << run.result.report;
  ASSERT_EQ(replanner.running, std::vector<int>{0});
  EXPECT_EQ(replanner.state[static_cast<std::size_t>(held)], plan.true_value());
}

// --- a part lost from the gripper while an operator holds it ----------------------------------

// The left arm (the vacuum gripper in the stool scene) gets the frame, holds it up for the
// person, who orients it, and lets go.
Plan left_hold_plan() {
  PlanBuilder b;
  b.agent("left_arm").agent("right_arm").agent("human", "human");
  b.init("hand_empty(left_arm)").init("hand_empty(right_arm)").init("loose(CF)");
  b.op("get", {"left_arm"}, {"left_arm", "CF"}, 6, {"hand_empty(left_arm)", "loose(CF)"},
       {"holding(left_arm, CF)", "!hand_empty(left_arm)", "!loose(CF)"});
  b.op("hold", {"left_arm"}, {"left_arm", "CF"}, 4, {"holding(left_arm, CF)"}, {"held(CF)"});
  b.op("orient", {"human"}, {"human", "CF"}, 4, {"held(CF)"}, {"oriented(CF)"});
  b.op("release", {"left_arm"}, {"left_arm", "CF"}, 3, {"holding(left_arm, CF)", "oriented(CF)"},
       {"!holding(left_arm, CF)", "hand_empty(left_arm)", "!held(CF)"});
  return b.build();
}

// Records what the executor tells the backend it undid.
template <typename Inner>
class Recording : public Inner {
 public:
  using Inner::Inner;
  void retract(const Retraction& r) override {
    retracted.push_back(r.ops);
    Inner::retract(r);
  }
  std::vector<std::vector<int>> retracted;
};

std::vector<json> retractions_in(const std::string& trace) {
  std::vector<json> out;
  std::istringstream in(trace);
  for (std::string l; std::getline(in, l);) {
    json j = json::parse(l);
    if (j.value("event", "") == "operator_retracted") out.push_back(j);
  }
  return out;
}

TEST(ExecutorFaults, PartLostDuringHoldRetractsItsGraspAndTellsTheBackend) {
  // The hold fails with grasp-lost: the frame is not in the gripper any more, so the get that
  // took it is undone like a late error's retraction and the backend hears [get, hold].
  Plan plan = left_hold_plan();
  std::string error;
  auto script = backends::parse_fault_script(
      R"J({"failures":[{"operator":"hold","attempts":[1],"reason":"grasp-lost"}]})J", error);
  ASSERT_TRUE(script) << error;
  EventLoop loop(ClockMode::virtual_time);
  Recording<backends::ScriptedBackend> backend(*script, 1);
  ASSERT_EQ(backend.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, backend, loop, trace, {});
  RunResult r = executor.run();
  ASSERT_EQ(r.status, RunStatus::completed) << r.report;
  ASSERT_EQ(backend.retracted.size(), 1u);
  EXPECT_EQ(backend.retracted[0], (std::vector<int>{0, 1}));
  auto retracted = retractions_in(trace.text());
  ASSERT_EQ(retracted.size(), 1u);
  EXPECT_EQ(retracted[0]["op"], 0);
  EXPECT_EQ(retracted[0]["cause"], 1);
  EXPECT_EQ(retracted[0]["why"], "its part was lost by hold(left_arm, CF)");
  EXPECT_EQ(starts_of(trace.text(), 0), 2);
  EXPECT_EQ(r.summary.failures, 1);  // the hold's; the get is redone, not failed
  std::vector<int> world = backend.world();
  world.resize(executor.state().size(), 0);
  EXPECT_EQ(world, executor.state());
}

TEST(ExecutorFaults, VacuumDropDuringHoldIsRetractedOnTheSimulator) {
  // The vacuum opens half a second into the hold and the arm notices: the frame falls back on
  // the table. The executor retracts the get with the hold, the simulator agrees, the get runs
  // again and the run completes with both worlds equal.
  Plan plan = left_hold_plan();
  std::string error;
  auto backend = sim::make_sim_backend(
      R"J({"sim":{"vacuum_open":[{"arm":"left_arm","on_start":"hold(left_arm, CF)",
                                  "attempts":[1],"delay":0.5,"detected":true}]}})J",
      1, error);
  ASSERT_TRUE(backend) << error;
  std::vector<std::vector<int>> told;
  struct Spy : Backend {
    Backend& inner;
    std::vector<std::vector<int>>& told;
    Spy(Backend& b, std::vector<std::vector<int>>& t) : inner(b), told(t) {}
    std::string name() const override { return inner.name(); }
    bool supports_virtual_clock() const override { return true; }
    std::string open(EventLoop& l, const Plan& p) override { return inner.open(l, p); }
    void start(const Operator& o, int a) override { inner.start(o, a); }
    void cancel(int o, int a) override { inner.cancel(o, a); }
    void ask(const AskPoint& a) override { inner.ask(a); }
    void retract(const Retraction& r) override {
      told.push_back(r.ops);
      inner.retract(r);
    }
  } spy(*backend, told);
  EventLoop loop(ClockMode::virtual_time);
  ASSERT_EQ(spy.open(loop, plan), "");
  Trace trace;
  Executor executor(plan, spy, loop, trace, {});
  RunResult r = executor.run();
  ASSERT_EQ(r.status, RunStatus::completed) << r.report << "\n" << trace.text();
  ASSERT_FALSE(told.empty());
  EXPECT_EQ(told[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(starts_of(trace.text(), 0), 2);
  auto* s = dynamic_cast<sim::SimBackend*>(backend.get());
  ASSERT_NE(s, nullptr);
  std::map<std::string, std::string> facts = s->facts();
  for (std::size_t f = 0; f < plan.facts.size(); ++f) {
    const std::string& fact = plan.facts[f];
    if (!fact.starts_with("holding(") && !fact.starts_with("held(")) continue;
    auto it = facts.find(fact);
    std::string sim_value = it == facts.end() ? "false" : it->second;
    EXPECT_EQ(sim_value, plan.values[static_cast<std::size_t>(executor.state()[f])]) << fact;
  }
}

// Runs a campaign: COPLAN_FAULT_CASES=N cases (default `suite`) from COPLAN_FAULT_FIRST=K.
void campaign(const char* name, int suite, Case (*gen)(std::uint64_t)) {
  int cases = suite;
  if (const char* n = std::getenv("COPLAN_FAULT_CASES")) cases = std::atoi(n);
  int first = 0;
  if (const char* n = std::getenv("COPLAN_FAULT_FIRST")) first = std::atoi(n);
  auto t0 = std::chrono::steady_clock::now();
  Tally t;
  run_cases(gen, first, cases, t);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Cases listed in open_violations.txt are known defects: reported, not failed. A listed case
  // that keeps the invariants now fails the test, so the list only ever shrinks.
  std::set<int> open;
  std::ifstream list(std::string(kSource) + "/tests/data/executor/faults/open_violations.txt");
  for (std::string line; std::getline(list, line);) {
    std::istringstream in(line);
    std::string campaign_name;
    int id = -1;
    if (line.starts_with("#") || !(in >> campaign_name >> id)) continue;
    if (campaign_name == std::string(name).substr(0, std::string(name).find(' '))) open.insert(id);
  }
  int unexpected = 0;
  for (const auto& [id, why] : t.violating) {
    if (open.count(id)) {
      std::cout << "open violation, case " << id << ": " << why << "\n";
    } else {
      ++unexpected;
      ADD_FAILURE() << why << "\n  case " << id;
    }
  }
  for (int id : open) {
    if (id >= first && id < first + cases && !t.violating.count(id)) {
      ADD_FAILURE() << "case " << id << " keeps the invariants now: remove it from "
                    << "tests/data/executor/faults/open_violations.txt";
    }
  }
  std::ostringstream summary;
  summary << name << ": " << cases << " cases in " << s << " s (" << cases / s << " runs/s), "
          << t.violations << " violations";
  for (const auto& [k, n] : t.outcomes) summary << "\n  " << k << ": " << n;
  std::cout << summary.str() << "\n";
  EXPECT_EQ(unexpected, 0);
}

TEST(FaultInvariants, GeneratedFaultScriptsKeepTheInvariants) {
  campaign("stool", 240, generate);
}

TEST(FaultInvariants, TestDomainsKeepTheInvariants) {
  campaign("chair and kitting", 120, generate_domain);
}

TEST(FaultInvariants, ProcessBackendKeepsTheInvariants) {
  campaign("process", 30, generate_process);
}

TEST(FaultShrink, ShrinksToTheEntriesThatMatter) {
  // A generated case with many entries, and a failure that needs exactly one of them (the
  // press naming the get) and its agent.
  json faults = generate(41).faults;
  faults["late_errors"].push_back(
      {{"agent", "left_arm"}, {"at", 12.3456}, {"operator", "get(left_arm, CF)"}});
  faults["failures"].push_back({{"operator", "get"}, {"reason", "ik-failed"}, {"after", 0.5}});
  int tries = 0;
  json shrunk = shrink_faults(faults, [&](const json& f) {
    ++tries;
    for (const json& e : f.value("late_errors", json::array())) {
      if (e.value("operator", "") == "get(left_arm, CF)" && e.contains("agent") &&
          e.value("at", 0.0) > 10) {
        return true;
      }
    }
    return false;
  });
  EXPECT_EQ(shrunk.dump(),
            R"J({"late_errors":[{"agent":"left_arm","at":12.3,"operator":"get(left_arm, CF)"}]})J");
  EXPECT_GT(tries, 5);
}

// A generated case named CAMPAIGN:N as a kept case, with its violation as "pre_fix"; null when
// `name` names no campaign.
json generated_case(const std::string& name) {
  std::map<std::string, Case (*)(std::uint64_t)> gens = {
      {"stool", generate}, {"domain", generate_domain}, {"process", generate_process}};
  auto colon = name.find(':');
  if (colon == std::string::npos || !gens.count(name.substr(0, colon))) return nullptr;
  int id = std::stoi(name.substr(colon + 1));
  Case c = gens[name.substr(0, colon)](static_cast<std::uint64_t>(id) + 1);
  json j = json::parse(describe(c));
  j["pre_fix"] = {{"violation", run_and_check(c, false)}};
  return j;
}

// By hand: COPLAN_FAULT_SHRINK=CASE.json prints the case with its fault script shrunk, keeping
// its violation of the invariants (with "pre_fix" in the file: on that code path, e.g. the
// replanner without the fit check) or else everything its trace shows (signature).
// COPLAN_FAULT_SHRINK=stool:N (or domain:N, process:N) shrinks generated case N keeping its
// violation, and prints it ready to be kept as a regression file.
TEST(FaultShrink, ShrinkAGivenCase) {
  const char* path = std::getenv("COPLAN_FAULT_SHRINK");
  if (!path) GTEST_SKIP() << "set COPLAN_FAULT_SHRINK=CASE.json to shrink a kept case";
  json j = generated_case(path);
  if (j.is_null()) j = json::parse(file_text(path));
  Case c = case_of(j);
  bool fit = !j.contains("pre_fix") || j["pre_fix"].value("fit", true);
  std::string violation = j.contains("pre_fix") ? j["pre_fix"].value("violation", "") : "";
  std::set<std::string> want = signature(run_case(setup_of(c)));
  json shrunk = shrink_faults(c.faults, [&](const json& f) {
    Case t = c;
    t.faults = f;
    if (!violation.empty()) {
      return run_and_check(t, false, nullptr, fit).starts_with(violation);
    }
    FaultRun run = run_case(setup_of(t));
    if (!check(run, injected_of(t), t.backend).empty()) return false;
    std::set<std::string> got = signature(run);
    return std::includes(got.begin(), got.end(), want.begin(), want.end());
  });
  j["faults"] = shrunk;
  std::cout << j.dump(1) << "\n";
}

TEST(FaultRegressions, KeptCasesKeepTheInvariants) {
  auto dir = std::filesystem::path(kSource) / "tests/data/executor/faults";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    json j = json::parse(file_text(entry.path().string()));
    Case c = case_of(j);
    std::string why = run_and_check(c, true);
    EXPECT_EQ(why, "") << entry.path().filename();
    if (j.contains("expect")) {
      FaultRun run = run_case(setup_of(c));
      EXPECT_EQ(to_string(run.result.status), j["expect"].get<std::string>())
          << entry.path().filename() << ": " << run.result.report;
    }
    // The case still shows its violation on the code path it was kept for.
    if (j.contains("pre_fix")) {
      std::string before = run_and_check(c, false, nullptr, j["pre_fix"].value("fit", true));
      EXPECT_TRUE(before.starts_with(j["pre_fix"].value("violation", "?")))
          << entry.path().filename() << ": " << before;
    }
    ++n;
  }
  EXPECT_GE(n, 1);
}

}  // namespace
}  // namespace coplan::exec::fault_tests

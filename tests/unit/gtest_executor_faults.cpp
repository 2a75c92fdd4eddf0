// The executor under faults (docs/runtime.md, "Late failures" and "Faults and agreement"): a
// retraction never blocks the plan, the backend's world and the executor's agree after it,
// presses that name only an arm are attributed by the part it holds, a lost backend is the run's
// failure, and re-planning starts from the state with running operators' effects assumed.
//
// FaultInvariants runs generated fault scripts (grasp and IK failures, hangs, broken parts, late
// presses naming an operator or only an arm, at random moments) on the four stool problems, on
// the scripted and the simulator backends, with and without re-planning, and checks: the run
// ends; a completed run leaves the backend's world at the goal (every mounted part mounted,
// nothing in a gripper or in the person's hands) and equal to the executor's; a failed run names
// an operator whose attempts were all spent on injected faults; equal seeds give equal traces.
// COPLAN_FAULT_CASES=N runs N cases instead of the suite's few hundred; cases that break an
// invariant are kept, shrunk, under tests/data/executor/faults/ and replayed by FaultRegressions.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/session/session.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/sim/backend.hpp"

namespace coplan::exec::fault_tests {
namespace {

using nlohmann::json;

const std::string kSource = COPLAN_SOURCE_DIR;

const bool kSimRegistered = [] {
  session::register_backend("sim", [](const session::RunConfig& c, std::string& error) {
    return sim::make_sim_backend(c.faults_text, c.seed, error);
  });
  return true;
}();

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// --- one run through the session, with the backend's world captured at its end ---------------

// The backend's final world as fact name -> value, read when the session closes it.
class Capture : public Backend {
 public:
  Capture(std::unique_ptr<Backend> inner, std::map<std::string, std::string>& out,
          std::vector<std::string>& facts)
      : inner_(std::move(inner)), out_(out), facts_(facts) {}
  std::string name() const override { return inner_->name(); }
  bool supports_virtual_clock() const override { return inner_->supports_virtual_clock(); }
  std::string open(EventLoop& loop, const Plan& plan) override { return inner_->open(loop, plan); }
  void start(const Operator& op, int attempt) override { inner_->start(op, attempt); }
  void cancel(int op, int attempt) override { inner_->cancel(op, attempt); }
  void ask(const AskPoint& ask) override { inner_->ask(ask); }
  void retract(const Retraction& r) override { inner_->retract(r); }
  std::vector<bn::Network> preference_models() const override {
    return inner_->preference_models();
  }
  void close() override {
    if (auto* s = dynamic_cast<sim::SimBackend*>(inner_.get())) {
      out_ = s->facts();
    } else if (auto* b = dynamic_cast<backends::ScriptedBackend*>(inner_.get())) {
      const std::vector<int>& w = b->world();
      for (std::size_t f = 0; f < w.size() && f < facts_.size(); ++f) {
        out_[facts_[f]] = values_[static_cast<std::size_t>(w[f])];
      }
    }
    inner_->close();
  }
  void set_names(const Plan& plan) {
    facts_ = plan.facts;
    values_ = plan.values;
  }

 private:
  std::unique_ptr<Backend> inner_;
  std::map<std::string, std::string>& out_;
  std::vector<std::string>& facts_;
  std::vector<std::string> values_;
};

struct FaultRun {
  RunResult result;
  std::string trace;
  std::string error;
  std::map<std::string, std::string> backend_world;   // fact -> value
  std::map<std::string, std::string> executor_world;  // fact -> value
  std::vector<std::string> mounted;                   // parts the plan mounts
};

struct Problem {
  std::string file;
  std::string plan_text;
};

const Problem& problem(const std::string& file) {
  static std::map<std::string, Problem> cache;
  auto it = cache.find(file);
  if (it != cache.end()) return it->second;
  auto r = planner::compile_files({kSource + "/domains/stool/" + file});
  EXPECT_TRUE(r.graph) << file;
  Problem p{file, r.graph ? ir::write_plan_graph(*r.graph) : "{}"};
  return cache.emplace(file, std::move(p)).first->second;
}

FaultRun run_case(const std::string& file, const std::string& backend, bool replan,
                  const std::string& faults, std::uint64_t seed) {
  session::RunConfig config;
  config.plan_text = problem(file).plan_text;
  config.faults_text = faults;
  config.backend = backend;
  config.seed = seed;
  if (replan) {
    config.options.on_exhausted = OnExhausted::replan;
    config.task_files = {kSource + "/domains/stool/" + file};
  }
  FaultRun out;
  std::vector<std::string> names;
  Capture* capture = nullptr;
  Executor* executor = nullptr;
  auto wrap = [&](std::unique_ptr<Backend> inner) -> std::unique_ptr<Backend> {
    auto c = std::make_unique<Capture>(std::move(inner), out.backend_world, names);
    capture = c.get();
    return c;
  };
  auto on_executor = [&](Executor* e) {
    if (e) {
      executor = e;
      return;
    }
    // After the run, before the backend is closed: the executor's world and its names.
    const Plan& plan = executor->plan();
    for (std::size_t f = 0; f < executor->state().size(); ++f) {
      out.executor_world[plan.facts[f]] =
          plan.values[static_cast<std::size_t>(executor->state()[f])];
    }
    for (const Operator& o : plan.ops) {
      if (o.name == "mount" && !o.params.empty()) out.mounted.push_back(o.params[1].second);
    }
    capture->set_names(plan);
  };
  session::SessionResult s = session::run_session(config, nullptr, on_executor, wrap);
  out.error = s.error;
  out.result = s.run;
  out.trace = s.trace;
  return out;
}

// --- the invariants -----------------------------------------------------------------------------

// The reasons the case's faults can produce for an operator.
struct Injected {
  std::set<std::string> reasons{"timeout", "human-error"};
};

// Returns "" when the run keeps every invariant, else what is wrong.
std::string check(const FaultRun& run, const Injected& injected, const std::string& backend) {
  if (!run.error.empty()) return "did not start: " + run.error;
  const std::string& report = run.result.report;
  if (run.result.status == RunStatus::failed) {
    if (report.starts_with("blocked") || report.starts_with("nothing can run")) {
      return "blocked: " + report;
    }
    auto open = report.find(" attempts (");
    if (open == std::string::npos || report.back() != ')') return "unexpected report: " + report;
    std::string reasons = report.substr(open + 11, report.size() - open - 12);
    std::stringstream in(reasons);
    for (std::string r; std::getline(in, r, ',');) {
      if (r.starts_with(" ")) r.erase(0, 1);
      if (!injected.reasons.count(r))
        return "failed on a reason no fault gave (" + r + "): " + report;
    }
    return "";
  }
  if (run.result.status != RunStatus::completed) return "status " + to_string(run.result.status);
  const auto& world = run.backend_world;
  auto value = [&](const std::string& fact) {
    auto it = world.find(fact);
    return it == world.end() ? std::string("false") : it->second;
  };
  for (const std::string& p : run.mounted) {
    if (value("mounted(" + p + ")") != "true") return "completed but " + p + " is not mounted";
  }
  for (const auto& [fact, v] : world) {
    if ((fact.starts_with("holding(") || fact.starts_with("has(")) && v == "true") {
      auto it = run.executor_world.find(fact);
      return "completed but " + fact + " in the " + backend +
             " world (executor: " + (it == run.executor_world.end() ? "-" : it->second) + ")";
    }
  }
  for (const auto& [fact, v] : world) {
    auto it = run.executor_world.find(fact);
    std::string mine = it == run.executor_world.end() ? "false" : it->second;
    if (backend == "sim" && fact.starts_with("position(")) {
      if (mine != v) return "position differs: " + fact + " executor " + mine + ", sim " + v;
      continue;
    }
    if (mine != v) return "worlds differ: " + fact + " executor " + mine + ", backend " + v;
  }
  return "";
}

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

// --- generated fault scripts ----------------------------------------------------------------

struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
  }
  bool chance(double p) { return uniform(0, 1) < p; }
};

struct Case {
  std::string problem;
  std::string backend;
  bool replan = false;
  std::uint64_t seed = 1;
  json faults;
};

const std::vector<std::string> kProblems = {"test1_case1.task", "test1_case2.task",
                                            "test2_case1.task", "test2_case2.task"};

Case generate(std::uint64_t seed) {
  Rng rng{seed * 0xA24BAED4963EE407ULL + 1};
  Case c;
  c.seed = seed;
  c.problem = kProblems[static_cast<std::size_t>(rng.below(4))];
  c.backend = rng.chance(0.5) ? "sim" : "scripted";
  c.replan = rng.chance(0.5);
  std::string error;
  auto plan = parse_plan(problem(c.problem).plan_text, error);
  std::vector<std::string> labels, robot_labels;
  for (const Operator& o : plan->ops) {
    labels.push_back(o.label);
    if (!plan->is_human(o.agents.front())) robot_labels.push_back(o.label);
  }
  auto pick = [&](const std::vector<std::string>& from) {
    return from[static_cast<std::size_t>(rng.below(static_cast<int>(from.size())))];
  };
  auto attempts = [&] {
    json a = json::array();
    for (int k = 1; k <= 3; ++k) {
      if (rng.chance(0.5)) a.push_back(k);
    }
    if (a.empty()) a.push_back(1 + rng.below(3));
    return a;
  };
  const char* reasons[] = {"grasp-lost", "ik-failed", "grasp-missed"};
  json f = json::object();
  int failures = rng.below(3);
  for (int i = 0; i < failures; ++i) {
    json e = {{"operator", pick(robot_labels)}, {"reason", reasons[rng.below(3)]}};
    if (rng.chance(0.8)) e["attempts"] = attempts();
    if (rng.chance(0.3)) e["after"] = rng.uniform(0.2, 2.0);
    f["failures"].push_back(e);
  }
  if (rng.chance(0.3)) {
    json a = json::array({1});
    if (rng.chance(0.3)) a.push_back(2);
    f["hangs"].push_back({{"operator", pick(labels)}, {"attempts", a}});
  }
  int presses = rng.below(3);
  const char* arms[] = {"left_arm", "right_arm"};
  for (int i = 0; i < presses; ++i) {
    json e = {{"agent", arms[rng.below(2)]}};
    if (rng.chance(0.6)) {
      e["on_start"] = pick(labels);
      e["delay"] = rng.uniform(0.0, 8.0);
    } else {
      e["at"] = rng.uniform(0.0, 60.0);
    }
    if (rng.chance(0.5)) e["operator"] = pick(robot_labels);
    f["late_errors"].push_back(e);
  }
  if (c.backend == "sim" && rng.chance(0.3)) {
    const char* parts[] = {"CF", "LL", "RL", "TO"};
    f["sim"]["broken"].push_back(parts[rng.below(4)]);
  }
  c.faults = f;
  return c;
}

Injected injected_of(const Case& c) {
  Injected in;
  for (const json& e : c.faults.value("failures", json::array())) in.reasons.insert(e["reason"]);
  return in;
}

std::string describe(const Case& c) {
  json j = {{"problem", c.problem},
            {"backend", c.backend},
            {"replan", c.replan},
            {"seed", c.seed},
            {"faults", c.faults}};
  return j.dump();
}

std::string run_and_check(const Case& c, bool twice, std::string* outcome = nullptr) {
  FaultRun run = run_case(c.problem, c.backend, c.replan, c.faults.dump(), c.seed);
  std::string why = check(run, injected_of(c), c.backend);
  if (outcome) {
    *outcome = run.result.status == RunStatus::completed ? "completed"
               : run.result.report.starts_with("operator")
                   ? "failed: attempts exhausted"
                   : "failed: " + run.result.report.substr(0, 20);
  }
  if (why.empty() && twice) {
    FaultRun again = run_case(c.problem, c.backend, c.replan, c.faults.dump(), c.seed);
    if (again.trace != run.trace) why = "the same seed gave another trace";
  }
  return why;
}

TEST(FaultInvariants, GeneratedFaultScriptsKeepTheInvariants) {
  int cases = 240;
  if (const char* n = std::getenv("COPLAN_FAULT_CASES")) cases = std::atoi(n);
  std::map<std::string, int> outcomes;
  auto t0 = std::chrono::steady_clock::now();
  int bad = 0;
  int first = 0;
  if (const char* n = std::getenv("COPLAN_FAULT_FIRST")) first = std::atoi(n);
  for (int i = first; i < first + cases; ++i) {
    Case c = generate(static_cast<std::uint64_t>(i) + 1);
    std::string outcome;
    std::string why = run_and_check(c, i % 8 == 0, &outcome);
    ++outcomes[c.backend + (c.replan ? "+replan " : " ") + outcome];
    if (!why.empty() && ++bad <= 5) ADD_FAILURE() << why << "\n  case " << describe(c);
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream summary;
  summary << cases << " cases in " << s << " s (" << cases / s << " runs/s)";
  for (const auto& [k, n] : outcomes) summary << "\n  " << k << ": " << n;
  std::cout << summary.str() << "\n";
  EXPECT_EQ(bad, 0);
}

TEST(FaultRegressions, KeptCasesKeepTheInvariants) {
  auto dir = std::filesystem::path(kSource) / "tests/data/executor/faults";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    json j = json::parse(file_text(entry.path().string()));
    Case c;
    c.problem = j.at("problem");
    c.backend = j.at("backend");
    c.replan = j.value("replan", false);
    c.seed = j.value("seed", 1);
    c.faults = j.at("faults");
    std::string why = run_and_check(c, true);
    EXPECT_EQ(why, "") << entry.path().filename();
    if (j.contains("expect")) {
      FaultRun run = run_case(c.problem, c.backend, c.replan, c.faults.dump(), c.seed);
      EXPECT_EQ(to_string(run.result.status), j["expect"].get<std::string>())
          << entry.path().filename() << ": " << run.result.report;
    }
    ++n;
  }
  EXPECT_GE(n, 1);
}

}  // namespace
}  // namespace coplan::exec::fault_tests

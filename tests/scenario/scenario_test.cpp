// End-to-end scenarios: the paper's Test 1 and Test 2 cases planned from domains/stool and run
// on the Baxter simulator through `coplan run ... --backend sim --trace`, as a user would, and
// checked from the trace (who gets, passes, holds and mounts; what the person gets themselves;
// overlapping arm operators; the error button while the other arm takes a leg; the broken frame
// discarded and its spare fetched; retries), plus the simulated human's preference feedback
// reaching the saved models. Virtual clock, seeded. domains/stool/README.md maps each test to
// the paper's case.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/sim/human.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSource = COPLAN_SOURCE_DIR;
const std::string kCoplan = COPLAN_BINARY;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  fs::path dir = fs::path(testing::TempDir()) / ("coplan_scenario_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// One operator attempt as the trace shows it.
struct Interval {
  int op = -1, attempt = 0;
  std::string label, agent, outcome;  // outcome: succeeded, failed, cancelled, "" (running)
  double start = 0, end = -1;
};

struct CliRun {
  int exit_code = -1;
  std::string output, trace_text;
  std::vector<json> trace;
  std::vector<Interval> intervals;

  const json& summary() const { return trace.back(); }
  std::vector<const Interval*> of(const std::string& label) const {
    std::vector<const Interval*> out;
    for (const Interval& i : intervals) {
      if (i.label == label) out.push_back(&i);
    }
    return out;
  }
  bool succeeded(const std::string& label) const {
    for (const Interval* i : of(label)) {
      if (i->outcome == "succeeded") return true;
    }
    return false;
  }
  std::vector<const json*> events(const std::string& name) const {
    std::vector<const json*> out;
    for (const json& j : trace) {
      if (j.value("event", "") == name) out.push_back(&j);
    }
    return out;
  }
  // The simulator's notes whose text contains `what`.
  std::vector<const json*> notes(const std::string& what) const {
    std::vector<const json*> out;
    for (const json* n : events("note")) {
      if (n->value("text", "").find(what) != std::string::npos) out.push_back(n);
    }
    return out;
  }
  // The attempts of operators whose label starts with `prefix`, e.g. "get(right_arm, ".
  std::vector<const Interval*> starting(const std::string& prefix) const {
    std::vector<const Interval*> out;
    for (const Interval& i : intervals) {
      if (i.label.starts_with(prefix)) out.push_back(&i);
    }
    return out;
  }
};

void read_intervals(CliRun& r) {
  std::map<std::pair<int, int>, std::size_t> open;
  std::map<int, int> attempt_of;
  for (const json& j : r.trace) {
    std::string e = j.value("event", "");
    int op = j.value("op", -1);
    if (e == "operator_started") {
      Interval i;
      i.op = op;
      i.attempt = j["attempt"].get<int>();
      i.label = j["label"].get<std::string>();
      i.agent = j["agents"][0].get<std::string>();
      i.start = j["t"].get<double>();
      attempt_of[op] = i.attempt;
      open[{op, i.attempt}] = r.intervals.size();
      r.intervals.push_back(i);
    } else if (e == "operator_succeeded" || e == "operator_failed" || e == "operator_cancelled" ||
               e == "operator_retracted") {
      auto it = open.find({op, j.value("attempt", attempt_of[op])});
      if (it == open.end()) continue;
      Interval& i = r.intervals[it->second];
      i.end = j["t"].get<double>();
      i.outcome = e.substr(9);
      open.erase(it);
    }
  }
}

CliRun coplan_run(const std::string& name, const std::string& args) {
  fs::path dir = scratch(name);
  std::string trace = (dir / "trace.jsonl").string();
  std::string out = (dir / "out.txt").string();
  std::string cmd =
      kCoplan + " run " + args + " --backend sim --trace " + trace + " > " + out + " 2>&1";
  CliRun r;
  int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_file(out);
  r.trace_text = read_file(trace);
  std::istringstream lines(r.trace_text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) r.trace.push_back(json::parse(line));
  }
  if (r.trace.empty()) r.trace.push_back(json::object());
  read_intervals(r);
  return r;
}

std::string stool(const std::string& problem) {
  return kSource + "/domains/stool/" + problem;
}

double overlap(const Interval& a, const Interval& b) {
  return std::min(a.end, b.end) - std::max(a.start, b.start);
}

// The arm that performed the first successful operator `name(ARM, part...)`, or "".
std::string arm_of(const CliRun& r, const std::string& name, const std::string& rest) {
  for (const Interval& i : r.intervals) {
    if (i.outcome == "succeeded" && i.label.starts_with(name + "(") &&
        i.label.ends_with(", " + rest + ")")) {
      return i.agent;
    }
  }
  return "";
}

TEST(Test1, CaseOneTheRobotBringsEveryPartAndHoldsTheFrame) {
  CliRun r = coplan_run("t1c1", stool("test1_case1.task") + " --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  // The frame: got by the left arm, handed over, held up by the right arm (Fig. 7(a)-(c)).
  EXPECT_TRUE(r.succeeded("get(left_arm, CF)")) << r.trace_text;
  EXPECT_TRUE(r.succeeded("hand_over(left_arm, right_arm, CF)"));
  EXPECT_TRUE(r.succeeded("hold(right_arm, CF)"));
  EXPECT_TRUE(r.succeeded("orient(human, CF)"));
  // Every other part is out of reach: an arm gets it and passes it, the person mounts it.
  for (const std::string p : {"LL", "RL", "TO"}) {
    std::string arm = arm_of(r, "get", p);
    EXPECT_EQ(arm, "left_arm") << p;  // the holding arm is busy; the side table is on the left
    EXPECT_TRUE(r.succeeded("pass(" + arm + ", human, " + p + ")")) << p;
    EXPECT_TRUE(r.succeeded("mount(human, " + p + ", CF)")) << p;
    EXPECT_TRUE(r.of("take(human, " + p + ")").empty()) << p;
  }
  EXPECT_TRUE(r.succeeded("release(right_arm, CF)"));
  EXPECT_TRUE(r.events("operator_failed").empty());
  // The right arm holds the frame up from its hold to its release, the whole time the left arm
  // passes the other parts. Getting the left leg needs nothing of the frame, so the left arm
  // starts it as soon as it is free, while the right arm is still lifting the frame (Fig. 3,
  // steps 2-5: an operator starts when its preconditions hold).
  const Interval* hold = r.of("hold(right_arm, CF)").front();
  const Interval* release = r.of("release(right_arm, CF)").front();
  for (const Interval& i : r.intervals) {
    if (i.agent != "left_arm" || i.start < hold->start) continue;
    if (i.label.starts_with("pass(")) {
      EXPECT_GE(i.start, hold->end) << i.label;
    }
    EXPECT_LE(i.end, release->start) << i.label;
  }
  EXPECT_LT(r.of("get(left_arm, LL)").front()->start, hold->end) << r.trace_text;
  // True concurrency: the left arm brings the right leg while the person mounts the left one.
  EXPECT_GT(overlap(*r.of("get(left_arm, RL)").front(), *r.of("mount(human, LL, CF)").front()), 1.0)
      << r.trace_text;
}

TEST(Test1, CaseTwoThePersonTakesTheLegsTheRobotPassesAndHolds) {
  CliRun r = coplan_run("t1c2", stool("test1_case2.task") + " --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  for (const std::string p : {"LL", "RL"}) {
    EXPECT_TRUE(r.succeeded("take(human, " + p + ")")) << p;
    EXPECT_EQ(arm_of(r, "get", p), "") << p;  // the robot does not intervene
    EXPECT_TRUE(r.succeeded("mount(human, " + p + ", CF)")) << p;
  }
  EXPECT_NE(arm_of(r, "get", "CF"), "");
  EXPECT_NE(arm_of(r, "hold", "CF"), "");
  std::string top = arm_of(r, "get", "TO");
  EXPECT_NE(top, "");
  EXPECT_TRUE(r.succeeded("pass(" + top + ", human, TO)"));
  EXPECT_TRUE(r.succeeded("mount(human, TO, CF)"));
  EXPECT_TRUE(r.of("take(human, CF)").empty());
  EXPECT_TRUE(r.of("take(human, TO)").empty());
  // No arm operator touches a leg: the robot does not intervene while the person gets them.
  for (const Interval& i : r.intervals) {
    if (i.agent == "human") continue;
    EXPECT_FALSE(i.label.ends_with(", LL)") || i.label.ends_with(", RL)")) << i.label;
  }
  // The frame is held up from its hold to its release, over both legs' mounting.
  std::string holder = arm_of(r, "hold", "CF");
  const Interval* hold = r.of("hold(" + holder + ", CF)").front();
  auto release = r.of("release(" + holder + ", CF)");
  ASSERT_EQ(release.size(), 1u) << r.trace_text;
  for (const std::string p : {"LL", "RL"}) {
    const Interval* mount = r.of("mount(human, " + p + ", CF)").front();
    EXPECT_LE(hold->end, mount->start) << p;
    EXPECT_GE(release[0]->start, mount->end) << p;
    EXPECT_LT(r.of("take(human, " + p + ")").front()->end, mount->start + 1e-9) << p;
  }
  EXPECT_TRUE(r.events("operator_failed").empty());
}

// Test 2 CASE I from the planner's own plan in the paper's Test 2 cell: the parts' table in
// front of the robot, where both arms reach it (domains/stool/test2_case1.task, scene
// stool_paper). No hand-over is needed: the left arm gets the frame and holds it up while the
// right arm gets the left leg, and then passes the legs and the top. The frame is broken: the
// person notices it while orienting it and presses the left arm's button; the right arm has the
// left leg by then, and keeps it (its get is not run again); the broken frame goes into the
// discard bin and the left arm takes the spare frame; the assembly completes.
TEST(Test2, CaseOneFromThePlannersPlanTheLegIsKeptAndTheSpareFrameFetched) {
  CliRun r = coplan_run("t2c1_planned", stool("test2_case1.task") + " --seed 1 --faults " +
                                            stool("faults/test2_case1.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  // The paper's shape: the left arm gets and holds the frame, nothing is handed over, the right
  // arm brings every other part, the person mounts them and takes nothing themselves.
  EXPECT_TRUE(r.starting("hand_over(").empty()) << r.trace_text;
  auto cf = r.of("get(left_arm, CF)");
  ASSERT_EQ(cf.size(), 2u) << r.trace_text;
  auto holds = r.of("hold(left_arm, CF)");
  ASSERT_FALSE(holds.empty()) << r.trace_text;
  for (const std::string p : {"LL", "RL", "TO"}) {
    auto get = r.of("get(right_arm, " + p + ")");
    ASSERT_EQ(get.size(), 1u) << p << "\n" << r.trace_text;  // the legs and the top kept
    EXPECT_EQ(get[0]->outcome, "succeeded") << p;
    EXPECT_TRUE(r.succeeded("pass(right_arm, human, " + p + ")")) << p;
    EXPECT_TRUE(r.succeeded("mount(human, " + p + ", CF)")) << p;
    EXPECT_TRUE(r.of("take(human, " + p + ")").empty()) << p;
  }
  // Both arms at work at once: the right arm takes the left leg while the left arm gets the
  // frame.
  const Interval* leg = r.of("get(right_arm, LL)").front();
  EXPECT_GT(overlap(*cf[0], *leg), 1.0) << r.trace_text;
  // The report: on the left arm, naming its get of the frame, after the frame was held up for
  // the person and while they orient it.
  auto buttons = r.events("error_button");
  ASSERT_EQ(buttons.size(), 1u) << r.trace_text;
  const json& press = *buttons[0];
  double t = press["t"].get<double>();
  EXPECT_EQ(press["agent"], "left_arm");
  EXPECT_EQ(press["op"], cf[0]->op);
  EXPECT_LT(holds[0]->end, t);
  const Interval* orient = r.of("orient(human, CF)").front();
  EXPECT_LT(orient->start, t);
  // The right arm has the left leg when the person presses (got, not yet passed: the person is
  // busy with the frame) and keeps it: it passes it once the new frame is oriented.
  EXPECT_LT(leg->end, t);
  auto pass_leg = r.of("pass(right_arm, human, LL)");
  ASSERT_FALSE(pass_leg.empty());
  EXPECT_GT(pass_leg.front()->start, t);
  // The broken frame goes into the discard bin when the person notices it; the spare (its own
  // marker, on the table) is what the left arm takes the second time.
  auto discarded = r.notes("the person puts the broken CF (marker 11) in the discard bin");
  ASSERT_EQ(discarded.size(), 1u) << r.trace_text;
  EXPECT_NE(
      (*discarded[0])["text"].get<std::string>().find("its spare (marker 21) lies on the table"),
      std::string::npos);
  EXPECT_LE((*discarded[0])["t"].get<double>(), t);
  EXPECT_GE(cf[1]->start, t);
  EXPECT_EQ(cf[1]->outcome, "succeeded");
  EXPECT_EQ(r.of("hold(left_arm, CF)").back()->outcome, "succeeded");
  const Interval* reoriented = r.of("orient(human, CF)").back();
  EXPECT_GE(reoriented->start, cf[1]->end);
  EXPECT_GE(pass_leg.back()->start, reoriented->end - 1e-9);
  // Then the legs and the top go on the new frame and the left arm lets go of it.
  auto release = r.of("release(left_arm, CF)");
  ASSERT_EQ(release.size(), 1u);
  EXPECT_EQ(release[0]->outcome, "succeeded");
  for (const std::string p : {"LL", "RL", "TO"}) {
    const Interval* mount = r.of("mount(human, " + p + ", CF)").back();
    EXPECT_GE(mount->start, reoriented->end) << p;
    EXPECT_LE(mount->end, release[0]->start) << p;
  }
  EXPECT_EQ(r.events("operator_failed").size(), 1u);  // the frame's get, reported wrong
  EXPECT_NE(r.output.find("fault script: 1 entry, all fired"), std::string::npos) << r.output;
}

// Test 2 CASE II from the planner's own plan (the Test 1 cell: the left arm, with the vacuum
// gripper, brings the legs): the vacuum gripper opens while the left arm takes the right leg,
// the arm carries on empty, the person presses the error button on that arm, and the same get
// runs a second time and succeeds.
TEST(Test2, CaseTwoTheVacuumOpensThePersonPressesTheLegIsTakenAgain) {
  CliRun r = coplan_run("t2c2_vacuum", stool("test2_case2.task") + " --seed 1 --faults " +
                                           stool("faults/test2_case2_vacuum.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  auto rl = r.of("get(left_arm, RL)");
  ASSERT_EQ(rl.size(), 2u) << r.trace_text;
  auto buttons = r.events("error_button");
  ASSERT_EQ(buttons.size(), 1u) << r.trace_text;
  const json& press = *buttons[0];
  double t = press["t"].get<double>();
  EXPECT_EQ(press["agent"], "left_arm");  // the arm that lost the leg
  EXPECT_EQ(press["op"], rl[0]->op);
  // The gripper opens 4.5 s into the get, before it ends; the person presses after that.
  EXPECT_LT(rl[0]->start + 4.5, rl[0]->end);
  EXPECT_GT(t, rl[0]->start + 4.5);
  EXPECT_GE(rl[1]->start, t);
  EXPECT_EQ(rl[1]->outcome, "succeeded");
  EXPECT_EQ(rl[1]->attempt, 2);
  auto pass = r.of("pass(left_arm, human, RL)");
  ASSERT_FALSE(pass.empty());
  EXPECT_EQ(pass.back()->outcome, "succeeded");
  EXPECT_GE(pass.back()->start, rl[1]->end);
  EXPECT_TRUE(r.succeeded("mount(human, RL, CF)"));
  // The other parts are not fetched again, and nothing is discarded: the leg was good.
  for (const std::string p : {"CF", "LL", "TO"}) {
    EXPECT_EQ(r.of("get(left_arm, " + p + ")").size(), 1u) << p;
  }
  EXPECT_TRUE(r.notes("discard bin").empty());
  EXPECT_TRUE(r.succeeded("mount(human, TO, CF)"));
}

// The same broken frame in the Test 1 cell, where only the left arm reaches the parts' table: the
// left arm gets the frame and hands it over, the right arm holds it, and the left arm, the only
// one that reaches the table, takes the legs. The button goes on the arm that got the frame while
// the left arm is already taking the left leg; that get runs to its end; then the frame (the
// spare) is taken again.
TEST(Test2, CaseOneInTheTestOneCellThePressFallsWhileTheLeftLegIsBeingTaken) {
  CliRun r = coplan_run("t2c1", stool("test1_case1.task") + " --seed 1 --faults " + kSource +
                                    "/tests/scenario/case2_broken_frame.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  auto buttons = r.events("error_button");
  ASSERT_EQ(buttons.size(), 1u) << r.trace_text;
  const json& press = *buttons[0];
  double t = press["t"].get<double>();
  auto cf = r.of("get(left_arm, CF)");
  ASSERT_EQ(cf.size(), 2u) << r.trace_text;
  EXPECT_EQ(press["agent"], "left_arm");  // the arm that got the frame
  EXPECT_EQ(press["op"], cf[0]->op);      // naming that get
  EXPECT_LT(cf[0]->end, t);
  // An arm is taking the left leg when the person presses.
  const Interval* leg = nullptr;
  for (const Interval& i : r.intervals) {
    if (i.label.starts_with("get(") && i.label.ends_with(", LL)") && i.start < t && t < i.end) {
      leg = &i;
    }
  }
  ASSERT_TRUE(leg) << "press at " << t << "\n" << r.trace_text;
  // It runs to its planned end: it is neither cancelled nor failed by the press (the executor
  // holds its success back only because it relied on the retracted hand-over).
  EXPECT_TRUE(leg->outcome == "succeeded" || leg->outcome == "retracted") << leg->outcome;
  EXPECT_GT(leg->end - t, 0.5);
  // Then the frame is taken again, and the assembly completes.
  EXPECT_GE(cf[1]->start, leg->end);
  EXPECT_EQ(cf[1]->outcome, "succeeded");
  EXPECT_TRUE(r.succeeded(leg->label));
  EXPECT_TRUE(r.succeeded("mount(human, TO, CF)"));
  EXPECT_GE(r.summary()["retractions"].get<int>(), 1);
  EXPECT_EQ(r.notes("the person puts the broken CF (marker 11) in the discard bin").size(), 1u);
}

// The paper's arrangement: the left arm gets and holds the frame, the right arm brings the
// other parts (the executor's hand-written plan of the paper's case) in the cell where both
// arms reach the parts' table. The press falls while the right arm takes the left leg; that
// get finishes successfully, and the frame is taken again after the press.
TEST(Test2, CaseOneAsInThePaperTheRightArmFinishesTakingTheLeftLeg) {
  CliRun r = coplan_run("t2c1_paper", kSource + "/tests/data/executor/stool_test2_case1.json" +
                                          " --seed 1 --faults " + kSource +
                                          "/tests/scenario/case2_broken_frame_paper.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  auto buttons = r.events("error_button");
  ASSERT_EQ(buttons.size(), 1u) << r.trace_text;
  const json& press = *buttons[0];
  double t = press["t"].get<double>();
  EXPECT_EQ(press["agent"], "left_arm");
  auto leg = r.of("get(right_arm, LL)");
  ASSERT_EQ(leg.size(), 1u) << r.trace_text;  // it is not run again
  EXPECT_LT(leg[0]->start, t);
  EXPECT_GT(leg[0]->end, t);
  EXPECT_EQ(leg[0]->outcome, "succeeded");
  auto cf = r.of("get(left_arm, CF)");
  ASSERT_EQ(cf.size(), 2u) << r.trace_text;
  EXPECT_EQ(press["op"], cf[0]->op);
  EXPECT_LT(cf[0]->end, t);
  EXPECT_GE(cf[1]->start, t);
  EXPECT_EQ(cf[1]->outcome, "succeeded");
  EXPECT_GT(overlap(*leg[0], *cf[1]), 0.5);  // both arms at work at once
  EXPECT_TRUE(r.succeeded("mount(human, TO, CF)"));
  EXPECT_TRUE(r.succeeded("release(left_arm, CF)"));
}

TEST(Test2, CaseTwoTheSameGraspRunsThreeTimesThenThePlanFails) {
  CliRun r = coplan_run("t2c2", stool("test2_case2.task") + " --seed 1 --faults " + kSource +
                                    "/tests/scenario/case2_vacuum_drop.json");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.summary()["status"], "failed");
  EXPECT_EQ(r.of("get(left_arm, RL)").size(), 3u) << r.trace_text;
  EXPECT_EQ(r.events("error_button").size(), 3u);
  auto failed = r.events("plan_failed");
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_NE((*failed[0])["report"].get<std::string>().find(
                "get(left_arm, RL) on left_arm failed 3 of 3 attempts"),
            std::string::npos)
      << (*failed[0])["report"];
  EXPECT_NE(r.output.find("failed 3 of 3 attempts"), std::string::npos);
}

TEST(Test2, CaseTwoWithReplanningTheArmGrabsTheLegAnotherWay) {
  // Only the GrabRight grasp loses the leg; after its three attempts the planner excludes that
  // variant and the assembly completes with another grip, the other work carrying on.
  CliRun r =
      coplan_run("t2c2r", stool("test2_case2.task") + " --seed 1 --on-exhausted replan --faults " +
                              kSource + "/domains/stool/faults/test2_case2_grab_right.json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary()["status"], "completed");
  EXPECT_EQ(r.events("replanned").size(), 1u) << r.trace_text;
  EXPECT_EQ(r.of("get(left_arm, RL)").size(), 4u) << r.trace_text;  // 3 x GrabRight, 1 other
}

TEST(Test1, SameSeedSameTraceAndItReplays) {
  std::string args = stool("test1_case1.task") + " --seed 3";
  CliRun a = coplan_run("det_a", args);
  CliRun b = coplan_run("det_b", args);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_EQ(a.trace_text, b.trace_text);
  fs::path trace = scratch("det_replay") / "trace.jsonl";
  std::ofstream(trace) << a.trace_text;
  std::string cmd = kCoplan + " replay " + trace.string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

// P(Act | ObjectId = part, ObjectPosition = table, Effect = Got) in a saved model of the
// domain's Human network.
double p_act(const std::string& model_path, const std::string& part) {
  json j = json::parse(read_file(model_path));
  auto net = coplan::sim::network_from_model(j);
  EXPECT_TRUE(net) << (net ? "" : net.error().message);
  if (!net) return -1;
  auto ev = coplan::bn::make_evidence(
      *net, {{"ObjectId", part}, {"ObjectPosition", "table"}, {"Effect", "Got"}});
  auto post = coplan::bn::Engine(*net).posterior(*net->node_id("Action"), *ev);
  return post ? (*post)[0] : -1;
}

TEST(SimulatedHuman, APersonWhoTakesTheLegsThemselvesTeachesTheSavedModel) {
  fs::path dir = scratch("human_prefs");
  fs::path models = dir / "models";
  fs::create_directories(models);
  // The person's own preferences: the domain's Human network, but Act for the legs.
  json person = {{"format", "coplan-bn-model"},
                 {"version", 1},
                 {"network", "Human"},
                 {"nodes", json::array()}};
  json rows = json::array();
  for (const char* part : {"CF", "LL", "RL", "TO"}) {
    bool leg = std::string(part) == "LL" || std::string(part) == "RL";
    for (int i = 0; i < 4; ++i) rows.push_back(leg ? json{0.99, 0.01} : json{0.01, 0.99});
  }
  person["nodes"].push_back({{"name", "Action"},
                             {"values", {"Act", "Support"}},
                             {"parents", {"ObjectId", "ObjectPosition", "Effect"}},
                             {"probabilities", rows}});
  std::ofstream(dir / "person.json") << person.dump();
  json faults = {{"sim", {{"human", {{"model", (dir / "person.json").string()}}}}}};
  std::ofstream(dir / "faults.json") << faults.dump();
  std::string args = stool("test1_case1.task") + " --seed 1 --faults " +
                     (dir / "faults.json").string() + " --models " + models.string();

  CliRun first = coplan_run("human_first", args);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  auto feedback = first.events("feedback");
  ASSERT_EQ(feedback.size(), 2u) << first.trace_text;
  for (const json* f : feedback) {
    EXPECT_EQ((*f)["network"], "Human");
    EXPECT_EQ((*f)["preferred"], "Act");
    EXPECT_NE((*f)["given"].get<std::string>().find("ObjectPosition=table"), std::string::npos);
  }
  // One update per disagreement; the run's confirmations (from: confirmation) come at its end.
  std::vector<const json*> updates;
  for (const json* u : first.events("bn_update")) {
    if (u->value("from", "") != "confirmation") updates.push_back(u);
  }
  ASSERT_EQ(updates.size(), 2u) << first.trace_text;
  for (const json* u : updates) {
    EXPECT_TRUE((*u)["saved"].get<bool>()) << u->dump();
    EXPECT_FALSE(u->contains("error")) << u->dump();
  }
  std::string saved = (models / "human.json").string();
  ASSERT_TRUE(fs::exists(saved));
  // The domain's prior: 2 of 47 for Act (LL, table, Got). Feedback moves it towards Act.
  double after_one = p_act(saved, "LL");
  EXPECT_GT(after_one, 2.0 / 47.0 + 1e-6);
  EXPECT_NEAR(p_act(saved, "CF"), 2.0 / 25.0, 1e-9);  // the frame was not disputed

  CliRun second = coplan_run("human_second", args);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_GT(p_act(saved, "LL"), after_one);  // the second run starts from the saved tables
}

}  // namespace

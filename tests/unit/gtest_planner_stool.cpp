// The paper's stool task (Test 1, CASE I and II) through the plan compiler, and the effect of
// the affordance tables on the plan.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "runtime/bn/model_file.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/replan.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::planner {
namespace {

using testing_plan::action_text;

namespace fs = std::filesystem;
const std::string kStool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ir::PlanGraph compile_ok(const std::vector<std::string>& files, PlanOptions options = {}) {
  auto r = compile_files(files, options);
  for (const auto& d : r.front.diagnostics.diagnostics())
    ADD_FAILURE() << d.code << " " << d.message;
  EXPECT_TRUE(r.graph.has_value());
  return r.graph ? *r.graph : ir::PlanGraph{};
}

int find(const ir::PlanGraph& g, const std::string& action) {
  for (const auto& n : g.nodes) {
    if (action_text(n) == action) return n.id;
  }
  ADD_FAILURE() << "no action " << action;
  return -1;
}

// Reachability over the plan graph's edges.
bool before(const ir::PlanGraph& g, int a, int b) {
  std::vector<bool> seen(g.nodes.size());
  std::vector<int> stack{a};
  while (!stack.empty()) {
    int v = stack.back();
    stack.pop_back();
    for (const auto& e : g.edges) {
      if (e.from == v && !seen[static_cast<std::size_t>(e.to)]) {
        if (e.to == b) return true;
        seen[static_cast<std::size_t>(e.to)] = true;
        stack.push_back(e.to);
      }
    }
  }
  return false;
}

// A copy of the stool domain with one line of a table replaced, and the given problem.
std::string edited_copy(const std::string& from, const std::string& to,
                        const std::string& problem) {
  fs::path dir = fs::temp_directory_path() / ("coplan_stool_" + std::to_string(::getpid()) + "_" +
                                              std::to_string(std::hash<std::string>{}(to)));
  fs::create_directories(dir);
  std::string domain = read(kStool + "stool.task");
  auto at = domain.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) domain.replace(at, from.size(), to);
  std::ofstream(dir / "stool.task") << domain;
  fs::copy_file(kStool + problem, dir / problem, fs::copy_options::overwrite_existing);
  return (dir / problem).string();
}

TEST(PlannerStool, CaseOneRobotGetsEveryPartAndHoldsTheFrame) {
  auto g = compile_ok({kStool + "test1_case1.task"});
  for (const char* p : {"CF", "LL", "RL", "TO"}) {
    EXPECT_GE(find(g, std::string("get(left_arm,") + p + ")"), 0) << p;
  }
  int handover = find(g, "hand_over(left_arm,right_arm,CF)");
  int hold = find(g, "hold(right_arm,CF)");
  EXPECT_TRUE(before(g, handover, hold));
  for (const char* p : {"LL", "RL", "TO"}) {
    int pass = find(g, std::string("pass(left_arm,human,") + p + ")");
    int mount = find(g, std::string("mount(human,") + p + ",CF)");
    EXPECT_TRUE(before(g, pass, mount));
    EXPECT_TRUE(before(g, hold, mount));
  }
  int release = find(g, "release(right_arm,CF)");
  EXPECT_TRUE(before(g, find(g, "mount(human,TO,CF)"), release));
  for (const auto& n : g.nodes) {
    if (n.op == "mount" || n.op == "orient") {
      EXPECT_EQ(n.agents, std::vector<std::string>{"human"});
    }
    EXPECT_NE(n.op, "take");
  }
  // The legs come in parallel branches: the arm gets the right leg while the person mounts the
  // left one.
  int mount_left = find(g, "mount(human,LL,CF)"), get_right = find(g, "get(left_arm,RL)");
  EXPECT_FALSE(before(g, mount_left, get_right));
  EXPECT_FALSE(before(g, get_right, mount_left));
  EXPECT_GT(g.parallelism, 1.0);
  EXPECT_TRUE(g.ask_points.empty());
}

TEST(PlannerStool, CaseTwoHumanTakesTheLegs) {
  auto g = compile_ok({kStool + "test1_case2.task"});
  EXPECT_GE(find(g, "take(human,LL)"), 0);
  EXPECT_GE(find(g, "take(human,RL)"), 0);
  EXPECT_GE(find(g, "hold(right_arm,CF)"), 0);
  EXPECT_GE(find(g, "pass(left_arm,human,TO)"), 0);
  for (const auto& n : g.nodes) {
    bool leg = false;
    for (const auto& p : n.params) leg = leg || p.second == "LL" || p.second == "RL";
    if (leg) {
      EXPECT_EQ(n.agents, std::vector<std::string>{"human"}) << action_text(n);
    }
  }
}

TEST(PlannerStool, VariantsComeFromTheRobotModel) {
  auto g = compile_ok({kStool + "test1_case1.task"});
  const auto& hold = g.nodes[static_cast<std::size_t>(find(g, "hold(right_arm,CF)"))];
  ASSERT_TRUE(hold.variant);
  EXPECT_EQ(hold.variant->value, "HoldSide");
  EXPECT_EQ(hold.variant->posterior.size(), 2u);
  EXPECT_GT(hold.variant->posterior.at("HoldSide"), hold.variant->posterior.at("HoldCenter"));
  EXPECT_EQ(g.nodes[static_cast<std::size_t>(find(g, "get(left_arm,LL)"))].variant->value,
            "GrabLeft");
}

TEST(PlannerStool, PreferenceChangeChangesOnlyTheVariant) {
  auto base = compile_ok({kStool + "test1_case1.task"});
  auto path = edited_copy("CF, Held: 2, 3, 4, 0, 3, 23, 10;", "CF, Held: 2, 3, 4, 0, 3, 10, 23;",
                          "test1_case1.task");
  auto changed = compile_ok({path});
  ASSERT_EQ(base.nodes.size(), changed.nodes.size());
  int hold = find(base, "hold(right_arm,CF)");
  for (std::size_t i = 0; i < base.nodes.size(); ++i) {
    EXPECT_EQ(action_text(base.nodes[i]), action_text(changed.nodes[i]));
    if (static_cast<int>(i) == hold) {
      EXPECT_EQ(changed.nodes[i].variant->value, "HoldCenter");
    } else if (base.nodes[i].variant) {
      EXPECT_EQ(base.nodes[i].variant->value, changed.nodes[i].variant->value);
    }
  }
  EXPECT_EQ(ir::to_json(base)["edges"], ir::to_json(changed)["edges"]);
}

TEST(PlannerStool, AmbiguousHumanModelGivesAnAskPoint) {
  auto path = edited_copy("LL, table, Got: 2, 45;", "LL, table, Got: 9, 10;", "test1_case1.task");
  auto g = compile_ok({path});
  ASSERT_EQ(g.ask_points.size(), 1u);
  EXPECT_EQ(g.ask_points[0].task, "bring(LL)");
  EXPECT_EQ(g.ask_points[0].chosen, "Support");
  EXPECT_NEAR(g.ask_points[0].candidates.at("Support"), 10.0 / 19.0, 1e-9);
  PlanOptions best;
  best.ambiguity = Ambiguity::best;
  auto r = compile_files({path}, best);
  ASSERT_TRUE(r.graph);
  EXPECT_TRUE(r.graph->ask_points.empty());
  PlanOptions fail;
  fail.ambiguity = Ambiguity::fail;
  auto f = compile_files({path}, fail);
  EXPECT_FALSE(f.graph);
  ASSERT_EQ(f.front.diagnostics.diagnostics().size(), 1u);
  EXPECT_EQ(f.front.diagnostics.diagnostics()[0].code, "E0604");
}

// A learned Robot model in which this user prefers HoldCenter for the frame, saved where
// `coplan run --models DIR` saves it.
std::string learned_models_dir() {
  auto lowered = lower_files({kStool + "test1_case1.task"});
  EXPECT_TRUE(lowered.domain);
  if (!lowered.domain) return {};
  bn::Network* robot = nullptr;
  for (auto& net : lowered.domain->networks)
    if (net.name() == "Robot") robot = &net;
  EXPECT_NE(robot, nullptr);
  if (!robot) return {};
  const bn::NodeId action = *robot->node_id("Action");
  std::vector<int> assignment(static_cast<std::size_t>(robot->size()), 0);
  assignment[static_cast<std::size_t>(*robot->node_id("ObjectId"))] =
      *robot->value_index(*robot->node_id("ObjectId"), "CF");
  assignment[static_cast<std::size_t>(*robot->node_id("Effect"))] =
      *robot->value_index(*robot->node_id("Effect"), "Held");
  const int row = robot->row_of(action, assignment);
  std::vector<double> counts = robot->node(action).table;
  const auto width = static_cast<std::size_t>(robot->cardinality(action));
  const auto side = static_cast<std::size_t>(*robot->value_index(action, "HoldSide"));
  const auto center = static_cast<std::size_t>(*robot->value_index(action, "HoldCenter"));
  std::swap(counts[static_cast<std::size_t>(row) * width + side],
            counts[static_cast<std::size_t>(row) * width + center]);
  EXPECT_TRUE(robot->set_counts(action, counts).ok());
  fs::path dir = fs::temp_directory_path() / ("coplan_models_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_TRUE(bn::save_model(*robot, (dir / "robot.json").string()).ok());
  return dir.string();
}

TEST(PlannerStool, LearnedModelsInTheModelsDirectoryChangeTheVariant) {
  const std::string dir = learned_models_dir();
  PlanOptions options;
  options.models_dir = dir;
  auto learned = compile_ok({kStool + "test1_case1.task"}, options);
  auto base = compile_ok({kStool + "test1_case1.task"});
  const int hold = find(base, "hold(right_arm,CF)");
  ASSERT_GE(hold, 0);
  EXPECT_EQ(base.nodes[static_cast<std::size_t>(hold)].variant->value, "HoldSide");
  EXPECT_EQ(learned.nodes[static_cast<std::size_t>(hold)].variant->value, "HoldCenter");
  // Only that variant changes.
  for (std::size_t i = 0; i < base.nodes.size(); ++i) {
    EXPECT_EQ(action_text(base.nodes[i]), action_text(learned.nodes[i]));
    if (static_cast<int>(i) != hold && base.nodes[i].variant) {
      EXPECT_EQ(base.nodes[i].variant->value, learned.nodes[i].variant->value);
    }
  }
  fs::remove_all(dir);
}

TEST(PlannerStool, ALearnedModelOfAnotherShapeIsE0607) {
  fs::path dir = fs::temp_directory_path() / ("coplan_bad_models_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "human.json") << R"json({"format": "coplan-bn-model", "version": 1,
    "network": "Human", "nodes": [{"name": "Action", "values": ["Yes", "No"], "parents": [],
    "counts": [[1, 1]]}]})json";
  PlanOptions options;
  options.models_dir = dir.string();
  auto r = compile_files({kStool + "test1_case1.task"}, options);
  EXPECT_FALSE(r.graph);
  const auto& ds = r.front.diagnostics.diagnostics();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].code, "E0607");
  EXPECT_NE(ds[0].message.find("human.json"), std::string::npos) << ds[0].message;
  fs::remove_all(dir);
}

// The paper's Test 2 faults happen at run time: CASE II plans exactly like Test 1 CASE I.
TEST(PlannerStool, TestTwoProblemsPlanLikeTestOneCaseOne) {
  auto base = ir::to_json(compile_ok({kStool + "test1_case1.task"}));
  auto g = ir::to_json(compile_ok({kStool + "test2_case2.task"}));
  EXPECT_EQ(g["problem"], "test2_case2");
  EXPECT_EQ(g["nodes"], base["nodes"]);
  EXPECT_EQ(g["edges"], base["edges"]);
}

// Test 2 CASE I is in the paper's Test 2 cell, where the right arm reaches the parts' table too:
// no arm needs a hand-over, so the left arm gets the frame and holds it itself while the right
// arm, the less loaded one, brings every other part.
TEST(PlannerStool, TestTwoCaseOneHoldsTheFrameWithTheArmThatGotIt) {
  auto g = compile_ok({kStool + "test2_case1.task"});
  for (const auto& n : g.nodes) EXPECT_NE(n.op, "hand_over") << action_text(n);
  int get = find(g, "get(left_arm,CF)"), hold = find(g, "hold(left_arm,CF)");
  EXPECT_TRUE(before(g, get, hold));
  EXPECT_TRUE(before(g, find(g, "mount(human,TO,CF)"), find(g, "release(left_arm,CF)")));
  for (const char* p : {"LL", "RL", "TO"}) {
    find(g, std::string("get(right_arm,") + p + ")");
    find(g, std::string("pass(right_arm,human,") + p + ")");
  }
  // The right arm's first get waits for nothing: it overlaps the frame's.
  EXPECT_FALSE(before(g, get, find(g, "get(right_arm,LL)")));
}

TEST(PlannerStool, AnOutcomeThatCannotBeDoneFallsBackToTheNextOne) {
  // This person would rather take the left leg themselves (Act, 0.9), but it is on the robot's
  // table, out of their reach: the arm brings it, as the less probable outcome.
  auto path = edited_copy("LL, table, Got: 2, 45;", "LL, table, Got: 18, 2;", "test1_case1.task");
  auto g = compile_ok({path});
  const int get = find(g, "get(left_arm,LL)");
  ASSERT_GE(get, 0);
  const auto way = ir::path_of(g, g.nodes[static_cast<std::size_t>(get)].parent);
  EXPECT_NE(std::find(way.begin(), way.end(), "bring_by_arm"), way.end());
  EXPECT_TRUE(g.ask_points.empty());  // 0.9 is above the threshold: nothing to ask
}

TEST(PlannerStool, WhenNoOutcomeCanBeDoneTheReportNamesThemInOrder) {
  // Neither the person nor an arm can bring a part that is nowhere: every outcome fails.
  auto path = edited_copy("LL, table, Got: 2, 45;", "LL, table, Got: 18, 2;", "test1_case1.task");
  std::string problem = read(path);
  auto at = problem.find("loose(LL);");
  ASSERT_NE(at, std::string::npos);
  problem.erase(at, std::string("loose(LL);").size());
  std::ofstream(path) << problem;
  auto r = compile_files({path});
  ASSERT_FALSE(r.graph);
  const auto& ds = r.front.diagnostics.diagnostics();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].code, "E0601");
  ASSERT_FALSE(ds[0].notes.empty());
  EXPECT_NE(ds[0].notes[0].message.find("Human.Action = Act (p = 0.900), then Support (p = 0.100)"),
            std::string::npos)
      << ds[0].notes[0].message;
}

// The paper's cell: both arms reach the parts' table. The first plan found is the paper's
// arrangement, one arm holding the frame while the other brings the legs and the top (a
// hand-over goes only to an arm that cannot fetch the part itself); comparing alternatives never
// gives a longer plan.
TEST(PlannerStool, ComparingPlansFindsTheShorterTwoArmArrangement) {
  auto path = edited_copy("", "", "test1_case1.task");
  std::string problem = read(path);
  auto at = problem.find("    loose(TO);\n");
  ASSERT_NE(at, std::string::npos);
  problem.insert(at, "    reaches(right_arm, table);\n");
  std::ofstream(path) << problem;
  auto first = compile_ok({path});
  PlanOptions compare;
  compare.plans = 100;
  auto best = compile_ok({path}, compare);
  EXPECT_LE(best.makespan, first.makespan);
  // Comparing chooses among arrangements, not against the network: the frame stays held.
  EXPECT_TRUE(std::any_of(best.nodes.begin(), best.nodes.end(),
                          [](const ir::PlanNode& n) { return n.op == "hold"; }));
  EXPECT_GE(find(first, "hold(left_arm,CF)"), 0);
  EXPECT_GE(find(first, "get(right_arm,LL)"), 0);
  EXPECT_GE(find(first, "get(right_arm,TO)"), 0);
  // Where one arm alone reaches the table, comparing never gives a longer plan either.
  auto planned = compile_ok({kStool + "test1_case1.task"}, compare);
  EXPECT_LE(planned.makespan, compile_ok({kStool + "test1_case1.task"}).makespan);
}

TEST(PlannerStool, OutputIsByteIdentical) {
  auto a = ir::write_plan_graph(compile_ok({kStool + "test1_case1.task"}));
  auto b = ir::write_plan_graph(compile_ok({kStool + "stool.task", kStool + "test1_case1.task"}));
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace coplan::planner

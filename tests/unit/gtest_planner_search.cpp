// The planner's search and plan-graph construction on small domains written for the purpose:
// backtracking, parallel blocks, causal links, transitive reduction, failures and limits.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "runtime/planner/planner.hpp"
#include "runtime/planner/state.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::planner {
namespace {

using testing_plan::action_text;

// A tiny domain: two robots, boxes, places; `carry` needs the robot at the box's place.
const std::string kDomain = R"task(domain depot;
import "std/agents";
type Box;
type Spot = { dock, shelf, bench };
kind Bot : Agent;
agent r1 : Bot;
agent r2 : Bot;
object b1, b2, b3 : Box;
state at(b: Box) : Spot;
predicate free(r: Bot);
predicate near(r: Bot, s: Spot);
predicate packed(b: Box);
operator carry(r: Bot, b: Box, to: Spot) by r {
  pre free(r) and near(r, at(b)) and at(b) != to;
  effect {
    at(b) = to;
  }
  duration 5;
}
operator pack(r: Bot, b: Box) by r {
  pre at(b) == bench and not packed(b);
  effect {
    packed(b);
  }
  duration 2;
}
operator idle(r: Bot) by r {
  pre free(r);
  effect {
    forall (b: Box) {
      when packed(b) {
        not packed(b);
      }
    }
  }
}
task deliver(b: Box);
method by_any for deliver(b) {
  vars r: Bot;
  do {
    carry(r, b, bench);
    pack(r, b);
  }
}
task loop(b: Box);
method again for loop(b) {
  do {
    loop(b);
  }
}
task fidget(b: Box);
method fidget_more for fidget(b) {
  vars r: Bot;
  do {
    idle(r);
    fidget(b);
  }
}
task fetch(b: Box);
method fetch_later for fetch(b) {
  do {
    fetch(b);
  }
}
method fetch_now for fetch(b) {
  do {
    deliver(b);
  }
}
)task";

CompileResult run(const std::string& problem, PlanOptions options = {},
                  const std::string& domain = kDomain) {
  return compile_texts({{"depot.task", domain + problem}}, options);
}

std::string problem(const std::string& init, const std::string& tasks) {
  return "problem p for depot {\n  init {\n" + init + "  }\n  tasks {\n" + tasks + "  }\n}\n";
}

const std::string kInit =
    "    at(b1) = dock;\n    at(b2) = shelf;\n    at(b3) = dock;\n    free(r1);\n    free(r2);\n"
    "    near(r1, shelf);\n    near(r2, dock);\n    near(r2, shelf);\n";

bool has_edge(const ir::PlanGraph& g, int a, int b) {
  for (const auto& e : g.edges) {
    if (e.from == a && e.to == b) return true;
  }
  return false;
}

TEST(PlannerSearch, BacktracksOverAgentBindings) {
  // r1 comes first but cannot reach the dock: the binding must be undone and r2 tried.
  auto r = run(problem(kInit, "    deliver(b1);\n"));
  ASSERT_TRUE(r.graph);
  ASSERT_EQ(r.graph->nodes.size(), 2u);
  EXPECT_EQ(action_text(r.graph->nodes[0]), "carry(r2,b1,bench)");
  EXPECT_EQ(action_text(r.graph->nodes[1]), "pack(r2,b1)");
  EXPECT_TRUE(has_edge(*r.graph, 0, 1));
}

TEST(PlannerSearch, ParallelBranchesStayUnordered) {
  auto r = run(problem(kInit, "    parallel {\n      deliver(b2);\n      deliver(b1);\n    }\n"));
  ASSERT_TRUE(r.graph);
  const auto& g = *r.graph;
  ASSERT_EQ(g.nodes.size(), 4u);
  EXPECT_EQ(action_text(g.nodes[0]), "carry(r1,b2,bench)");
  EXPECT_EQ(action_text(g.nodes[2]), "carry(r2,b1,bench)");  // least-loaded robot first
  EXPECT_EQ(g.edges.size(), 2u);  // carry -> pack in each branch, nothing across
  EXPECT_TRUE(has_edge(g, 0, 1));
  EXPECT_TRUE(has_edge(g, 2, 3));
  EXPECT_DOUBLE_EQ(g.makespan, 7);
  EXPECT_DOUBLE_EQ(g.parallelism, 2);
}

TEST(PlannerSearch, SequenceWithResourceAndCausalEdgesIsReduced) {
  auto r = run(problem(kInit, "    deliver(b1);\n    deliver(b3);\n"));
  ASSERT_TRUE(r.graph);
  const auto& g = *r.graph;
  ASSERT_EQ(g.nodes.size(), 4u);
  // carry(b1) -> pack(b1) -> carry(b3) -> pack(b3): every other order is implied.
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_TRUE(has_edge(g, 0, 1));
  EXPECT_TRUE(has_edge(g, 1, 2));
  EXPECT_TRUE(has_edge(g, 2, 3));
  EXPECT_FALSE(has_edge(g, 0, 2));
  unsigned kinds = g.edges[0].kinds;
  EXPECT_TRUE(kinds & static_cast<unsigned>(ir::EdgeKind::causal));  // pack reads at(b1)
  EXPECT_TRUE(kinds & static_cast<unsigned>(ir::EdgeKind::resource));  // the same robot
  EXPECT_FALSE(kinds & static_cast<unsigned>(ir::EdgeKind::sequence));  // written order: no wait
  EXPECT_EQ(g.critical_path, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(g.makespan, 14);
}

TEST(PlannerSearch, CausalLinkAcrossParallelBranches) {
  // pack(b2) by r1 needs b2 at the bench, which the other branch's carry achieves.
  auto r = run(
      problem(kInit, "    parallel {\n      carry(r1, b2, bench);\n      pack(r2, b2);\n    }\n"));
  ASSERT_TRUE(r.graph);
  ASSERT_EQ(r.graph->edges.size(), 1u);
  EXPECT_EQ(r.graph->edges[0].kinds, static_cast<unsigned>(ir::EdgeKind::causal));
}

TEST(PlannerSearch, GroundPreconditionsAndEffectsAreRecorded) {
  auto r = run(problem(kInit, "    deliver(b2);\n"));
  ASSERT_TRUE(r.graph);
  const auto& carry = r.graph->nodes[0];
  bool saw = false;
  for (const auto& f : carry.pre) saw = saw || (f.fact == "near(r1, shelf)" && f.value == "true");
  EXPECT_TRUE(saw);
  ASSERT_EQ(carry.effects.size(), 1u);
  EXPECT_EQ(carry.effects[0].fact, "at(b2)");
  EXPECT_EQ(carry.effects[0].value, "bench");
  EXPECT_EQ(carry.attempts, 3);
  EXPECT_EQ(ir::path_of(*r.graph, carry.parent),
            (std::vector<std::string>{"deliver(b2)", "by_any"}));
}

TEST(PlannerSearch, DefaultDurationIsOneSecond) {
  auto r = run(problem(kInit, "    idle(r1);\n"));
  ASSERT_TRUE(r.graph);
  EXPECT_DOUBLE_EQ(r.graph->nodes[0].duration, 1);
}

TEST(PlannerSearch, NoMethodAppliesNamesEachMethod) {
  std::string init = "    at(b1) = dock;\n    at(b2) = shelf;\n    at(b3) = dock;\n    free(r1);\n";
  auto r = run(problem(init, "    deliver(b1);\n"));
  EXPECT_FALSE(r.graph);
  const auto& ds = r.front.diagnostics.diagnostics();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].code, "E0601");
  EXPECT_NE(ds[0].message.find("deliver(b1)"), std::string::npos);
  ASSERT_FALSE(ds[0].notes.empty());
  EXPECT_NE(ds[0].notes[0].message.find("by_any"), std::string::npos);
  EXPECT_NE(ds[0].notes[0].message.find("free(r)' does not hold"), std::string::npos);
  EXPECT_TRUE(ds[0].notes[0].has_range);
}

TEST(PlannerSearch, UnsatisfiablePreconditionOfAPrimitive) {
  auto r = run(problem(kInit, "    pack(r1, b1);\n"));
  EXPECT_FALSE(r.graph);
  const auto& ds = r.front.diagnostics.diagnostics();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].code, "E0602");
  EXPECT_NE(ds[0].message.find("at(b) == bench"), std::string::npos);
}

TEST(PlannerSearch, RunawayRecursionHitsTheDepthLimit) {
  // Every level plans an action, so this is not a cycle without progress: only the limit stops it.
  PlanOptions o;
  o.max_depth = 200;
  auto r = run(problem(kInit, "    fidget(b1);\n"), o);
  EXPECT_FALSE(r.graph);
  const auto& ds = r.front.diagnostics.diagnostics();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].code, "E0603");
}

TEST(PlannerSearch, DeepRecursionDoesNotOverflowTheStack) {
  auto r = run(problem(kInit, "    fidget(b1);\n"));  // default limit: 10000 levels
  EXPECT_FALSE(r.graph);
  EXPECT_EQ(r.front.diagnostics.diagnostics().at(0).code, "E0603");
}

TEST(PlannerSearch, CycleWithoutProgressIsDetectedNotRecursedInto) {
  auto r = run(problem(kInit, "    loop(b1);\n"));
  EXPECT_FALSE(r.graph);
  const auto& ds = r.front.diagnostics.diagnostics();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].code, "E0601");
  EXPECT_EQ(ds[0].message, "no way to do task loop(b1)");
  ASSERT_FALSE(ds[0].notes.empty());
  EXPECT_NE(ds[0].notes[0].message.find("decomposition cycle without progress"), std::string::npos);
}

TEST(PlannerSearch, CycleIsPrunedAndTheNextMethodTried) {
  // fetch_later only calls fetch(b) again; without loop detection it would recurse to the
  // depth limit and stop the search before fetch_now is tried.
  auto r = run(problem(kInit, "    fetch(b1);\n"));
  for (const auto& d : r.front.diagnostics.diagnostics()) ADD_FAILURE() << d.message;
  ASSERT_TRUE(r.graph);
  ASSERT_EQ(r.graph->nodes.size(), 2u);
  EXPECT_EQ(action_text(r.graph->nodes[0]), "carry(r2,b1,bench)");
  const auto path = ir::path_of(*r.graph, r.graph->nodes[0].parent);
  EXPECT_NE(std::find(path.begin(), path.end(), "fetch_now"), path.end());
  EXPECT_EQ(std::find(path.begin(), path.end(), "fetch_later"), path.end());
}

TEST(PlannerIr, RoundTripsAndRejectsCorruptGraphs) {
  auto r = run(problem(kInit, "    deliver(b1);\n    deliver(b2);\n"));
  ASSERT_TRUE(r.graph);
  std::string text = ir::write_plan_graph(*r.graph), error;
  auto back = ir::read_plan_graph(text, error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(ir::write_plan_graph(*back), text);
  auto j = nlohmann::json::parse(text);
  j["edges"][0]["to"] = 99;
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_NE(error.find("edges[0]"), std::string::npos);
  j = nlohmann::json::parse(text);
  j["nodes"][1]["duration"] = "long";
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "nodes[1].duration: expected a number");
  j = nlohmann::json::parse(text);
  j["version"] = 7;
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_NE(error.find("version 7"), std::string::npos);
  EXPECT_FALSE(ir::read_plan_graph("{ not json", error));
}

TEST(PlannerIr, TheDecompositionTreeIsStoredOncePerTask) {
  auto r = run(problem(kInit, "    deliver(b1);\n    deliver(b2);\n"));
  ASSERT_TRUE(r.graph);
  const ir::PlanGraph& g = *r.graph;
  // Every entry names an earlier parent, and each task call appears once.
  for (std::size_t i = 0; i < g.tree.size(); ++i) EXPECT_LT(g.tree[i].parent, static_cast<int>(i));
  std::set<std::pair<int, std::string>> seen;
  for (const auto& t : g.tree) EXPECT_TRUE(seen.emplace(t.parent, t.task).second) << t.task;
  ASSERT_GE(g.nodes.size(), 2u);
  EXPECT_EQ(ir::path_of(g, g.nodes[0].parent), (std::vector<std::string>{"deliver(b1)", "by_any"}));
  EXPECT_EQ(ir::path_of(g, g.nodes.back().parent),
            (std::vector<std::string>{"deliver(b2)", "by_any"}));
  EXPECT_TRUE(ir::path_of(g, -1).empty());
  auto j = ir::to_json(g);
  EXPECT_EQ(j["version"], 2);
  EXPECT_FALSE(j["nodes"][0].contains("path"));
  EXPECT_EQ(j["tree"][0]["task"], "deliver(b1)");
}

TEST(PlannerIr, ReadsVersionOneGraphsByRebuildingTheTree) {
  auto r = run(problem(kInit, "    deliver(b1);\n    deliver(b2);\n"));
  ASSERT_TRUE(r.graph);
  // The same graph in version 1's form: a whole path on every node, no tree.
  auto j = ir::to_json(*r.graph);
  j["version"] = 1;
  j.erase("tree");
  for (std::size_t i = 0; i < r.graph->nodes.size(); ++i) {
    j["nodes"][i].erase("parent");
    j["nodes"][i]["path"] = ir::path_of(*r.graph, r.graph->nodes[i].parent);
  }
  std::string error;
  auto old = ir::from_json(j, error);
  ASSERT_TRUE(old) << error;
  EXPECT_EQ(old->tree.size(), r.graph->tree.size());  // shared prefixes become one entry
  for (std::size_t i = 0; i < r.graph->nodes.size(); ++i) {
    EXPECT_EQ(ir::path_of(*old, old->nodes[i].parent),
              ir::path_of(*r.graph, r.graph->nodes[i].parent));
  }
  j["nodes"][0]["path"] = 5;
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "nodes[0].path: expected an array");
}

TEST(PlannerIr, RejectsTreeReferencesThatDoNotExist) {
  auto r = run(problem(kInit, "    deliver(b1);\n"));
  ASSERT_TRUE(r.graph);
  const auto text = ir::write_plan_graph(*r.graph);
  std::string error;
  auto j = nlohmann::json::parse(text);
  j["nodes"][0]["parent"] = 40;
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "nodes[0].parent: refers to a tree entry that does not exist");
  j = nlohmann::json::parse(text);
  j["nodes"][0]["parent"] = -3;
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "nodes[0].parent: expected a tree index (0 or more)");
  j = nlohmann::json::parse(text);
  j["tree"][0]["parent"] = 0;  // its own parent: a cycle
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "tree[0].parent: must name an earlier entry of the tree");
  j = nlohmann::json::parse(text);
  j["tree"][0]["id"] = 3;
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "tree[0].id: expected 0");
  j = nlohmann::json::parse(text);
  j["tree"][0].erase("task");
  EXPECT_FALSE(ir::from_json(j, error));
  EXPECT_EQ(error, "tree[0]: missing field 'task'");
}

TEST(PlannerIr, ReductionKeepsOnlyNecessaryEdges) {
  ir::PlanGraph g;
  g.agents = {{"a", "K", 0}};
  for (int i = 0; i < 4; ++i) g.nodes.push_back({i, "op", {"a"}, {}, {}, 1, 3, {}, {}, -1});
  g.edges = {{0, 1, 1}, {1, 2, 1}, {0, 2, 2}, {2, 3, 1}, {0, 3, 4}, {0, 1, 2}};
  ir::reduce_edges(g);
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_EQ(g.edges[0].kinds, 3u);  // duplicates merged
  ir::compute_derived(g);
  EXPECT_DOUBLE_EQ(g.makespan, 4);
  EXPECT_EQ(validate(g), "");
}

}  // namespace
}  // namespace coplan::planner

namespace coplan::planner {
namespace {

TEST(PlannerState, HoldersOfOneArgumentPredicatesFollowSetAndUndo) {
  State s;
  s.init({1, 2}, 5);
  ASSERT_NE(s.holders(0), nullptr);
  EXPECT_EQ(s.holders(1), nullptr);  // two arguments: not indexed
  const std::size_t start = s.mark();
  s.set(0, 3, 1);
  s.set(0, 1, 1);
  s.set(0, 4, 1);
  s.set(0, 3, kAbsent);
  EXPECT_EQ(*s.holders(0), (std::vector<int>{1, 4}));
  const std::size_t middle = s.mark();
  s.set(0, 0, 1);
  s.set(0, 4, kAbsent);
  EXPECT_EQ(*s.holders(0), (std::vector<int>{0, 1}));
  s.undo(middle);
  EXPECT_EQ(*s.holders(0), (std::vector<int>{1, 4}));
  s.undo(start);
  EXPECT_TRUE(s.holders(0)->empty());
}

}  // namespace
}  // namespace coplan::planner

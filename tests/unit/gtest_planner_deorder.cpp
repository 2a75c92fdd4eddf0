// The plan graph orders only what must be ordered: causal links, threats and each agent's order of
// work, never the written order of a method body. Soundness: every linearisation of the graph is
// executable from the initial state and ends in the planned final state. The checks below replay
// linearisations on their own (a small STRIPS simulator over the nodes' `pre` and `effects`, and,
// for generated domains, an interpreter of the operators as written), independently of the planner.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "bench/task_generator.hpp"
#include "runtime/planner/planner.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::deorder_test {
namespace {

using planner::compile_files;
using planner::compile_texts;
using testing_plan::action_text;
using State = std::map<std::string, std::string>;

const std::string kRoot = std::string(COPLAN_SOURCE_DIR) + "/";

std::string value_in(const State& s, const std::string& fact, const std::string& expected) {
  auto it = s.find(fact);
  if (it != s.end()) return it->second;
  // Facts missing from the initial state are false (predicates) or unset (state variables).
  return expected == "true" || expected == "false" ? "false" : "none";
}

// A random topological order of the graph's nodes (Kahn's algorithm, random choice of the ready).
std::vector<int> random_linearisation(const ir::PlanGraph& g, std::mt19937& rng) {
  const std::size_t n = g.nodes.size();
  std::vector<std::vector<int>> out(n);
  std::vector<int> in(n, 0);
  for (const auto& e : g.edges) {
    out[static_cast<std::size_t>(e.from)].push_back(e.to);
    ++in[static_cast<std::size_t>(e.to)];
  }
  std::vector<int> ready, order;
  for (std::size_t i = 0; i < n; ++i)
    if (in[i] == 0) ready.push_back(static_cast<int>(i));
  while (!ready.empty()) {
    std::uniform_int_distribution<std::size_t> pick(0, ready.size() - 1);
    std::size_t k = pick(rng);
    int v = ready[k];
    ready.erase(ready.begin() + static_cast<std::ptrdiff_t>(k));
    order.push_back(v);
    for (int w : out[static_cast<std::size_t>(v)])
      if (--in[static_cast<std::size_t>(w)] == 0) ready.push_back(w);
  }
  return order;
}

// Replays `order` over pre/effects; returns the first violated precondition ("" when none) and
// the final state in `end`.
std::string replay(const ir::PlanGraph& g, const std::vector<int>& order, State& end) {
  State s;
  for (const auto& f : g.initial_state) s[f.fact] = f.value;
  for (int id : order) {
    const ir::PlanNode& n = g.nodes[static_cast<std::size_t>(id)];
    for (const auto& p : n.pre) {
      std::string now = value_in(s, p.fact, p.value);
      if (now != p.value)
        return action_text(n) + " needs " + p.fact + " = " + p.value + ", finds " + now;
    }
    for (const auto& e : n.effects) s[e.fact] = e.value;
  }
  end = std::move(s);
  return "";
}

void normalise(State& s) {
  for (auto it = s.begin(); it != s.end();)
    it = (it->second == "false" || it->second == "none") ? s.erase(it) : std::next(it);
}

// Every sampled linearisation executes and ends in the planned final state.
void expect_sound(const ir::PlanGraph& g, unsigned seed, int samples) {
  std::vector<int> planned(g.nodes.size());
  for (std::size_t i = 0; i < planned.size(); ++i) planned[i] = static_cast<int>(i);
  State goal;
  ASSERT_EQ(replay(g, planned, goal), "") << "the planned order itself";
  normalise(goal);
  std::mt19937 rng(seed);
  for (int k = 0; k < samples; ++k) {
    std::vector<int> order = random_linearisation(g, rng);
    ASSERT_EQ(order.size(), g.nodes.size());
    State end;
    std::string why = replay(g, order, end);
    ASSERT_EQ(why, "") << "linearisation " << k << " of seed " << seed;
    normalise(end);
    ASSERT_EQ(end, goal) << "linearisation " << k << " of seed " << seed;
  }
}

bool reaches(const ir::PlanGraph& g, int from, int to) {
  std::vector<char> seen(g.nodes.size(), 0);
  std::vector<int> stack{from};
  while (!stack.empty()) {
    int v = stack.back();
    stack.pop_back();
    if (v == to) return true;
    for (const auto& e : g.edges)
      if (e.from == v && !seen[static_cast<std::size_t>(e.to)]) {
        seen[static_cast<std::size_t>(e.to)] = 1;
        stack.push_back(e.to);
      }
  }
  return false;
}

int find_node(const ir::PlanGraph& g, const std::string& text) {
  for (const auto& n : g.nodes)
    if (action_text(n) == text) return n.id;
  ADD_FAILURE() << "no action " << text;
  return -1;
}

ir::PlanGraph compile_ok(const std::vector<std::string>& files) {
  auto r = compile_files(files);
  for (const auto& d : r.front.diagnostics.diagnostics()) ADD_FAILURE() << d.message;
  EXPECT_TRUE(r.graph);
  return r.graph ? *r.graph : ir::PlanGraph{};
}

const char* const kShipped[] = {
    "domains/stool/test1_case1.task",      "domains/stool/test1_case2.task",
    "domains/stool/test2_case1.task",      "domains/stool/test2_case2.task",
    "domains/blocks/sussman.task",         "tests/data/domains/chair/all_on_table.task",
    "tests/data/domains/chair/mixed.task", "tests/data/domains/kitting/shelves.task",
};

TEST(PlannerDeorder, ShippedProblemsEveryLinearisationExecutes) {
  unsigned seed = 1;
  for (const char* file : kShipped) {
    SCOPED_TRACE(file);
    expect_sound(compile_ok({kRoot + file}), seed++, 300);
  }
}

// Test 1 CASE I: the left arm fetches the next part while the person works (Fig. 3 steps 2-5).
TEST(PlannerDeorder, StoolArmDoesNotWaitForThePersonWithoutCause) {
  ir::PlanGraph g = compile_ok({kRoot + "domains/stool/test1_case1.task"});
  ASSERT_FALSE(g.nodes.empty());
  int orient = find_node(g, "orient(human,CF)");
  int get_ll = find_node(g, "get(left_arm,LL)");
  int mount_rl = find_node(g, "mount(human,RL,CF)");
  int get_to = find_node(g, "get(left_arm,TO)");
  int mount_ll = find_node(g, "mount(human,LL,CF)");
  EXPECT_FALSE(reaches(g, orient, get_ll));
  EXPECT_FALSE(reaches(g, mount_rl, get_to));
  EXPECT_TRUE(reaches(g, orient, mount_ll));  // mounting needs the oriented frame
  for (const auto& e : g.edges)
    EXPECT_FALSE(e.kinds & static_cast<unsigned>(ir::EdgeKind::sequence)) << e.from << "->" << e.to;
  EXPECT_LT(g.makespan, 71.0);
}

// The graph's edges are necessary, and the check above can fail: without any one causal edge
// (from, to), the order that runs `to` and everything before it first breaks a precondition.
TEST(PlannerDeorder, DroppingACausalEdgeBreaksSomeLinearisation) {
  for (const char* file : kShipped) {
    SCOPED_TRACE(file);
    ir::PlanGraph g = compile_ok({kRoot + file});
    for (std::size_t k = 0; k < g.edges.size(); ++k) {
      if (!(g.edges[k].kinds & static_cast<unsigned>(ir::EdgeKind::causal))) continue;
      ir::PlanGraph cut = g;
      cut.edges.erase(cut.edges.begin() + static_cast<std::ptrdiff_t>(k));
      const int from = g.edges[k].from, to = g.edges[k].to;
      ASSERT_FALSE(reaches(cut, from, to));
      // Ancestors of `to` in the cut graph first (planned order), then the rest.
      std::vector<int> first, rest;
      for (const auto& n : cut.nodes) (reaches(cut, n.id, to) ? first : rest).push_back(n.id);
      first.insert(first.end(), rest.begin(), rest.end());
      State end;
      EXPECT_NE(replay(cut, first, end), "")
          << "edge " << action_text(g.nodes[static_cast<std::size_t>(from)]) << " -> "
          << action_text(g.nodes[static_cast<std::size_t>(to)]);
    }
  }
}

// Random problems of the shipped and test domains: parts and items placed at random.
TEST(PlannerDeorder, RandomProblemsOfTheDomainsEveryLinearisationExecutes) {
  std::mt19937 rng(20261217u);
  int planned = 0;
  for (int k = 0; k < 60; ++k) {
    std::ostringstream p;
    std::string file;
    auto pick = [&](std::initializer_list<const char*> xs) {
      std::vector<const char*> v(xs);
      return std::string(v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)]);
    };
    switch (k % 3) {
      case 0:
        file = "stool.task";
        p << "import \"" << kRoot
          << "domains/stool/stool.task\";\nproblem r for stool {\n  init {\n";
        for (const char* part : {"CF", "LL", "RL", "TO"})
          p << "    position(" << part << ") = " << pick({"table", "workspace"}) << ";\n    loose("
            << part << ");\n";
        p << "  }\n  tasks {\n    assemble_stool(CF, LL, RL, TO);\n  }\n}\n";
        break;
      case 1:
        file = "chair.task";
        p << "import \"" << kRoot
          << "tests/data/domains/chair/chair.task\";\nproblem r for chair {\n  init {\n";
        for (const char* part : {"SE", "L1", "L2", "L3", "L4", "BK"})
          p << "    position(" << part << ") = " << pick({"table", "workspace"}) << ";\n    loose("
            << part << ");\n";
        p << "  }\n  tasks {\n    assemble_chair(SE, L1, L2, L3, L4, BK);\n  }\n}\n";
        break;
      default:
        file = "kitting.task";
        p << "import \"" << kRoot
          << "tests/data/domains/kitting/kitting.task\";\nproblem r for kitting {\n  init {\n";
        for (const char* item : {"cable", "board", "case_part", "screws"})
          p << "    site(" << item << ") = " << pick({"shelf_a", "shelf_b", "station"})
            << ";\n    lying(" << item << ");\n";
        p << "  }\n  tasks {\n    build_kit(cable, board, case_part, screws);\n  }\n}\n";
    }
    SCOPED_TRACE(p.str());
    auto r = compile_texts({{"random_" + file, p.str()}});
    if (!r.graph) continue;
    ++planned;
    expect_sound(*r.graph, static_cast<unsigned>(k), 40);
  }
  EXPECT_GE(planned, 40);
  for (int n = 3; n <= 30; n += 3) {
    SCOPED_TRACE(std::to_string(n) + " blocks");
    auto r = compile_texts({{"random_blocks.task", bench::generate_blocks_problem(
                                                       n, kRoot + "domains/blocks/blocks.task")}});
    ASSERT_TRUE(r.graph);
    expect_sound(*r.graph, static_cast<unsigned>(n), 40);
  }
}

// Regressions met by the generated domains, shrunk.
const std::string kSmall = R"task(domain small;
import "std/agents";
type Thing;
kind Bot : Agent;
agent r0 : Bot;
agent r1 : Bot;
object o0, o1, o2 : Thing;
predicate p(x: Thing);
state s(x: Thing) : Thing;
operator look(r: Bot) by r {
  effect {
    when p(o0) {
      p(o1);
    }
  }
}
operator mark(r: Bot) by r {
  effect {
    p(o0);
  }
}
operator flip(r: Bot) by r {
  effect {
    p(o1);
    when p(o2) {
      not p(o1);
    }
  }
}
operator point(r: Bot) by r {
  effect {
    s(o0) = o2;
  }
}
operator tag(r: Bot) by r {
  effect {
    p(s(o0));
  }
}
)task";

ir::PlanGraph small(const std::string& init, const std::string& steps) {
  auto r = compile_texts({{"small.task", kSmall + "task run();\nmethod all for run() {\n  do {\n" +
                                             steps + "  }\n}\nproblem pr for small {\n  init {\n" +
                                             init + "  }\n  tasks {\n    run();\n  }\n}\n"}});
  for (const auto& d : r.front.diagnostics.diagnostics())
    if (d.severity == Severity::Error) ADD_FAILURE() << d.message;
  EXPECT_TRUE(r.graph);
  return r.graph ? *r.graph : ir::PlanGraph{};
}

// A `when` condition is read by the action: another order could make the effect happen.
TEST(PlannerDeorder, WhenConditionOrdersTheActionBeforeItsWriter) {
  ir::PlanGraph g = small("", "    look(r0);\n    mark(r1);\n");
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_TRUE(g.nodes[0].effects.empty());
  ASSERT_EQ(g.nodes[0].pre.size(), 1u);
  EXPECT_EQ(g.nodes[0].pre[0].fact, "p(o0)");
  EXPECT_EQ(g.nodes[0].pre[0].value, "false");
  EXPECT_TRUE(reaches(g, 0, 1));
  expect_sound(g, 1, 20);
}

// A state variable inside a term is read: tag(p(s(o0))) waits for point(s(o0) = o2).
TEST(PlannerDeorder, StateVariableInsideATermOrdersTheActionAfterItsWriter) {
  ir::PlanGraph g = small("    s(o0) = o1;\n", "    point(r0);\n    tag(r1);\n");
  ASSERT_EQ(g.nodes.size(), 2u);
  ASSERT_EQ(g.nodes[1].effects.size(), 1u);
  EXPECT_EQ(g.nodes[1].effects[0].fact, "p(o2)");
  EXPECT_TRUE(reaches(g, 0, 1));
  expect_sound(g, 2, 20);
}

// An action that writes a fact twice reports the value it leaves (deletes go first).
TEST(PlannerDeorder, FactWrittenTwiceKeepsTheValueTheActionLeaves) {
  ir::PlanGraph g = small("    p(o2);\n", "    flip(r0);\n");
  ASSERT_EQ(g.nodes.size(), 1u);
  ASSERT_EQ(g.nodes[0].effects.size(), 1u);
  EXPECT_EQ(g.nodes[0].effects[0].fact, "p(o1)");
  EXPECT_EQ(g.nodes[0].effects[0].value, "true");
}

// ---- generated domains: operators with conditional effects, state variables, nested terms ------
//
// Each step of a method body is an operator of its own, generated with preconditions that hold
// where it is called. The interpreter below runs the operators as written (not the graph's
// recorded facts), so a read the planner failed to record shows up as a broken linearisation.

struct Lit {
  enum Kind { P, NotP, SEq, SNe } kind;
  int a, b;  // P/NotP: p(o_a); SEq/SNe: s(o_a) == o_b
};
struct Eff {
  enum Kind { Add, Del, Assign, AddNested, When } kind;
  int a = 0, b = 0;  // Add/Del: p(o_a); Assign: s(o_a) = o_b; AddNested: p(s(o_a))
  Lit cond{Lit::P, 0, 0};
  std::vector<Eff> body;
};
struct Op {
  int agent;
  std::vector<Lit> pre;
  std::vector<Eff> effects;
};

constexpr int kObjects = 4;
constexpr int kNone = -1;
struct World {
  std::vector<char> p = std::vector<char>(kObjects, 0);
  std::vector<int> s = std::vector<int>(kObjects, kNone);
  bool operator==(const World&) const = default;
};

bool holds(const World& w, const Lit& l) {
  switch (l.kind) {
    case Lit::P:
      return w.p[static_cast<std::size_t>(l.a)];
    case Lit::NotP:
      return !w.p[static_cast<std::size_t>(l.a)];
    case Lit::SEq:
      return w.s[static_cast<std::size_t>(l.a)] == l.b;
    case Lit::SNe:
      return w.s[static_cast<std::size_t>(l.a)] != l.b;
  }
  return false;
}

// Writes on the state before the action: (p index or kObjects + s index, value); deletes first.
void collect(const World& w, const Eff& e, std::vector<std::pair<int, int>>& out) {
  switch (e.kind) {
    case Eff::Add:
      out.push_back({e.a, 1});
      break;
    case Eff::Del:
      out.push_back({e.a, 0});
      break;
    case Eff::Assign:
      out.push_back({kObjects + e.a, e.b});
      break;
    case Eff::AddNested:
      if (w.s[static_cast<std::size_t>(e.a)] != kNone)
        out.push_back({w.s[static_cast<std::size_t>(e.a)], 1});
      break;
    case Eff::When:
      if (holds(w, e.cond))
        for (const auto& b : e.body) collect(w, b, out);
      break;
  }
}

void apply(World& w, const Op& op) {
  std::vector<std::pair<int, int>> writes;
  for (const auto& e : op.effects) collect(w, e, writes);
  std::stable_partition(writes.begin(), writes.end(),
                        [](const auto& x) { return x.first < kObjects && x.second == 0; });
  for (auto [at, v] : writes) {
    if (at < kObjects)
      w.p[static_cast<std::size_t>(at)] = static_cast<char>(v);
    else
      w.s[static_cast<std::size_t>(at - kObjects)] = v;
  }
}

std::string lit_text(const Lit& l) {
  std::string o = "o" + std::to_string(l.a);
  switch (l.kind) {
    case Lit::P:
      return "p(" + o + ")";
    case Lit::NotP:
      return "not p(" + o + ")";
    case Lit::SEq:
      return "s(" + o + ") == o" + std::to_string(l.b);
    case Lit::SNe:
      return "s(" + o + ") != o" + std::to_string(l.b);
  }
  return "";
}

void eff_text(const Eff& e, std::ostream& out, const std::string& indent) {
  std::string a = "o" + std::to_string(e.a), b = "o" + std::to_string(e.b);
  switch (e.kind) {
    case Eff::Add:
      out << indent << "p(" << a << ");\n";
      break;
    case Eff::Del:
      out << indent << "not p(" << a << ");\n";
      break;
    case Eff::Assign:
      out << indent << "s(" << a << ") = " << b << ";\n";
      break;
    case Eff::AddNested:
      out << indent << "p(s(" << a << "));\n";
      break;
    case Eff::When:
      out << indent << "when " << lit_text(e.cond) << " {\n";
      for (const auto& c : e.body) eff_text(c, out, indent + "  ");
      out << indent << "}\n";
      break;
  }
}

struct Generated {
  std::string text;
  World init;
  std::vector<Op> ops;
};

Generated generate(std::mt19937& rng) {
  auto below = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  Generated g;
  for (int o = 0; o < kObjects; ++o) {
    g.init.p[static_cast<std::size_t>(o)] = static_cast<char>(below(2));
    g.init.s[static_cast<std::size_t>(o)] = below(3) == 0 ? kNone : below(kObjects);
  }
  World w = g.init;
  auto lit = [&](bool true_now) {
    Lit l{static_cast<Lit::Kind>(below(4)), below(kObjects), below(kObjects)};
    if (holds(w, l) != true_now) {
      static constexpr Lit::Kind flip[] = {Lit::NotP, Lit::P, Lit::SNe, Lit::SEq};
      l.kind = flip[l.kind];
    }
    return l;
  };
  auto simple = [&]() {
    Eff e;
    e.kind = static_cast<Eff::Kind>(below(4));
    e.a = below(kObjects);
    e.b = below(kObjects);
    return e;
  };
  const int steps = 2 + below(9);
  for (int k = 0; k < steps; ++k) {
    Op op;
    op.agent = below(3);
    for (int i = below(3); i-- > 0;) op.pre.push_back(lit(true));
    for (int i = 1 + below(3); i-- > 0;) {
      if (below(3) == 0) {
        Eff e;
        e.kind = Eff::When;
        e.cond = lit(below(2) == 0);
        for (int j = 1 + below(2); j-- > 0;) e.body.push_back(simple());
        op.effects.push_back(e);
      } else {
        op.effects.push_back(simple());
      }
    }
    apply(w, op);
    g.ops.push_back(op);
  }
  std::ostringstream t;
  t << "domain gen;\nimport \"std/agents\";\ntype Thing;\nkind Bot : Agent;\n"
       "agent r0 : Bot;\nagent r1 : Bot;\nagent r2 : Bot;\nobject o0, o1, o2, o3 : Thing;\n"
       "predicate p(x: Thing);\nstate s(x: Thing) : Thing;\n";
  for (std::size_t k = 0; k < g.ops.size(); ++k) {
    const Op& op = g.ops[k];
    t << "operator op" << k << "(r: Bot) by r {\n";
    for (const auto& l : op.pre) t << "  pre " << lit_text(l) << ";\n";
    t << "  effect {\n";
    for (const auto& e : op.effects) eff_text(e, t, "    ");
    t << "  }\n  duration " << 1 + k % 3 << ";\n}\n";
  }
  t << "task run();\nmethod all for run() {\n  do {\n";
  for (std::size_t k = 0; k < g.ops.size(); ++k)
    t << "    op" << k << "(r" << g.ops[k].agent << ");\n";
  t << "  }\n}\nproblem pr for gen {\n  init {\n";
  for (int o = 0; o < kObjects; ++o) {
    if (g.init.p[static_cast<std::size_t>(o)]) t << "    p(o" << o << ");\n";
    if (g.init.s[static_cast<std::size_t>(o)] != kNone)
      t << "    s(o" << o << ") = o" << g.init.s[static_cast<std::size_t>(o)] << ";\n";
  }
  t << "  }\n  tasks {\n    run();\n  }\n}\n";
  g.text = t.str();
  return g;
}

TEST(PlannerDeorder, GeneratedDomainsEveryLinearisationRunsTheOperatorsAsWritten) {
  std::mt19937 rng(7u);
  for (int k = 0; k < 300; ++k) {
    Generated gen = generate(rng);
    SCOPED_TRACE(gen.text);
    auto r = compile_texts({{"gen.task", gen.text}});
    for (const auto& d : r.front.diagnostics.diagnostics())
      if (d.severity == Severity::Error) ADD_FAILURE() << d.message;
    ASSERT_TRUE(r.graph);
    const ir::PlanGraph& g = *r.graph;
    ASSERT_EQ(g.nodes.size(), gen.ops.size());
    expect_sound(g, static_cast<unsigned>(k), 5);
    World planned = gen.init;
    for (const auto& op : gen.ops) apply(planned, op);
    for (int s = 0; s < 20; ++s) {
      std::vector<int> order = random_linearisation(g, rng);
      World w = gen.init;
      for (int id : order) {
        const Op& op = gen.ops[static_cast<std::size_t>(id)];
        for (const auto& l : op.pre)
          ASSERT_TRUE(holds(w, l)) << "op" << id << ": " << lit_text(l) << " in order " << s;
        apply(w, op);
      }
      ASSERT_TRUE(w == planned) << "order " << s << " ends elsewhere";
    }
  }
}

}  // namespace
}  // namespace coplan::deorder_test

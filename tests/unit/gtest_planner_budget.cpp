// The search budget bounds all of the search: every value tried for a method variable is a
// step, so a method whose variables multiply into billions of bindings stops at --max-steps
// with E0603; variables are bound in the order of how constrained they are. Generated domains,
// seeded: the invariant holds for every case.
#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "runtime/planner/planner.hpp"

namespace coplan::planner {
namespace {

// A domain over `n` objects of type Obj and one agent; `method` is the method of task go().
std::string domain(int n, const std::string& predicates, const std::string& method) {
  std::string s = "domain gen;\nimport \"std/agents\";\ntype Obj;\nkind Bot : Agent;\n";
  s += "agent bot : Bot;\n";
  for (int i = 0; i < n; ++i) s += "object o" + std::to_string(i) + " : Obj;\n";
  s += "predicate never(x: Obj);\npredicate ok(x: Obj);\npredicate did(x: Obj);\n" + predicates;
  s += "operator act(r: Bot, x: Obj) by r {\n  pre ok(x);\n  effect {\n    did(x);\n  }\n}\n";
  s += "operator stuck(r: Bot, x: Obj) by r {\n  pre never(x);\n  effect {\n    did(x);\n  }\n}\n";
  s += "task go();\n" + method;
  return s;
}

std::string vars(int k) {
  std::string s = "  vars ";
  for (int i = 0; i < k; ++i) s += (i ? ", x" : "x") + std::to_string(i) + ": Obj";
  return s + ";\n";
}

struct Outcome {
  CompileResult result;
  long long steps = 0;
  std::string code() const {
    for (const auto& d : result.front.diagnostics.diagnostics()) {
      if (d.severity == Severity::Error) return d.code;
    }
    return result.graph ? "plan" : "";
  }
};

Outcome plan_text(const std::string& text, long long max_steps, PlanOptions options = {}) {
  Outcome out;
  options.max_steps = max_steps;
  options.progress = [&](const SearchProgress& p) {
    if (p.done) out.steps = p.steps;
  };
  out.result = compile_texts({{"gen.task", text}}, options);
  return out;
}

std::string problem(const std::string& init) {
  return "problem p for gen {\n  init {\n" + init + "  }\n  tasks {\n    go();\n  }\n}\n";
}

TEST(PlannerBudget, UnboundVariablesStopAtTheStepBudget) {
  // Five variables over 100 objects that no precondition binds, and a body that always fails:
  // 10^10 bindings, each tried and then undone. The budget counts every value tried.
  std::string method = "method m for go() {\n" + vars(5) + "  do {\n    stuck(bot, x4);\n  }\n}\n";
  for (long long budget : {1000LL, 25'000LL}) {
    Outcome o = plan_text(domain(100, "", method) + problem(""), budget);
    EXPECT_EQ(o.code(), "E0603");
    EXPECT_EQ(o.steps, budget + 1);
  }
}

TEST(PlannerBudget, AJointPreconditionOverAllVariablesStopsAtTheStepBudget) {
  // The only precondition needs all four variables: no order can check it before the last
  // one is bound, so the bindings are tried without any method being applied.
  std::string method = "method m for go() {\n" + vars(4) +
                       "  pre rel(x0, x1, x2, x3);\n  do {\n    act(bot, x0);\n  }\n}\n";
  std::string preds = "predicate rel(a: Obj, b: Obj, c: Obj, d: Obj);\n";
  Outcome o = plan_text(domain(100, preds, method) + problem(""), 1000);
  EXPECT_EQ(o.code(), "E0603");
  EXPECT_EQ(o.steps, 1001);
  const auto& d = o.result.front.diagnostics.diagnostics();
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d.front().message.find("search stopped after 1000 steps"), std::string::npos);
}

TEST(PlannerBudget, ConstrainedVariablesAreBoundFirst) {
  // x4 is declared last but is the only one a precondition fixes: bound first, from the one
  // fact that holds, so the search fails (or succeeds) after a handful of steps instead of
  // enumerating the 100^4 values of the others before it.
  std::string fails =
      "method m for go() {\n" + vars(5) + "  pre never(x4);\n  do {\n    act(bot, x0);\n  }\n}\n";
  Outcome none = plan_text(domain(100, "", fails) + problem(""), 1'000'000);
  EXPECT_EQ(none.code(), "E0601");
  EXPECT_LE(none.steps, 2);

  std::string picks = "method m for go() {\n" + vars(5) +
                      "  pre ok(x4) and not did(x4);\n  do {\n    act(bot, x4);\n  }\n}\n";
  Outcome one = plan_text(domain(100, "", picks) + problem("    ok(o57);\n"), 1'000'000);
  ASSERT_EQ(one.code(), "plan");
  ASSERT_EQ(one.result.graph->nodes.size(), 1u);
  EXPECT_EQ(one.result.graph->nodes[0].params[1].second, "o57");
  EXPECT_LE(one.steps, 10);
}

TEST(PlannerBudget, VariablesBoundByTwoArgumentFactsFollowTheJoin) {
  // on(x0, x1) with x1 fixed by a one-argument fact: x1 first, then x0 checked against it.
  std::string preds = "predicate on(a: Obj, b: Obj);\npredicate top(a: Obj);\n";
  std::string method = "method m for go() {\n" + vars(3) +
                       "  pre on(x0, x1) and top(x1);\n  do {\n    act(bot, x0);\n  }\n}\n";
  Outcome o = plan_text(
      domain(60, preds, method) + problem("    top(o40);\n    on(o7, o40);\n    ok(o7);\n"),
      1'000'000);
  ASSERT_EQ(o.code(), "plan");
  EXPECT_EQ(o.result.graph->nodes[0].params[1].second, "o7");
  EXPECT_LE(o.steps, 200);  // 1 (top) + 60 (x0) + 60 (x2) at most, not 60^2
}

// Random methods: k variables over n objects, each unconstrained, fixed by a one-argument fact,
// excluded by a negated one, or joined with an earlier variable; a body that acts on one of
// them. The invariant: the search ends, with a plan exactly when a brute-force enumeration
// finds a binding (unless it stops at the budget), never spends more than the budget plus the
// step that exceeds it, and a plan's action satisfies the constraints.
struct Case {
  int n = 0, k = 0, target = 0;
  std::vector<int> kind;                // per variable: 0 free, 1 fact, 2 negated fact, 3 join
  std::vector<int> partner;             // for joins: the earlier variable
  std::vector<std::vector<char>> fact;  // per variable: f_i(o)
  std::vector<std::vector<std::vector<char>>> rel;  // per variable: r_i(o, p)
  std::vector<char> ok;
  long long budget = 0;
};

Case random_case(std::mt19937& rng) {
  Case c;
  c.n = 1 + static_cast<int>(rng() % 12);
  c.k = 1 + static_cast<int>(rng() % 4);
  c.target = static_cast<int>(rng() % static_cast<unsigned>(c.k));
  c.budget = 20 + static_cast<long long>(rng() % 3000);
  auto n = static_cast<std::size_t>(c.n);
  c.ok.resize(n);
  for (auto& b : c.ok) b = rng() % 3 == 0;
  for (int v = 0; v < c.k; ++v) {
    int kind = static_cast<int>(rng() % 4);
    if (kind == 3 && v == 0) kind = 0;
    c.kind.push_back(kind);
    c.partner.push_back(v ? static_cast<int>(rng() % static_cast<unsigned>(v)) : -1);
    std::vector<char> f(n);
    for (auto& b : f) b = rng() % 2 == 0;
    c.fact.push_back(f);
    std::vector<std::vector<char>> r(n, std::vector<char>(n));
    for (auto& row : r) {
      for (auto& b : row) b = rng() % 3 == 0;
    }
    c.rel.push_back(r);
  }
  return c;
}

std::string case_text(const Case& c) {
  std::string preds, pre, init;
  for (int v = 0; v < c.k; ++v) {
    const std::string i = std::to_string(v), x = "x" + i;
    preds += "predicate f" + i + "(a: Obj);\npredicate r" + i + "(a: Obj, b: Obj);\n";
    std::string conj;
    if (c.kind[static_cast<std::size_t>(v)] == 1) conj = "f" + i + "(" + x + ")";
    if (c.kind[static_cast<std::size_t>(v)] == 2) conj = "not f" + i + "(" + x + ")";
    if (c.kind[static_cast<std::size_t>(v)] == 3)
      conj =
          "r" + i + "(x" + std::to_string(c.partner[static_cast<std::size_t>(v)]) + ", " + x + ")";
    if (!conj.empty()) pre += (pre.empty() ? "" : " and ") + conj;
    for (int o = 0; o < c.n; ++o) {
      const std::string on = "o" + std::to_string(o);
      if (c.fact[static_cast<std::size_t>(v)][static_cast<std::size_t>(o)])
        init += "    f" + i + "(" + on + ");\n";
      for (int p = 0; p < c.n; ++p) {
        if (c.rel[static_cast<std::size_t>(v)][static_cast<std::size_t>(o)]
                 [static_cast<std::size_t>(p)])
          init += "    r" + i + "(" + on + ", o" + std::to_string(p) + ");\n";
      }
    }
  }
  for (int o = 0; o < c.n; ++o) {
    if (c.ok[static_cast<std::size_t>(o)]) init += "    ok(o" + std::to_string(o) + ");\n";
  }
  std::string method = "method m for go() {\n" + vars(c.k) +
                       (pre.empty() ? "" : "  pre " + pre + ";\n") + "  do {\n    act(bot, x" +
                       std::to_string(c.target) + ");\n  }\n}\n";
  return domain(c.n, preds, method) + problem(init);
}

bool satisfies(const Case& c, const std::vector<int>& x) {
  for (int v = 0; v < c.k; ++v) {
    const auto u = static_cast<std::size_t>(v);
    const auto o = static_cast<std::size_t>(x[u]);
    if (c.kind[u] == 1 && !c.fact[u][o]) return false;
    if (c.kind[u] == 2 && c.fact[u][o]) return false;
    if (c.kind[u] == 3 &&
        !c.rel[u][static_cast<std::size_t>(x[static_cast<std::size_t>(c.partner[u])])][o])
      return false;
  }
  return c.ok[static_cast<std::size_t>(x[static_cast<std::size_t>(c.target)])];
}

bool exists(const Case& c) {
  std::vector<int> x(static_cast<std::size_t>(c.k), 0);
  for (;;) {
    if (satisfies(c, x)) return true;
    int v = c.k - 1;
    while (v >= 0 && ++x[static_cast<std::size_t>(v)] == c.n) x[static_cast<std::size_t>(v--)] = 0;
    if (v < 0) return false;
  }
}

TEST(PlannerBudget, RandomMethodsKeepTheBudgetAndFindWhatExists) {
  const char* env = std::getenv("COPLAN_BUDGET_CASES");
  const int cases = env ? std::atoi(env) : 300;
  std::mt19937 rng(20261218);
  int planned = 0, exhausted = 0, stopped = 0;
  for (int i = 0; i < cases; ++i) {
    Case c = random_case(rng);
    const std::string text = case_text(c);
    Outcome o = plan_text(text, c.budget);
    const std::string code = o.code();
    ASSERT_TRUE(code == "plan" || code == "E0601" || code == "E0603") << code << "\n" << text;
    ASSERT_LE(o.steps, c.budget + 1) << text;
    const bool some = exists(c);
    if (code == "E0603") {
      ++stopped;
      ASSERT_EQ(o.steps, c.budget + 1) << text;
      continue;
    }
    ASSERT_EQ(code == "plan", some) << text;
    if (code == "plan") {
      ++planned;
      const auto& node = o.result.graph->nodes.at(0);
      const int obj = std::stoi(node.params.at(1).second.substr(1));
      ASSERT_TRUE(c.ok[static_cast<std::size_t>(obj)]) << text;
    } else {
      ++exhausted;
    }
  }
  // The generator reaches all three outcomes.
  if (cases >= 300) {
    EXPECT_GT(planned, 0);
    EXPECT_GT(exhausted, 0);
    EXPECT_GT(stopped, 0);
  }
}

}  // namespace
}  // namespace coplan::planner

// A problem's init overrides its domain's (docs/language.md, State): `not p(x);` removes a fact
// the domain's init states, `f(x) = v;` replaces the value the domain gave f(x). The planner's
// initial state, the plan graph's initial state and the plan follow the override.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "compiler/driver/frontend.hpp"
#include "runtime/planner/lower.hpp"
#include "runtime/planner/planner.hpp"

namespace problem_init_test {

// An arm that must put down what it holds before it picks the bolt, and a bolt that the domain
// puts on the shelf.
const char* kDomain = R"task(domain lab;
kind Arm;
type Part;
type Place = { bench, shelf };
object bolt, nut : Part;
agent arm : Arm;
predicate hand_empty(a: Arm);
predicate loose(p: Part);
predicate holding(a: Arm, p: Part);
state position(p: Part) : Place;

operator pick(a: Arm, p: Part) by a {
  pre hand_empty(a) and loose(p);
  effect {
    holding(a, p);
    not hand_empty(a);
    not loose(p);
  }
}

operator put_down(a: Arm, p: Part) by a {
  pre holding(a, p);
  effect {
    hand_empty(a);
    loose(p);
    not holding(a, p);
  }
}

task fetch(p: Part);

method fetch_free for fetch(p) {
  vars a: Arm;
  pre hand_empty(a);
  do {
    pick(a, p);
  }
}

method fetch_after_put_down for fetch(p) {
  vars a: Arm, q: Part;
  pre holding(a, q);
  do {
    put_down(a, q);
    pick(a, p);
  }
}

init {
  hand_empty(arm);
  loose(bolt);
  position(bolt) = shelf;
}
)task";

std::string problem(const std::string& init) {
  return "import \"lab.task\";\nproblem q for lab {\n  init {\n" + init +
         "  }\n  tasks {\n    fetch(bolt);\n  }\n}\n";
}

// The domain and the problem in a fresh folder (imports are resolved on disk); the problem's
// path.
std::string write_files(const std::string& init) {
  namespace fs = std::filesystem;
  static int counter = 0;
  fs::path dir = fs::temp_directory_path() / ("coplan-problem-init-" + std::to_string(::getpid()) +
                                              "-" + std::to_string(counter++));
  fs::create_directories(dir);
  std::ofstream(dir / "lab.task") << kDomain;
  std::ofstream(dir / "q.task") << problem(init);
  return (dir / "q.task").string();
}

void remove_files(const std::string& problem_path) {
  std::filesystem::remove_all(std::filesystem::path(problem_path).parent_path());
}

coplan::FrontEndResult front_end(const std::string& init) {
  std::string path = write_files(init);
  coplan::FrontEndResult r = coplan::run_front_end({path});
  remove_files(path);
  return r;
}

std::vector<std::string> codes(const coplan::DiagnosticSink& sink) {
  std::vector<std::string> out;
  for (const auto& d : sink.diagnostics()) out.push_back(d.code + " " + d.message);
  return out;
}

// The lowered initial state as text: "pred(args)" or "pred(args)=value", in its order.
std::vector<std::string> initial_state(const std::string& init) {
  coplan::FrontEndResult front = front_end(init);
  EXPECT_FALSE(front.diagnostics.has_errors())
      << ::testing::PrintToString(codes(front.diagnostics));
  coplan::DiagnosticSink sink;
  int p = coplan::planner::find_problem(front, "q", sink);
  EXPECT_GE(p, 0);
  if (p < 0) return {};
  auto domain = coplan::planner::lower_problem(front, p, sink);
  EXPECT_TRUE(domain) << ::testing::PrintToString(codes(sink));
  if (!domain) return {};
  std::vector<std::string> out;
  for (const auto& f : domain->init) {
    const auto& pred = domain->predicates[static_cast<std::size_t>(f.pred)];
    std::string text = pred.name + "(";
    for (std::size_t i = 0; i < f.args.size(); ++i)
      text += (i ? "," : "") + domain->objects[static_cast<std::size_t>(f.args[i])].name;
    text += ")";
    if (pred.is_state) text += "=" + domain->objects[static_cast<std::size_t>(f.value)].name;
    out.push_back(text);
  }
  return out;
}

TEST(ProblemInit, WithoutOverrideTheDomainsInitIsTheInitialState) {
  EXPECT_EQ(initial_state(""),
            (std::vector<std::string>{"hand_empty(arm)", "loose(bolt)", "position(bolt)=shelf"}));
}

TEST(ProblemInit, NegationRemovesTheDomainsFact) {
  EXPECT_EQ(initial_state("    not hand_empty(arm);\n    holding(arm, nut);\n"),
            (std::vector<std::string>{"loose(bolt)", "position(bolt)=shelf", "holding(arm,nut)"}));
}

TEST(ProblemInit, ReassignmentReplacesTheDomainsValueOnce) {
  // One entry for position(bolt), with the problem's value: the plan graph lists each fact once.
  EXPECT_EQ(initial_state("    position(bolt) = bench;\n"),
            (std::vector<std::string>{"hand_empty(arm)", "loose(bolt)", "position(bolt)=bench"}));
}

TEST(ProblemInit, OverrideHoldsWhateverOrderTheProblemWritesItsFacts) {
  std::vector<std::string> a = initial_state(
      "    not hand_empty(arm);\n    position(bolt) = bench;\n    holding(arm, nut);\n");
  std::vector<std::string> b = initial_state(
      "    holding(arm, nut);\n    position(bolt) = bench;\n    not hand_empty(arm);\n");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  EXPECT_EQ(std::count(a.begin(), a.end(), "hand_empty(arm)"), 0);
}

TEST(ProblemInit, ThePlanStartsFromTheOverriddenState) {
  auto plan_of = [](const std::string& init) {
    std::string path = write_files(init);
    auto r = coplan::planner::compile_files({path});
    remove_files(path);
    EXPECT_TRUE(r.graph) << ::testing::PrintToString(codes(r.front.diagnostics));
    std::vector<std::string> ops;
    if (!r.graph) return std::make_pair(ops, std::vector<std::string>{});
    for (const auto& n : r.graph->nodes) ops.push_back(n.op);
    std::vector<std::string> facts;
    for (const auto& f : r.graph->initial_state) facts.push_back(f.fact + "=" + f.value);
    return std::make_pair(ops, facts);
  };
  auto [free_ops, free_facts] = plan_of("");
  EXPECT_EQ(free_ops, std::vector<std::string>{"pick"});
  // The arm holds the nut instead of being empty: it puts the nut down first.
  auto [busy_ops, busy_facts] =
      plan_of("    not hand_empty(arm);\n    holding(arm, nut);\n    position(bolt) = bench;\n");
  EXPECT_EQ(busy_ops, (std::vector<std::string>{"put_down", "pick"}));
  EXPECT_EQ(std::count_if(busy_facts.begin(), busy_facts.end(),
                          [](const std::string& f) { return f.rfind("hand_empty(", 0) == 0; }),
            0)
      << ::testing::PrintToString(busy_facts);
  EXPECT_EQ(std::count_if(busy_facts.begin(), busy_facts.end(),
                          [](const std::string& f) { return f.rfind("position(bolt)", 0) == 0; }),
            1)
      << ::testing::PrintToString(busy_facts);
}

TEST(ProblemInit, ContradictionsAndNegationsWithoutEffectAreReported) {
  auto has = [](const coplan::FrontEndResult& r, const std::string& code) {
    const auto& ds = r.diagnostics.diagnostics();
    return std::any_of(ds.begin(), ds.end(), [&](const auto& d) { return d.code == code; });
  };
  EXPECT_TRUE(has(front_end("    not loose(bolt);\n    loose(bolt);\n"), "E0504"));
  EXPECT_TRUE(has(front_end("    loose(nut);\n    not loose(nut);\n"), "E0504"));
  EXPECT_TRUE(has(front_end("    not loose(nut);\n"), "W0205"));
  EXPECT_FALSE(has(front_end("    not loose(bolt);\n"), "W0205"));
  EXPECT_TRUE(has(front_end("    not position(bolt);\n"), "E0203"));
  EXPECT_TRUE(has(front_end("    not position(bolt) = bench;\n"), "E0504"));
}

}  // namespace problem_init_test

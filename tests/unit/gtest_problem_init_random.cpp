// Randomly generated problem inits (seeded) against an independent reading of what was
// generated. The parser makes each initial fact its AST node as soon as it is matched and the
// checker indexes a problem's facts by what they state; whatever the facts, the comments and the
// init blocks around them:
//   - the problem's facts in the AST are the facts generated, in order, with their places;
//   - the diagnostics of the init (E0504 contradictions, W0205 negations without effect, E0102
//     unknown objects) are those a plain reading of the generated list predicts, at their lines;
//   - without errors, the planner's initial state is the domain's init with the problem's facts
//     applied on top, as computed from the generated list.
// COPLAN_INIT_CASES=N runs N cases instead of 300.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "compiler/driver/frontend.hpp"
#include "runtime/planner/lower.hpp"

namespace problem_init_random_test {

// Domain objects c0..c3, problem objects o0..o5; predicates of one and two arguments and a state
// variable; the domain's init states p(c0), q(c1, c2) and s(c0) = c1.
const char* kDomain = R"task(domain d;
kind Arm;
type T;
object c0, c1, c2, c3 : T;
agent arm : Arm;
predicate p(x: T);
predicate q(x: T, y: T);
state s(x: T) : T;

operator touch(a: Arm, x: T) by a {
  pre p(x);
  effect {
    q(x, x);
  }
}

task go();

method go_now for go() {
  vars a: Arm;
  do {
    touch(a, c0);
  }
}

init {
  p(c0);
  q(c1, c2);
  s(c0) = c1;
}
)task";

struct GenFact {
  enum Kind { Assert, Negate, Assign } kind = Assert;
  std::string pred;
  std::vector<std::string> args;
  std::string value;
  int line = 0;  // 1-based line of the fact in the text
  std::string key() const {
    std::string k = pred + "(";
    for (const auto& a : args) k += a + ",";
    return k;
  }
};

struct Case {
  std::string text;
  std::vector<GenFact> facts;
  bool unknown_object = false;
};

Case generate(std::mt19937& rng) {
  Case c;
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  auto object = [&] {
    if (pick(40) == 0) {
      c.unknown_object = true;
      return std::string("zz") + std::to_string(pick(3));
    }
    return pick(3) == 0 ? "c" + std::to_string(pick(4)) : "o" + std::to_string(pick(6));
  };
  std::string text = kDomain;
  auto line_of_end = [&] {
    return 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  };
  text += "\nproblem pr for d {\n  object o0, o1, o2, o3, o4, o5 : T;\n";
  const int blocks = 1 + pick(3);
  for (int b = 0; b < blocks; ++b) {
    text += pick(2) ? "  init {\n" : "  init { // the facts; } of this block\n";
    const int n = pick(12);
    for (int i = 0; i < n; ++i) {
      GenFact f;
      const int shape = pick(3);
      f.pred = shape == 0 ? "p" : shape == 1 ? "q" : "s";
      f.args.push_back(object());
      if (f.pred == "q") f.args.push_back(object());
      if (f.pred == "s") {
        f.kind = GenFact::Assign;
        f.value = object();
      } else {
        f.kind = pick(3) == 0 ? GenFact::Negate : GenFact::Assert;
      }
      // Repeat an earlier fact's atom now and then, to make contradictions and duplicates.
      if (!c.facts.empty() && pick(4) == 0) {
        const GenFact& earlier =
            c.facts[static_cast<std::size_t>(pick(static_cast<int>(c.facts.size())))];
        f.pred = earlier.pred;
        f.args = earlier.args;
        f.kind = earlier.kind == GenFact::Assign ? GenFact::Assign
                 : pick(2)                       ? GenFact::Negate
                                                 : GenFact::Assert;
        f.value = f.kind == GenFact::Assign ? object() : std::string();
      }
      f.line = line_of_end();
      text += "    ";
      if (f.kind == GenFact::Negate) text += "not ";
      text += f.pred + "(";
      for (std::size_t k = 0; k < f.args.size(); ++k) text += (k ? ", " : "") + f.args[k];
      text += ")";
      if (f.kind == GenFact::Assign) text += " = " + f.value;
      text += ";";
      switch (pick(6)) {
        case 0:
          text += " // a comment; with } and ;";
          break;
        case 1:
          text += " /* ; } */";
          break;
        default:
          break;
      }
      text += "\n";
      if (pick(8) == 0) text += "    /* a block comment\n       over lines; } */\n";
      c.facts.push_back(std::move(f));
    }
    text += "  }\n";
  }
  text += "  tasks {\n    go();\n  }\n}\n";
  c.text = std::move(text);
  return c;
}

// What a plain reading of the generated facts predicts: code and line of each diagnostic.
std::multiset<std::pair<std::string, int>> expected_diagnostics(const Case& c) {
  std::multiset<std::pair<std::string, int>> out;
  std::map<std::string, int> asserted, negated, assigned;
  const std::set<std::string> domain_facts = {"p(c0,", "q(c1,c2,"};
  for (const auto& f : c.facts) {
    for (const auto& a : f.args) {
      if (a.rfind("zz", 0) == 0) out.insert({"E0102", f.line});
    }
    if (f.value.rfind("zz", 0) == 0) out.insert({"E0102", f.line});
    const std::string k = f.key();
    if (f.kind == GenFact::Negate) {
      if (asserted.count(k)) out.insert({"E0504", f.line});
      negated.try_emplace(k, f.line);
    } else if (f.kind == GenFact::Assert) {
      if (negated.count(k)) out.insert({"E0504", f.line});
      asserted.try_emplace(k, f.line);
    } else if (!assigned.try_emplace(k, f.line).second) {
      out.insert({"E0504", f.line});
    }
  }
  for (const auto& f : c.facts) {
    const std::string k = f.key();
    if (f.kind == GenFact::Negate && !asserted.count(k) && !domain_facts.count(k))
      out.insert({"W0205", f.line});
  }
  return out;
}

// The initial state a plain reading predicts: the domain's init with the problem's facts on top.
std::set<std::string> expected_state(const Case& c) {
  std::set<std::string> facts = {"p(c0)", "q(c1,c2)"};
  std::map<std::string, std::string> values = {{"s(c0)", "c1"}};
  for (const auto& f : c.facts) {
    std::string atom = f.pred + "(";
    for (std::size_t k = 0; k < f.args.size(); ++k) atom += (k ? "," : "") + f.args[k];
    atom += ")";
    if (f.kind == GenFact::Assert) facts.insert(atom);
    if (f.kind == GenFact::Negate) facts.erase(atom);
    if (f.kind == GenFact::Assign) values[atom] = f.value;
  }
  for (const auto& [atom, value] : values) facts.insert(atom + "=" + value);
  return facts;
}

int cases() {
  const char* n = std::getenv("COPLAN_INIT_CASES");
  return n ? std::max(1, std::atoi(n)) : 300;
}

TEST(ProblemInitRandom, FactsDiagnosticsAndInitialStateFollowTheGeneratedList) {
  std::mt19937 rng(20261218);
  int lowered = 0;
  for (int i = 0; i < cases(); ++i) {
    Case c = generate(rng);
    SCOPED_TRACE("case " + std::to_string(i) + ":\n" + c.text.substr(std::string(kDomain).size()));
    coplan::FrontEndOptions options;
    options.load.stdlib_dir = std::string(COPLAN_SOURCE_DIR) + "/stdlib";
    coplan::FrontEndResult front = coplan::run_front_end_texts({{"case.task", c.text}}, options);
    const coplan::SourceManager& sm = front.program->sources;

    // The AST's facts are the generated ones, in order, each on its line.
    ASSERT_EQ(front.model.problems.size(), 1u);
    const auto& init = front.model.problems[0].decl->init;
    ASSERT_EQ(init.size(), c.facts.size());
    for (std::size_t k = 0; k < init.size(); ++k) {
      const auto& f = init[k];
      const GenFact& g = c.facts[k];
      EXPECT_EQ(f.atom.head.text, g.pred);
      ASSERT_EQ(f.atom.args.size(), g.args.size());
      for (std::size_t a = 0; a < g.args.size(); ++a)
        EXPECT_EQ(f.atom.args[a].head.text, g.args[a]);
      EXPECT_EQ(f.negated, g.kind == GenFact::Negate);
      EXPECT_EQ(static_cast<bool>(f.value), g.kind == GenFact::Assign);
      if (f.value) EXPECT_EQ(f.value->head.text, g.value);
      EXPECT_EQ(sm.location(f.range.file, f.range.begin).line, static_cast<uint32_t>(g.line));
    }

    // The problem's diagnostics (the domain's lints are the same in every case).
    const auto domain_lines =
        static_cast<int>(std::count(kDomain, kDomain + std::strlen(kDomain), '\n'));
    std::multiset<std::pair<std::string, int>> got;
    for (const auto& d : front.diagnostics.diagnostics()) {
      const auto line = static_cast<int>(sm.location(d.range.file, d.range.begin).line);
      if (line > domain_lines + 1) got.insert({d.code, line});
    }
    EXPECT_EQ(got, expected_diagnostics(c));

    if (front.diagnostics.has_errors()) continue;
    coplan::DiagnosticSink sink;
    int p = coplan::planner::find_problem(front, "pr", sink);
    ASSERT_GE(p, 0);
    auto domain = coplan::planner::lower_problem(front, p, sink);
    ASSERT_TRUE(domain);
    std::set<std::string> state;
    for (const auto& f : domain->init) {
      const auto& pred = domain->predicates[static_cast<std::size_t>(f.pred)];
      std::string text = pred.name + "(";
      for (std::size_t k = 0; k < f.args.size(); ++k)
        text += (k ? "," : "") + domain->objects[static_cast<std::size_t>(f.args[k])].name;
      text += ")";
      if (pred.is_state) text += "=" + domain->objects[static_cast<std::size_t>(f.value)].name;
      state.insert(text);
    }
    EXPECT_EQ(state, expected_state(c));
    ++lowered;
  }
  // Enough cases without errors reach the planner for the comparison to mean something.
  EXPECT_GT(lowered, cases() / 10);
}

}  // namespace problem_init_random_test

// `coplan verify`'s checker against the planner: plans the planner finds for seeded, randomly
// generated small HDDL problems (two domains) verify; the same plans with an action dropped, two
// different actions swapped or a wrong method name are rejected, each with a reason.
// COPLAN_HDDL_VERIFY_CASES=N runs N problems per domain instead of 100, COPLAN_HDDL_SEED=S
// other ones.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "compiler/hddl/ipc_plan.hpp"
#include "compiler/hddl/translate.hpp"
#include "compiler/hddl/verify.hpp"
#include "runtime/planner/planner.hpp"

namespace hddl_verify_test {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Transport with capacities, as the IPC domain, and a goal.
const std::string kTransport = R"((define (domain transport)
  (:requirements :typing :hierarchy :negative-preconditions)
  (:types location capacity-number - object package vehicle - locatable locatable - object)
  (:predicates (road ?a ?b - location) (at ?x - locatable ?l - location)
               (in ?p - package ?v - vehicle) (capacity ?v - vehicle ?c - capacity-number)
               (capacity-predecessor ?a ?b - capacity-number))
  (:task deliver :parameters (?p - package ?l - location))
  (:task get-to :parameters (?v - vehicle ?l - location))
  (:method m-deliver :parameters (?l1 ?l2 - location ?p - package ?v - vehicle)
    :task (deliver ?p ?l2)
    :ordered-subtasks (and (get-to ?v ?l1) (pick-up ?v ?l1 ?p) (get-to ?v ?l2) (drop ?v ?l2 ?p)))
  (:method m-here :parameters (?v - vehicle ?l - location) :task (get-to ?v ?l)
    :precondition (at ?v ?l) :ordered-subtasks ())
  (:method m-drive :parameters (?v - vehicle ?l1 ?l2 - location) :task (get-to ?v ?l2)
    :precondition (at ?v ?l1) :ordered-subtasks (drive ?v ?l1 ?l2))
  (:method m-via :parameters (?v - vehicle ?l2 ?l3 - location) :task (get-to ?v ?l3)
    :subtasks (and (t0 (get-to ?v ?l2)) (t1 (drive ?v ?l2 ?l3))) :ordering (< t0 t1))
  (:action drive :parameters (?v - vehicle ?a ?b - location)
    :precondition (and (at ?v ?a) (road ?a ?b)) :effect (and (not (at ?v ?a)) (at ?v ?b)))
  (:action pick-up :parameters (?v - vehicle ?l - location ?p - package)
    :precondition (and (at ?v ?l) (at ?p ?l) (exists (?s1 ?s2 - capacity-number)
                      (and (capacity-predecessor ?s1 ?s2) (capacity ?v ?s2))))
    :effect (and (not (at ?p ?l)) (in ?p ?v)
                 (forall (?s1 ?s2 - capacity-number)
                   (when (and (capacity-predecessor ?s1 ?s2) (capacity ?v ?s2))
                     (and (capacity ?v ?s1) (not (capacity ?v ?s2)))))))
  (:action drop :parameters (?v - vehicle ?l - location ?p - package)
    :precondition (and (at ?v ?l) (in ?p ?v))
    :effect (and (not (in ?p ?v)) (at ?p ?l)
                 (forall (?s1 ?s2 - capacity-number)
                   (when (and (capacity-predecessor ?s1 ?s2) (capacity ?v ?s1))
                     (and (capacity ?v ?s2) (not (capacity ?v ?s1))))))))
)";

std::string transport_problem(std::mt19937& rng) {
  int locations = 2 + static_cast<int>(rng() % 4), packages = 1 + static_cast<int>(rng() % 3);
  std::string s = "(define (problem t) (:domain transport)\n  (:objects";
  for (int l = 0; l < locations; ++l) s += " l" + std::to_string(l);
  s += " - location";
  for (int p = 0; p < packages; ++p) s += " p" + std::to_string(p);
  s += " - package v0 - vehicle c0 c1 c2 - capacity-number)\n  (:htn :ordered-subtasks (and";
  std::vector<int> goal(packages);
  for (int p = 0; p < packages; ++p) {
    goal[p] = static_cast<int>(rng() % locations);
    s += " (deliver p" + std::to_string(p) + " l" + std::to_string(goal[p]) + ")";
  }
  s += "))\n  (:init (capacity-predecessor c0 c1) (capacity-predecessor c1 c2) (capacity v0 c" +
       std::to_string(1 + rng() % 2) + ") (at v0 l" + std::to_string(rng() % locations) + ")";
  for (int l = 1; l < locations; ++l) {  // a random tree, roads both ways, and a few more
    int to = static_cast<int>(rng() % l);
    s += " (road l" + std::to_string(l) + " l" + std::to_string(to) + ") (road l" +
         std::to_string(to) + " l" + std::to_string(l) + ")";
  }
  for (int p = 0; p < packages; ++p)
    s += " (at p" + std::to_string(p) + " l" + std::to_string(rng() % locations) + ")";
  s += ")\n  (:goal (and";
  for (int p = 0; p < packages; ++p)
    s += " (at p" + std::to_string(p) + " l" + std::to_string(goal[p]) + ")";
  return s + ")))\n";
}

std::string rooms_problem(std::mt19937& rng) {
  int rooms = 1 + static_cast<int>(rng() % 4), items = 1 + static_cast<int>(rng() % 3);
  std::string s = "(define (problem r) (:domain rooms)\n  (:objects";
  for (int r = 0; r < rooms; ++r) s += " r" + std::to_string(r);
  s += " - room";
  for (int i = 0; i < items; ++i)
    s += std::string(" i") + std::to_string(i) + (rng() % 2 ? " - parcel" : " - letter");
  s += " bot - robot)\n  (:htn :ordered-subtasks (and";
  auto place = [&](unsigned k) {
    return k == 0 ? std::string("hall") : "r" + std::to_string(k - 1);
  };
  for (int i = 0; i < items; ++i)
    s += " (deliver i" + std::to_string(i) + " " + place(rng() % (rooms + 1)) + ")";
  s += "))\n  (:init (empty bot) (at bot " + place(rng() % (rooms + 1)) + ")";
  for (int r = 0; r < rooms; ++r) s += " (door r" + std::to_string(r) + " hall)";
  for (int i = 0; i < items; ++i)
    s += " (in i" + std::to_string(i) + " " + place(rng() % (rooms + 1)) + ")";
  return s + "))\n";
}

struct Line {
  std::string text;
  bool action = false, abstract = false;
};

std::vector<Line> lines_of(const std::string& plan) {
  std::vector<Line> out;
  std::istringstream in(plan);
  bool roots = false;
  for (std::string l; std::getline(in, l);) {
    Line x{l};
    if (l.rfind("root", 0) == 0) roots = true;
    if (!l.empty() && std::isdigit(static_cast<unsigned char>(l[0]))) {
      x.action = !roots;
      x.abstract = roots;
    }
    out.push_back(x);
  }
  return out;
}

std::string join(const std::vector<Line>& lines) {
  std::string s;
  for (const auto& l : lines) s += l.text + "\n";
  return s;
}

// "ID rest": the id and the rest.
std::pair<std::string, std::string> split_id(const std::string& l) {
  auto sp = l.find(' ');
  return {l.substr(0, sp), sp == std::string::npos ? "" : l.substr(sp + 1)};
}

struct Verdict {
  bool valid;
  std::string code, message;
};

Verdict check(coplan::hddl::ImportResult& r, const std::string& plan) {
  coplan::DiagnosticSink sink;
  uint32_t f = r.sources.add("plan.txt", plan);
  auto v = coplan::hddl::verify_plan(*r.domain, *r.problem, r.sources, f, sink);
  Verdict out{v.valid, "", ""};
  if (!sink.diagnostics().empty()) {
    out.code = sink.diagnostics()[0].code;
    out.message = sink.diagnostics()[0].message;
  }
  return out;
}

void run_family(const std::string& name, const std::string& domain,
                std::string (*generate)(std::mt19937&)) {
  const int cases = std::getenv("COPLAN_HDDL_VERIFY_CASES")
                        ? std::atoi(std::getenv("COPLAN_HDDL_VERIFY_CASES"))
                        : 100;
  const unsigned seed =
      std::getenv("COPLAN_HDDL_SEED") ? std::atoi(std::getenv("COPLAN_HDDL_SEED")) : 2020;
  std::mt19937 rng(seed);
  int planned = 0, mutants = 0;
  for (int c = 0; c < cases; ++c) {
    std::string problem = generate(rng);
    SCOPED_TRACE(name + " case " + std::to_string(c) + " of seed " + std::to_string(seed) + "\n" +
                 problem);
    auto r = coplan::hddl::import_texts("domain.hddl", domain, "p.hddl", problem);
    ASSERT_TRUE(r.translation) << (r.diagnostics.diagnostics().empty()
                                       ? ""
                                       : r.diagnostics.diagnostics()[0].message);
    coplan::planner::PlanOptions options;
    options.max_steps = 200'000;
    auto compiled = coplan::planner::compile_texts({{"p.hddl.task", r.translation->text}}, options);
    if (!compiled.graph) continue;  // unsolvable (or beyond the bound): nothing to verify
    ++planned;
    std::string error;
    std::string plan =
        coplan::hddl::write_ipc_plan(*compiled.graph, *r.translation, *r.domain, *r.problem, error);
    ASSERT_TRUE(error.empty()) << error;
    Verdict ok = check(r, plan);
    ASSERT_TRUE(ok.valid) << plan << ok.code << ": " << ok.message;

    auto lines = lines_of(plan);
    std::vector<std::size_t> actions, abstract;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].action) actions.push_back(i);
      if (lines[i].abstract) abstract.push_back(i);
    }
    auto expect_rejected = [&](const std::string& mutant, const std::string& what) {
      Verdict v = check(r, mutant);
      EXPECT_FALSE(v.valid) << what << "\n" << mutant;
      EXPECT_TRUE(v.code == "E0908" || v.code == "E0909") << what << ": " << v.code;
      EXPECT_FALSE(v.message.empty()) << what;
      ++mutants;
    };
    if (!actions.empty()) {  // an action dropped
      auto m = lines;
      m.erase(m.begin() + static_cast<long>(actions[rng() % actions.size()]));
      expect_rejected(join(m), "dropped action");
    }
    for (int tries = 0; tries < 20 && actions.size() >= 2;
         ++tries) {  // two different actions swapped
      std::size_t a = actions[rng() % actions.size()], b = actions[rng() % actions.size()];
      auto [ia, ra] = split_id(lines[a].text);
      auto [ib, rb] = split_id(lines[b].text);
      if (ra.substr(0, ra.find(' ')) == rb.substr(0, rb.find(' '))) continue;
      auto m = lines;
      m[a].text = ia + " " + rb;
      m[b].text = ib + " " + ra;
      expect_rejected(join(m), "swapped actions");
      break;
    }
    if (!abstract.empty()) {  // a wrong method name
      auto m = lines;
      std::string& l = m[abstract[rng() % abstract.size()]].text;
      auto arrow = l.find(" -> ");
      auto end = l.find(' ', arrow + 4);
      std::string method =
          l.substr(arrow + 4, end == std::string::npos ? std::string::npos : end - arrow - 4);
      // Another method is wrong only when it decomposes another task (a method of the same
      // task may fit as well), or a name that is no method.
      std::string task, other;
      for (const auto& dm : r.domain->methods) {
        if (dm.name.text == method) task = dm.task.text;
      }
      for (const auto& dm : r.domain->methods) {
        if (dm.task.text != task && (rng() % 2 || other.empty())) other = dm.name.text;
      }
      if (other.empty() || rng() % 4 == 0) other = method + "-x";
      l.replace(arrow + 4, method.size(), other);
      expect_rejected(join(m), "wrong method " + other);
    }
  }
  EXPECT_GT(planned, cases / 2) << name;
  EXPECT_GT(mutants, planned) << name;
}

TEST(HddlVerify, TransportPlansVerifyAndMutantsAreRejected) {
  run_family("transport", kTransport, transport_problem);
}

TEST(HddlVerify, RoomsPlansVerifyAndMutantsAreRejected) {
  run_family("rooms", read(fs::path(COPLAN_SOURCE_DIR) / "tests/data/hddl/rooms/domain.hddl"),
             rooms_problem);
}

TEST(HddlVerify, MalformedPlansAreE0908AtTheirLine) {
  auto r = coplan::hddl::import_texts(
      "d.hddl",
      "(define (domain d) (:predicates (a)) (:task t :parameters ())\n"
      " (:method m :parameters () :task (t) :ordered-subtasks (x)) (:action x :effect (a)))",
      "p.hddl",
      "(define (problem p) (:domain d) (:htn :ordered-subtasks (t)) (:init) (:goal (a)))");
  ASSERT_TRUE(r.domain && r.problem);
  EXPECT_TRUE(check(r, "==>\n0 x\nroot 1\n1 t -> m 0\n<==\n").valid);
  for (const char* bad : {"0 x\nroot 1\n1 t -> m 0\n<==\n", "==>\n0 x\nroot 1\n1 t -> m 0\n",
                          "==>\n0 x\n1 t -> m 0\n<==\n", "==>\n0 x\nroot 1\n1 t -> m 7\n<==\n",
                          "==>\n0 x\n0 x\nroot 1\n1 t -> m 0\n<==\n", "==>\nx 0\nroot 1\n<==\n",
                          "==>\n0 x\nroot 1\n1 t ->\n<==\n"}) {
    Verdict v = check(r, bad);
    EXPECT_FALSE(v.valid) << bad;
    EXPECT_EQ(v.code, "E0908") << bad << v.message;
  }
  Verdict goal = check(r, "==>\nroot 0\n0 t -> m\n<==\n");
  EXPECT_FALSE(goal.valid);
  EXPECT_EQ(goal.code, "E0909");
}

}  // namespace hddl_verify_test

namespace hddl_verify_test {

// A decomposition 60000 levels deep (Towers of 14 rings is 16383 actions deep): the checker walks
// it with a stack of its own, so the depth never reaches the C++ stack (it crashed on Towers 14).
TEST(HddlVerify, DeepDecompositionsVerifyWithoutRecursion) {
  auto r = coplan::hddl::import_texts(
      "d.hddl",
      "(define (domain d) (:predicates (done)) (:task t :parameters ())\n"
      " (:method rec :parameters () :task (t) :ordered-subtasks (and (x) (t)))\n"
      " (:method stop :parameters () :task (t) :ordered-subtasks (x))\n"
      " (:action x :parameters () :effect (done)))",
      "p.hddl",
      "(define (problem p) (:domain d) (:htn :ordered-subtasks (t)) (:init) (:goal (done)))");
  ASSERT_TRUE(r.domain && r.problem);
  const int n = 60000;
  std::string plan = "==>\n";
  for (int i = 0; i < n; ++i) plan += std::to_string(i) + " x\n";
  plan += "root " + std::to_string(n) + "\n";
  for (int i = 0; i < n; ++i) {
    plan += std::to_string(n + i) + " t -> " + (i + 1 < n ? "rec " : "stop ") + std::to_string(i) +
            (i + 1 < n ? " " + std::to_string(n + i + 1) : "") + "\n";
  }
  plan += "<==\n";
  Verdict v = check(r, plan);
  EXPECT_TRUE(v.valid) << v.code << ": " << v.message;
  auto swapped = plan;
  swapped.replace(swapped.find("-> stop"), 7, "-> rec ");
  EXPECT_FALSE(check(r, swapped).valid);
}

}  // namespace hddl_verify_test

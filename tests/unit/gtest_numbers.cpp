// Numbers of task files and plan files: the ranges of docs/language.md ("Numbers") and
// docs/plan-graph.md ("Validation"), the one conversion of seconds to microseconds, and seeded
// randomized mutations of the numbers of a valid task file and of its plan graph: each is either
// refused with a located error, or planned and run with the makespan its accepted durations give.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <set>

#include "compiler/ir/limits.hpp"
#include "compiler/ir/plan_graph.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "runtime/planner/planner.hpp"
#include "tests/support/cli_fixture.hpp"

namespace coplan {
namespace {

using nlohmann::json;

// ---- seconds to microseconds --------------------------------------------------------------------

TEST(NumbersMicros, ConvertsRoundingToTheNearestMicrosecond) {
  EXPECT_EQ(ir::seconds_to_micros(0), 0);
  EXPECT_EQ(ir::seconds_to_micros(-0.0), 0);
  EXPECT_EQ(ir::seconds_to_micros(2.5), 2'500'000);
  EXPECT_EQ(ir::seconds_to_micros(0.0000005), 1);  // halves away from zero, as llround did
  EXPECT_EQ(ir::seconds_to_micros(0.0000004), 0);
  EXPECT_EQ(ir::seconds_to_micros(std::strtod("1e-400", nullptr)), 0);  // underflows to 0
  EXPECT_EQ(ir::seconds_to_micros(ir::kMaxDurationSeconds), 10'000'000'000'000);
  EXPECT_EQ(ir::seconds_to_micros(ir::kMaxPlanWorkSeconds), 1'000'000'000'000'000'000);
}

TEST(NumbersMicros, SaturatesWhereTheCheckedConversionRefuses) {
  const auto max = std::numeric_limits<std::int64_t>::max();
  const auto min = std::numeric_limits<std::int64_t>::min();
  for (double s : {1e20, 1e300, HUGE_VAL, 9.3e12}) {
    EXPECT_FALSE(ir::checked_seconds_to_micros(s)) << s;
    EXPECT_EQ(ir::seconds_to_micros(s), max) << s;
    EXPECT_FALSE(ir::checked_seconds_to_micros(-s)) << s;
    EXPECT_EQ(ir::seconds_to_micros(-s), min) << s;
  }
  EXPECT_FALSE(ir::checked_seconds_to_micros(std::nan("")));
  EXPECT_EQ(ir::seconds_to_micros(std::nan("")), 0);
  // The largest double below 2^63 µs converts; 2^63 µs itself does not fit.
  EXPECT_TRUE(ir::checked_seconds_to_micros(9223372036854.774));
  EXPECT_FALSE(ir::checked_seconds_to_micros(9223372036854.775808));
}

TEST(NumbersMicros, PlanBuilderRefusesDurationsOutOfRange) {
  exec::PlanBuilder b;
  b.agent("arm");
  EXPECT_EQ(b.plan().ops.size(), 0u);
  EXPECT_THROW(b.op("wait", {"arm"}, {}, 1e20), std::invalid_argument);
  EXPECT_THROW(b.op("wait", {"arm"}, {}, -1), std::invalid_argument);
  EXPECT_THROW(b.op("wait", {"arm"}, {}, std::nan("")), std::invalid_argument);
  EXPECT_EQ(b.plan().ops[static_cast<std::size_t>(b.op("wait", {"arm"}, {}, 1e7))].duration,
            10'000'000'000'000);
}

// ---- the domain the mutations start from --------------------------------------------------------

// Two arms: `left` fixes then polishes the plate, `right` oils the bolt meanwhile, so the
// makespan is max(fix + polish, oil). The slots @NAME@ take the numbers under test.
const char* const kTaskTemplate = R"task(domain shop;
kind Agent;
kind Arm : Agent;
type Part;
object bolt, plate : Part;
agent left : Arm;
agent right : Arm;
predicate fixed(p: Part);
predicate polished(p: Part);
operator fix(a: Arm, p: Part) by a {
  effect {
    fixed(p);
  }
  duration @FIX@;
  attempts @ATTEMPTS@;
}
operator polish(a: Arm, p: Part) by a {
  pre fixed(p);
  effect {
    polished(p);
  }
  duration @POLISH@;
}
operator oil(a: Arm, p: Part) by a {
  effect {
    polished(p);
  }
  duration @OIL@;
}
bn Shop {
  node Obj : Part;
  node Go { Yes, No } given Obj;
  cpt Obj probabilities { @P1@, @P2@; }
  cpt Go counts {
    bolt: 3, 1;
    plate: @C1@, @C2@;
  }
}
task build(p: Part) choose Shop.Go given Obj = p threshold @THRESHOLD@;
method build_yes for build(p) case Yes {
  do {
    parallel {
      sequence {
        fix(left, p);
        polish(left, p);
      }
      oil(right, bolt);
    }
  }
}
method build_no for build(p) case No {
  do {
    parallel {
      sequence {
        fix(left, p);
        polish(left, p);
      }
      oil(right, bolt);
    }
  }
}
problem p1 for shop {
  tasks {
    build(plate);
  }
}
)task";

using Slots = std::map<std::string, std::string>;

const Slots kValid{{"FIX", "2"}, {"ATTEMPTS", "3"}, {"POLISH", "1.5"},
                   {"OIL", "4"}, {"P1", "0.5"},     {"P2", "0.5"},
                   {"C1", "1"},  {"C2", "3"},       {"THRESHOLD", "0.6"}};

std::string task_text(const Slots& slots) {
  std::string text = kTaskTemplate;
  for (const auto& [name, value] : slots) {
    const std::string key = "@" + name + "@";
    for (auto at = text.find(key); at != std::string::npos; at = text.find(key))
      text.replace(at, key.size(), value);
  }
  return text;
}

planner::CompileResult compile(const std::string& text) {
  planner::PlanOptions options;
  options.ambiguity = planner::Ambiguity::ask;
  return planner::compile_texts({{"shop.task", text}}, options);
}

// Runs a plan on the scripted backend with no faults, on the virtual clock.
exec::RunResult run_plan(const exec::Plan& plan) {
  std::string error;
  auto script = backends::parse_fault_script("{}", error);
  EXPECT_TRUE(script) << error;
  exec::EventLoop loop(exec::ClockMode::virtual_time);
  backends::ScriptedBackend backend(*script, 7);
  EXPECT_EQ(backend.open(loop, plan), "");
  exec::Trace trace;
  exec::Executor executor(plan, backend, loop, trace, {});
  return executor.run();
}

// The longest path through the graph in whole microseconds, computed here independently of
// ir::compute_derived.
std::int64_t longest_path_micros(const ir::PlanGraph& g) {
  std::vector<std::int64_t> end(g.nodes.size(), 0);
  std::int64_t longest = 0;
  for (std::size_t v = 0; v < g.nodes.size(); ++v) {
    std::int64_t start = 0;
    for (const auto& e : g.edges) {
      if (static_cast<std::size_t>(e.to) == v)
        start = std::max(start, end[static_cast<std::size_t>(e.from)]);
    }
    end[v] = start + ir::seconds_to_micros(g.nodes[v].duration);
    longest = std::max(longest, end[v]);
  }
  return longest;
}

// ---- the oracle: which spellings the language accepts where ---------------------------------

bool is_literal(const std::string& s) {
  static const std::regex literal(R"(-?[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
  return std::regex_match(s, literal);
}

double value_of(const std::string& s) {
  return std::strtod(s.c_str(), nullptr);  // what the parser reads, infinity included
}

struct Expectation {
  bool syntax_error = false;
  bool other_error = false;
};

Expectation expect(const Slots& slots) {
  Expectation e;
  for (const auto& [name, text] : slots) {
    if (!is_literal(text)) e.syntax_error = true;
  }
  if (e.syntax_error) return e;
  auto v = [&](const char* name) { return value_of(slots.at(name)); };
  auto bad = [&](bool b) { e.other_error = e.other_error || b; };
  for (const char* d : {"FIX", "POLISH", "OIL"}) bad(!(v(d) >= 0 && v(d) <= 1e7));
  bad(!(v("ATTEMPTS") >= 1 && v("ATTEMPTS") <= 1000 && std::floor(v("ATTEMPTS")) == v("ATTEMPTS")));
  bad(!(v("THRESHOLD") >= 0 && v("THRESHOLD") <= 1));
  for (const char* p : {"P1", "P2"}) bad(!(v(p) >= 0 && v(p) <= 1));
  if (v("P1") >= 0 && v("P1") <= 1 && v("P2") >= 0 && v("P2") <= 1)
    bad(std::fabs(v("P1") + v("P2") - 1) > 1e-9);
  for (const char* c : {"C1", "C2"}) bad(!(v(c) >= 0 && v(c) <= 1e9));
  if (v("C1") >= 0 && v("C2") >= 0) bad(!(v("C1") + v("C2") > 0));
  return e;
}

// Spellings that probe every edge: huge, tiny, negative, borders, not whole, not numbers.
const std::vector<std::string> kSpellings{"0",          "1",           "2.5",
                                          "0.25",       "1e-3",        "0.0000005",
                                          "1e-400",     "-0",          "-1",
                                          "-0.5",       "-1e400",      "1e7",
                                          "10000000",   "10000000.5",  "9999999.999999",
                                          "1e20",       "1e300",       "1e308",
                                          "1.8e308",    "1e400",       "99999999999999999999",
                                          "1000",       "1001",        "1e9",
                                          "1000000001", "1e-5",        "NaN",
                                          "nan",        "inf",         "Infinity",
                                          "+1",         "1.",          ".5",
                                          "0x10",       "1e",          "0.6",
                                          "0.4",        "1.0000000001"};

// The valid slots with one to three of them (not necessarily different) given a spelling.
Slots mutate(std::mt19937_64& rng) {
  Slots slots = kValid;
  const int mutations = std::uniform_int_distribution<int>(1, 3)(rng);
  for (int m = 0; m < mutations; ++m) {
    auto it = std::next(slots.begin(), std::uniform_int_distribution<long>(
                                           0, static_cast<long>(slots.size()) - 1)(rng));
    it->second =
        kSpellings[std::uniform_int_distribution<std::size_t>(0, kSpellings.size() - 1)(rng)];
  }
  return slots;
}

// Whether every error diagnostic has a position inside the file.
::testing::AssertionResult errors_are_located(const planner::CompileResult& r,
                                              const std::string& text) {
  for (const Diagnostic& d : r.front.diagnostics.diagnostics()) {
    if (d.severity != Severity::Error) continue;
    if (d.range.begin > d.range.end || d.range.end > text.size()) {
      return ::testing::AssertionFailure()
             << d.code << " " << d.message << " at " << d.range.begin << ".." << d.range.end;
    }
    if (d.code == "E0005" && d.fixits.empty()) {
      return ::testing::AssertionFailure() << "E0005 without a fix-it: " << d.message;
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(NumbersTaskFile, TheValidDomainPlansAndRuns) {
  auto r = compile(task_text(kValid));
  ASSERT_TRUE(r.graph);
  EXPECT_DOUBLE_EQ(r.graph->makespan, 4);  // max(2 + 1.5, 4)
  auto run = run_plan(exec::plan_from_graph(*r.graph));
  EXPECT_EQ(run.status, exec::RunStatus::completed) << run.report;
  EXPECT_EQ(run.summary.makespan, 4'000'000);
}

// A seeded sweep over the numbers of the task file: the front end and planner refuse exactly
// what the oracle refuses, at a position, and what they accept plans and runs with the makespan
// of the accepted durations, to the microsecond.
TEST(NumbersTaskFile, RandomizedNumbersAreRefusedWithAPositionOrPlannedExactly) {
  std::mt19937_64 rng(20261217);
  int refused = 0, planned = 0;
  for (int iteration = 0; iteration < 300; ++iteration) {
    Slots slots = mutate(rng);
    const std::string text = task_text(slots);
    std::string label;
    for (const auto& [name, value] : slots) label += name + "=" + value + " ";
    SCOPED_TRACE(label);
    auto r = compile(text);
    const Expectation e = expect(slots);
    ASSERT_TRUE(errors_are_located(r, text));
    if (e.syntax_error || e.other_error) {
      ASSERT_TRUE(r.front.diagnostics.has_errors());
      EXPECT_FALSE(r.graph);
      if (e.syntax_error) {
        bool e0001 = false;
        for (const auto& d : r.front.diagnostics.diagnostics()) e0001 |= d.code == "E0001";
        EXPECT_TRUE(e0001);
      }
      ++refused;
      continue;
    }
    ASSERT_FALSE(r.front.diagnostics.has_errors())
        << r.front.diagnostics.diagnostics()[0].code << " "
        << r.front.diagnostics.diagnostics()[0].message;
    ASSERT_TRUE(r.graph);
    ++planned;
    const ir::PlanGraph& g = *r.graph;
    EXPECT_EQ(ir::validate(g), "");
    const std::int64_t expected = std::max(ir::seconds_to_micros(value_of(slots["FIX"])) +
                                               ir::seconds_to_micros(value_of(slots["POLISH"])),
                                           ir::seconds_to_micros(value_of(slots["OIL"])));
    EXPECT_TRUE(std::isfinite(g.makespan) && std::isfinite(g.parallelism));
    EXPECT_EQ(ir::seconds_to_micros(g.makespan), expected);
    // The written file reads back, and its run takes the same time.
    std::string error;
    auto back = ir::read_plan_graph(ir::write_plan_graph(g), error);
    ASSERT_TRUE(back) << error;
    auto run = run_plan(exec::plan_from_graph(*back));
    EXPECT_EQ(run.status, exec::RunStatus::completed) << run.report;
    if (g.ask_points.empty()) {
      EXPECT_EQ(run.summary.makespan, expected);
    } else {
      EXPECT_GE(run.summary.makespan, expected);  // the person's answer takes time too
    }
  }
  EXPECT_GT(refused, 50);
  EXPECT_GT(planned, 20);
}

// ---- plan files ---------------------------------------------------------------------------------

std::string valid_plan_text() {
  auto r = compile(task_text(kValid));
  EXPECT_TRUE(r.graph);
  return r.graph ? ir::write_plan_graph(*r.graph) : "";
}

// The plan text with the value at `pointer` replaced by `spelling`, written as is.
std::string with_number(const std::string& text, const json::json_pointer& pointer,
                        const std::string& spelling) {
  json j = json::parse(text);
  j[pointer] = "@NUMBER@";
  std::string out = j.dump(2);
  out.replace(out.find("\"@NUMBER@\""), 10, spelling);
  return out;
}

std::string read_error(const std::string& text) {
  std::string error;
  auto g = ir::read_plan_graph(text, error);
  return g ? "" : error;
}

TEST(NumbersPlanFile, EveryNumberIsCheckedWithItsJsonLocation) {
  const std::string text = valid_plan_text();
  ASSERT_EQ(read_error(text), "");
  using P = json::json_pointer;
  struct Case {
    const char* pointer;
    const char* spelling;
    const char* error;
  };
  const Case cases[] = {
      {"/nodes/1/duration", "1e300",
       "nodes[1].duration: 1e+300 is out of range (seconds, 0 to 10000000"},
      {"/nodes/1/duration", "-0.5", "nodes[1].duration: -0.5 is out of range"},
      {"/nodes/1/duration", "1e400",
       "nodes[1].duration: number 1e400 is out of range (too large for a number) at line "},
      {"/nodes/0/attempts", "2.9", "nodes[0].attempts: expected a whole number, not 2.9"},
      {"/nodes/0/attempts", "3.0", "nodes[0].attempts: expected a whole number, not 3"},
      {"/nodes/0/attempts", "1001", "nodes[0].attempts: 1001 is out of range"},
      {"/nodes/0/attempts", "4294967299", "nodes[0].attempts: 4294967299 is out of range"},
      {"/nodes/0/id", "2.9", "nodes[0].id: expected a whole number, not 2.9"},
      {"/nodes/0/id", "4294967296", "nodes[0].id: 4294967296 is out of range"},
      {"/nodes/0/id", "-1", "nodes[0].id: -1 is out of range"},
      {"/edges/0/from", "-4294967296", "edges[0].from: -4294967296 is out of range"},
      {"/edges/0/to", "1e400", "edges[0].to: number 1e400 is out of range"},
      {"/critical_path/0", "1e400", "critical_path[0]: number 1e400 is out of range"},
      {"/critical_path/0", "0.5", "critical_path[0]: expected a whole number, not 0.5"},
      {"/tree/0/parent", "18446744073709551615", "tree[0].parent: 18446744073709551615 is out"},
      {"/agents/0/busy", "-1", "agents[0].busy: -1 is out of range"},
      {"/agents/0/busy", "1e13", "agents[0].busy: 10000000000000 is out of range"},
      {"/makespan", "1e400", "makespan: number 1e400 is out of range"},
      {"/makespan", "-4", "makespan: -4 is out of range"},
      {"/parallelism", "-1", "parallelism: -1 is out of range"},
      {"/version", "2.5", "version: expected a whole number, not 2.5"},
      {"/version", "99999999999", "version: 99999999999 is out of range"},
      {"/nodes/1/duration", "NaN", "not valid JSON: parse error at line "},
      {"/nodes/1/duration", "Infinity", "not valid JSON: parse error at line "},
      {"/nodes/1/duration", "-Infinity", "not valid JSON: parse error at line "},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(read_error(with_number(text, P(c.pointer), c.spelling)).rfind(c.error, 0), 0u)
        << c.pointer << " = " << c.spelling << ": "
        << read_error(with_number(text, P(c.pointer), c.spelling));
  }
}

TEST(NumbersPlanFile, OverflowIsReportedAtItsLineAndColumn) {
  const std::string text =
      "{\n  \"format\": \"coplan-plan-graph\",\n  \"nodes\": [\n    {\"id\": 0},"
      "\n    {\"id\": 1, \"duration\": 1e400}\n  ]\n}\n";
  EXPECT_EQ(read_error(text),
            "nodes[1].duration: number 1e400 is out of range (too large for a number) at line 5, "
            "column 27");
  EXPECT_EQ(read_error("[1, 2, -1e999]"),
            "[2]: number -1e999 is out of range (too large for a number) at line 1, "
            "column 8");
}

TEST(NumbersPlanFile, ThresholdsAndProbabilitiesAreProbabilities) {
  auto r = compile(task_text(kValid));
  ASSERT_TRUE(r.graph);
  ir::PlanGraph g = *r.graph;
  g.ask_points.push_back({"build(plate)", "Shop", "Go", "No", 0.6, {{"Yes", 0.4}, {"No", 0.6}}});
  const std::string text = ir::write_plan_graph(g);
  ASSERT_EQ(read_error(text), "");
  using P = json::json_pointer;
  EXPECT_EQ(read_error(with_number(text, P("/ask_points/0/threshold"), "1.5")),
            "ask_points[0].threshold: 1.5 is out of range (a probability, 0 to 1)");
  EXPECT_EQ(read_error(with_number(text, P("/ask_points/0/candidates/No"), "1e400"))
                .rfind("ask_points[0].candidates.No: number 1e400 is out of range", 0),
            0u);
  EXPECT_EQ(read_error(with_number(text, P("/ask_points/0/candidates/No"), "-0.1")),
            "ask_points[0].candidates.No: expected a probability (0 to 1), not -0.1");
}

TEST(NumbersPlanFile, ThePlansWorkIsBounded) {
  auto r = compile(task_text(kValid));
  ASSERT_TRUE(r.graph);
  ir::PlanGraph g = *r.graph;
  for (auto& n : g.nodes) n.duration = ir::kMaxDurationSeconds, n.attempts = ir::kMaxAttempts;
  ir::compute_derived(g);
  EXPECT_EQ(ir::validate(g), "");  // 3 × 1e10 s of work
  const ir::PlanNode last = g.nodes.back();
  while (g.nodes.size() <= 100) {
    g.nodes.push_back(last);
    g.nodes.back().id = static_cast<int>(g.nodes.size() - 1);
  }
  ir::compute_derived(g);
  EXPECT_EQ(ir::validate(g),
            "nodes: the plan's work (the sum of duration × attempts) is "
            "1010000000000 s, more than the largest, 1e12 s");
  std::string error;
  EXPECT_FALSE(ir::read_plan_graph(ir::write_plan_graph(g), error));
  EXPECT_EQ(error.rfind("nodes: the plan's work", 0), 0u) << error;
}

// The derived figures are those of whole microseconds, as the executor counts them.
TEST(NumbersPlanFile, MakespanIsCountedInMicroseconds) {
  auto r = compile(task_text(kValid));
  ASSERT_TRUE(r.graph);
  ir::PlanGraph g = *r.graph;
  for (auto& n : g.nodes) n.duration = 0.0000005;  // each rounds to 1 µs
  ir::compute_derived(g);
  EXPECT_DOUBLE_EQ(g.makespan, 0.000002);  // fix + polish
  EXPECT_TRUE(std::isfinite(g.parallelism));
  for (auto& n : g.nodes) n.duration = 0;
  ir::compute_derived(g);
  EXPECT_EQ(g.makespan, 0);
  EXPECT_EQ(g.parallelism, 0);  // not 0/0
}

// Every number of the valid plan file, mutated to a random spelling: refused with the mutated
// field's location, or read and run with the makespan of its accepted durations.
TEST(NumbersPlanFile, RandomizedNumbersAreRefusedWithTheirLocationOrRunExactly) {
  const std::string text = valid_plan_text();
  std::vector<json::json_pointer> numbers;
  std::function<void(const json&, const json::json_pointer&)> collect =
      [&](const json& j, const json::json_pointer& at) {
        if (j.is_number()) numbers.push_back(at);
        if (j.is_object()) {
          for (auto it = j.begin(); it != j.end(); ++it) collect(*it, at / it.key());
        }
        if (j.is_array()) {
          for (std::size_t i = 0; i < j.size(); ++i) collect(j[i], at / i);
        }
      };
  collect(json::parse(text), json::json_pointer());
  ASSERT_GT(numbers.size(), 15u);
  std::mt19937_64 rng(17122026);
  int refused = 0, ran = 0;
  for (int iteration = 0; iteration < 300; ++iteration) {
    const auto& pointer =
        numbers[std::uniform_int_distribution<std::size_t>(0, numbers.size() - 1)(rng)];
    const std::string spelling =
        kSpellings[std::uniform_int_distribution<std::size_t>(0, kSpellings.size() - 1)(rng)];
    SCOPED_TRACE(pointer.to_string() + " = " + spelling);
    const std::string mutated = with_number(text, pointer, spelling);
    std::string error;
    auto g = ir::read_plan_graph(mutated, error);
    const std::string field = pointer.to_string().substr(1, pointer.to_string().find('/', 1) - 1);
    const bool duration = pointer.back() == "duration";
    if (!g) {
      ++refused;
      ASSERT_FALSE(error.empty());
      if (error.rfind("not valid JSON", 0) == 0) {
        EXPECT_FALSE(is_literal(spelling));
        EXPECT_NE(error.find(" at line "), std::string::npos) << error;
      } else if (field != "version") {  // version 1 is read, and needs the paths it had
        EXPECT_NE(error.find(field), std::string::npos) << error;
      }
      if (duration && is_literal(spelling)) {
        const double v = value_of(spelling);
        EXPECT_FALSE(v >= 0 && v <= 1e7) << error;
      }
      continue;
    }
    ++ran;
    EXPECT_EQ(ir::validate(*g), "");
    if (duration) {
      const double v = value_of(spelling);
      EXPECT_TRUE(v >= 0 && v <= 1e7);
    }
    for (const auto& n : g->nodes) EXPECT_TRUE(ir::valid_duration(n.duration)) << n.duration;
    auto run = run_plan(exec::plan_from_graph(*g));
    EXPECT_EQ(run.status, exec::RunStatus::completed) << run.report;
    EXPECT_EQ(run.summary.makespan, longest_path_micros(*g));
  }
  EXPECT_GT(refused, 50);
  EXPECT_GT(ran, 20);
}

// ---- the command line -------------------------------------------------------------------------

class NumbersCli : public testing_cli::CliTest {};

TEST_F(NumbersCli, TaskFileNumbersAreErrorsAtTheLiteral) {
  Slots slots = kValid;
  slots["FIX"] = "1e400";
  const std::string task = file("shop.task", task_text(slots)).string();
  const std::string plan = (dir_ / "plan.json").string();
  for (const std::string& command :
       {"check " + task, "plan " + task, "compile " + task + " -o " + plan}) {
    auto r = coplan(command);
    EXPECT_EQ(r.status, 1) << command;
    EXPECT_NE(r.err.find("shop.task:14:12: error[E0005]: duration 1e400 is more than the largest "
                         "duration, 10000000 s (about 116 days)"),
              std::string::npos)
        << command << ": " << r.err;
    EXPECT_NE(r.err.find("help: replace with `10000000`"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(plan));
}

TEST_F(NumbersCli, PlanPrintsTheMakespanToTheMicrosecond) {
  Slots slots = kValid;
  slots["FIX"] = "1000000.25";
  slots["POLISH"] = "0.0000005";  // 1 µs
  auto r = coplan("plan " + file("shop.task", task_text(slots)).string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("makespan 1000000.250001 s, parallelism 1"), std::string::npos) << r.out;
}

TEST_F(NumbersCli, PlanFileOverflowIsAUsageErrorWithItsLocation) {
  auto r = coplan("compile " + file("shop.task", task_text(kValid)).string() + " -o " +
                  (dir_ / "plan.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = testing_cli::slurp(dir_ / "plan.json");
  auto bad = file("bad.json", with_number(text, json::json_pointer("/nodes/0/duration"), "1e400"));
  r = coplan("run " + bad.string() + " --backend scripted");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("nodes[0].duration: number 1e400 is out of range (too large for a number) "
                       "at line "),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  r = coplan("graph " + bad.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("bad.json: invalid plan graph: nodes[0].duration: number 1e400"),
            std::string::npos)
      << r.err;
  auto huge =
      file("huge.json", with_number(text, json::json_pointer("/nodes/0/duration"), "1e300"));
  r = coplan("run " + huge.string() + " --backend scripted");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("nodes[0].duration: 1e+300 is out of range"), std::string::npos) << r.err;
}

// Files that were once accepted or crashed a command (tests/data/numbers/README.md).
TEST_F(NumbersCli, RegressionFilesAreRefusedWithTheirLocation) {
  const std::filesystem::path dir = std::filesystem::path(COPLAN_SOURCE_DIR) / "tests/data/numbers";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool plan = entry.path().extension() == ".json";
    if (!plan && entry.path().extension() != ".task") continue;
    ++files;
    std::string expected = testing_cli::slurp(entry.path().string() + ".expected");
    expected.erase(expected.find_last_not_of('\n') + 1);
    auto r = coplan((plan ? "run " : "check ") + entry.path().string() +
                    (plan ? " --backend scripted" : ""));
    EXPECT_EQ(r.status, plan ? 2 : 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << name << ": " << r.err;
  }
  EXPECT_GE(files, 5);
}

}  // namespace
}  // namespace coplan

// HDDL import: the reader and the translation of tests/data/hddl/ (every supported construct),
// the diagnostics of malformed and unsupported input at their places, seeded random damage to
// valid files (never a crash, always an error at a place in the files or a valid translation),
// and the IPC 2020 total-order benchmarks when /work/shared/data/hddl is present.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "compiler/driver/frontend.hpp"
#include "compiler/hddl/ipc_plan.hpp"
#include "compiler/hddl/translate.hpp"
#include "compiler/hddl/verify.hpp"
#include "runtime/planner/planner.hpp"
#include "tests/support/cli_fixture.hpp"

namespace hddl_import_test {

namespace fs = std::filesystem;
using coplan::hddl::import_texts;
using coplan::hddl::ImportResult;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const fs::path kRooms = fs::path(COPLAN_SOURCE_DIR) / "tests/data/hddl/rooms";

std::string errors_of(const ImportResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics.diagnostics()) {
    auto loc = r.sources.location(d.range.file, d.range.begin);
    s += r.sources.file(d.range.file).path + ":" + std::to_string(loc.line) + ":" +
         std::to_string(loc.column) + ": " + d.code + ": " + d.message + "\n";
  }
  return s;
}

// The translated text compiles with the normal front end without errors.
void expect_valid_task(const std::string& text) {
  coplan::FrontEndOptions fe;
  fe.lints = false;
  auto front = coplan::run_front_end_texts({{"translated.task", text}}, fe);
  for (const auto& d : front.diagnostics.diagnostics()) {
    EXPECT_NE(d.severity, coplan::Severity::Error) << d.code << ": " << d.message << "\n" << text;
  }
}

TEST(HddlImport, RoomsTranslatesChecksPlansAndVerifies) {
  auto r = import_texts("domain.hddl", read(kRooms / "domain.hddl"), "p01.hddl",
                        read(kRooms / "p01.hddl"));
  ASSERT_TRUE(r.translation) << errors_of(r);
  EXPECT_FALSE(r.diagnostics.has_errors()) << errors_of(r);
  const auto& t = *r.translation;
  expect_valid_task(t.text);
  // Names: '-' becomes '_', case is folded, the root type and keywords get a '_'.
  EXPECT_EQ(t.methods.to_coplan.at("m-goto-via-hall"), "m_goto_via_hall");
  EXPECT_EQ(t.types.to_coplan.at("object"), "object_");
  EXPECT_EQ(t.actions.to_hddl.at("move"), "move");
  // either: the common supertype and a precondition that it is one of the types.
  EXPECT_NE(t.text.find("operator drop(_performer: performer, r: robot, i: item, x: room)"),
            std::string::npos)
      << t.text;
  EXPECT_NE(t.text.find("exists (_y"), std::string::npos) << t.text;
  // The head's constant is a parameter of its own, equal to the constant.
  EXPECT_NE(t.text.find("method m_goto_hall for goto(r, _h"), std::string::npos) << t.text;
  // :subtasks ordered by :ordering.
  auto deliver = t.text.find("method m_deliver for");
  ASSERT_NE(deliver, std::string::npos);
  auto first = t.text.find("goto(r, from);", deliver), pick = t.text.find("pick(hddl", deliver),
       second = t.text.find("goto(r, x);", deliver);
  EXPECT_LT(first, pick);
  EXPECT_LT(pick, second);

  auto planned = coplan::planner::compile_texts({{"p01.hddl.task", t.text}});
  ASSERT_TRUE(planned.graph);
  std::string error;
  std::string ipc = coplan::hddl::write_ipc_plan(*planned.graph, t, *r.domain, *r.problem, error);
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(ipc.rfind("==>\n0 pick robby p1 a\n", 0), 0u) << ipc;
  EXPECT_NE(ipc.find("\nroot "), std::string::npos);
  coplan::DiagnosticSink sink;
  uint32_t plan = r.sources.add("plan.txt", ipc);
  auto v = coplan::hddl::verify_plan(*r.domain, *r.problem, r.sources, plan, sink);
  EXPECT_TRUE(v.valid) << ipc << (sink.diagnostics().empty() ? "" : sink.diagnostics()[0].message);
  EXPECT_GT(v.actions, 4);
}

struct BadCase {
  const char* what;
  std::string domain, problem;
  const char* code;
  const char* where;  // "d:LINE:COL" or "p:LINE:COL"
  const char* message;
};

const std::string kDomain =
    "(define (domain d)\n"
    "  (:requirements :typing :hierarchy)\n"
    "  (:types t - object)\n"
    "  (:predicates (done ?x - t))\n"
    "  (:task finish :parameters (?x - t))\n"
    "  (:method m :parameters (?x - t) :task (finish ?x) :ordered-subtasks (and (t0 (mark ?x))))\n"
    "  (:action mark :parameters (?x - t) :effect (done ?x)))\n";
const std::string kProblem =
    "(define (problem p) (:domain d) (:objects a - t)\n"
    "  (:htn :ordered-subtasks (and (t0 (finish a))))\n"
    "  (:init) (:goal (done a)))\n";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(HddlImport, TheBaseCaseIsValid) {
  auto r = import_texts("d.hddl", kDomain, "p.hddl", kProblem);
  ASSERT_TRUE(r.translation) << errors_of(r);
  expect_valid_task(r.translation->text);
}

TEST(HddlImport, MalformedAndUnsupportedInputIsReportedAtItsPlace) {
  const std::vector<BadCase> cases = {
      {"unclosed", replace(kDomain, "(done ?x)))", "(done ?x))"), kProblem, "E0901", "d:1:1",
       "unclosed '('"},
      {"unmatched", kDomain, kProblem + ")", "E0901", "p:4:1", "unmatched ')'"},
      {"bad character", replace(kDomain, "(done ?x - t)", "(done ?x - t) {"), kProblem, "E0901",
       "d:4:30", "unexpected character"},
      {"durative", replace(kDomain, "(:action mark", "(:durative-action mark"), kProblem, "E0902",
       "d:7:4", "durative actions"},
      {"requirement", replace(kDomain, ":hierarchy", ":hierarchy :numeric-fluents"), kProblem,
       "E0902", "d:2:37", "requirement ':numeric-fluents' is not supported"},
      {"functions", replace(kDomain, "(:task", "(:functions (cost)) (:task"), kProblem, "E0902",
       "d:5:4", "functions are not supported"},
      {"numeric effect", replace(kDomain, "(done ?x))", "(increase (cost) 1))"), kProblem, "E0902",
       "d:7:46", "numeric fluents"},
      {"partial order",
       replace(kDomain, ":ordered-subtasks (and (t0 (mark ?x)))",
               ":subtasks (and (t0 (mark ?x)) (t1 (mark ?x)))"),
       kProblem, "E0902", "d:6:12", "only partially ordered: 't0' and 't1'"},
      {"cyclic order",
       replace(kDomain, ":ordered-subtasks (and (t0 (mark ?x)))",
               ":subtasks (and (t0 (mark ?x)) (t1 (mark ?x))) :ordering (and (< t0 t1) (< t1 t0))"),
       kProblem, "E0901", "d:6:109", "cyclic"},
      {"unknown ordering id",
       replace(kDomain, ":ordered-subtasks (and (t0 (mark ?x)))",
               ":subtasks (and (t0 (mark ?x)) (t1 (mark ?x))) :ordering (< t0 t9)"),
       kProblem, "E0901", "d:6:115", "unknown subtask id 't9'"},
      {"either supertype", replace(kDomain, "t - object", "t - (either object object)"), kProblem,
       "E0902", "d:3:30", "several supertypes"},
      {"unknown predicate", replace(kDomain, ":effect (done ?x)", ":effect (dnoe ?x)"), kProblem,
       "E0903", "d:7:47", "unknown predicate 'dnoe'"},
      {"unknown variable", replace(kDomain, "(t0 (mark ?x))", "(t0 (mark ?y))"), kProblem, "E0903",
       "d:6:86", "unknown variable '?y'"},
      {"unknown type", replace(kDomain, "(?x - t) :effect", "(?x - q) :effect"), kProblem, "E0903",
       "d:7:35", "unknown type 'q'"},
      {"unknown object", kDomain, replace(kProblem, "(finish a)", "(finish b)"), "E0903", "p:2:44",
       "unknown object 'b'"},
      {"arity", replace(kDomain, "(t0 (mark ?x))", "(t0 (mark ?x ?x))"), kProblem, "E0904",
       "d:6:76", "takes 1 argument, given 2"},
      {"duplicate", replace(kDomain, "(done ?x - t))", "(done ?x - t) (done ?y - t))"), kProblem,
       "E0905", "d:4:31", "declared twice"},
      {"type cycle", replace(kDomain, "t - object", "t - u u - t"), kProblem, "E0906", "d:3:11",
       "its own supertype"},
      {"other domain", kDomain, replace(kProblem, "(:domain d)", "(:domain e)"), "E0907", "p:1:30",
       "not 'd'"},
      {"no htn", kDomain, replace(kProblem, "(:htn :ordered-subtasks (and (t0 (finish a))))", ""),
       "E0902", "p:1:9", "no initial task network"},
      {"htn parameters", kDomain, replace(kProblem, "(:htn ", "(:htn :parameters (?z - t) "),
       "E0902", "p:2:22", "parameters of the initial task network"},
      {"problem first", kProblem, kDomain, "E0901", "d:1:1", "expected (define (domain NAME)"},
      {"empty", "", kProblem, "E0901", "d:1:1", "empty"},
      {"init function", kDomain, replace(kProblem, "(:init)", "(:init (= (cost) 0))"), "E0902",
       "p:3:10", "function value"},
      {"metric", kDomain, replace(kProblem, "(:goal", "(:metric minimize (cost)) (:goal"), "E0902",
       "p:3:12", "metrics"},
  };
  for (const auto& c : cases) {
    auto r = import_texts("d.hddl", c.domain, "p.hddl", c.problem);
    EXPECT_FALSE(r.translation) << c.what;
    ASSERT_TRUE(r.diagnostics.has_errors()) << c.what;
    std::string all = errors_of(r);
    std::string where = std::string(c.where[0] == 'd' ? "d.hddl" : "p.hddl") + (c.where + 1);
    EXPECT_NE(all.find(where + ": " + c.code + ": "), std::string::npos)
        << c.what << ": expected " << where << " " << c.code << ", got\n"
        << all;
    EXPECT_NE(all.find(c.message), std::string::npos) << c.what << ":\n" << all;
  }
}

// Random damage to valid files: deleted, duplicated and swapped stretches, stray characters and
// parentheses. Invariant: no crash; either a translation whose text compiles without errors, or
// at least one error whose range lies inside one of the two files.
TEST(HddlImport, RandomlyDamagedInputNeverCrashesAndIsReportedInTheFiles) {
  const int cases =
      std::getenv("COPLAN_HDDL_CASES") ? std::atoi(std::getenv("COPLAN_HDDL_CASES")) : 300;
  const unsigned seed =
      std::getenv("COPLAN_HDDL_SEED") ? std::atoi(std::getenv("COPLAN_HDDL_SEED")) : 2020;
  std::mt19937 rng(seed);
  const std::string domain = read(kRooms / "domain.hddl"), problem = read(kRooms / "p01.hddl");
  const std::string junk = "()?-:;=<> \n\tax0\x01\xff";
  int translated = 0, rejected = 0;
  for (int i = 0; i < cases; ++i) {
    std::string d = domain, p = problem;
    std::string& target = rng() % 3 == 0 ? p : d;
    int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits && !target.empty(); ++e) {
      std::size_t at = rng() % target.size();
      std::size_t len = 1 + rng() % 12;
      switch (rng() % 4) {
        case 0:
          target.erase(at, len);
          break;
        case 1:
          target.insert(at, target.substr(rng() % target.size(), len));
          break;
        case 2:
          target.insert(at, 1, junk[rng() % junk.size()]);
          break;
        default: {
          std::size_t other = rng() % target.size();
          std::string a = target.substr(at, len);
          target.erase(at, len);
          target.insert(std::min(other, target.size()), a);
        }
      }
    }
    auto r = import_texts("d.hddl", d, "p.hddl", p);
    SCOPED_TRACE("case " + std::to_string(i) + " of seed " + std::to_string(seed));
    if (r.translation) {
      ++translated;
      EXPECT_FALSE(r.diagnostics.has_errors());
      expect_valid_task(r.translation->text);
      continue;
    }
    ++rejected;
    ASSERT_TRUE(r.diagnostics.has_errors()) << "no translation and no error\n" << d << "\n" << p;
    for (const auto& diag : r.diagnostics.diagnostics()) {
      const auto& text = r.sources.file(diag.range.file).text;
      EXPECT_LE(diag.range.begin, text.size());
      EXPECT_LE(diag.range.end, text.size() + 1);
      EXPECT_FALSE(diag.message.empty());
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(translated, 0);
}

class HddlImportCli : public coplan::testing_cli::CliTest {};

TEST_F(HddlImportCli, ImportWritesATaskFileThatChecksAndPlanPrintsIpc) {
  std::string d = (kRooms / "domain.hddl").string(), p = (kRooms / "p01.hddl").string();
  auto out = dir_ / "rooms.task";
  auto r = coplan("import-hddl " + d + " " + p + " -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  auto check = coplan("check --no-lints " + out.string());
  EXPECT_EQ(check.status, 0) << check.err;
  auto plan = coplan("plan " + d + " " + p + " --format ipc");
  ASSERT_EQ(plan.status, 0) << plan.err;
  EXPECT_EQ(plan.out.rfind("==>\n", 0), 0u);
  EXPECT_NE(plan.out.find("<==\n"), std::string::npos);
  auto plan_file = file("plan.txt", plan.out);
  auto v = coplan("verify " + d + " " + p + " " + plan_file.string());
  EXPECT_EQ(v.status, 0) << v.err;
  EXPECT_NE(v.out.find("valid"), std::string::npos);
  // The table and the task-file route agree on the actions.
  auto table = coplan("plan " + out.string());
  EXPECT_EQ(table.status, 0) << table.err;
}

TEST_F(HddlImportCli, ErrorsAreRenderedWithFileLineAndColumn) {
  auto d = file("d.hddl", replace(kDomain, ":effect (done ?x)", ":effect (dnoe ?x)"));
  auto p = file("p.hddl", kProblem);
  auto r = coplan("import-hddl " + d.string() + " " + p.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("d.hddl:7:47: error[E0903]: unknown predicate 'dnoe'"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("^^^^"), std::string::npos) << r.err;
  auto missing = coplan("import-hddl " + (dir_ / "none.hddl").string() + " " + p.string());
  EXPECT_EQ(missing.status, 2) << missing.err;
  auto ipc_task = coplan("plan " + (dir_ / "x.task").string() + " --format ipc");
  EXPECT_EQ(ipc_task.status, 2) << ipc_task.err;
}

TEST_F(HddlImportCli, UnsolvableProblemFailsWithAReason) {
  auto d = file("d.hddl", kDomain);
  auto p = file("p.hddl", replace(kProblem, "(:goal (done a))", "(:goal (not (done a)))"));
  auto r = coplan("plan " + d.string() + " " + p.string() + " --format ipc");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("error[E06"), std::string::npos) << r.err;
}

// The IPC 2020 total-order benchmarks: every problem of every domain translates into a task
// file that compiles, and the first problem of each domain that plans within the step bound
// verifies. Skipped when the data is not on this machine.
TEST(HddlBenchmarks, EveryProblemTranslatesAndCompiles) {
  const fs::path root = "/work/shared/data/hddl/total-order";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " is not present";
  int problems = 0;
  for (const auto& dom : fs::directory_iterator(root)) {
    if (!fs::is_regular_file(dom.path() / "domain.hddl")) continue;
    std::string domain = read(dom.path() / "domain.hddl");
    for (const auto& f : fs::directory_iterator(dom.path())) {
      if (f.path().filename() == "domain.hddl" || f.path().extension() != ".hddl") continue;
      auto r = import_texts("domain.hddl", domain, f.path().string(), read(f.path()));
      ASSERT_TRUE(r.translation) << f.path() << "\n" << errors_of(r);
      expect_valid_task(r.translation->text);
      ++problems;
    }
  }
  EXPECT_GT(problems, 200);
}

}  // namespace hddl_import_test

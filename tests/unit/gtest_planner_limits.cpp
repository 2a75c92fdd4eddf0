// The planner's limits and reports: the time limit on an injectable clock, the progress
// reports and the terminal line they drive, the depth limit that follows the problem's size,
// and failures that keep their cause (the deepest failed point, with the tasks above it).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "compiler/diagnostics/render.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/planner/progress.hpp"

namespace coplan::planner {
namespace {

// go() enumerates 100^4 bindings of a precondition that never holds: a search that only a
// limit stops.
const std::string kEndless = R"task(domain endless;
import "std/agents";
type Obj;
kind Bot : Agent;
agent bot : Bot;
predicate rel(a: Obj, b: Obj, c: Obj, d: Obj);
predicate did(x: Obj);
operator act(r: Bot, x: Obj) by r {
  effect {
    did(x);
  }
}
task go();
method m for go() {
  vars a: Obj, b: Obj, c: Obj, d: Obj;
  pre rel(a, b, c, d);
  do {
    act(bot, a);
  }
}
problem p for endless {
)task";

std::string endless() {
  std::string s = kEndless;
  for (int i = 0; i < 100; ++i) s += "  object o" + std::to_string(i) + " : Obj;\n";
  return s + "  tasks {\n    go();\n  }\n}\n";
}

const Diagnostic* error_of(const CompileResult& r) {
  for (const auto& d : r.front.diagnostics.diagnostics()) {
    if (d.severity == Severity::Error) return &d;
  }
  return nullptr;
}

TEST(PlannerLimits, TimeLimitStopsTheSearchOnItsClock) {
  // A clock that advances a second at every reading: the limit of 5 s is reached at the fifth
  // poll after the start, whatever the machine's speed.
  double t = 100;
  PlanOptions options;
  options.time_limit = 5;
  options.poll_steps = 100;
  options.clock = [&] { return t += 1; };
  long long steps = 0;
  options.progress = [&](const SearchProgress& p) { steps = p.steps; };
  auto r = compile_texts({{"endless.task", endless()}}, options);
  ASSERT_FALSE(r.graph);
  const Diagnostic* d = error_of(r);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->code, "E0603");
  EXPECT_EQ(d->message, "search stopped at the time limit of 5 s, after 500 steps at depth 1");
  EXPECT_EQ(steps, 500);
  ASSERT_FALSE(d->notes.empty());
  EXPECT_NE(d->notes.back().message.find("--time-limit"), std::string::npos);
}

TEST(PlannerLimits, WithoutATimeLimitTheClockIsNotTheStop) {
  double t = 0;
  PlanOptions options;
  options.max_steps = 5000;
  options.clock = [&] { return t += 1000; };
  auto r = compile_texts({{"endless.task", endless()}}, options);
  const Diagnostic* d = error_of(r);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->message.rfind("search stopped after 5000 steps", 0), 0u) << d->message;
}

TEST(PlannerLimits, ProgressIsReportedEveryPollAndAtTheEnd) {
  PlanOptions options;
  options.max_steps = 2500;
  options.poll_steps = 1000;
  std::vector<SearchProgress> seen;
  options.progress = [&](const SearchProgress& p) { seen.push_back(p); };
  (void)compile_texts({{"endless.task", endless()}}, options);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].steps, 1000);
  EXPECT_EQ(seen[1].steps, 2000);
  EXPECT_FALSE(seen[1].done);
  EXPECT_TRUE(seen[2].done);
  EXPECT_EQ(seen[2].steps, 2501);
  EXPECT_GE(seen[1].seconds, seen[0].seconds);
}

TEST(PlannerProgress, TextNamesStepsDepthAndSeconds) {
  EXPECT_EQ(progress_text({1'234'567, 431, 12.34, false}),
            "searching: 1.2M steps, depth 431, 12.3 s");
  EXPECT_EQ(progress_text({532, 0, 0.04, false}), "searching: 532 steps, depth 0, 0.0 s");
  EXPECT_EQ(progress_text({12'345, 7, 1, false}), "searching: 12.3k steps, depth 7, 1.0 s");
  EXPECT_EQ(progress_text({999'999, 7, 1, false}), "searching: 1.0M steps, depth 7, 1.0 s");
  EXPECT_EQ(progress_text({3'400'000'000LL, 7, 1, false}), "searching: 3.4G steps, depth 7, 1.0 s");
}

TEST(PlannerProgress, OnlyATerminalWithoutQuietShowsIt) {
  EXPECT_TRUE(show_progress(true, false));
  EXPECT_FALSE(show_progress(false, false));
  EXPECT_FALSE(show_progress(true, true));
  EXPECT_FALSE(show_progress(false, true));
}

TEST(PlannerProgress, LineAppearsAfterASecondIsRewrittenAtMostFourTimesASecondAndErased) {
  std::ostringstream out;
  ProgressLine line(out, true);
  line({100, 1, 0.5, false});
  EXPECT_EQ(out.str(), "");  // a short search shows nothing
  line({200, 2, 1.1, false});
  EXPECT_EQ(out.str(), "\rsearching: 200 steps, depth 2, 1.1 s\x1b[K");
  out.str("");
  line({300, 3, 1.2, false});  // 0.1 s after the last: not rewritten
  EXPECT_EQ(out.str(), "");
  line({400, 4, 1.36, false});
  EXPECT_EQ(out.str(), "\rsearching: 400 steps, depth 4, 1.4 s\x1b[K");
  out.str("");
  line({500, 4, 1.5, true});
  EXPECT_EQ(out.str(), "\r\x1b[K");
  EXPECT_FALSE(line.shown());

  std::ostringstream quiet;
  ProgressLine off(quiet, false);
  off({200, 2, 5, false});
  off({200, 2, 6, true});
  EXPECT_EQ(quiet.str(), "");

  std::ostringstream brief;
  ProgressLine fast(brief, true);
  fast({10, 1, 0.2, false});
  fast({10, 1, 0.3, true});  // never shown: nothing to erase
  EXPECT_EQ(brief.str(), "");
}

// A tower of n blocks from the table (domains/blocks): n - 1 moves, each a level of recursion.
std::string tower(int n) {
  std::string s = "import \"" + std::string(COPLAN_SOURCE_DIR) +
                  "/domains/blocks/blocks.task\";\nproblem tower for blocks {\n"
                  "  agent hand : Gripper;\n";
  for (int b = 0; b < n; ++b) s += "  object b" + std::to_string(b) + " : Block;\n";
  s += "  init {\n    done(b0);\n";
  for (int b = 0; b < n; ++b) {
    const std::string name = "b" + std::to_string(b);
    s += "    pos(" + name + ") = table;\n    clear(" + name + ");\n    goal(" + name +
         ") = " + (b ? "b" + std::to_string(b - 1) : std::string("table")) + ";\n";
  }
  return s + "  }\n  tasks {\n    stack_all();\n  }\n}\n";
}

TEST(PlannerLimits, DefaultDepthFollowsTheProblemsSize) {
  // 300 blocks need about 600 levels: a fixed limit of 500 stops them, as 10000 stopped
  // towers of more than about 5000 blocks; the default grows with the problem.
  PlanOptions fixed;
  fixed.max_depth = 500;
  auto stopped = compile_texts({{"tower.task", tower(300)}}, fixed);
  ASSERT_FALSE(stopped.graph);
  ASSERT_TRUE(error_of(stopped));
  EXPECT_EQ(error_of(stopped)->code, "E0603");
  EXPECT_NE(error_of(stopped)->message.find("deeper than 500 levels"), std::string::npos);

  auto planned = compile_texts({{"tower.task", tower(300)}});
  ASSERT_TRUE(planned.graph);
  EXPECT_EQ(planned.graph->nodes.size(), 299u);
}

TEST(PlannerLimits, ATowerOf6400BlocksPlansWithTheDefaultDepth) {
  auto r = compile_texts({{"tower.task", tower(6400)}});
  ASSERT_TRUE(r.graph) << (error_of(r) ? error_of(r)->message : "");
  EXPECT_EQ(r.graph->nodes.size(), 6399u);
}

// Failures keep their cause: the deepest failed point, with the tasks open above it.
const std::string kChain = R"task(domain chain;
import "std/agents";
type Part;
kind Bot : Agent;
agent bot : Bot;
object bolt : Part;
predicate ready(p: Part);
predicate placed(p: Part);
operator place(r: Bot, p: Part) by r {
  effect {
    placed(p);
  }
}
operator finish(r: Bot, p: Part) by r {
  pre ready(p);
  effect {
    ready(p);
  }
}
task build(p: Part);
task first(p: Part);
method in_order for build(p) {
  do {
    first(p);
    finish(bot, p);
  }
}
method place_it for first(p) {
  do {
    place(bot, p);
  }
}
problem p for chain {
  tasks {
    build(bolt);
  }
}
)task";

TEST(PlannerFailures, AFailureAfterATaskIsNotCalledItsSubtask) {
  auto r = compile_texts({{"chain.task", kChain}});
  ASSERT_FALSE(r.graph);
  const Diagnostic* d = error_of(r);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->code, "E0601");
  std::string notes;
  for (const auto& n : d->notes) notes += n.message + "\n";
  // first(bolt) did its part; finish, which follows it, failed.
  EXPECT_EQ(notes.find("its subtasks fail"), std::string::npos) << notes;
  EXPECT_NE(notes.find("method 'place_it' applies, but what follows the task fails: operator "
                       "finish(bot, bolt): precondition 'ready(p)' does not hold"),
            std::string::npos)
      << notes;
  // The deepest failure, with the task chain from the root and the spans of each.
  const auto& last = d->notes.back();
  EXPECT_EQ(last.message,
            "the deepest failure, after 1 action: operator finish(bot, bolt): precondition "
            "'ready(p)' does not hold");
  ASSERT_TRUE(last.has_range);
  const auto& sm = r.front.program->sources;
  EXPECT_EQ(sm.location(last.range.file, last.range.begin).line, 15u);
  const auto& up = d->notes[d->notes.size() - 2];
  EXPECT_EQ(up.message, "while planning build(bolt) with method 'in_order'");
  ASSERT_TRUE(up.has_range);
  EXPECT_EQ(sm.location(up.range.file, up.range.begin).line, 35u);

  // The shared renderers carry the chain: text with carets, JSON with spans.
  std::ostringstream text;
  render_text(sm, r.front.diagnostics, text);
  EXPECT_NE(text.str().find("note: while planning build(bolt) with method 'in_order'"),
            std::string::npos)
      << text.str();
  auto j = diagnostic_to_json(sm, *d);
  EXPECT_NE(j.dump().find("the deepest failure"), std::string::npos);
}

TEST(PlannerFailures, TheStepLimitNamesTheDeepestFailure) {
  // build(bolt) succeeds in its first part and fails at finish; the variables of retry()
  // then spend the budget. E0603 says where the search failed deepest.
  std::string text = kChain;
  text.replace(text.find("problem p"), std::string::npos, R"task(type Obj;
object o0, o1, o2, o3, o4, o5, o6, o7, o8, o9 : Obj;
predicate rel(a: Obj, b: Obj, c: Obj, d: Obj, e: Obj);
task retry();
method again for retry() {
  do {
    build(bolt);
    retry();
  }
}
method spin for retry() {
  vars a: Obj, b: Obj, c: Obj, d: Obj, e: Obj;
  pre rel(a, b, c, d, e);
  do {
  }
}
problem p for chain {
  tasks {
    retry();
  }
}
)task");
  PlanOptions options;
  options.max_steps = 20'000;
  auto r = compile_texts({{"chain.task", text}}, options);
  const Diagnostic* d = error_of(r);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->code, "E0603");
  std::string notes;
  for (const auto& n : d->notes) notes += n.message + "\n";
  EXPECT_NE(notes.find("while planning retry() with method 'again'"), std::string::npos) << notes;
  EXPECT_NE(notes.find("the deepest failure, after 1 action: operator finish(bot, bolt)"),
            std::string::npos)
      << notes;
}

}  // namespace
}  // namespace coplan::planner

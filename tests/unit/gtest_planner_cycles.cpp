// State cycles: a method that plans actions which undo each other (switch an instrument off and
// on again) and then calls its own task again, directly or through another task, in the state
// its ancestor started from. Followed depth-first, such a method recursed until the depth bound
// (E0603) before a later method was ever tried. The search now cuts a call that repeats an
// open ancestor's call in the ancestor's state, and searches again with more rounds allowed
// only when that search fails (iterative deepening on cycles).
//
// Invariant, over seeded generated domains whose methods for prepare(x) put cycles of every
// shape (direct, through another task, over a free variable, from either state) in random order
// around the two methods that do the work: the plan is found, and it is the shortest one (for
// each device prepared, switch it on when it is off, then calibrate it), as the search that
// follows no cycle finds it first.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "runtime/planner/planner.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::planner::cycle_tests {
namespace {

namespace fs = std::filesystem;
using testing_plan::action_text;

const char* kHead = R"(domain cyc;
import "std/agents";
type Dev;
kind Bot : Agent;
agent bot : Bot;
predicate on(x: Dev);
predicate ready(x: Dev);
operator switch_off(r: Bot, x: Dev) by r {
  pre on(x);
  effect {
    not on(x);
  }
}
operator switch_on(r: Bot, x: Dev) by r {
  pre not on(x);
  effect {
    on(x);
  }
}
operator calibrate(r: Bot, x: Dev) by r {
  pre on(x);
  effect {
    ready(x);
  }
}
task prepare(x: Dev);
task again(x: Dev);
method again_prepare for again(x) {
  do {
    prepare(x);
  }
}
)";

// The methods of prepare(x): four shapes of cycle and the two methods that do the work.
const std::vector<std::string> kCycles = {
    "method off_on for prepare(x) {\n  pre on(x);\n  do {\n    switch_off(bot, x);\n"
    "    switch_on(bot, x);\n    prepare(x);\n  }\n}\n",
    "method off_on_again for prepare(x) {\n  pre on(x);\n  do {\n    switch_off(bot, x);\n"
    "    switch_on(bot, x);\n    again(x);\n  }\n}\n",
    "method other_off_on for prepare(x) {\n  vars y: Dev;\n  pre on(y);\n  do {\n"
    "    switch_off(bot, y);\n    switch_on(bot, y);\n    prepare(x);\n  }\n}\n",
    "method on_off for prepare(x) {\n  pre not on(x);\n  do {\n    switch_on(bot, x);\n"
    "    switch_off(bot, x);\n    again(x);\n  }\n}\n",
};
const std::vector<std::string> kWork = {
    "method calibrate_on for prepare(x) {\n  pre on(x);\n  do {\n    calibrate(bot, x);\n  }\n}\n",
    "method switch_on_first for prepare(x) {\n  pre not on(x);\n  do {\n    switch_on(bot, x);\n"
    "    calibrate(bot, x);\n  }\n}\n",
};

struct Case {
  std::string text;
  std::vector<std::string> expected;  // the shortest plan, as action_text gives it
};

Case generate(unsigned seed) {
  std::mt19937 rng(seed);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  std::vector<std::string> methods = kWork;
  const int cycles = 1 + pick(5);
  for (int i = 0; i < cycles; ++i) {
    std::string m = kCycles[static_cast<std::size_t>(pick(static_cast<int>(kCycles.size())))];
    m.replace(m.find(" for "), 0, "_" + std::to_string(i));  // a name of its own
    methods.push_back(m);
  }
  std::shuffle(methods.begin(), methods.end(), rng);
  const int devices = 1 + pick(3);
  Case c;
  c.text = kHead;
  for (int i = 0; i < devices; ++i) c.text += "object d" + std::to_string(i) + " : Dev;\n";
  for (const auto& m : methods) c.text += m;
  std::vector<bool> on(static_cast<std::size_t>(devices));
  std::string init, tasks;
  for (int i = 0; i < devices; ++i) {
    on[static_cast<std::size_t>(i)] = pick(2) == 0;
    if (on[static_cast<std::size_t>(i)]) init += "    on(d" + std::to_string(i) + ");\n";
  }
  std::vector<int> order(static_cast<std::size_t>(devices));
  for (int i = 0; i < devices; ++i) order[static_cast<std::size_t>(i)] = i;
  std::shuffle(order.begin(), order.end(), rng);
  order.resize(static_cast<std::size_t>(1 + pick(devices)));
  for (int i : order) {
    const std::string d = "d" + std::to_string(i);
    tasks += "    prepare(" + d + ");\n";
    if (!on[static_cast<std::size_t>(i)]) c.expected.push_back("switch_on(bot," + d + ")");
    c.expected.push_back("calibrate(bot," + d + ")");
  }
  c.text += "problem p for cyc {\n  init {\n" + init + "  }\n  tasks {\n" + tasks + "  }\n}\n";
  return c;
}

std::vector<std::string> plan_of(const std::string& text, std::string& diagnostics) {
  fs::path file =
      fs::temp_directory_path() / ("coplan_cycles_" + std::to_string(::getpid()) + ".task");
  std::ofstream(file) << text;
  auto r = compile_files({file.string()}, {});
  fs::remove(file);
  for (const auto& d : r.front.diagnostics.diagnostics())
    diagnostics += d.code + " " + d.message + "\n";
  std::vector<std::string> out;
  if (r.graph) {
    for (const auto& n : r.graph->nodes) out.push_back(action_text(n));
  }
  return out;
}

TEST(PlannerCycles, CyclesBeforeTheWorkingMethodsAreCutOverGeneratedDomains) {
  const int cases =
      std::getenv("COPLAN_CYCLE_CASES") ? std::atoi(std::getenv("COPLAN_CYCLE_CASES")) : 300;
  for (int seed = 1; seed <= cases; ++seed) {
    Case c = generate(static_cast<unsigned>(seed));
    std::string diagnostics;
    auto plan = plan_of(c.text, diagnostics);
    ASSERT_EQ(plan, c.expected) << "seed " << seed << "\n" << diagnostics << c.text;
  }
}

// The smallest case: without the cut, `restart` recursed to the depth bound (E0603).
TEST(PlannerCycles, ACycleOfOnlyItsOwnTaskIsCut) {
  std::string text = kHead;
  text += "object d0 : Dev;\n" + kCycles[0] + kWork[0];
  text += "problem p for cyc {\n  init {\n    on(d0);\n  }\n  tasks {\n    prepare(d0);\n  }\n}\n";
  std::string diagnostics;
  EXPECT_EQ(plan_of(text, diagnostics), std::vector<std::string>{"calibrate(bot,d0)"})
      << diagnostics;
}

// A cycle that is the only way is still followed: the later searches allow rounds of it. Here
// only the copy of t(x) called inside one round of the cycle leaves `seal` to follow it.
TEST(PlannerCycles, ACycleThatIsNeededIsFollowedByALaterSearch) {
  std::string text = kHead;
  text += R"(object d0 : Dev;
predicate sealed(x: Dev);
operator seal(r: Bot, x: Dev) by r {
  pre ready(x);
  effect {
    sealed(x);
  }
}
operator check(r: Bot, x: Dev) by r {
  pre sealed(x);
  effect {
    ready(x);
  }
}
task t(x: Dev);
task whole(x: Dev);
method whole_then_check for whole(x) {
  do {
    t(x);
    check(bot, x);
  }
}
method round for t(x) {
  pre on(x) and not ready(x);
  do {
    switch_off(bot, x);
    switch_on(bot, x);
    t(x);
    seal(bot, x);
  }
}
method just_calibrate for t(x) {
  pre on(x) and not ready(x);
  do {
    calibrate(bot, x);
  }
}
problem p for cyc {
  init {
    on(d0);
  }
  tasks {
    whole(d0);
  }
}
)";
  std::string diagnostics;
  EXPECT_EQ(plan_of(text, diagnostics),
            (std::vector<std::string>{"switch_off(bot,d0)", "switch_on(bot,d0)",
                                      "calibrate(bot,d0)", "seal(bot,d0)", "check(bot,d0)"}))
      << diagnostics;
}

// A problem without a plan is still reported as such once every search has failed.
TEST(PlannerCycles, NoPlanIsStillReported) {
  std::string text = kHead;
  text += "object d0 : Dev;\n" + kCycles[0] + kCycles[3];
  text += "problem p for cyc {\n  init {\n    on(d0);\n  }\n  tasks {\n    prepare(d0);\n  }\n}\n";
  std::string diagnostics;
  EXPECT_TRUE(plan_of(text, diagnostics).empty());
  EXPECT_NE(diagnostics.find("E060"), std::string::npos) << diagnostics;
}

}  // namespace
}  // namespace coplan::planner::cycle_tests

// Comparing plans (`--plans N`): the networks decide what is done, the makespan decides how.
// Invariant, over seeded random affordance tables of the stool domain: the plan kept from N
// compared plans departs from the human network's most probable outcomes no more than the first
// plan does, and when it departs as little it is no longer. The departure is computed here from
// the generated counts themselves, not from the planner's own ranking.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "runtime/planner/planner.hpp"
#include "tests/support/plan_text.hpp"

namespace coplan::planner::comparison_tests {
namespace {

namespace fs = std::filesystem;
const std::string kStool = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Counts of the human network's Action rows: (part, position, effect) -> {Act, Support}.
using Row = std::array<std::string, 3>;
using Counts = std::map<Row, std::array<int, 2>>;

const std::array<std::string, 4> kParts{"CF", "LL", "RL", "TO"};
const std::array<std::string, 2> kPlaces{"workspace", "table"};
const std::array<std::string, 2> kEffects{"Got", "Mounted"};
const std::array<std::string, 2> kActions{"Act", "Support"};

std::string counts_block(const Counts& counts) {
  std::string s = "cpt Human.Action counts {\n";
  for (const auto& [row, c] : counts) {
    s += "  " + row[0] + ", " + row[1] + ", " + row[2] + ": " + std::to_string(c[0]) + ", " +
         std::to_string(c[1]) + ";\n";
  }
  return s + "}\n";
}

// A stool problem: where each part lies, and whether the right arm reaches the table too.
std::string problem_text(const std::array<std::string, 4>& positions, bool right_reaches) {
  std::string s = "import \"stool.task\";\n\nproblem generated for stool {\n  init {\n";
  if (right_reaches) s += "    reaches(right_arm, table);\n";
  for (std::size_t i = 0; i < kParts.size(); ++i)
    s += "    position(" + kParts[i] + ") = " + positions[i] + ";\n";
  for (const auto& p : kParts) s += "    loose(" + p + ");\n";
  return s + "  }\n  tasks {\n    assemble_stool(CF, LL, RL, TO);\n  }\n}\n";
}

// The stool domain with its human Action table replaced, beside `problem`; the problem's path.
std::string domain_with(const Counts& counts, const std::string& problem, int seed) {
  std::string domain = read(kStool + "stool.task");
  const std::string head = "cpt Human.Action counts {";
  auto at = domain.find(head);
  auto end = domain.find("}\n", at);
  EXPECT_NE(at, std::string::npos);
  domain.replace(at, end + 2 - at, counts_block(counts));
  fs::path dir = fs::temp_directory_path() /
                 ("coplan_compare_" + std::to_string(::getpid()) + "_" + std::to_string(seed));
  fs::create_directories(dir);
  std::ofstream(dir / "stool.task") << domain;
  std::ofstream(dir / "problem.task") << problem;
  return (dir / "problem.task").string();
}

// For every task the human network chose: how many actions have a strictly larger count in its
// row than the action the plan follows (a zero row is uniform: 0).
int departure(const ir::PlanGraph& g, const Counts& counts) {
  int sum = 0;
  for (const auto& t : g.tree) {
    if (t.choice_network != "Human") continue;
    Row row{t.choice_given.at("ObjectId"), t.choice_given.at("ObjectPosition"),
            t.choice_given.at("Effect")};
    const auto& c = counts.at(row);
    const int chosen = t.choice_value == kActions[0] ? 0 : 1;
    EXPECT_TRUE(t.choice_value == kActions[0] || t.choice_value == kActions[1]) << t.choice_value;
    sum += c[1 - chosen] > c[chosen] ? 1 : 0;
  }
  return sum;
}

struct Compared {
  ir::PlanGraph first, best;
};

Compared plan_both(const std::string& problem, int plans) {
  PlanOptions one;
  PlanOptions many;
  many.plans = plans;
  auto a = compile_files({problem}, one);
  auto b = compile_files({problem}, many);
  Compared out;
  EXPECT_EQ(a.graph.has_value(), b.graph.has_value()) << problem;
  if (a.graph) out.first = *a.graph;
  if (b.graph) out.best = *b.graph;
  return out;
}

TEST(PlanComparison, KeepsTheNetworksChoicesOverRandomTables) {
  int departed_first = 0, compared = 0, shorter = 0;
  for (int seed = 1; seed <= 60; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::uniform_int_distribution<int> count(0, 40);
    Counts counts;
    for (const auto& p : kParts)
      for (const auto& pos : kPlaces)
        for (const auto& e : kEffects) counts[{p, pos, e}] = {count(rng), count(rng)};
    std::array<std::string, 4> positions;
    for (auto& pos : positions) pos = kPlaces[rng() % 2];
    const std::string problem = problem_text(positions, rng() % 2 == 0);
    SCOPED_TRACE("seed " + std::to_string(seed) + "\n" + problem + counts_block(counts));
    const std::string path = domain_with(counts, problem, seed);
    auto r = plan_both(path, 30);
    fs::remove_all(fs::path(path).parent_path());
    if (r.first.nodes.empty()) continue;  // these tables leave the problem without a plan
    ++compared;
    const int d1 = departure(r.first, counts);
    const int dn = departure(r.best, counts);
    departed_first += d1 > 0;
    EXPECT_LE(dn, d1);
    if (dn == d1) EXPECT_LE(r.best.makespan, r.first.makespan + 1e-9);
    shorter += r.best.makespan < r.first.makespan - 1e-9;
  }
  // The generated cases must exercise the invariant: before plans were compared by their
  // departure first, 49 of these 58 kept a plan that departed further than the first one.
  EXPECT_GE(compared, 30);
  EXPECT_GE(departed_first, 1);
  EXPECT_GE(shorter, 1);
}

// The shipped tables: Test 1 CASE I's Mounted row says Support for the frame on the table, so
// every compared plan holds the frame, however much faster passing it would be.
TEST(PlanComparison, TheShippedStoolPlanKeepsTheFrameHeld) {
  auto r = plan_both(kStool + "test1_case1.task", 100);
  auto holds = [](const ir::PlanGraph& g) {
    return std::any_of(g.nodes.begin(), g.nodes.end(),
                       [](const ir::PlanNode& n) { return n.op == "hold"; });
  };
  EXPECT_TRUE(holds(r.first));
  EXPECT_TRUE(holds(r.best));
  EXPECT_LE(r.best.makespan, r.first.makespan);
}

}  // namespace
}  // namespace coplan::planner::comparison_tests

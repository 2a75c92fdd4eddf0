// Golden tests of the plan compiler: for each tests/golden/compile/NAME.task, the plan graph that
// `coplan compile` writes (or, when planning fails, the diagnostics) must equal
// NAME.expected.json. UPDATE_GOLDEN=1 rewrites the expected files instead.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "runtime/planner/planner.hpp"

namespace coplan::planner {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(COPLAN_SOURCE_DIR) / "tests/golden/compile";

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The diagnostics of a failed compile, without file paths (they depend on the working directory).
std::string failure_text(const CompileResult& r) {
  nlohmann::json out = nlohmann::json::array();
  const auto& sm = r.front.program->sources;
  for (const auto& d : r.front.diagnostics.diagnostics()) {
    nlohmann::json notes = nlohmann::json::array();
    for (const auto& n : d.notes) notes.push_back(n.message);
    auto line = d.range.file < sm.size() ? sm.location(d.range.file, d.range.begin).line : 0;
    out.push_back({{"code", d.code}, {"message", d.message}, {"line", line}, {"notes", notes}});
  }
  return nlohmann::json{{"diagnostics", out}}.dump(2) + "\n";
}

std::string compile_text(const fs::path& task) {
  auto r = compile_files({task.string()});
  return r.graph ? ir::write_plan_graph(*r.graph) : failure_text(r);
}

std::vector<fs::path> cases() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kDir)) {
    if (e.path().extension() == ".task") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class PlannerGolden : public ::testing::TestWithParam<fs::path> {};

TEST_P(PlannerGolden, MatchesExpected) {
  const fs::path task = GetParam();
  fs::path expected = task;
  expected.replace_extension(".expected.json");
  const std::string actual = compile_text(task);
  const char* update = std::getenv("UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::ofstream(expected, std::ios::binary) << actual;
    GTEST_SKIP() << "rewrote " << expected;
  }
  ASSERT_TRUE(fs::exists(expected)) << expected << " is missing (run with UPDATE_GOLDEN=1)";
  EXPECT_EQ(actual, read(expected)) << task;
}

std::string case_name(const ::testing::TestParamInfo<fs::path>& info) {
  return info.param.stem().string();
}

INSTANTIATE_TEST_SUITE_P(Compile, PlannerGolden, ::testing::ValuesIn(cases()), case_name);

TEST(PlannerGoldenSet, HasTheCases) {
  EXPECT_GE(cases().size(), 6u);
}

}  // namespace
}  // namespace coplan::planner

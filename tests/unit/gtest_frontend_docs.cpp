// The documentation pages of the diagnostic codes (docs/errors/CODE.md, compiled into the
// binary): each has a title, and its examples are real — the first `coplan` block produces the
// code, the second (the corrected one) neither the code nor any error.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "compiler/diagnostics/codes.hpp"
#include "compiler/driver/frontend.hpp"

namespace frontend_docs_test {

std::vector<std::string> coplan_blocks(std::string_view page, std::string_view lang = "coplan") {
  std::vector<std::string> out;
  const std::string open = "```" + std::string(lang) + "\n";
  for (auto at = page.find(open); at != std::string_view::npos; at = page.find(open, at)) {
    at += open.size();
    auto end = page.find("```", at);
    if (end == std::string_view::npos) break;
    out.emplace_back(page.substr(at, end - at));
    at = end + 3;
  }
  return out;
}

std::multiset<std::string> codes_of(const std::string& text) {
  coplan::FrontEndResult r = coplan::run_front_end_texts({{"example.task", text}});
  std::multiset<std::string> out;
  for (const auto& d : r.diagnostics.diagnostics()) out.insert(d.code);
  return out;
}

bool has_error(const std::multiset<std::string>& codes) {
  for (const auto& c : codes) {
    if (c[0] == 'E') return true;
  }
  return false;
}

// These need files on disk (directories, bytes that are not UTF-8, sizes, other modules); the
// golden check cases cover them.
const std::set<std::string> kNeedFiles{"E0002", "E0003", "E0004", "E0101", "E0104"};

bool is_hddl(std::string_view code) { return code.rfind("E09", 0) == 0; }

TEST(FrontendDocs, EveryPageHasTitleExampleAndCorrection) {
  for (const auto& c : coplan::all_diagnostic_codes()) {
    std::string_view page = coplan::diagnostic_explanation(c.code);
    std::string title = "# " + std::string(c.code) + ": " + std::string(c.title) + "\n";
    EXPECT_EQ(page.rfind(title, 0), 0u) << c.code << " must start with " << title;
    EXPECT_NE(page.find("## Example"), std::string_view::npos) << c.code;
    EXPECT_NE(page.find("## Corrected"), std::string_view::npos) << c.code;
    EXPECT_NE(page.find("## Notes"), std::string_view::npos) << c.code;
    // HDDL codes (E09xx) show HDDL input; gtest_hddl_docs.cpp runs their examples.
    EXPECT_GE(coplan_blocks(page, is_hddl(c.code) ? "hddl" : "coplan").size(), 2u) << c.code;
  }
}

TEST(FrontendDocs, ExamplesProduceTheirCodeAndCorrectionsFixIt) {
  int checked = 0, planning = 0, hddl = 0;
  for (const auto& c : coplan::all_diagnostic_codes()) {
    std::string code(c.code);
    if (kNeedFiles.count(code)) continue;
    if (is_hddl(code)) {
      ++hddl;
      continue;
    }
    if (coplan::is_planning_code(code)) {
      ++planning;
      continue;
    }
    auto blocks = coplan_blocks(coplan::diagnostic_explanation(code));
    ASSERT_GE(blocks.size(), 2u) << code;
    EXPECT_GE(codes_of(blocks[0]).count(code), 1u) << code << " example:\n" << blocks[0];
    auto fixed = codes_of(blocks[1]);
    EXPECT_EQ(fixed.count(code), 0u) << code << " correction:\n" << blocks[1];
    EXPECT_FALSE(has_error(fixed)) << code << " correction has errors:\n" << blocks[1];
    ++checked;
  }
  EXPECT_GT(planning, 0);
  EXPECT_EQ(checked + planning + hddl + static_cast<int>(kNeedFiles.size()),
            static_cast<int>(coplan::all_diagnostic_codes().size()));
}

TEST(FrontendDocs, UnknownCodeHasNoPage) {
  EXPECT_TRUE(coplan::diagnostic_explanation("E9999").empty());
  EXPECT_FALSE(coplan::find_diagnostic_code("E9999"));
  EXPECT_EQ(coplan::find_diagnostic_code("W0302")->title, "unreachable BN outcome");
}

}  // namespace frontend_docs_test

// docs/paper.md maps the paper's mechanisms to tests: every test it names must exist, as
// `TEST(Suite, Name)`, `TEST_F(Suite, Name)` or `TEST_P(Suite, Name)` in the unit or scenario
// tests, so that the table cannot cite a test that was renamed or never written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace paper_doc_test {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(PaperDoc, EveryTestItNamesExists) {
  const fs::path root = COPLAN_SOURCE_DIR;
  std::set<std::string> defined;
  const std::regex test_re(R"(\bTEST(?:_F|_P)?\(\s*([A-Za-z0-9_]+),\s*([A-Za-z0-9_]+)\s*\))");
  for (const char* dir : {"tests/unit", "tests/scenario", "tests/golden"}) {
    for (const auto& e : fs::directory_iterator(root / dir)) {
      if (e.path().extension() != ".cpp") continue;
      const std::string text = read(e.path());
      for (std::sregex_iterator it(text.begin(), text.end(), test_re), end; it != end; ++it)
        defined.insert((*it)[1].str() + "." + (*it)[2].str());
    }
  }
  ASSERT_GT(defined.size(), 100u);
  const std::string doc = read(root / "docs/paper.md");
  ASSERT_FALSE(doc.empty());
  const std::regex cited_re(R"(`(?:scenario\.)?([A-Z][A-Za-z0-9]*\.[A-Z][A-Za-z0-9_]*)`)");
  int cited = 0;
  for (std::sregex_iterator it(doc.begin(), doc.end(), cited_re), end; it != end; ++it) {
    ++cited;
    EXPECT_TRUE(defined.count((*it)[1].str()))
        << "docs/paper.md names " << (*it)[1].str() << ", which no test defines";
  }
  EXPECT_GT(cited, 50);
}

}  // namespace paper_doc_test

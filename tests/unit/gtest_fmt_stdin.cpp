// `coplan fmt -` as a filter (an editor's formatprg, a pipeline): formatted text on standard
// output, broken text back unchanged with its errors located by --stdin-filename, and the
// same usage errors for `-` and --stdin-filename as `coplan check`.
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace coplan::testing_cli {
namespace {

using FmtStdin = CliTest;

TEST_F(FmtStdin, FormatsStandardInputToStandardOutput) {
  auto r = coplan("fmt -", "domain x;\ntype   A;\npredicate  p(a:A);\n");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "domain x;\ntype A;\npredicate p(a: A);\n");
  EXPECT_EQ(r.err, "");
}

TEST_F(FmtStdin, BrokenTextComesBackUnchangedWithLocatedErrors) {
  const std::string broken = "domain x;\ntype   A\npredicate  p(a:A);\n";
  auto r = coplan("fmt --stdin-filename=mine.task -", broken);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, broken);
  EXPECT_NE(r.err.find("mine.task:2:9: error[E0001]"), std::string::npos) << r.err;
}

TEST_F(FmtStdin, CheckReportsStandardInputThatIsNotFormatted) {
  auto r = coplan("fmt --check -", "domain x;\ntype   A;\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "<stdin>: not formatted\n");
  r = coplan("fmt --check -", "domain x;\ntype A;\n");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
}

TEST_F(FmtStdin, MisusedStandardInputIsAUsageError) {
  const char* cases[][2] = {
      {"fmt - -", "standard input (-) is given more than once"},
      {"fmt --stdin-filename=a.task x.task", "--stdin-filename names standard input"},
      {"fmt --stdin-filename= -", "--stdin-filename is empty"},
  };
  for (const auto& c : cases) {
    auto r = coplan(c[0]);
    EXPECT_EQ(r.status, 2) << c[0];
    EXPECT_NE(r.err.find(c[1]), std::string::npos) << c[0] << "\n" << r.err;
  }
}

}  // namespace
}  // namespace coplan::testing_cli

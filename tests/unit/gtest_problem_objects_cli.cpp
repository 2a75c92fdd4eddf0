// Objects declared in a problem, of a type whose objects are the values of a network node: the
// domain's tables have no entry for them. `coplan check` reports it at the object's declaration,
// naming the object and the tables (E0409), instead of `coplan plan` failing on the first query
// that asks about the object (E0605, which also names it). Objects of other types, and objects
// of the domain, are fine. Run through the CLI as a user would.
#include <string>

#include "tests/support/cli_fixture.hpp"

namespace problem_objects_cli_test {

using ProblemObjectsCli = coplan::testing_cli::CliTest;

std::string stool_problem(const std::string& objects, const std::string& part) {
  return "import \"" + std::string(COPLAN_SOURCE_DIR) +
         "/domains/stool/stool.task\";\n"
         "problem extra for stool {\n" +
         objects +
         "  init {\n"
         "    position(" +
         part + ") = table;\n    loose(" + part +
         ");\n"
         "  }\n"
         "  tasks {\n"
         "    bring(" +
         part + ");\n  }\n}\n";
}

TEST_F(ProblemObjectsCli, CheckReportsAProblemObjectTheTablesLackAtItsDeclaration) {
  auto p = file("extra.task", stool_problem("  object SP : Part;\n", "SP"));
  auto r = coplan("check --color=never " + p.string());
  EXPECT_EQ(r.status, 1) << r.err;
  // At the declaration (line 3, column 10), naming the object, the node and the tables.
  EXPECT_NE(r.err.find("extra.task:3:10: error[E0409]: object 'SP' of problem 'extra' is a value "
                       "of node Human.ObjectId (a Part), but the tables of Human.ObjectId and "
                       "Human.Action have no entry for it"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("error[E0409]: object 'SP' of problem 'extra' is a value of node "
                       "Robot.ObjectId"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("note: the table of Human.ObjectId is here"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("declare 'SP' in the domain"), std::string::npos) << r.err;
}

TEST_F(ProblemObjectsCli, PlanOfSuchAProblemNamesTheObject) {
  auto p = file("extra.task", stool_problem("  object SP : Part;\n", "SP"));
  auto r = coplan("plan " + p.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("'SP'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("E0409"), std::string::npos) << r.err;
}

TEST_F(ProblemObjectsCli, DomainObjectsAndProblemObjectsOfOtherTypesAreFine) {
  auto plain = file("plain.task", stool_problem("", "CF"));
  auto r = coplan("check --color=never " + plain.string());
  EXPECT_EQ(r.status, 0) << r.err;
  r = coplan("plan " + plain.string());
  EXPECT_EQ(r.status, 0) << r.err;
  // A person of the problem: no node takes its values from Person.
  auto helper = file("helper.task", stool_problem("  agent helper : Person;\n", "CF"));
  r = coplan("check --color=never " + helper.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("E0409"), std::string::npos) << r.err;
  r = coplan("plan " + helper.string());
  EXPECT_EQ(r.status, 0) << r.err;
}

}  // namespace problem_objects_cli_test

// BIF import errors carry file:line:col; export round-trips.
#include <gtest/gtest.h>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/inference.hpp"

namespace coplan::bn {
namespace {

const std::string kBifData = COPLAN_SOURCE_DIR "/tests/data/bn/";

Error bif_error(std::string_view text) {
  auto net = read_bif(text, "t.bif");
  EXPECT_FALSE(net.ok());
  return net.ok() ? Error{} : net.error();
}

TEST(BnBif, ReadsPropertiesCommentsAndRows) {
  std::vector<std::string> warnings;
  auto net = read_bif_file(kBifData + "sprinkler.bif", &warnings);
  ASSERT_TRUE(net.ok()) << net.error().describe();
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(net->name(), "sprinkler");
  NodeId grass = *net->node_id("Grass");
  EXPECT_EQ(net->node(grass).parents, (std::vector<NodeId>{1, 0}));
  // (off, no) is row 1 * 2 + 1 = 3.
  EXPECT_EQ(net->probability(grass, 3, 1), 1.0);
  EXPECT_EQ(net->probability(grass, 1, 0), 0.9);
}

TEST(BnBif, MissingRowIsReportedAtItsBlock) {
  auto net = read_bif_file(kBifData + "missing_row.bif");
  ASSERT_FALSE(net.ok());
  EXPECT_EQ(net.error().describe(),
            kBifData +
                "missing_row.bif:12:1: probability of 'B' lacks the row (f); add the row, or a "
                "'default' row for every row not listed");
}

TEST(BnBif, UnknownParentValueIsReportedWithLineAndColumn) {
  auto net = read_bif_file(kBifData + "bad_value.bif");
  ASSERT_FALSE(net.ok());
  EXPECT_EQ(net.error().line, 14);
  EXPECT_EQ(net.error().column, 3);
  EXPECT_NE(net.error().message.find("'maybe'"), std::string::npos);
}

TEST(BnBif, SyntaxAndValueErrors) {
  EXPECT_EQ(bif_error("variable A {\n  type discrete [ 2 ] { x, y }\n}\n").describe(),
            "t.bif:3:1: expected ';', found '}'");
  EXPECT_EQ(bif_error("variable A { type discrete [ 3 ] { x, y }; }").line, 1);
  Error num = bif_error(
      "variable A { type discrete [ 2 ] { x, y }; }\nprobability ( A ) { table 0.5, abc; }");
  EXPECT_EQ(num.line, 2);
  EXPECT_EQ(num.column, 32);
  Error sum = bif_error(
      "variable A { type discrete [ 2 ] { x, y }; }\nprobability ( A ) { table 0.5, 0.4; }");
  EXPECT_NE(sum.message.find("sums to 0.9"), std::string::npos) << sum.message;
  Error undeclared = bif_error("probability ( A ) { table 1; }");
  EXPECT_NE(undeclared.message.find("undeclared"), std::string::npos);
  Error no_table = bif_error("variable A { type discrete [ 2 ] { x, y }; }");
  EXPECT_NE(no_table.message.find("no probability block"), std::string::npos);
  Error comment = bif_error("/* open");
  EXPECT_EQ(comment.describe(), "t.bif:1:1: unterminated /* comment");
  Error cycle = bif_error(
      "variable A { type discrete [ 1 ] { x }; }\nvariable B { type discrete [ 1 ] { x }; }\n"
      "probability ( A | B ) { (x) 1; }\nprobability ( B | A ) { (x) 1; }");
  EXPECT_NE(cycle.message.find("cycle"), std::string::npos);
  EXPECT_GE(cycle.line, 3);
}

TEST(BnBif, NearlyNormalisedRowsAreKeptWithAWarning) {
  std::vector<std::string> warnings;
  auto net = read_bif(
      "variable A { type discrete [ 2 ] { x, y }; }\nprobability ( A ) { table 0.3, 0.6999999; }",
      "w.bif", &warnings);
  ASSERT_TRUE(net.ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("w.bif:2:", 0), 0u) << warnings[0];
  EXPECT_EQ(net->probability(0, 0, 1), 0.6999999);
}

TEST(BnBif, TableFormWithParentsListsChildValuesSlowest) {
  auto net = read_bif(
      "variable A { type discrete [ 2 ] { a0, a1 }; }\nvariable B { type discrete [ 2 ] { b0, b1 "
      "}; }\n"
      "probability ( A ) { table 0.5, 0.5; }\nprobability ( B | A ) { table 0.1, 0.8, 0.9, 0.2; }",
      "t.bif");
  ASSERT_TRUE(net.ok()) << net.error().describe();
  EXPECT_EQ(net->probability(1, 0, 0), 0.1);
  EXPECT_EQ(net->probability(1, 0, 1), 0.9);
  EXPECT_EQ(net->probability(1, 1, 0), 0.8);
}

TEST(BnBif, ExportReadsBackIdentically) {
  auto net = read_bif_file(kBifData + "sprinkler.bif");
  ASSERT_TRUE(net.ok());
  const std::string text = write_bif(*net);
  auto again = read_bif(text, "again.bif");
  ASSERT_TRUE(again.ok()) << again.error().describe();
  EXPECT_EQ(write_bif(*again), text);
  EXPECT_NE(text.find("probability ( Grass | Sprinkler, Rain ) {"), std::string::npos);
  EXPECT_NE(text.find("(off, no) 0, 1;"), std::string::npos) << text;
}

}  // namespace
}  // namespace coplan::bn

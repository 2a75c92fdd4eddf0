// The BIF reader makes tokens one at a time: an unterminated comment or string anywhere in the
// file still outranks an earlier parse error, as it did when the whole file was split first, and
// comment and string edges are read as before.
#include <gtest/gtest.h>

#include "runtime/bn/bif.hpp"

namespace coplan::bn::bif_stream_test {
namespace {

std::string error_of(const std::string& text) {
  auto net = read_bif(text, "s.bif");
  return net ? "ok" : net.error().describe();
}

const std::string kGood =
    "network n { }\nvariable A { type discrete [ 2 ] { x, y }; }\nprobability ( A ) { table 0.5, "
    "0.5; }\n";

TEST(BnBifStream, AnUnterminatedCommentAfterAParseErrorIsTheErrorReported) {
  EXPECT_EQ(error_of("networx n { }\n\n/* never closed"), "s.bif:3:1: unterminated /* comment");
  EXPECT_EQ(error_of("variable A { type discrete [ 0 ] { }; }\n\"open"),
            "s.bif:2:1: unterminated string");
  // Without the comment, the parse error itself.
  EXPECT_EQ(error_of("networx n { }\n"),
            "s.bif:1:1: expected 'network', 'variable' or 'probability', found 'networx'");
}

TEST(BnBifStream, AnUnterminatedCommentAfterACompleteNetworkIsAnError) {
  EXPECT_EQ(error_of(kGood + "/* tail"), "s.bif:4:1: unterminated /* comment");
  EXPECT_EQ(error_of(kGood + "// a line comment at the end"), "ok");
}

TEST(BnBifStream, CommentAndStringEdges) {
  // "/*/" opens and closes nothing more than "/*" … "*/" does: the '*' of the opener may end it.
  EXPECT_EQ(error_of("/*/ " + kGood), "ok");
  EXPECT_EQ(error_of("/**/" + kGood), "ok");
  EXPECT_EQ(error_of("network \"two words\" { }\nvariable A { type discrete [ 2 ] { x, y }; }\n"
                     "probability ( A ) { table 0.5, 0.5; }"),
            "ok");
  auto net = read_bif(
      "network \"two words\" { }\nvariable A { type discrete [ 2 ] { x, y }; }\n"
      "probability ( A ) { table 0.5, 0.5; }",
      "s.bif");
  ASSERT_TRUE(net.ok());
  EXPECT_EQ(net->name(), "two words");
  // Positions count columns across a multi-line comment.
  EXPECT_EQ(error_of("/* one\n two */ networx"),
            "s.bif:2:9: expected 'network', 'variable' or 'probability', found 'networx'");
}

}  // namespace
}  // namespace coplan::bn::bif_stream_test

// Fix-its whose text spans lines: the text output shows the lines as they read once the fix-it
// is applied, each behind the gutter (`N + ` for the lines it writes, `N | ` for the rest of the
// line it ends in), as rustc and clang do, instead of the raw text whose line breaks broke the
// layout. JSON and SARIF carry the text exactly. One-line fix-its keep their one-line form.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "compiler/diagnostics/render.hpp"

namespace render_fixits_test {

using coplan::Diagnostic;
using coplan::DiagnosticSink;
using coplan::SourceManager;

const char* kText =
    "domain d;\n"
    "method m for t(p) {\n"
    "  do {\n"
    "  }\n"
    "}\n";

std::string text_of(const SourceManager& sm, const Diagnostic& d) {
  std::ostringstream out;
  coplan::render_text(sm, d, out);
  return out.str();
}

TEST(RenderFixits, InsertedLinesAreShownBehindTheGutter) {
  SourceManager sm;
  uint32_t f = sm.add("a.task", kText);
  DiagnosticSink sink;
  const uint32_t method = 10;  // line 2, column 1
  sink.report("E0102", {f, 23, 24}, "unknown task 't'")
      .fix({f, method, method}, "task t(p: Part);\n\n");
  const std::string text = text_of(sm, sink.diagnostics()[0]);
  EXPECT_NE(text.find("  = help: insert this:\n"
                      "  |\n"
                      "2 + task t(p: Part);\n"
                      "3 +\n"
                      "4 | method m for t(p) {\n"
                      "  |\n"),
            std::string::npos)
      << text;
  // No line of the output is a piece of the fix-it's text without a gutter.
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) EXPECT_NE(line, "`") << text;
}

TEST(RenderFixits, AReplacementWithinALineKeepsWhatSurroundsIt) {
  SourceManager sm;
  uint32_t f = sm.add("a.task", kText);
  DiagnosticSink sink;
  // "t(p)" on line 2 (bytes 23..27) becomes two lines.
  sink.report("E0102", {f, 23, 24}, "unknown task 't'").fix({f, 23, 27}, "first(p);\nsecond(p)");
  const std::string text = text_of(sm, sink.diagnostics()[0]);
  EXPECT_NE(text.find("  = help: replace with this:\n"
                      "  |\n"
                      "2 + method m for first(p);\n"
                      "3 + second(p) {\n"
                      "  |\n"),
            std::string::npos)
      << text;
}

TEST(RenderFixits, GutterWidthFollowsTheLastLineNumber) {
  std::string source;
  for (int i = 0; i < 9; ++i) source += "domain d;\n";
  SourceManager sm;
  uint32_t f = sm.add("a.task", source);
  DiagnosticSink sink;
  const auto at = static_cast<uint32_t>(8 * 10);  // line 9
  sink.report("E0102", {f, at, at}, "x").fix({f, at, at}, "a;\nb;\n");
  const std::string text = text_of(sm, sink.diagnostics()[0]);
  EXPECT_NE(text.find("   |\n 9 + a;\n10 + b;\n11 | domain d;\n   |\n"), std::string::npos) << text;
}

TEST(RenderFixits, OneLineFixitsKeepTheirForm) {
  SourceManager sm;
  uint32_t f = sm.add("a.task", kText);
  DiagnosticSink sink;
  sink.report("E0102", {f, 23, 24}, "unknown task 't'").fix({f, 23, 24}, "task");
  EXPECT_NE(text_of(sm, sink.diagnostics()[0]).find("  = help: replace with `task`\n"),
            std::string::npos);
}

TEST(RenderFixits, JsonAndSarifCarryTheExactText) {
  SourceManager sm;
  uint32_t f = sm.add("a.task", kText);
  DiagnosticSink sink;
  sink.report("E0102", {f, 23, 24}, "unknown task 't'").fix({f, 10, 10}, "task t(p: Part);\n\n");
  nlohmann::json j = coplan::diagnostic_to_json(sm, sink.diagnostics()[0]);
  EXPECT_EQ(j["fixits"][0]["replacement"], "task t(p: Part);\n\n");
  nlohmann::json sarif = coplan::diagnostics_to_sarif(sm, sink);
  EXPECT_EQ(sarif["runs"][0]["results"][0]["fixes"][0]["artifactChanges"][0]["replacements"][0]
                 ["insertedContent"]["text"],
            "task t(p: Part);\n\n");
}

}  // namespace render_fixits_test

// Front end foundations: the grammar has no PEG defects, SourceManager converts offsets to
// lines, code-point columns and UTF-16 positions, and the parser recovers after syntax errors.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <tao/pegtl/contrib/analyze.hpp>

#include "compiler/diagnostics/render.hpp"
#include "compiler/diagnostics/source.hpp"
#include "compiler/parser/parser.hpp"
#include "grammar/coplan/grammar.hpp"

namespace frontend_source_test {

using coplan::SourceManager;

TEST(FrontendGrammar, AnalyzeFindsNoInfiniteLoopsOrLeftRecursion) {
  EXPECT_EQ(tao::pegtl::analyze<coplan::grammar::file>(), 0u);
  EXPECT_EQ(tao::pegtl::analyze<coplan::grammar::one_declaration>(), 0u);
}

// "é" is 2 bytes (1 UTF-16 unit), "日" 3 bytes (1 unit), "𝄞" 4 bytes (2 units).
const std::string kText = "é日x\n𝄞y\r\nlast";

TEST(FrontendSource, LineAndColumnCountCodePoints) {
  SourceManager sm;
  uint32_t f = sm.add("u.task", kText);
  auto x = sm.location(f, static_cast<uint32_t>(kText.find('x')));
  EXPECT_EQ(x.line, 1u);
  EXPECT_EQ(x.column, 3u);
  auto y = sm.location(f, static_cast<uint32_t>(kText.find('y')));
  EXPECT_EQ(y.line, 2u);
  EXPECT_EQ(y.column, 2u);
  auto end = sm.location(f, static_cast<uint32_t>(kText.size()));
  EXPECT_EQ(end.line, 3u);
  EXPECT_EQ(end.column, 5u);
  // Offsets past the end are clamped to the end.
  EXPECT_EQ(sm.location(f, 1000).column, 5u);
}

TEST(FrontendSource, LspPositionsCountUtf16Units) {
  SourceManager sm;
  uint32_t f = sm.add("u.task", kText);
  auto xo = static_cast<uint32_t>(kText.find('x'));
  auto yo = static_cast<uint32_t>(kText.find('y'));
  EXPECT_EQ(sm.lsp_position(f, xo), std::make_pair(0u, 2u));
  EXPECT_EQ(sm.lsp_position(f, yo), std::make_pair(1u, 2u));  // 𝄞 is a surrogate pair
  EXPECT_EQ(sm.offset_of_lsp(f, 0, 2), xo);
  EXPECT_EQ(sm.offset_of_lsp(f, 1, 2), yo);
  EXPECT_EQ(sm.offset_of_lsp(f, 1, 0), kText.find("𝄞"));
  // Past the end of a line: the line's end; past the last line: the end of the text.
  EXPECT_EQ(sm.offset_of_lsp(f, 0, 99), kText.find('\n'));
  EXPECT_EQ(sm.offset_of_lsp(f, 9, 0), kText.size());
}

TEST(FrontendSource, LspRoundTripsEveryCodePointBoundary) {
  SourceManager sm;
  uint32_t f = sm.add("u.task", kText);
  for (uint32_t i = 0; i <= kText.size(); ++i) {
    if (i < kText.size() && (static_cast<unsigned char>(kText[i]) & 0xC0) == 0x80) continue;
    auto [line, col] = sm.lsp_position(f, i);
    EXPECT_EQ(sm.offset_of_lsp(f, line, col), i) << "offset " << i;
  }
}

TEST(FrontendSource, LineTextDropsLineEndings) {
  SourceManager sm;
  uint32_t f = sm.add("u.task", kText);
  EXPECT_EQ(sm.line_text(f, 1), "é日x");
  EXPECT_EQ(sm.line_text(f, 2), "𝄞y");
  EXPECT_EQ(sm.line_text(f, 3), "last");
  EXPECT_EQ(sm.line_text(f, 4), "");
  EXPECT_EQ(sm.line_text(f, 0), "");
}

TEST(FrontendSource, SignificantEndSkipsTrailingSpaceAndComments) {
  SourceManager sm;
  std::string text = "holding(a, p)  // why\n  /* more */ next";
  uint32_t f = sm.add("u.task", text);
  auto end = static_cast<uint32_t>(text.find("next"));
  EXPECT_EQ(sm.significant_end({f, 0, end}), text.find(')') + 1);
  std::string quoted = "\"a // not a comment\"  ";
  uint32_t g = sm.add("q.task", quoted);
  EXPECT_EQ(sm.significant_end({g, 0, static_cast<uint32_t>(quoted.size())}),
            quoted.rfind('"') + 1);
}

TEST(FrontendSource, LongLinesAreClippedAroundTheCaret) {
  // A 20,000-character line with an error in the middle: the snippet shows a window of the line
  // with the caret under the offending name, not the whole line.
  std::string line =
      "predicate p(x: T" + std::string(10000, ' ') + "bad" + std::string(10000, ' ') + ");\n";
  SourceManager sm;
  uint32_t file = sm.add("long.task", line);
  auto at = static_cast<uint32_t>(line.find("bad"));
  coplan::Diagnostic d;
  d.code = "E0001";
  d.range = {file, at, at + 3};
  d.message = "something is wrong here";
  std::ostringstream out;
  coplan::render_text(sm, d, out);
  std::string text = out.str();
  EXPECT_LT(text.size(), 600u) << text.size();
  std::istringstream lines(text);
  std::string header, bar, source, caret;
  std::getline(lines, header);
  std::getline(lines, bar);
  std::getline(lines, source);
  std::getline(lines, caret);
  auto hat = caret.find('^');
  ASSERT_NE(hat, std::string::npos);
  EXPECT_EQ(source.substr(hat, 3), "bad") << source << "\n" << caret;
  EXPECT_EQ(caret.substr(hat), "^^^");
  EXPECT_NE(source.find("..."), std::string::npos);
}

TEST(FrontendSource, FindsInvalidUtf8) {
  EXPECT_FALSE(coplan::find_invalid_utf8(kText));
  EXPECT_EQ(coplan::find_invalid_utf8("ab\xE9z"), 2u);           // Latin-1 byte
  EXPECT_EQ(coplan::find_invalid_utf8("\xC0\x80"), 0u);          // overlong NUL
  EXPECT_EQ(coplan::find_invalid_utf8("x\xED\xA0\x80"), 1u);     // UTF-16 surrogate
  EXPECT_EQ(coplan::find_invalid_utf8("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(coplan::find_invalid_utf8("ok\xE6\x97"), 2u);        // truncated sequence
}

TEST(FrontendSource, FindsPathsAsGiven) {
  SourceManager sm;
  sm.add("a.task", "");
  uint32_t b = sm.add("dir/b.task", "x");
  EXPECT_EQ(sm.find("dir/b.task"), b);
  EXPECT_FALSE(sm.find("b.task"));
  EXPECT_EQ(sm.size(), 2u);
}

// ---- Parser recovery ---------------------------------------------------------------------------

struct Parsed {
  coplan::ast::Module module;
  coplan::DiagnosticSink sink;
};

Parsed parse(const std::string& text) {
  Parsed p;
  SourceManager sm;
  uint32_t f = sm.add("r.task", text);
  p.module = coplan::parse_module(sm, f, p.sink);
  return p;
}

std::size_t count_code(const coplan::DiagnosticSink& sink, std::string_view code) {
  std::size_t n = 0;
  for (const auto& d : sink.diagnostics()) n += d.code == code;
  return n;
}

TEST(FrontendRecovery, ReportsEachIndependentError) {
  const char* broken[] = {"predicate p(a: A b: B);\n", "type T = { x, };\n",
                          "task t(x: X) choose;\n",    "operator o() by {\n}\n",
                          "bn N { node };\n",          "init { f(x) = ; }\n"};
  for (std::size_t n = 1; n <= std::size(broken); ++n) {
    std::string text;
    for (std::size_t i = 0; i < n; ++i) text += "type Good" + std::to_string(i) + ";\n" + broken[i];
    text += "type Last;\n";
    Parsed p = parse(text);
    EXPECT_EQ(count_code(p.sink, "E0001"), n) << text;
    EXPECT_EQ(p.sink.diagnostics().size(), n) << text;
    EXPECT_EQ(p.module.decls.size(), n + 1) << "good declarations must survive:\n" << text;
  }
}

TEST(FrontendRecovery, ErrorsAreInSourceOrderOnTheirLines) {
  Parsed p = parse("type A\ntype B;\npredicate q(;\nkind K;\n");
  ASSERT_EQ(p.sink.diagnostics().size(), 2u);
  SourceManager sm;
  sm.add("r.task", "type A\ntype B;\npredicate q(;\nkind K;\n");
  // just after 'A', the last token of the line that lacks its ';'
  EXPECT_EQ(sm.location(0, p.sink.diagnostics()[0].range.begin).line, 1u);
  EXPECT_EQ(sm.location(0, p.sink.diagnostics()[1].range.begin).line, 3u);
  EXPECT_NE(p.sink.diagnostics()[0].message.find("found 'type'"), std::string::npos);
}

TEST(FrontendRecovery, DroppedDeclarationsArePoisoned) {
  Parsed p = parse("predicate broken(a: Arm;\ntype Fine;\n");
  ASSERT_EQ(p.module.poisoned_names.size(), 1u);
  EXPECT_EQ(p.module.poisoned_names[0], "broken");
  ASSERT_EQ(p.module.decls.size(), 1u);
}

TEST(FrontendRecovery, CleanInputHasNoDiagnostics) {
  Parsed p = parse("// c\nkind Agent; /* b */ type Part;\n/// doc\npredicate p(x: Part);\n");
  EXPECT_TRUE(p.sink.diagnostics().empty());
  ASSERT_EQ(p.module.decls.size(), 3u);
  EXPECT_EQ(p.module.decls[2].doc, "doc");
}

}  // namespace frontend_source_test

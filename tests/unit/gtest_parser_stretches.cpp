// Large files are parsed in stretches on several threads. Whatever the cuts, the module and the
// diagnostics must be exactly those of one sequential pass: checked on every golden input, the
// standard library, the stool domain, generated files and seeded mutants of them, with the
// file cut at every few declarations.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench/task_generator.hpp"
#include "compiler/ast/dump.hpp"
#include "compiler/parser/parser.hpp"

namespace coplan {
namespace {

namespace fs = std::filesystem;

// Everything a parse produces, as text: the AST dump, the diagnostics with their spans and
// notes, and the names of declarations dropped by errors.
std::string parse_result(const std::string& text, const ParseOptions& options) {
  SourceManager sm;
  uint32_t file = sm.add("test.task", text);
  DiagnosticSink sink;
  ast::Module module = parse_module(sm, file, sink, options);
  std::ostringstream out;
  ast::dump(sm, module, out);
  for (const auto& d : sink.diagnostics()) {
    out << d.code << ' ' << d.range.begin << '-' << d.range.end << ' ' << d.message << '\n';
    for (const auto& n : d.notes) out << "  note " << n.range.begin << ' ' << n.message << '\n';
  }
  for (const auto& p : module.poisoned_names) out << "poisoned " << p << '\n';
  return out.str();
}

ParseOptions one_thread() {
  ParseOptions o;
  o.threads = 1;
  return o;
}

// Cut as often as the parser allows: eight stretches of any size.
ParseOptions many_cuts() {
  ParseOptions o;
  o.threads = 8;
  o.min_stretch_bytes = 1;
  return o;
}

void expect_same_parse(const std::string& text, const std::string& what) {
  EXPECT_EQ(parse_result(text, one_thread()), parse_result(text, many_cuts())) << what;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> task_files() {
  std::vector<fs::path> out;
  for (const char* dir : {"stdlib", "domains", "tests/golden"}) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(COPLAN_SOURCE_DIR) / dir)) {
      if (e.path().extension() == ".task") out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ParserStretches, LargeFilesAreCutAtDeclarations) {
  std::string text = bench::generate_task_file(1 << 20);
  ParseOptions two;
  two.threads = 2;
  std::vector<std::size_t> starts = parse_stretch_starts(text, two);
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_EQ(starts[0], 0u);
  // The cut is where a declaration of the sequential parse begins.
  SourceManager sm;
  DiagnosticSink sink;
  ast::Module m = parse_module(sm, sm.add("generated.task", text), sink, one_thread());
  EXPECT_TRUE(std::any_of(m.decls.begin(), m.decls.end(),
                          [&](const ast::Decl& d) { return d.range.begin == starts[1]; }));
  // Near the middle: the two threads get about the same work.
  EXPECT_NEAR(static_cast<double>(starts[1]) / static_cast<double>(text.size()), 0.5, 0.01);
  EXPECT_EQ(parse_stretch_starts(text, one_thread()).size(), 1u);
  // Small files are not cut.
  EXPECT_EQ(parse_stretch_starts(bench::generate_task_file(64 << 10), two).size(), 1u);
}

TEST(ParserStretches, CutsAvoidComments) {
  // Lines that look like declarations inside a block comment are no place to cut.
  std::string text = "domain d;\n/*\n";
  for (int i = 0; i < 200; ++i) text += "type T" + std::to_string(i) + ";\n";
  text += "*/\ntype U;\n";
  auto starts = parse_stretch_starts(text, many_cuts());
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_EQ(text.substr(starts[1], 7), "type U;");
  expect_same_parse(text, "block comment");
}

TEST(ParserStretches, ADeclarationRunningOverACutIsParsedWhole) {
  // `task(a);` in column 1 inside an effect block looks like the start of a declaration: a cut
  // lands there, and the stretch before it runs over the cut.
  std::string text;
  for (int i = 0; i < 50; ++i) {
    text += "operator o" + std::to_string(i) +
            "(a: Arm) by a {\n  effect {\ntask(a);\ntask(a);\n  }\n}\n";
  }
  auto starts = parse_stretch_starts(text, many_cuts());
  ASSERT_GT(starts.size(), 1u);
  EXPECT_TRUE(std::any_of(starts.begin() + 1, starts.end(),
                          [&](std::size_t s) { return text.compare(s, 5, "task(") == 0; }));
  std::string sequential = parse_result(text, one_thread());
  EXPECT_EQ(sequential.find("E0001"), std::string::npos) << sequential;
  EXPECT_EQ(sequential, parse_result(text, many_cuts()));
}

TEST(ParserStretches, ErrorsNearCutsAreReportedOnce) {
  // Every declaration broken, so that recovery runs into every cut.
  std::string text;
  for (int i = 0; i < 60; ++i) text += "type T" + std::to_string(i) + " = {a, ;\nobject x" + ";\n";
  std::string sequential = parse_result(text, one_thread());
  EXPECT_NE(sequential.find("E0001"), std::string::npos);
  EXPECT_EQ(sequential, parse_result(text, many_cuts()));
}

TEST(ParserStretches, EveryTaskFileParsesAsInOnePass) {
  auto files = task_files();
  ASSERT_GT(files.size(), 40u);
  for (const auto& p : files) expect_same_parse(read(p), p.string());
}

TEST(ParserStretches, GeneratedFilesParseAsInOnePass) {
  expect_same_parse(bench::generate_task_file(300 << 10), "generated");
}

// Seeded mutants of a small generated file plus the stool domain: byte flips, deletions, and
// insertions of comment and string openers and of declaration keywords in column 1.
TEST(ParserStretches, MutantsParseAsInOnePass) {
  std::string base = bench::generate_task_file(16 << 10) +
                     read(fs::path(COPLAN_SOURCE_DIR) / "domains/stool/stool.task");
  const std::vector<std::string> inserts = {"/*",    "*/", "\"", "//", "\ntask ", "\noperator ",
                                            "\n///", "{",  "}",  ";",  "\n"};
  std::mt19937 rng(20261217u);
  for (int i = 0; i < 200; ++i) {
    std::string t = base;
    for (int edits = 1 + static_cast<int>(rng() % 4); edits > 0; --edits) {
      std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0:
          t[at] = static_cast<char>(32 + rng() % 95);
          break;
        case 1:
          t.erase(at, 1 + rng() % 40);
          break;
        default:
          t.insert(at, inserts[rng() % inserts.size()]);
      }
    }
    expect_same_parse(t, "mutant " + std::to_string(i));
    if (HasFailure()) break;
  }
}

}  // namespace
}  // namespace coplan

// The parser's flat parse tree and the AST it builds: alternatives that fail part-way leave no
// nodes behind, every node keeps its source range, and large generated files parse cleanly.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bench/task_generator.hpp"
#include "compiler/parser/parser.hpp"

namespace coplan {
namespace {

ast::Module parse_text(const std::string& text, DiagnosticSink& sink, SourceManager& sm) {
  uint32_t file = sm.add("test.task", text);
  return parse_module(sm, file, sink);
}

std::string_view slice(const std::string& text, SourceRange r) {
  return std::string_view(text).substr(r.begin, r.end - r.begin);
}

TEST(ParserTree, BacktrackedAlternativesLeaveNoNodes) {
  // `x(a) == y` first matches as an atom, `not s(a);` is tried as a delete effect before an atom
  // effect, and `f(a) = v;` is an atom effect with a value: each retries its alternatives.
  std::string text =
      "operator o(a: Arm) by a {\n"
      "  pre x(a) == y and not p(a) or q;\n"
      "  effect {\n    f(a) = v;\n    when r(a) {\n      not s(a);\n    }\n  }\n}\n";
  SourceManager sm;
  DiagnosticSink sink;
  ast::Module m = parse_text(text, sink, sm);
  ASSERT_TRUE(sink.diagnostics().empty());
  ASSERT_EQ(m.decls.size(), 1u);
  const auto& op = std::get<ast::OperatorDecl>(m.decls[0].node);
  ASSERT_EQ(op.preconditions.size(), 1u);
  const ast::Formula& pre = op.preconditions[0];
  ASSERT_EQ(pre.kind, ast::Formula::Kind::Or);
  ASSERT_EQ(pre.children.size(), 2u);
  const ast::Formula& conj = pre.children[0];
  ASSERT_EQ(conj.kind, ast::Formula::Kind::And);
  ASSERT_EQ(conj.children.size(), 2u);
  const ast::Formula& eq = conj.children[0];
  EXPECT_EQ(eq.kind, ast::Formula::Kind::Equal);
  EXPECT_EQ(eq.lhs->head.text, "x");
  EXPECT_EQ(eq.lhs->args.size(), 1u);
  EXPECT_EQ(eq.rhs->head.text, "y");
  // Ranges run to the end of the rule's last token, white space after it included.
  EXPECT_EQ(slice(text, eq.range), "x(a) == y ");
  EXPECT_EQ(conj.children[1].kind, ast::Formula::Kind::Not);
  EXPECT_EQ(pre.children[1].atom.head.text, "q");
  ASSERT_EQ(op.effects.size(), 2u);
  EXPECT_EQ(op.effects[0].kind, ast::Effect::Kind::Assign);
  EXPECT_EQ(op.effects[0].atom.head.text, "f");
  EXPECT_EQ(op.effects[0].value->head.text, "v");
  const ast::Effect& when = op.effects[1];
  EXPECT_EQ(when.kind, ast::Effect::Kind::When);
  EXPECT_EQ(when.condition->atom.head.text, "r");
  ASSERT_EQ(when.body.size(), 1u);
  EXPECT_EQ(when.body[0].kind, ast::Effect::Kind::Delete);
  EXPECT_EQ(slice(text, when.body[0].range), "not s(a);\n    ");
}

TEST(ParserTree, BoxReadsAsItsValueAndCopiesDeeply) {
  ast::Effect e;
  EXPECT_EQ(e.condition->kind, ast::Formula::Kind::True);  // empty: a default Formula
  EXPECT_TRUE(e.value->head.text.empty());
  ast::Term t;
  t.head = ast::Name("v");
  e.value = t;
  ast::Effect copy = e;
  t.head = ast::Name("w");
  copy.value = t;
  EXPECT_EQ(e.value->head.text, "v");
  EXPECT_EQ(copy.value->head.text, "w");
  const ast::Term& read = e.value;
  EXPECT_EQ(read.head.text, "v");
}

TEST(ParserTree, GeneratedFileParsesWithoutDiagnostics) {
  std::string text = bench::generate_task_file(200 << 10);
  SourceManager sm;
  DiagnosticSink sink;
  ast::Module m = parse_text(text, sink, sm);
  EXPECT_TRUE(sink.diagnostics().empty());
  std::size_t operators = 0;
  for (const auto& d : m.decls) {
    operators += std::holds_alternative<ast::OperatorDecl>(d.node);
    ASSERT_LT(d.range.begin, d.range.end);
    ASSERT_LE(d.range.end, text.size());
  }
  // One operator, and seven declarations, per generated unit; plus domain and two imports.
  EXPECT_GT(operators, 100u);
  EXPECT_EQ(m.decls.size(), operators * 7 + 3);
  EXPECT_EQ(m.decls[1].doc, "");
  const auto& pred = m.decls[4];
  EXPECT_EQ(pred.doc, "Unit 0 is finished for this part.");
}

std::string repeat(std::string_view piece, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += piece;
  return out;
}

// Each kind of nesting the grammar allows: parentheses, `not`, quantifiers, nested terms, `when`
// effects and blocks. `depth` levels of it inside one declaration.
std::vector<std::string> nested_declarations(int depth) {
  return {
      "operator o(a: Arm) by a {\n  pre " + repeat("(", depth) + "p(a)" + repeat(")", depth) +
          ";\n}\n",
      "operator o(a: Arm) by a {\n  pre " + repeat("not ", depth) + "p(a);\n}\n",
      "operator o(a: Arm) by a {\n  pre " + repeat("forall (x: Part) ", depth) + "p(a);\n}\n",
      "operator o(a: Arm) by a {\n  pre p(" + repeat("f(", depth) + "a" + repeat(")", depth) +
          ");\n}\n",
      "operator o(a: Arm) by a {\n  effect {\n" + repeat("when p(a) {\n", depth) + "q(a);\n" +
          repeat("}\n", depth) + "  }\n}\n",
      "method m for t() {\n  do {\n" + repeat("parallel {\n", depth) + "u();\n" +
          repeat("}\n", depth) + "  }\n}\n",
  };
}

TEST(ParserTree, NestingWithinTheLimitParses) {
  for (const std::string& decl : nested_declarations(100)) {
    SourceManager sm;
    DiagnosticSink sink;
    ast::Module m = parse_text(decl, sink, sm);
    EXPECT_TRUE(sink.diagnostics().empty()) << decl.substr(0, 60);
    EXPECT_EQ(m.decls.size(), 1u);
  }
}

TEST(ParserTree, NestingPastTheLimitIsAnErrorNotACrash) {
  // A hundred thousand levels would exhaust the stack of a recursive-descent parser; the limit
  // stops it with a syntax error, and the declaration after the deep one still parses.
  for (const std::string& decl : nested_declarations(100000)) {
    SourceManager sm;
    DiagnosticSink sink;
    ast::Module m = parse_text(decl + "predicate after(p: Part);\n", sink, sm);
    ASSERT_EQ(sink.diagnostics().size(), 1u) << decl.substr(0, 60);
    const Diagnostic& d = sink.diagnostics()[0];
    EXPECT_EQ(d.code, "E0001");
    EXPECT_NE(d.message.find("nest deeper than 256 levels"), std::string::npos) << d.message;
    ASSERT_EQ(d.notes.size(), 1u);
    EXPECT_NE(d.notes[0].message.find("split"), std::string::npos);
    EXPECT_GT(d.range.begin, 20u);  // inside the deep declaration, not at its start
    ASSERT_EQ(m.decls.size(), 1u);
    EXPECT_TRUE(std::holds_alternative<ast::PredicateDecl>(m.decls[0].node));
  }
}

}  // namespace
}  // namespace coplan

// The AST's arena: lists and boxes made while a module is parsed come from the module's arena,
// others from the heap, and the two kinds mix freely (copies, moves, assignment) without either
// outliving its memory.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "compiler/ast/ast.hpp"
#include "compiler/parser/parser.hpp"

namespace coplan {
namespace {

ast::Name name(const std::string& text) {
  return {text, {}};
}

TEST(AstArena, ListsMadeInScopeComeFromTheArena) {
  ast::Arena arena;
  EXPECT_EQ(ast::current_arena(), nullptr);
  {
    ast::ArenaScope scope(&arena);
    EXPECT_EQ(ast::current_arena(), &arena);
    ast::List<ast::Name> names;
    for (int i = 0; i < 100; ++i) names.push_back(name("n" + std::to_string(i)));
    EXPECT_GT(arena.bytes_reserved(), 100 * sizeof(ast::Name));
  }
  EXPECT_EQ(ast::current_arena(), nullptr);
  const std::size_t before = arena.bytes_reserved();
  ast::List<ast::Name> outside(50, name("x"));  // the heap: the arena does not grow
  EXPECT_EQ(arena.bytes_reserved(), before);
}

TEST(AstArena, ScopesNest) {
  ast::Arena outer, inner;
  ast::ArenaScope a(&outer);
  {
    ast::ArenaScope b(&inner);
    EXPECT_EQ(ast::current_arena(), &inner);
  }
  EXPECT_EQ(ast::current_arena(), &outer);
}

TEST(AstArena, LargeRequestsGetTheirOwnBlock) {
  ast::Arena arena;
  ast::ArenaScope scope(&arena);
  ast::List<double> small{1, 2, 3};
  const std::size_t first = arena.bytes_reserved();
  ast::List<double> big(100000, 1.5);
  EXPECT_GE(arena.bytes_reserved(), first + 100000 * sizeof(double));
  small.push_back(4);  // still fits in the first block
  EXPECT_EQ(small.back(), 4);
  EXPECT_EQ(big[99999], 1.5);
}

TEST(AstArena, LargeBlocksAreReusedByTheNextArena) {
  const std::size_t big = 3 * 1024 * 1024 / sizeof(double);
  ast::Arena::release_pooled();  // blocks kept by earlier tests would be taken instead
  const std::size_t pooled = ast::Arena::bytes_pooled();
  {
    ast::Arena arena;
    ast::ArenaScope scope(&arena);
    ast::List<double> values(big, 2.0);
  }
#if defined(__linux__)
  EXPECT_GE(ast::Arena::bytes_pooled(), pooled + big * sizeof(double));
#endif
  ast::Arena again;
  ast::ArenaScope scope(&again);
  ast::List<double> values(big, 3.0);  // takes the kept block, whatever it held before
  EXPECT_EQ(values[big - 1], 3.0);
  EXPECT_LE(ast::Arena::bytes_pooled(), pooled + big * sizeof(double));
}

// Assigning a parsed module to another must drop the old declarations before the arena that
// holds them (the sanitizer builds catch the use after free member-wise assignment makes).
TEST(AstArena, AssigningAModuleDropsItsDeclarationsBeforeItsArena) {
  SourceManager sm;
  DiagnosticSink sink;
  std::string first =
      "type A;\npredicate p(a: A);\n/// A documented predicate, long enough to "
      "be on the heap.\npredicate q(a: A);\n";
  ast::Module m = parse_module(sm, sm.add("a.task", first), sink);
  ASSERT_EQ(m.decls.size(), 3u);
  std::weak_ptr<ast::Arena> old = m.arena;
  m = parse_module(sm, sm.add("b.task", "type B;\n"), sink);
  EXPECT_TRUE(old.expired());
  ASSERT_EQ(m.decls.size(), 1u);
  EXPECT_EQ(ast::declared_name(m.decls[0])->text, "B");
  ast::Module copy;
  copy = m;
  EXPECT_EQ(copy.decls.size(), 1u);
  m = ast::Module(7);
  EXPECT_TRUE(m.decls.empty());
  EXPECT_EQ(copy.decls[0].range.file, 1u);
}

TEST(AstArena, ReleasingThePoolEmptiesIt) {
  {
    ast::Arena arena;
    ast::ArenaScope scope(&arena);
    ast::List<double> values(5 * 1024 * 1024 / sizeof(double), 1.0);  // a mapped block
    EXPECT_EQ(values.back(), 1.0);
  }
#if defined(__linux__)
  EXPECT_GT(ast::Arena::bytes_pooled(), 0u);
#endif
  ast::Arena::release_pooled();
  EXPECT_EQ(ast::Arena::bytes_pooled(), 0u);
  ast::Arena arena;  // and arenas still work after it
  ast::ArenaScope scope(&arena);
  ast::List<double> values(3 * 1024 * 1024 / sizeof(double), 2.0);
  EXPECT_EQ(values[12345], 2.0);
}

TEST(AstArena, CopiesOutliveTheModuleTheyWereMadeFrom) {
  SourceManager sm;
  DiagnosticSink sink;
  uint32_t file = sm.add("t.task",
                         "operator o(a: Arm, p: Part) by a {\n  pre loose(p) and not held(p);\n"
                         "  effect { held(p); }\n  duration 2;\n}\n");
  ast::Module copy;
  {
    ast::Module parsed = parse_module(sm, file, sink);
    ASSERT_TRUE(sink.diagnostics().empty());
    ASSERT_TRUE(parsed.arena);
    EXPECT_GT(parsed.arena->bytes_reserved(), 0u);
    copy = parsed;
    copy.arena.reset();                     // the copy must not need the parsed module's arena
    ast::Module moved = std::move(parsed);  // the arena moves with the declarations
    ASSERT_EQ(moved.decls.size(), 1u);
  }
  // Both the parsed module and its arena are gone (the sanitizer build checks that nothing
  // reads freed memory); the copy's lists are its own.
  ASSERT_EQ(copy.decls.size(), 1u);
  const auto& op = std::get<ast::OperatorDecl>(copy.decls[0].node);
  ASSERT_EQ(op.params.size(), 2u);
  EXPECT_EQ(op.params[1].type.text, "Part");
  ASSERT_EQ(op.preconditions.size(), 1u);
  EXPECT_EQ(op.preconditions[0].children.size(), 2u);
  EXPECT_EQ(op.preconditions[0].children[1].children[0].atom.head.text, "held");
  ASSERT_TRUE(op.duration);
  EXPECT_EQ(op.duration->value, 2);
}

TEST(AstArena, HeapOptionalReadsLikeAnOptional) {
  ast::HeapOptional<ast::Name> o;
  EXPECT_FALSE(o);
  EXPECT_EQ(o.value_or(name("none")).text, "none");
  EXPECT_THROW((void)o.value(), std::bad_optional_access);
  o = name("left_arm");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->text, "left_arm");
  ast::HeapOptional<ast::Name> copy = o;
  *o = name("right_arm");
  EXPECT_EQ(copy->text, "left_arm");  // a deep copy
  o = std::nullopt;
  EXPECT_FALSE(o);
  EXPECT_EQ(copy.emplace(name("human")).text, "human");
}

TEST(AstArena, BoxReadsAsADefaultWhenEmpty) {
  ast::Box<ast::Term> empty;
  EXPECT_TRUE(empty->head.text.empty());
  ast::Box<ast::Term> b = ast::Term{name("position"), {}, true, {}};
  ast::Box<ast::Term> copy = b;
  EXPECT_EQ(copy->head.text, "position");
  EXPECT_TRUE(copy->is_call);
}

}  // namespace
}  // namespace coplan

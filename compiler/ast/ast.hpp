// The typed AST of a Coplan module. Every node carries the source range it was parsed from.
// Small closed sets of alternatives are std::variant; recursive nodes hold their children in
// vectors. The AST is what the parser produces and what sema, the formatter and the LSP read.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "compiler/diagnostics/source.hpp"

namespace coplan::ast {

// A member that only some kinds of a node use, kept on the heap so that it does not make every
// node large. It reads as the `const T&` it holds; an empty box reads as a default `T`.
template <typename T>
class Box {
 public:
  Box() = default;
  Box(T value) : p_(std::make_unique<T>(std::move(value))) {}
  Box(const Box& o) : p_(o.p_ ? std::make_unique<T>(*o.p_) : nullptr) {}
  Box(Box&&) noexcept = default;
  Box& operator=(const Box& o) {
    if (this != &o) p_ = o.p_ ? std::make_unique<T>(*o.p_) : nullptr;
    return *this;
  }
  Box& operator=(Box&&) noexcept = default;
  Box& operator=(T value) {
    p_ = std::make_unique<T>(std::move(value));
    return *this;
  }
  ~Box() = default;

  const T& get() const { return p_ ? *p_ : empty(); }
  operator const T&() const { return get(); }
  const T* operator->() const { return &get(); }
  const T& operator*() const { return get(); }

 private:
  static const T& empty() {
    static const T value{};
    return value;
  }
  std::unique_ptr<T> p_;
};

struct Name {
  std::string text;
  SourceRange range;
};

// A variable, a constant, or a state-variable application such as position(p).
struct Term {
  Name head;
  std::vector<Term> args;
  bool is_call = false;  // written with parentheses
  SourceRange range;
};

// A predicate applied to arguments, as in holding(a, p). Also the left side of assignments.
struct Atom {
  Name head;
  std::vector<Term> args;
  bool is_call = false;
  SourceRange range;
};

struct Param {
  Name name;
  Name type;
  SourceRange range;
};

struct Formula {
  enum class Kind { True, False, Atom, Equal, NotEqual, Not, And, Or, Forall, Exists };
  Kind kind = Kind::True;
  SourceRange range;
  Atom atom;                      // Atom
  Box<Term> lhs, rhs;             // Equal, NotEqual
  std::vector<Formula> children;  // Not (1), And, Or (2+), Forall/Exists (1)
  std::vector<Param> vars;        // Forall, Exists
};

struct Effect {
  enum class Kind { Add, Delete, Assign, When, Forall };
  Kind kind = Kind::Add;
  SourceRange range;
  Atom atom;                 // Add, Delete, Assign (the state variable)
  Box<Term> value;           // Assign
  Box<Formula> condition;    // When
  std::vector<Param> vars;   // Forall
  std::vector<Effect> body;  // When, Forall
};

// Network.Node given Node = term, ...
struct Binding {
  Name node;
  Term value;
  SourceRange range;
};

struct BnQuery {
  Name network;
  Name node;
  std::vector<Binding> evidence;
  SourceRange range;
};

struct ImportDecl {
  std::string path;
  SourceRange path_range;
};

struct DomainDecl {
  Name name;
};

// `type T;`, `type T : Parent;`, `type T = { a, b };` and `kind K : Parent;` (agent kinds).
struct TypeDecl {
  Name name;
  std::optional<Name> parent;
  std::vector<Name> values;
  bool is_enum = false;
  bool is_kind = false;
};

struct ObjectDecl {
  std::vector<Name> names;
  Name type;
};

struct AgentDecl {
  Name name;
  Name kind;
  std::vector<Name> capabilities;
  bool has_capabilities = false;
};

// `predicate p(...)` or, with a value type, `state f(...) : T`.
struct PredicateDecl {
  Name name;
  std::vector<Param> params;
  std::optional<Name> value_type;
};

struct Clause {
  SourceRange range;
};

struct VariantClause {
  BnQuery query;
  std::vector<Name> among;
  SourceRange range;
};

struct NumberClause {
  double value = 0;
  std::string text;
  SourceRange range;
};

struct OperatorDecl {
  Name name;
  std::vector<Param> params;
  std::vector<Name> performers;
  std::vector<Formula> preconditions;  // one per `pre` clause; all must hold
  std::vector<Effect> effects;
  std::vector<SourceRange> effect_clauses;
  std::optional<NumberClause> duration;
  std::optional<NumberClause> attempts;
  std::optional<VariantClause> variant;
  // Clause order as written, for the formatter: 'p' pre, 'e' effect, 'd', 'a', 'v'.
  std::string clause_order;
};

struct TaskDecl {
  Name name;
  std::vector<Param> params;
  std::optional<BnQuery> choose;
  std::optional<NumberClause> threshold;
};

struct Step {
  enum class Kind { Call, Sequence, Parallel };
  Kind kind = Kind::Call;
  Name task;               // Call
  std::vector<Term> args;  // Call
  std::vector<Step> children;
  SourceRange range;
};

struct MethodDecl {
  Name name;
  Name task;
  std::vector<Name> args;
  std::optional<Name> case_value;
  std::vector<Param> vars;
  std::vector<Formula> preconditions;
  std::optional<Step> body;  // a Sequence
  std::string clause_order;  // 'v' vars, 'p' pre, 'd' do
};

struct CptRow {
  std::vector<Name> key;  // parent values, in the node's parent order
  std::vector<double> values;
  std::vector<std::string> value_texts;
  std::vector<SourceRange> value_ranges;
  SourceRange range;
};

struct CptDecl {
  std::optional<Name> network;  // qualified form outside a bn block
  Name node;
  bool counts = false;
  std::vector<CptRow> rows;
  SourceRange range;
};

struct BnNode {
  Name name;
  std::optional<Name> type;  // values are the objects of a type
  std::vector<Name> values;  // or listed
  std::vector<Name> parents;
  SourceRange range;
  std::string doc;
};

struct BnDecl {
  Name name;
  std::vector<BnNode> nodes;
  std::vector<CptDecl> cpts;
  std::string item_order;  // 'n' node, 'c' cpt
};

struct Fact {
  Atom atom;
  std::optional<Term> value;
  SourceRange range;
};

struct InitBlock {
  std::vector<Fact> facts;
};

struct TasksBlock {
  Step body;
};

struct ProblemDecl {
  Name name;
  Name domain;
  std::vector<ObjectDecl> objects;
  std::vector<AgentDecl> agents;
  std::vector<Fact> init;
  std::optional<Step> tasks;
  std::string item_order;  // 'o' object, 'a' agent, 'i' init, 't' tasks
  std::vector<SourceRange> item_ranges;
};

using DeclNode =
    std::variant<ImportDecl, DomainDecl, TypeDecl, ObjectDecl, AgentDecl, PredicateDecl,
                 OperatorDecl, TaskDecl, MethodDecl, BnDecl, CptDecl, InitBlock, ProblemDecl>;

struct Decl {
  DeclNode node;
  SourceRange range;
  std::string doc;  // text of the `///` comments right before the declaration
};

struct Module {
  uint32_t file = 0;
  std::vector<Decl> decls;
  // Names of declarations dropped because of syntax errors: uses of them are not reported
  // again as unknown names.
  std::vector<std::string> poisoned_names;
};

// The declared name of a declaration, when it has one.
const Name* declared_name(const Decl& decl);

}  // namespace coplan::ast

// The typed AST of a Coplan module. Every node carries the source range it was parsed from.
// Small closed sets of alternatives are std::variant; recursive nodes hold their children in
// lists whose memory comes from the module's arena (ast/arena.hpp). The AST is what the parser
// produces and what sema, the formatter and the LSP read.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "compiler/ast/arena.hpp"
#include "compiler/diagnostics/source.hpp"

namespace coplan::ast {

// A member that only some kinds of a node use, kept on the heap so that it does not make every
// node large. It reads as the `const T&` it holds; an empty box reads as a default `T`.
template <typename T>
class Box {
 public:
  Box() = default;
  Box(T value) : p_(Owned<T>::make(std::move(value))) {}
  Box& operator=(T value) {
    p_ = Owned<T>::make(std::move(value));
    return *this;
  }

  const T& get() const { return p_.get() ? *p_.get() : empty(); }
  operator const T&() const { return get(); }
  const T* operator->() const { return &get(); }
  const T& operator*() const { return get(); }

 private:
  static const T& empty() {
    static const T value{};
    return value;
  }
  Owned<T> p_;
};

// An optional member kept on the heap: it reads and assigns like std::optional<T> but costs one
// pointer when absent, so that clauses most declarations leave out do not make every node large.
template <typename T>
class HeapOptional {
 public:
  HeapOptional() = default;
  HeapOptional(std::nullopt_t) {}
  HeapOptional(T value) : p_(Owned<T>::make(std::move(value))) {}
  HeapOptional& operator=(std::nullopt_t) {
    p_.reset();
    return *this;
  }
  HeapOptional& operator=(T value) {
    p_ = Owned<T>::make(std::move(value));
    return *this;
  }

  template <typename... Args>
  T& emplace(Args&&... args) {
    p_ = Owned<T>::make(std::forward<Args>(args)...);
    return *p_.get();
  }
  void reset() { p_.reset(); }
  bool has_value() const { return p_.get() != nullptr; }
  explicit operator bool() const { return has_value(); }
  const T& operator*() const { return *p_.get(); }
  T& operator*() { return *p_.get(); }
  const T* operator->() const { return p_.get(); }
  T* operator->() { return p_.get(); }
  const T& value() const {
    if (!has_value()) throw std::bad_optional_access();
    return *p_.get();
  }
  T value_or(T fallback) const { return has_value() ? *p_.get() : std::move(fallback); }

 private:
  Owned<T> p_;
};

// The text of a name: a view of the source file it was parsed from (kept by the program's
// SourceManager for as long as the program), or of a process-wide copy for names made in code.
// It reads as a std::string_view and converts to std::string, and `+` joins it with strings, so
// that messages are written as they are with strings.
class NameText : public std::string_view {
 public:
  NameText() = default;
  std::string str() const { return std::string(*this); }
  operator std::string() const { return str(); }

 private:
  friend struct Name;
  explicit NameText(std::string_view text) : std::string_view(text) {}
};

std::string operator+(const std::string& a, NameText b);
std::string operator+(std::string&& a, NameText b);
std::string operator+(const char* a, NameText b);
std::string operator+(char a, NameText b);
std::string operator+(NameText a, const std::string& b);
std::string operator+(NameText a, const char* b);
std::string operator+(NameText a, char b);
std::string operator+(NameText a, NameText b);

// A name as written: its text and where it is. Names are small and trivially copied: the text is
// never owned by the name.
struct Name {
  NameText text;
  SourceRange range;

  Name() = default;
  // A name made in code: its text is copied into a store that lives as long as the process.
  Name(std::string_view text, SourceRange range = {});
  // A name parsed from a source file: `text` lies in the file's text, which outlives the AST.
  static Name in_source(std::string_view text, SourceRange range) {
    Name n;
    n.text = NameText(text);
    n.range = range;
    return n;
  }
};

// A variable, a constant, or a state-variable application such as position(p).
struct Term {
  Name head;
  List<Term> args;
  bool is_call = false;  // written with parentheses
  SourceRange range;
};

// A predicate applied to arguments, as in holding(a, p). Also the left side of assignments.
struct Atom {
  Name head;
  List<Term> args;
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
  Atom atom;               // Atom
  Box<Term> lhs, rhs;      // Equal, NotEqual
  List<Formula> children;  // Not (1), And, Or (2+), Forall/Exists (1)
  List<Param> vars;        // Forall, Exists
};

struct Effect {
  enum class Kind { Add, Delete, Assign, When, Forall };
  Kind kind = Kind::Add;
  SourceRange range;
  Atom atom;               // Add, Delete, Assign (the state variable)
  Box<Term> value;         // Assign
  Box<Formula> condition;  // When
  List<Param> vars;        // Forall
  List<Effect> body;       // When, Forall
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
  List<Binding> evidence;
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
  List<Name> values;
  bool is_enum = false;
  bool is_kind = false;
};

struct ObjectDecl {
  List<Name> names;
  Name type;
};

struct AgentDecl {
  Name name;
  Name kind;
  List<Name> capabilities;
  bool has_capabilities = false;
};

// `predicate p(...)` or, with a value type, `state f(...) : T`.
struct PredicateDecl {
  Name name;
  List<Param> params;
  std::optional<Name> value_type;
};

struct Clause {
  SourceRange range;
};

struct NumberClause {
  double value = 0;
  std::string text;
  SourceRange range;    // the clause
  SourceRange literal;  // the number alone
};

struct VariantClause {
  BnQuery query;
  List<Name> among;
  HeapOptional<NumberClause> threshold;  // below it the planner records an ask point
  SourceRange range;
};

struct OperatorDecl {
  Name name;
  List<Param> params;
  List<Name> performers;
  List<Formula> preconditions;  // one per `pre` clause; all must hold
  List<Effect> effects;
  List<SourceRange> effect_clauses;
  HeapOptional<NumberClause> duration;
  HeapOptional<NumberClause> attempts;
  HeapOptional<VariantClause> variant;
  // Clause order as written, for the formatter: 'p' pre, 'e' effect, 'd', 'a', 'v'.
  std::string clause_order;
};

struct TaskDecl {
  Name name;
  List<Param> params;
  HeapOptional<BnQuery> choose;
  HeapOptional<NumberClause> threshold;
};

struct Step {
  enum class Kind { Call, Sequence, Parallel };
  Kind kind = Kind::Call;
  Name task;        // Call
  List<Term> args;  // Call
  List<Step> children;
  SourceRange range;
};

struct MethodDecl {
  Name name;
  Name task;
  List<Name> args;
  HeapOptional<Name> case_value;
  List<Param> vars;
  List<Formula> preconditions;
  HeapOptional<Step> body;   // a Sequence
  std::string clause_order;  // 'v' vars, 'p' pre, 'd' do
};

struct CptRow {
  List<Name> key;  // parent values, in the node's parent order
  List<double> values;
  List<SourceRange> value_ranges;  // each value as written (the formatter keeps that text)
  SourceRange range;
};

struct CptDecl {
  std::optional<Name> network;  // qualified form outside a bn block
  Name node;
  bool counts = false;
  List<CptRow> rows;
  SourceRange range;
};

struct BnNode {
  Name name;
  HeapOptional<Name> type;  // values are the objects of a type
  List<Name> values;        // or listed
  List<Name> parents;
  SourceRange range;
  std::string doc;
};

struct BnDecl {
  Name name;
  List<BnNode> nodes;
  List<CptDecl> cpts;
  std::string item_order;  // 'n' node, 'c' cpt
};

struct Fact {
  Atom atom;
  HeapOptional<Term> value;
  bool negated = false;  // `not p(x);`: undoes a fact of the domain's init (problems only)
  SourceRange range;
};

struct InitBlock {
  List<Fact> facts;
};

struct TasksBlock {
  Step body;
};

struct ProblemDecl {
  Name name;
  Name domain;
  List<ObjectDecl> objects;
  List<AgentDecl> agents;
  List<Fact> init;
  HeapOptional<Step> tasks;
  std::string item_order;  // 'o' object, 'a' agent, 'i' init, 't' tasks
  List<SourceRange> item_ranges;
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
  std::shared_ptr<Arena> arena;  // the nodes' memory: first, so that it is released last
  uint32_t file = 0;
  List<Decl> decls;
  // Names of declarations dropped because of syntax errors: uses of them are not reported
  // again as unknown names.
  std::vector<std::string> poisoned_names;
  // Names written in declarations dropped because of syntax errors: lints do not call them
  // unused, since the dropped text may be their use.
  std::vector<std::string> rejected_words;
  // Tasks named by `method NAME for TASK` of methods dropped because of syntax errors: W0201
  // does not say they have no method.
  std::vector<std::string> rejected_method_tasks;

  Module() = default;
  explicit Module(uint32_t f) : file(f) {}
  Module(const Module&) = default;
  Module(Module&&) noexcept = default;
  // Assignment drops the old declarations before the arena that holds them (member-wise
  // assignment would release the arena first).
  Module& operator=(Module&& o) noexcept {
    decls = std::move(o.decls);
    poisoned_names = std::move(o.poisoned_names);
    rejected_words = std::move(o.rejected_words);
    rejected_method_tasks = std::move(o.rejected_method_tasks);
    file = o.file;
    arena = std::move(o.arena);
    return *this;
  }
  Module& operator=(const Module& o) {
    if (this != &o) *this = Module(o);
    return *this;
  }
  ~Module() = default;
};

// The declared name of a declaration, when it has one.
const Name* declared_name(const Decl& decl);

}  // namespace coplan::ast

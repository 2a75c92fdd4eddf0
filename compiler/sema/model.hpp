// The resolved program: every declaration of every loaded module in flat tables, with names
// resolved to indices. Its names are views of the program's source texts, like the AST's: a
// model lives no longer than the program it was analysed from. Semantic analysis builds it and
// reports into the diagnostics sink; the planner, the BN lowering and the language server read it.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "compiler/ast/ast.hpp"
#include "compiler/diagnostics/diagnostic.hpp"
#include "compiler/driver/loader.hpp"
#include "compiler/sema/name_table.hpp"

namespace coplan::sema {

inline constexpr int kNone = -1;

struct Type {
  ast::NameText name;
  int parent = kNone;
  bool is_kind = false;  // objects of a kind are agents
  bool is_enum = false;
  uint32_t module = 0;
  SourceRange range;
  std::vector<int> objects;  // objects declared directly of this type, in order
  bool used = false;
};

struct Object {
  ast::NameText name;
  int type = kNone;
  uint32_t module = 0;
  SourceRange range;
  const ast::AgentDecl* agent = nullptr;  // set for agents
  int problem = kNone;                    // declared inside this problem only
};

struct Predicate {
  ast::NameText name;
  std::vector<int> params;
  int value_type = kNone;  // set for state variables
  uint32_t module = 0;
  SourceRange range;
  const ast::PredicateDecl* decl = nullptr;
  bool used = false;
  bool added = false;  // some effect or initial fact makes it true / assigns it
};

struct Operator {
  const ast::OperatorDecl* decl = nullptr;
  std::vector<int> param_types;
  std::vector<int> performers;  // parameter indices
  uint32_t module = 0;
  bool reached = false;
};

struct Task {
  const ast::TaskDecl* decl = nullptr;
  std::vector<int> param_types;
  std::vector<int> methods;
  uint32_t module = 0;
  int choose_network = kNone;
  int choose_node = kNone;
  bool dropped_method = false;  // a method for it was dropped at a syntax error
};

struct Method {
  const ast::MethodDecl* decl = nullptr;
  int task = kNone;
  uint32_t module = 0;
  SourceRange range;  // the whole declaration
};

struct BnNode {
  ast::NameText name;
  const ast::BnNode* decl = nullptr;
  int type = kNone;  // values are the objects of this type (or kNone: listed values)
  std::vector<ast::NameText> values;
  std::vector<int> parents;
  const ast::CptDecl* cpt = nullptr;
  bool queried = false;
};

struct Network {
  ast::NameText name;
  const ast::BnDecl* decl = nullptr;
  uint32_t module = 0;
  std::vector<BnNode> nodes;
  std::vector<const ast::Name*> unknown_tables;  // tables naming no node of it, reported late

  // The index of the node with this name, or kNone. Networks are small (tens of nodes), so a
  // scan beats a hash table per network.
  int find_node(std::string_view name) const;
};

struct Domain {
  ast::NameText name;
  uint32_t module = 0;
  SourceRange range;
};

struct Problem {
  const ast::ProblemDecl* decl = nullptr;
  uint32_t module = 0;
  int domain = kNone;
  // Problem-local objects and agents, by name: the names are views of the problem's text.
  NameTable<int, std::string_view> objects;
};

struct InitFact {
  const ast::Fact* fact = nullptr;
  uint32_t module = 0;
};

enum class SymbolKind { Type, Object, Predicate, Operator, Task, Network, Domain, Problem };
std::string_view to_string(SymbolKind k);

struct Symbol {
  SymbolKind kind;
  int index = kNone;
  uint32_t module = 0;
  SourceRange range;
};

struct Model {
  std::vector<Type> types;
  std::vector<Object> objects;
  std::vector<Predicate> predicates;
  std::vector<Operator> operators;
  std::vector<Task> tasks;
  std::vector<Method> methods;
  std::vector<Network> networks;
  std::vector<Domain> domains;
  std::vector<Problem> problems;
  std::vector<InitFact> domain_init;
  NameTable<Symbol> symbols;
  NameTable<int> method_names;

  bool is_subtype(int sub, int super) const;
  bool compatible(int a, int b) const;
  // Objects of a type and of all its subtypes, in declaration order (problem-local excluded).
  std::vector<int> objects_of(int type) const;
  const Symbol* find(std::string_view name) const;
};

struct AnalyzeOptions {
  bool lints = true;
  // The checks of operators, methods and networks run on this many threads at most (0: one per
  // core), each over at least `min_items_per_thread` of them. The result does not depend on it.
  int threads = 0;
  std::size_t min_items_per_thread = 512;
};

Model analyze(const Program& program, DiagnosticSink& sink, AnalyzeOptions options = {});

}  // namespace coplan::sema

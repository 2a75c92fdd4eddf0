// The planning domain lowered from the resolved model: names replaced by indices, formulas and
// effects over variable slots, method bodies as step trees, Bayesian networks built and their
// queries compiled. One Domain is one problem (its objects, initial state and root tasks).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/diagnostics/source.hpp"
#include "runtime/bn/compiled_query.hpp"
#include "runtime/bn/network.hpp"

namespace coplan::ast {
struct Formula;
}

namespace coplan::planner {

// A variable (slot), a constant object, or a state variable applied to terms.
struct Term {
  enum class Kind { Var, Const, Apply };
  Kind kind = Kind::Const;
  int index = -1;  // slot, object or predicate
  std::vector<Term> args;
  SourceRange range;
};

struct Formula {
  enum class Kind { True, False, Atom, Equal, NotEqual, Not, And, Or, Forall, Exists };
  Kind kind = Kind::True;
  int pred = -1;  // Atom
  std::vector<Term> args;
  Term lhs, rhs;
  std::vector<Formula> children;
  std::vector<int> slots, types;  // quantified variables
  SourceRange range;
  const ast::Formula* source = nullptr;  // as written, for diagnostics (formula_text)
};

struct Effect {
  enum class Kind { Add, Delete, Assign, When, Forall };
  Kind kind = Kind::Add;
  int pred = -1;
  std::vector<Term> args;
  Term value;
  Formula condition;
  std::vector<int> slots, types;
  std::vector<Effect> body;
};

// `Net.Node given Node = term, ...` with its precompiled table.
struct Query {
  int network = -1;
  int node = -1;
  std::vector<int> evidence_nodes;
  std::vector<Term> evidence;          // Const with index -1 for listed values (see fixed)
  std::vector<int> fixed;              // value index for listed-value evidence, -1 otherwise
  std::vector<std::vector<int>> maps;  // per evidence: object -> value index (typed nodes)
  std::vector<int> among;              // allowed outcomes (value indices); empty: all
  double threshold = 0;
  int compiled = -1;  // index into Domain::queries
  SourceRange range;
};

struct Step {
  enum class Kind { Call, Sequence, Parallel };
  Kind kind = Kind::Sequence;
  bool is_operator = false;
  int callee = -1;
  std::vector<Term> args;
  std::vector<Step> children;
  SourceRange range;
};

struct Operator {
  std::string name;
  std::vector<std::string> param_names;
  std::vector<int> param_types;
  std::vector<int> performers;  // parameter indices
  std::vector<Formula> pre;     // conjuncts
  std::vector<Effect> effects;
  double duration = 1;
  int attempts = 3;
  std::optional<Query> variant;
  int slots = 0;
  SourceRange range;
};

struct Method {
  std::string name;
  int task = -1;
  std::vector<int> var_slots, var_types;
  std::vector<Formula> pre;  // conjuncts
  std::vector<int> level;    // per conjunct: last var (index into var_slots) it needs, -1 none
  int case_value = -1;       // outcome index of the task's choose node
  Step body;
  int slots = 0;
  SourceRange range;
};

struct Task {
  std::string name;
  std::vector<int> param_types;
  std::vector<int> methods;
  std::optional<Query> choose;
  SourceRange range;
};

struct Predicate {
  std::string name;
  int arity = 0;
  bool is_state = false;  // finite-domain state variable
};

struct Object {
  std::string name;
  int type = -1;
  bool is_agent = false;
  bool can_all = true;   // no `can` list
  std::vector<int> can;  // operator indices
};

struct Type {
  std::string name;
  bool is_kind = false;
  std::vector<int> objects;  // objects of the type and its subtypes, in declaration order
};

struct InitFact {
  int pred = -1;
  std::vector<int> args;
  int value = 1;  // 1 for predicates, the object for state variables
};

struct Domain {
  std::string domain_name, problem_name;
  std::vector<Type> types;
  std::vector<Object> objects;
  std::vector<Predicate> predicates;
  std::vector<Operator> operators;
  std::vector<Task> tasks;
  std::vector<Method> methods;
  std::vector<bn::Network> networks;
  std::vector<bn::CompiledQuery> queries;
  std::vector<int> query_networks;          // the network of each compiled query
  std::vector<SourceRange> network_ranges;  // where each network is declared
  std::vector<InitFact> init;
  Step root;  // the problem's tasks block
  SourceRange problem_range;
  const SourceManager* sources = nullptr;  // of the front end it was lowered from
};

// A precondition as written in the task file (or as printed from its syntax tree), for messages.
std::string formula_text(const Domain& d, const Formula& f);

}  // namespace coplan::planner

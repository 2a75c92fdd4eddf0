// The HDDL syntax tree: what compiler/hddl/parser.cpp reads from a domain and a problem file,
// with the source range of every name, term and construct. Names are in lower case (HDDL is
// case-insensitive); variables keep their '?'. The fragment read is documented in docs/hddl.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "compiler/diagnostics/source.hpp"

namespace coplan::hddl {

struct Name {
  std::string text;  // lower case
  SourceRange range;
};

// `?x - t`: one name and its type; several types for `(either t1 t2)`; none for `object`.
struct TypedName {
  Name name;
  std::vector<Name> types;
};

struct Term {
  Name name;
  bool variable = false;  // `?x`; else a constant or object
};

struct Atom {
  Name predicate;
  std::vector<Term> args;
  SourceRange range;
};

enum class FormulaKind { True, Atom, Equal, Not, And, Or, Imply, Forall, Exists };

struct Formula {
  FormulaKind kind = FormulaKind::True;
  Atom atom;                      // Atom; Equal: the two terms in atom.args
  std::vector<Formula> children;  // Not: one; Imply: two; And, Or: any number
  std::vector<TypedName> vars;    // Forall, Exists
  SourceRange range;
};

enum class EffectKind { And, Add, Delete, Forall, When };

struct Effect {
  EffectKind kind = EffectKind::And;
  Atom atom;                       // Add, Delete
  std::vector<Effect> children;    // And: any number; Forall, When: one
  std::vector<TypedName> vars;     // Forall
  std::vector<Formula> condition;  // When: one
  SourceRange range;
};

// One subtask of a method or of the initial task network: `(id (task args))` or `(task args)`.
struct Subtask {
  Name id;  // empty text when the subtask has no id
  Name task;
  std::vector<Term> args;
  SourceRange range;
};

struct Signature {
  Name name;
  std::vector<TypedName> params;
  SourceRange range;
};

struct Method {
  Name name;
  std::vector<TypedName> params;
  Name task;
  std::vector<Term> task_args;
  SourceRange task_range;
  std::optional<Formula> pre;
  std::vector<Subtask> subtasks;  // in their total order
  SourceRange range;
};

struct Action {
  Name name;
  std::vector<TypedName> params;
  std::optional<Formula> pre;
  std::optional<Effect> effect;
  SourceRange range;
};

struct TypeDecl {
  Name name;
  std::vector<Name> supertypes;  // none: `object`; several: `(either ...)`
};

struct Domain {
  Name name;
  std::vector<Name> requirements;
  std::vector<TypeDecl> types;
  std::vector<TypedName> constants;
  std::vector<Signature> predicates;
  std::vector<Signature> tasks;
  std::vector<Method> methods;
  std::vector<Action> actions;
  uint32_t file = 0;
};

struct Problem {
  Name name;
  Name domain;
  std::vector<Name> requirements;
  std::vector<TypedName> objects;
  bool has_htn = false;
  SourceRange htn_range;
  std::vector<TypedName> htn_params;
  std::vector<Subtask> htn;  // the initial task network, in its total order
  std::vector<Atom> init;
  std::optional<Formula> goal;
  uint32_t file = 0;
};

}  // namespace coplan::hddl

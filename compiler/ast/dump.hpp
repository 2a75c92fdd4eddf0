// A stable text form of the AST, for `coplan dump-ast` and the parse golden tests.
#pragma once

#include <ostream>

#include "compiler/ast/ast.hpp"

namespace coplan::ast {

void dump(const SourceManager& sm, const Module& module, std::ostream& out);
// How a formula prints: as the dump's prefix lists, `(and (not a) b)`, or as source text,
// `not a and b`, with the parentheses that give the same tree when parsed again.
enum class FormulaSyntax { Prefix, Source };
std::string to_string(const Formula& f, FormulaSyntax syntax = FormulaSyntax::Prefix);
std::string to_string(const Term& t);

}  // namespace coplan::ast

// A stable text form of the AST, for `coplan dump-ast` and the parse golden tests.
#pragma once

#include <ostream>

#include "compiler/ast/ast.hpp"

namespace coplan::ast {

void dump(const SourceManager& sm, const Module& module, std::ostream& out);
std::string to_string(const Formula& f);
std::string to_string(const Term& t);

}  // namespace coplan::ast

// The canonical formatter of `coplan fmt`: prints a module's AST in the one canonical layout
// and keeps every comment (own-line comments before the construct that follows them, trailing
// comments on their line). Formatting its own output changes nothing.
#pragma once

#include <string>

#include "compiler/ast/ast.hpp"

namespace coplan {

// Formats a module that parsed without errors; `source` is its text.
std::string format_module(const ast::Module& module, std::string_view source);

}  // namespace coplan

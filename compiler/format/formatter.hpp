// The canonical formatter of `coplan fmt`: prints a module's AST in the one canonical layout
// and keeps every comment, in source order, at the place fixed by the source token it follows
// (before a line, inside it after that token, or trailing it; docs/language.md, Formatting).
// The output parses to the same AST, and formatting it again changes nothing.
#pragma once

#include <string>

#include "compiler/ast/ast.hpp"

namespace coplan {

// Formats a module that parsed without errors; `source` is its text.
std::string format_module(const ast::Module& module, std::string_view source);

}  // namespace coplan

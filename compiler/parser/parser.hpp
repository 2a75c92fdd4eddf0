// The Coplan parser: runs the PEGTL grammar one top-level declaration at a time, converts the
// parse tree into the AST, and after a syntax error skips to the next declaration so one run
// reports every independent error.
#pragma once

#include <string>
#include <vector>

#include "compiler/ast/ast.hpp"
#include "compiler/diagnostics/diagnostic.hpp"

namespace coplan {

ast::Module parse_module(const SourceManager& sm, uint32_t file, DiagnosticSink& sink);

// A comment of the source, found by a lexical scan that knows strings.
struct Comment {
  uint32_t begin = 0;
  uint32_t end = 0;
  bool is_doc = false;    // starts with `///`
  bool is_block = false;  // /* ... */
};
std::vector<Comment> scan_comments(std::string_view text);

}  // namespace coplan

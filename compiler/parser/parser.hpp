// The Coplan parser: runs the PEGTL grammar one top-level declaration at a time, converts the
// parse tree into the AST, and after a syntax error skips to the next declaration so one run
// reports every independent error.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "compiler/ast/ast.hpp"
#include "compiler/diagnostics/diagnostic.hpp"

namespace coplan {

// How a file is parsed. The result does not depend on them.
struct ParseOptions {
  int threads = 0;                             // at most this many at once; 0: one per core
  std::size_t min_stretch_bytes = 256 * 1024;  // a file is cut in stretches of at least this
};

ast::Module parse_module(const SourceManager& sm, uint32_t file, DiagnosticSink& sink,
                         const ParseOptions& options = {});

// Where parse_module cuts `text` into stretches parsed on threads of their own: byte offsets of
// lines that start a declaration outside comments, the first 0. One entry: not cut.
std::vector<std::size_t> parse_stretch_starts(std::string_view text,
                                              const ParseOptions& options = {});

// A comment of the source, found by a lexical scan that knows strings.
struct Comment {
  uint32_t begin = 0;
  uint32_t end = 0;
  bool is_doc = false;    // starts with `///`
  bool is_block = false;  // /* ... */
};
std::vector<Comment> scan_comments(std::string_view text);

}  // namespace coplan

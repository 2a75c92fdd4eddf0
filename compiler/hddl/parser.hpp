// The HDDL reader: the PEGTL grammar (grammar/hddl/) tokenizes the text, the parentheses are
// paired into a tree, and the domain or problem structure is read from the tree into the syntax
// tree of compiler/hddl/ast.hpp. Every problem is a diagnostic at its place (E0901 malformed,
// E0902 outside the supported fragment); the reader never stops at the first one when the rest
// of the file can still be read section by section.
#pragma once

#include <optional>

#include "compiler/diagnostics/diagnostic.hpp"
#include "compiler/hddl/ast.hpp"

namespace coplan::hddl {

// Nesting deeper than this many parentheses is refused (E0901) at the parenthesis that passes it.
inline constexpr int kMaxNesting = 256;

// Reads file `file` of `sources` as a domain (a problem); nullopt when it has errors.
std::optional<Domain> parse_domain(const SourceManager& sources, uint32_t file,
                                   DiagnosticSink& sink);
std::optional<Problem> parse_problem(const SourceManager& sources, uint32_t file,
                                     DiagnosticSink& sink);

// The requirements this reader and the translation support, and whether `name` (":typing") is
// one of them.
bool supported_requirement(const std::string& name);

}  // namespace coplan::hddl

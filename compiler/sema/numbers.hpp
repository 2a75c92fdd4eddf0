// The upper bounds of the language's number literals (durations, attempts, thresholds, table
// entries): a literal above its bound, including one too large for a double at all (it reads as
// infinity), is E0005 at the literal, with the bound as a fix-it. Lower bounds and whole numbers
// stay with the clause's own code (E0502, E0404, E0407).
#pragma once

#include <string>
#include <string_view>

#include "compiler/diagnostics/diagnostic.hpp"

namespace coplan::sema {

// `max` as a literal of the language: "10000000", "1000000000", "1".
std::string number_literal_text(double max);

// Reports E0005 at `range` when `value` is more than `max` (NaN counts as more): "WHAT LITERAL is
// more than LIMIT", e.g. "duration 1e20 is more than the largest duration, 10000000 s (about 116
// days)"; the fix-it replaces the literal with `max`. Returns whether it reported.
bool check_upper_bound(DiagnosticSink& sink, double value, SourceRange range, double max,
                       std::string_view what, std::string_view literal, std::string_view limit);

}  // namespace coplan::sema

#include "compiler/sema/numbers.hpp"

#include <cstdio>

namespace coplan::sema {

std::string number_literal_text(double max) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", max);
  return buf;
}

bool check_upper_bound(DiagnosticSink& sink, double value, SourceRange range, double max,
                       std::string_view what, std::string_view literal, std::string_view limit) {
  if (value <= max) return false;
  std::string message(what);
  if (!literal.empty()) message += " " + std::string(literal);
  message += " is more than " + std::string(limit);
  sink.report("E0005", range, std::move(message)).fix(range, number_literal_text(max));
  return true;
}

}  // namespace coplan::sema

#include "compiler/diagnostics/diagnostic.hpp"

#include <algorithm>
#include <iterator>
#include <tuple>

namespace coplan {

std::string_view to_string(Severity s) {
  switch (s) {
    case Severity::Error:
      return "error";
    case Severity::Warning:
      return "warning";
    case Severity::Note:
      return "note";
  }
  return "error";
}

Diagnostic& Diagnostic::note(std::string text, SourceRange where) {
  notes.push_back({std::move(text), where, true});
  return *this;
}

Diagnostic& Diagnostic::note(std::string text) {
  notes.push_back({std::move(text), {}, false});
  return *this;
}

Diagnostic& Diagnostic::fix(SourceRange where, std::string replacement) {
  fixits.push_back({where, std::move(replacement)});
  return *this;
}

Diagnostic& DiagnosticSink::report(std::string_view code, SourceRange range, std::string message) {
  Diagnostic d;
  d.code = std::string(code);
  d.severity = (!code.empty() && code[0] == 'W') ? Severity::Warning : Severity::Error;
  d.range = range;
  d.message = std::move(message);
  diagnostics_.push_back(std::move(d));
  return diagnostics_.back();
}

std::size_t DiagnosticSink::error_count() const {
  return std::count_if(diagnostics_.begin(), diagnostics_.end(),
                       [](const Diagnostic& d) { return d.severity == Severity::Error; });
}

std::size_t DiagnosticSink::warning_count() const {
  return std::count_if(diagnostics_.begin(), diagnostics_.end(),
                       [](const Diagnostic& d) { return d.severity == Severity::Warning; });
}

void DiagnosticSink::sort() {
  std::stable_sort(diagnostics_.begin(), diagnostics_.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     return std::tie(a.range.file, a.range.begin, a.code) <
                            std::tie(b.range.file, b.range.begin, b.code);
                   });
}

void DiagnosticSink::absorb(DiagnosticSink& other) {
  diagnostics_.insert(diagnostics_.end(), std::make_move_iterator(other.diagnostics_.begin()),
                      std::make_move_iterator(other.diagnostics_.end()));
  other.diagnostics_.clear();
}

void DiagnosticSink::promote_warnings() {
  for (auto& d : diagnostics_) {
    if (d.severity == Severity::Warning) d.severity = Severity::Error;
  }
}

}  // namespace coplan

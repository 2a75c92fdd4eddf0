// The one diagnostic record of Coplan, and the sink every phase reports into. Every output
// (text with carets, JSON, SARIF, LSP) is rendered from these records.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "compiler/diagnostics/source.hpp"

namespace coplan {

enum class Severity { Error, Warning, Note };
std::string_view to_string(Severity s);

struct DiagnosticNote {
  std::string message;
  SourceRange range;
  bool has_range = false;
};

// A confident, mechanical repair: replace `range` with `replacement`.
struct FixIt {
  SourceRange range;
  std::string replacement;
};

struct Diagnostic {
  std::string code;  // stable code such as E0102, documented in docs/errors/
  Severity severity = Severity::Error;
  SourceRange range;
  std::string message;
  std::vector<DiagnosticNote> notes;
  std::vector<FixIt> fixits;

  Diagnostic& note(std::string text, SourceRange where);
  Diagnostic& note(std::string text);
  Diagnostic& fix(SourceRange where, std::string replacement);
};

class DiagnosticSink {
 public:
  // Reports a diagnostic; its severity follows from the code (E… errors, W… warnings).
  Diagnostic& report(std::string_view code, SourceRange range, std::string message);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  std::size_t error_count() const;
  std::size_t warning_count() const;
  bool has_errors() const { return error_count() > 0; }
  // Orders by file, position, then code, so output is stable whatever the phase order.
  void sort();
  void clear() { diagnostics_.clear(); }
  // Appends `other`'s diagnostics, in their order, and empties it.
  void absorb(DiagnosticSink& other);
  void promote_warnings();  // --werror

 private:
  std::vector<Diagnostic> diagnostics_;
};

}  // namespace coplan

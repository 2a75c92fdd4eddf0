// Renderers of diagnostics: human text with the source line and a caret underline, JSON
// (schema in docs/diagnostics.md) and SARIF 2.1.0.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <ostream>

#include "compiler/diagnostics/diagnostic.hpp"

namespace coplan {

struct TextStyle {
  bool color = false;
};

void render_text(const SourceManager& sm, const DiagnosticSink& sink, std::ostream& out,
                 TextStyle style = {});
void render_text(const SourceManager& sm, const Diagnostic& d, std::ostream& out,
                 TextStyle style = {});
// One JSON object per diagnostic, as documented in docs/diagnostics.md.
nlohmann::json diagnostic_to_json(const SourceManager& sm, const Diagnostic& d);
nlohmann::json diagnostics_to_json(const SourceManager& sm, const DiagnosticSink& sink);
nlohmann::json diagnostics_to_sarif(const SourceManager& sm, const DiagnosticSink& sink);

}  // namespace coplan

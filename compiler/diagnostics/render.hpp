// Renderers of diagnostics: human text with the source line and a caret underline, JSON
// (schema in docs/diagnostics.md) and SARIF 2.1.0.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <ostream>
#include <string>
#include <vector>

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
// How the tool was run, for SARIF's `invocations`.
struct SarifInvocation {
  std::vector<std::string> arguments;  // the command line, word by word, the program first
  int exit_code = 0;
  std::string start_time_utc;  // ISO 8601, "2026-12-17T18:47:24.123Z"
  std::string end_time_utc;
  std::string working_directory;  // absolute; empty: left out
};
nlohmann::json diagnostics_to_sarif(const SourceManager& sm, const DiagnosticSink& sink,
                                    const SarifInvocation* invocation = nullptr);
// The current time as SARIF writes it (UTC, milliseconds).
std::string sarif_time_now();
// A path as a URI reference: relative paths stay relative, absolute ones become file:// URIs;
// characters that URIs do not allow are percent-encoded.
std::string path_to_uri(const std::string& path);

}  // namespace coplan

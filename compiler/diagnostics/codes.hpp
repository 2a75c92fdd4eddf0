// The table of diagnostic codes. Each code has a one-line title here and a page under
// docs/errors/CODE.md, compiled into the binary for `coplan explain`.
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace coplan {

struct DiagnosticCode {
  std::string_view code;
  std::string_view title;
};

std::span<const DiagnosticCode> all_diagnostic_codes();
std::optional<DiagnosticCode> find_diagnostic_code(std::string_view code);
// Codes the planner reports (E06xx): they depend on the state a plan reaches, so `coplan check`
// never produces them; `coplan compile` and `coplan plan` do.
bool is_planning_code(std::string_view code);
// The long explanation (the docs/errors page), or empty when the code is unknown.
std::string_view diagnostic_explanation(std::string_view code);
// The URL of the code's documentation page.
std::string diagnostic_doc_url(std::string_view code);

}  // namespace coplan

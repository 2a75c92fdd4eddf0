#include "compiler/diagnostics/codes.hpp"

#include <array>
#include <filesystem>
#include <string>

#include "compiler/diagnostics/error_docs.inc"

namespace coplan {

namespace {

constexpr std::array kCodes{
    DiagnosticCode{"E0001", "syntax error"},
    DiagnosticCode{"E0002", "file cannot be read"},
    DiagnosticCode{"E0003", "file is not valid UTF-8 text"},
    DiagnosticCode{"E0004", "file is too large"},
    DiagnosticCode{"E0005", "number too large"},
    DiagnosticCode{"E0101", "imported module not found"},
    DiagnosticCode{"E0102", "unknown name"},
    DiagnosticCode{"E0103", "duplicate declaration"},
    DiagnosticCode{"E0104", "import cycle"},
    DiagnosticCode{"E0105", "name used as the wrong kind of thing"},
    DiagnosticCode{"E0201", "wrong number of arguments"},
    DiagnosticCode{"E0202", "type mismatch"},
    DiagnosticCode{"E0203", "state variable and predicate confused"},
    DiagnosticCode{"E0204", "invalid type declaration"},
    DiagnosticCode{"E0301", "invalid performer"},
    DiagnosticCode{"E0302", "agent lacks the capability"},
    DiagnosticCode{"E0401", "cycle in a Bayesian network"},
    DiagnosticCode{"E0402", "missing or duplicate CPT row"},
    DiagnosticCode{"E0403", "probabilities do not sum to 1"},
    DiagnosticCode{"E0404", "negative probability or count"},
    DiagnosticCode{"E0405", "wrong number of values in a CPT row"},
    DiagnosticCode{"E0406", "node without a table, or with two"},
    DiagnosticCode{"E0407", "invalid BN query"},
    DiagnosticCode{"E0408", "Bayesian network without nodes"},
    DiagnosticCode{"E0409", "problem object missing from a network's tables"},
    DiagnosticCode{"E0501", "invalid method"},
    DiagnosticCode{"E0502", "invalid operator clause"},
    DiagnosticCode{"E0503", "invalid problem"},
    DiagnosticCode{"E0504", "invalid initial fact"},
    DiagnosticCode{"E0601", "no decomposition for a task"},
    DiagnosticCode{"E0602", "operator precondition does not hold"},
    DiagnosticCode{"E0603", "search limit reached"},
    DiagnosticCode{"E0604", "ambiguous choice"},
    DiagnosticCode{"E0605", "BN query cannot be evaluated"},
    DiagnosticCode{"E0606", "no problem to plan"},
    DiagnosticCode{"E0607", "learned model does not fit the network"},
    DiagnosticCode{"E0608", "plan too long to run"},
    DiagnosticCode{"E0901", "malformed HDDL"},
    DiagnosticCode{"E0902", "HDDL construct not supported"},
    DiagnosticCode{"E0903", "unknown name in HDDL"},
    DiagnosticCode{"E0904", "wrong number of arguments in HDDL"},
    DiagnosticCode{"E0905", "duplicate declaration in HDDL"},
    DiagnosticCode{"E0906", "invalid HDDL type or object declaration"},
    DiagnosticCode{"E0907", "HDDL problem for another domain"},
    DiagnosticCode{"E0908", "malformed hierarchical plan"},
    DiagnosticCode{"E0909", "hierarchical plan does not verify"},
    DiagnosticCode{"W0101", "unused declaration"},
    DiagnosticCode{"W0102", "shadowed name"},
    DiagnosticCode{"W0201", "task with no method"},
    DiagnosticCode{"W0202", "method can never apply"},
    DiagnosticCode{"W0203", "operator never used"},
    DiagnosticCode{"W0204", "decomposition cycle that consumes nothing"},
    DiagnosticCode{"W0205", "negated initial fact that has no effect"},
    DiagnosticCode{"W0206", "method variable bound by no precondition"},
    DiagnosticCode{"W0301", "BN node never queried"},
    DiagnosticCode{"W0302", "unreachable BN outcome"},
};

}  // namespace

std::span<const DiagnosticCode> all_diagnostic_codes() {
  return kCodes;
}

std::optional<DiagnosticCode> find_diagnostic_code(std::string_view code) {
  for (const auto& c : kCodes) {
    if (c.code == code) return c;
  }
  return std::nullopt;
}

bool is_planning_code(std::string_view code) {
  return code.rfind("E06", 0) == 0;
}

std::string_view diagnostic_explanation(std::string_view code) {
  for (const auto& doc : kErrorDocs) {
    if (doc.code == code) return doc.text;
  }
  return {};
}

namespace {

// The error pages of this installation, found from the running executable: PREFIX/share/doc/
// coplan/errors when installed, the source tree's docs/errors above a build tree. No path of
// the machine that built coplan is compiled in.
std::string error_docs_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return "/usr/share/doc/coplan/errors";
  for (fs::path d = exe.parent_path();; d = d.parent_path()) {
    for (const fs::path& c : {d / "share" / "doc" / "coplan" / "errors", d / "docs" / "errors"}) {
      if (fs::is_regular_file(c / "E0001.md", ec)) return c.string();
    }
    if (d == d.parent_path() || d.empty()) break;
  }
  return (exe.parent_path().parent_path() / "share" / "doc" / "coplan" / "errors").string();
}

}  // namespace

std::string diagnostic_doc_url(std::string_view code) {
  static const std::string dir = error_docs_dir();
  return "file://" + dir + "/" + std::string(code) + ".md";
}

}  // namespace coplan

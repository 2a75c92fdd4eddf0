#include "compiler/diagnostics/render.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "compiler/diagnostics/codes.hpp"

namespace coplan {

namespace {

struct Span {
  SourceLocation begin;
  SourceLocation end;
};

Span resolve(const SourceManager& sm, const SourceRange& r) {
  uint32_t end = sm.significant_end(r);
  return {sm.location(r.file, r.begin), sm.location(r.file, end)};
}

const char* color_of(Severity s) {
  switch (s) {
    case Severity::Error:
      return "\033[1;31m";
    case Severity::Warning:
      return "\033[1;33m";
    case Severity::Note:
      return "\033[1;36m";
  }
  return "";
}

// Expands tabs so that the caret line lines up with the source line.
std::string expand_tabs(std::string_view line) {
  std::string out;
  for (char c : line) out += (c == '\t') ? std::string("    ") : std::string(1, c);
  return out;
}

std::size_t display_width(std::string_view line, uint32_t column) {
  std::size_t width = 0;
  uint32_t col = 1;
  for (std::size_t i = 0; i < line.size() && col < column; ++i) {
    auto c = static_cast<unsigned char>(line[i]);
    if ((c & 0xC0) == 0x80) continue;
    width += (c == '\t') ? 4 : 1;
    ++col;
  }
  return width;
}

// Source lines wider than this are shown as a window around the caret, so that a diagnostic on
// a generated or minified file's very long line stays readable.
constexpr std::size_t kWidestLine = 160;
constexpr std::size_t kBeforeCaret = 60;

// Columns [from, to) of a line whose tabs are expanded (one code point per column).
std::string columns(std::string_view shown, std::size_t from, std::size_t to) {
  std::size_t col = 0, begin = shown.size(), end = shown.size();
  for (std::size_t i = 0; i < shown.size(); ++i) {
    if ((static_cast<unsigned char>(shown[i]) & 0xC0) == 0x80) continue;
    if (col == from) begin = i;
    if (col == to) {
      end = i;
      break;
    }
    ++col;
  }
  return std::string(shown.substr(begin, end - begin));
}

void render_snippet(const SourceManager& sm, const SourceRange& r, std::ostream& out,
                    std::string_view label) {
  if (r.file >= sm.size() || sm.file(r.file).text.empty()) return;  // unreadable: no source line
  Span s = resolve(sm, r);
  std::string_view line = sm.line_text(r.file, s.begin.line);
  std::string number = std::to_string(s.begin.line);
  std::string pad(number.size(), ' ');
  std::string shown = expand_tabs(line);
  std::size_t width = display_width(line, 1u << 30);
  std::size_t start = display_width(line, s.begin.column);
  std::size_t stop = (s.end.line == s.begin.line) ? display_width(line, s.end.column) : width;
  std::size_t length = stop > start ? stop - start : 1;
  if (width > kWidestLine) {
    std::size_t from = start > kBeforeCaret ? start - kBeforeCaret : 0;
    std::size_t to = std::min(width, from + kWidestLine);
    std::size_t lead = from > 0 ? 3 : 0;  // the "..." before the window
    shown = (from > 0 ? "..." : "") + columns(shown, from, to) + (to < width ? "..." : "");
    start = start - from + lead;
    std::size_t window_end = to - from + lead;
    length =
        std::max<std::size_t>(1, std::min(length, window_end > start ? window_end - start : 1));
  }
  out << pad << " |\n" << number << " | " << shown << "\n";
  out << pad << " | " << std::string(start, ' ') << std::string(length, '^');
  if (!label.empty()) out << " " << label;
  out << "\n";
}

std::string location_prefix(const SourceManager& sm, const SourceRange& r) {
  SourceLocation l = sm.location(r.file, r.begin);
  return sm.file(r.file).path + ":" + std::to_string(l.line) + ":" + std::to_string(l.column);
}

}  // namespace

void render_text(const SourceManager& sm, const Diagnostic& d, std::ostream& out, TextStyle style) {
  const char* reset = style.color ? "\033[0m" : "";
  out << location_prefix(sm, d.range) << ": " << (style.color ? color_of(d.severity) : "")
      << to_string(d.severity) << "[" << d.code << "]" << reset << ": " << d.message << "\n";
  render_snippet(sm, d.range, out, "");
  for (const auto& n : d.notes) {
    if (n.has_range) {
      out << location_prefix(sm, n.range) << ": note: " << n.message << "\n";
      render_snippet(sm, n.range, out, "");
    } else {
      out << "  = note: " << n.message << "\n";
    }
  }
  for (const auto& f : d.fixits) {
    out << "  = help: replace with `" << f.replacement << "`\n";
  }
}

void render_text(const SourceManager& sm, const DiagnosticSink& sink, std::ostream& out,
                 TextStyle style) {
  for (const auto& d : sink.diagnostics()) render_text(sm, d, out, style);
}

namespace {

nlohmann::json position_json(const SourceManager& sm, const SourceRange& r) {
  Span s = resolve(sm, r);
  return {{"file", sm.file(r.file).path},
          {"line", s.begin.line},
          {"column", s.begin.column},
          {"end_line", s.end.line},
          {"end_column", s.end.column}};
}

}  // namespace

nlohmann::json diagnostic_to_json(const SourceManager& sm, const Diagnostic& d) {
  nlohmann::json j = position_json(sm, d.range);
  j["code"] = d.code;
  j["severity"] = std::string(to_string(d.severity));
  j["message"] = d.message;
  j["notes"] = nlohmann::json::array();
  for (const auto& n : d.notes) {
    nlohmann::json note = n.has_range ? position_json(sm, n.range) : nlohmann::json::object();
    note["message"] = n.message;
    j["notes"].push_back(note);
  }
  j["fixits"] = nlohmann::json::array();
  for (const auto& f : d.fixits) {
    nlohmann::json fix = position_json(sm, f.range);
    fix["replacement"] = f.replacement;
    j["fixits"].push_back(fix);
  }
  return j;
}

nlohmann::json diagnostics_to_json(const SourceManager& sm, const DiagnosticSink& sink) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : sink.diagnostics()) list.push_back(diagnostic_to_json(sm, d));
  return {{"version", 1},
          {"errors", sink.error_count()},
          {"warnings", sink.warning_count()},
          {"diagnostics", list}};
}

namespace {

nlohmann::json sarif_location(const SourceManager& sm, const SourceRange& r) {
  Span s = resolve(sm, r);
  return {{"physicalLocation",
           {{"artifactLocation", {{"uri", sm.file(r.file).path}}},
            {"region",
             {{"startLine", s.begin.line},
              {"startColumn", s.begin.column},
              {"endLine", s.end.line},
              {"endColumn", s.end.column}}}}}};
}

nlohmann::json sarif_result(const SourceManager& sm, const Diagnostic& d) {
  nlohmann::json result = {{"ruleId", d.code},
                           {"level", d.severity == Severity::Error ? "error" : "warning"},
                           {"message", {{"text", d.message}}},
                           {"locations", {sarif_location(sm, d.range)}}};
  nlohmann::json related = nlohmann::json::array();
  for (const auto& n : d.notes) {
    if (!n.has_range) continue;
    nlohmann::json loc = sarif_location(sm, n.range);
    loc["message"] = {{"text", n.message}};
    related.push_back(loc);
  }
  if (!related.empty()) result["relatedLocations"] = related;
  if (!d.fixits.empty()) {
    nlohmann::json fixes = nlohmann::json::array();
    for (const auto& f : d.fixits) {
      Span s = resolve(sm, f.range);
      fixes.push_back({{"description", {{"text", "replace with `" + f.replacement + "`"}}},
                       {"artifactChanges",
                        {{{"artifactLocation", {{"uri", sm.file(f.range.file).path}}},
                          {"replacements",
                           {{{"deletedRegion",
                              {{"startLine", s.begin.line},
                               {"startColumn", s.begin.column},
                               {"endLine", s.end.line},
                               {"endColumn", s.end.column}}},
                             {"insertedContent", {{"text", f.replacement}}}}}}}}}});
    }
    result["fixes"] = fixes;
  }
  return result;
}

}  // namespace

nlohmann::json diagnostics_to_sarif(const SourceManager& sm, const DiagnosticSink& sink) {
  nlohmann::json rules = nlohmann::json::array();
  for (const auto& c : all_diagnostic_codes()) {
    rules.push_back({{"id", std::string(c.code)},
                     {"shortDescription", {{"text", std::string(c.title)}}},
                     {"helpUri", diagnostic_doc_url(c.code)}});
  }
  nlohmann::json results = nlohmann::json::array();
  for (const auto& d : sink.diagnostics()) results.push_back(sarif_result(sm, d));
  return {{"$schema", "https://json.schemastore.org/sarif-2.1.0.json"},
          {"version", "2.1.0"},
          {"runs",
           {{{"tool", {{"driver", {{"name", "coplan"}, {"version", "0.1.0"}, {"rules", rules}}}}},
             {"results", results}}}}};
}

}  // namespace coplan

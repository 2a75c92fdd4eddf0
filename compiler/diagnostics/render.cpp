#include "compiler/diagnostics/render.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

// Colours as clang shows them: the location and the message bold, the severity in its colour
// (errors red, warnings magenta, notes cyan), the caret line green.
constexpr const char* kBold = "\033[1m";
constexpr const char* kReset = "\033[0m";
constexpr const char* kCaret = "\033[1;32m";

const char* color_of(Severity s) {
  switch (s) {
    case Severity::Error:
      return "\033[1;31m";
    case Severity::Warning:
      return "\033[1;35m";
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
                    std::string_view label, TextStyle style) {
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
  out << pad << " | " << std::string(start, ' ') << (style.color ? kCaret : "")
      << std::string(length, '^');
  if (!label.empty()) out << " " << label;
  out << (style.color ? kReset : "") << "\n";
}

// "replace with `X`", or "insert `X`" for an empty range, "delete it" for an empty text.
std::string fixit_description(const FixIt& f) {
  if (f.replacement.empty()) return "delete it";
  if (f.range.begin == f.range.end) return "insert `" + f.replacement + "`";
  return "replace with `" + f.replacement + "`";
}

// A fix-it whose text spans lines, shown as rustc and clang show one: the lines as they read
// once it is applied, numbered as they will be, those it writes marked `+` and the rest of the
// line it ends in, when there is one, as context. The text itself would break the layout. False
// when the file's text is not at hand (the one-line form is printed then).
bool render_lines_fix(const SourceManager& sm, const FixIt& f, std::ostream& out, TextStyle style) {
  if (f.range.file >= sm.size()) return false;
  const std::string& text = sm.file(f.range.file).text;
  if (text.empty() || f.range.begin > f.range.end || f.range.end > text.size()) return false;
  std::size_t line_begin = text.rfind('\n', f.range.begin == 0 ? 0 : f.range.begin - 1);
  line_begin = f.range.begin == 0 || line_begin == std::string::npos ? 0 : line_begin + 1;
  std::size_t line_end = std::min(text.find('\n', f.range.end), text.size());
  const std::string_view before(text.data() + line_begin, f.range.begin - line_begin);
  const std::string_view after(text.data() + f.range.end, line_end - f.range.end);
  std::vector<std::string> written;  // the lines the replacement writes, split at its breaks
  std::string current(before);
  for (char c : f.replacement) {
    if (c == '\n') {
      if (!current.empty() && current.back() == '\r') current.pop_back();
      written.push_back(std::move(current));
      current.clear();
    } else {
      current += c;
    }
  }
  const bool last_written = !current.empty();  // the text after the fix-it's last break
  std::string last = current + std::string(after);
  const uint32_t first_line = sm.location(f.range.file, f.range.begin).line;
  const std::size_t shown = written.size() + (last.empty() ? 0 : 1);
  const std::string pad(std::to_string(first_line + shown - 1).size(), ' ');
  const char* green = style.color ? kCaret : "";
  const char* reset = style.color ? kReset : "";
  out << "  = " << green << "help" << reset << ": "
      << (f.range.begin == f.range.end ? "insert this" : "replace with this") << ":\n";
  out << pad << " |\n";
  auto line = [&](std::size_t i, std::string_view content, bool added) {
    std::string number = std::to_string(first_line + i);
    out << std::string(pad.size() - number.size(), ' ') << number << " ";
    if (added) {
      out << green << "+" << reset;
    } else {
      out << "|";
    }
    if (!content.empty()) out << " " << expand_tabs(content);
    out << "\n";
  };
  for (std::size_t i = 0; i < written.size(); ++i) line(i, written[i], true);
  if (!last.empty()) line(written.size(), last, last_written);
  out << pad << " |\n";
  return true;
}

std::string location_prefix(const SourceManager& sm, const SourceRange& r) {
  SourceLocation l = sm.location(r.file, r.begin);
  return sm.file(r.file).path + ":" + std::to_string(l.line) + ":" + std::to_string(l.column);
}

}  // namespace

void render_text(const SourceManager& sm, const Diagnostic& d, std::ostream& out, TextStyle style) {
  const char* bold = style.color ? kBold : "";
  const char* reset = style.color ? kReset : "";
  auto heading = [&](const std::string& where, Severity severity, const std::string& label,
                     const std::string& message) {
    out << bold << where << ":" << reset << " " << (style.color ? color_of(severity) : "") << label
        << ":" << reset << " " << bold << message << reset << "\n";
  };
  heading(location_prefix(sm, d.range), d.severity,
          std::string(to_string(d.severity)) + "[" + d.code + "]", d.message);
  render_snippet(sm, d.range, out, "", style);
  for (const auto& n : d.notes) {
    if (n.has_range) {
      heading(location_prefix(sm, n.range), Severity::Note, "note", n.message);
      render_snippet(sm, n.range, out, "", style);
    } else {
      out << "  = " << (style.color ? color_of(Severity::Note) : "") << "note" << reset << ": "
          << n.message << "\n";
    }
  }
  for (const auto& f : d.fixits) {
    if (f.replacement.find('\n') != std::string::npos && render_lines_fix(sm, f, out, style))
      continue;
    out << "  = " << (style.color ? kCaret : "") << "help" << reset << ": " << fixit_description(f)
        << "\n";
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

std::string path_to_uri(const std::string& path) {
  auto keep = [](unsigned char c) {
    return std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/' ||
           c == '!' || c == '$' || c == '&' || c == '\'' || c == '(' || c == ')' || c == '*' ||
           c == '+' || c == ',' || c == ';' || c == '=' || c == '@';
  };
  std::string out = (!path.empty() && path[0] == '/') ? "file://" : "";
  for (unsigned char c : path) {
    if (keep(c)) {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  // A relative path whose first segment has a colon would read as a scheme.
  if (out.find(':') != std::string::npos && out.rfind("file://", 0) != 0) {
    std::string fixed = "./" + out;
    out = fixed;
  }
  return out;
}

std::string sarif_time_now() {
  auto now = std::chrono::system_clock::now();
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(ms % 1000));
  return buf;
}

namespace {

nlohmann::json sarif_location(const SourceManager& sm, const SourceRange& r) {
  Span s = resolve(sm, r);
  return {{"physicalLocation",
           {{"artifactLocation", {{"uri", path_to_uri(sm.file(r.file).path)}}},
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
      fixes.push_back({{"description", {{"text", fixit_description(f)}}},
                       {"artifactChanges",
                        {{{"artifactLocation", {{"uri", path_to_uri(sm.file(f.range.file).path)}}},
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

nlohmann::json diagnostics_to_sarif(const SourceManager& sm, const DiagnosticSink& sink,
                                    const SarifInvocation* invocation) {
  nlohmann::json rules = nlohmann::json::array();
  for (const auto& c : all_diagnostic_codes()) {
    rules.push_back({{"id", std::string(c.code)},
                     {"shortDescription", {{"text", std::string(c.title)}}},
                     {"helpUri", diagnostic_doc_url(c.code)}});
  }
  nlohmann::json results = nlohmann::json::array();
  for (const auto& d : sink.diagnostics()) results.push_back(sarif_result(sm, d));
  nlohmann::json run = {
      {"tool", {{"driver", {{"name", "coplan"}, {"version", "0.1.0"}, {"rules", rules}}}}},
      {"results", results}};
  if (invocation) {
    std::string line;
    for (const auto& a : invocation->arguments) {
      bool plain = !a.empty() && a.find_first_not_of(
                                     "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRS"
                                     "TUVWXYZ0123456789-_./=:,+@%") == std::string::npos;
      std::string word = a;
      if (!plain) {
        word = "'";
        for (char ch : a) word += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
        word += "'";
      }
      line += (line.empty() ? "" : " ") + word;
    }
    nlohmann::json inv = {
        {"commandLine", line},
        {"arguments", invocation->arguments},
        {"exitCode", invocation->exit_code},
        {"executionSuccessful", invocation->exit_code == 0 || invocation->exit_code == 1},
        {"startTimeUtc", invocation->start_time_utc},
        {"endTimeUtc", invocation->end_time_utc}};
    if (!invocation->working_directory.empty()) {
      inv["workingDirectory"] = {{"uri", path_to_uri(invocation->working_directory + "/")}};
    }
    run["invocations"] = nlohmann::json::array({inv});
  }
  return {{"$schema", "https://json.schemastore.org/sarif-2.1.0.json"},
          {"version", "2.1.0"},
          {"runs", nlohmann::json::array({run})}};
}

}  // namespace coplan

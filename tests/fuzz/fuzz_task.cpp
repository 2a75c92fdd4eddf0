// Fuzz target: a task file through the front end (parser, loader, sema, lints) and `fmt`.
// Properties, for any input:
// - the front end returns (no crash, no hang, no exception) and every diagnostic's range lies
//   inside the file it names;
// - when the file parses, fmt's output parses, formatting it again changes nothing, it keeps
//   every comment's text once and in order, and checking it gives the same diagnostic codes.
#include <algorithm>
#include <optional>
#include <set>
#include <sstream>

#include "compiler/ast/dump.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/format/formatter.hpp"
#include "compiler/parser/parser.hpp"
#include "tests/fuzz/fuzz.hpp"

namespace {

using namespace coplan;

constexpr const char* kPath = "fuzz.task";

std::string rtrim(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return std::string(s);
}

std::vector<std::string> comments_of(std::string_view text) {
  std::vector<std::string> out;
  for (const auto& c : scan_comments(text)) out.push_back(rtrim(text.substr(c.begin, c.end - c.begin)));
  return out;
}

// Parses `text` alone (no imports), as `coplan fmt` does. Returns the formatted text, or nothing
// when the file has syntax errors.
std::optional<std::string> format_text(const std::string& text) {
  Program program;
  DiagnosticSink sink;
  LoadOptions load;
  load.follow_imports = false;
  load.parse.threads = 1;
  Loader loader(program, sink, load);
  uint32_t id = loader.load_text(kPath, text);
  if (sink.has_errors()) return std::nullopt;
  const ast::Module& module = program.modules[id];
  return format_module(module, program.sources.file(module.file).text);
}

std::multiset<std::string> codes_of(const std::string& text, std::string* rendered = nullptr) {
  FrontEndOptions options;
  options.threads = 1;
  auto r = run_front_end_texts({{kPath, text}}, options);
  std::multiset<std::string> codes;
  std::ostringstream all;
  for (const auto& d : r.diagnostics.diagnostics()) {
    const auto& file = r.program->sources.file(d.range.file);
    if (d.range.begin > d.range.end || d.range.end > file.text.size()) {
      coplan::fuzz::fail("a diagnostic's range lies inside its file",
                         d.code + " " + d.message + " in " + file.path);
    }
    if (file.path == kPath) codes.insert(d.code);
    all << d.code << " " << d.message << "\n";
  }
  if (rendered != nullptr) *rendered = all.str();
  return codes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(coplan::fuzz::as_text(data, size));
  std::string before_diagnostics;
  auto before = codes_of(text, &before_diagnostics);

  auto once = format_text(text);
  if (!once) return 0;
  auto twice = format_text(*once);
  if (!twice) coplan::fuzz::fail("fmt's output parses", *once);
  if (*twice != *once) coplan::fuzz::fail("fmt is idempotent", *once + "\n---- formats to ----\n" + *twice);
  if (comments_of(text) != comments_of(*once)) {
    coplan::fuzz::fail("fmt keeps every comment once and in order", text + "\n---- formats to ----\n" + *once);
  }
  std::string after_diagnostics;
  if (codes_of(*once, &after_diagnostics) != before) {
    coplan::fuzz::fail("fmt keeps the diagnostics",
                       before_diagnostics + "---- after fmt ----\n" + after_diagnostics);
  }
  return 0;
}

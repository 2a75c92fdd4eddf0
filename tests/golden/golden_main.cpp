// Golden tests of the front end. Every tests/golden/{parse,check,format}/*.task found at run time
// becomes one test case, compared with its NAME.task.expected file. See tests/golden/README.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "compiler/ast/dump.hpp"
#include "compiler/diagnostics/codes.hpp"
#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/format/formatter.hpp"
#include "compiler/parser/parser.hpp"

namespace golden {

namespace fs = std::filesystem;

int g_rewritten = 0;

const char* const kKinds[] = {"parse", "check", "format"};

bool update_mode() {
  const char* env = std::getenv("UPDATE_GOLDEN");
  return env && std::string(env) == "1";
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// ---- Line diff (longest common subsequence) -----------------------------------------------------

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// One edit-script entry: ' ' kept, '-' only in expected, '+' only in actual.
struct DiffLine {
  char op;
  std::string text;
};

std::vector<DiffLine> edit_script(const std::vector<std::string>& a,
                                  const std::vector<std::string>& b) {
  std::vector<std::vector<int>> lcs(a.size() + 1, std::vector<int>(b.size() + 1, 0));
  for (std::size_t i = a.size(); i-- > 0;) {
    for (std::size_t j = b.size(); j-- > 0;) {
      lcs[i][j] = a[i] == b[j] ? lcs[i + 1][j + 1] + 1 : std::max(lcs[i + 1][j], lcs[i][j + 1]);
    }
  }
  std::vector<DiffLine> out;
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (i < a.size() && j < b.size() && a[i] == b[j]) {
      out.push_back({' ', a[i++]});
      ++j;
    } else if (j < b.size() && (i == a.size() || lcs[i][j + 1] >= lcs[i + 1][j])) {
      out.push_back({'+', b[j++]});
    } else {
      out.push_back({'-', a[i++]});
    }
  }
  return out;
}

// A unified-style diff: changed lines with two lines of context, "@@" between distant hunks.
std::string line_diff(const std::string& expected, const std::string& actual) {
  auto script = edit_script(split_lines(expected), split_lines(actual));
  const std::size_t context = 2;
  std::vector<bool> shown(script.size(), false);
  for (std::size_t k = 0; k < script.size(); ++k) {
    if (script[k].op == ' ') continue;
    std::size_t lo = k >= context ? k - context : 0;
    std::size_t hi = std::min(script.size(), k + context + 1);
    for (std::size_t m = lo; m < hi; ++m) shown[m] = true;
  }
  std::string out = "--- expected\n+++ actual\n";
  for (std::size_t k = 0; k < script.size(); ++k) {
    if (!shown[k]) continue;
    if (k > 0 && !shown[k - 1]) out += "@@\n";
    out += script[k].op + script[k].text + "\n";
  }
  if (expected != actual && script.size() == split_lines(expected).size())
    out += "(the texts differ only in line endings or a final newline)\n";
  return out;
}

// ---- Inline expectations of check cases --------------------------------------------------------

struct Expectation {
  std::string file;
  uint32_t line = 0;
  std::string code;
  auto operator<=>(const Expectation&) const = default;
};

std::string to_string(const Expectation& e) {
  return e.file + ":" + std::to_string(e.line) + ": " + e.code;
}

std::vector<std::string> codes_in(const std::string& list) {
  static const std::regex code_re("[EW][0-9]{4}");
  std::vector<std::string> out;
  for (std::sregex_iterator it(list.begin(), list.end(), code_re), end; it != end; ++it)
    out.push_back(it->str());
  return out;
}

// `// expect: CODE...` (this line), `// expect-next-line: CODE...` and
// `// expect-in: PATH:LINE: CODE...` (a diagnostic in another file, such as an imported module).
std::vector<Expectation> inline_expectations(const std::string& path, const std::string& text) {
  static const std::regex here_re("//\\s*expect(-next-line)?:\\s*((?:[EW][0-9]{4}[ ,]*)+)");
  static const std::regex in_re("//\\s*expect-in:\\s*(\\S+):([0-9]+):\\s*((?:[EW][0-9]{4}[ ,]*)+)");
  std::vector<Expectation> out;
  auto lines = split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    auto line = static_cast<uint32_t>(i + 1);
    std::smatch m;
    if (std::regex_search(lines[i], m, in_re)) {
      for (const auto& c : codes_in(m[3])) out.push_back({m[1], uint32_t(std::stoul(m[2])), c});
    } else if (std::regex_search(lines[i], m, here_re)) {
      for (const auto& c : codes_in(m[2])) out.push_back({path, line + (m[1].matched ? 1 : 0), c});
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Expectation> produced(const coplan::FrontEndResult& r) {
  std::vector<Expectation> out;
  const auto& sm = r.program->sources;
  for (const auto& d : r.diagnostics.diagnostics()) {
    auto loc = sm.location(d.range.file, d.range.begin);
    out.push_back({sm.file(d.range.file).path, loc.line, d.code});
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string difference(const std::vector<Expectation>& a, const std::vector<Expectation>& b) {
  std::vector<Expectation> only;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(only));
  std::string out;
  for (const auto& e : only) out += "  " + to_string(e) + "\n";
  return out.empty() ? "  (none)\n" : out;
}

// ---- Running the front end ---------------------------------------------------------------------

bool is_plain_text(const std::string& text) {
  return text.find('\0') == std::string::npos && !coplan::find_invalid_utf8(text);
}

// The formatted text, or nothing when the text does not parse cleanly.
std::optional<std::string> format_text(const std::string& path, const std::string& text) {
  if (!is_plain_text(text)) return std::nullopt;
  coplan::SourceManager sm;
  uint32_t file = sm.add(path, text);
  coplan::DiagnosticSink sink;
  coplan::ast::Module module = coplan::parse_module(sm, file, sink);
  if (sink.has_errors()) return std::nullopt;
  return coplan::format_module(module, sm.file(file).text);
}

std::string parse_output(const std::string& path, const std::string& text) {
  coplan::SourceManager sm;
  uint32_t file = sm.add(path, text);
  coplan::DiagnosticSink sink;
  coplan::ast::Module module = coplan::parse_module(sm, file, sink);
  std::ostringstream out;
  coplan::ast::dump(sm, module, out);
  if (!sink.diagnostics().empty()) {
    sink.sort();
    out << "--- diagnostics\n";
    coplan::render_text(sm, sink, out);
  }
  return out.str();
}

// Per-case options, from `// golden: max-file-bytes=N` and `// golden: no-lints` lines.
coplan::FrontEndOptions check_options(const std::string& text) {
  coplan::FrontEndOptions options;
  options.load.stdlib_dir = "stdlib";  // relative, so that notes do not depend on the checkout
  std::smatch m;
  static const std::regex size_re("//\\s*golden:\\s*max-file-bytes=([0-9]+)");
  if (std::regex_search(text, m, size_re)) options.load.max_file_bytes = std::stoul(m[1]);
  if (text.find("// golden: no-lints") != std::string::npos) options.lints = false;
  return options;
}

int exit_code(const coplan::FrontEndResult& r) {
  if (r.io_error) return 2;
  return r.diagnostics.has_errors() ? 1 : 0;
}

// Absolute paths of the checkout become `<repo>/`, so that expected files do not depend on it.
std::string without_checkout_path(std::string text) {
  const std::string root = fs::current_path().generic_string() + "/";
  for (auto at = text.find(root); at != std::string::npos; at = text.find(root, at))
    text.replace(at, root.size(), "<repo>/");
  return text;
}

std::string check_output(const coplan::FrontEndResult& r) {
  std::ostringstream out;
  coplan::render_text(r.program->sources, r.diagnostics, out);
  out << "exit: " << exit_code(r) << "\n";
  return without_checkout_path(out.str());
}

// ---- The test case -----------------------------------------------------------------------------

class GoldenCase : public testing::Test {
 public:
  GoldenCase(std::string kind, std::string path) : kind_(std::move(kind)), path_(std::move(path)) {}

  void TestBody() override {
    text_ = read_file(path_);
    if (kind_ == "parse") compare(parse_output(path_, text_));
    if (kind_ == "check") run_check();
    if (kind_ == "format") run_format();
    expect_idempotent(text_, "the input");
  }

 private:
  void run_check() {
    coplan::FrontEndResult r = coplan::run_front_end({path_}, check_options(text_));
    auto want = inline_expectations(path_, text_);
    auto got = produced(r);
    EXPECT_EQ(want, got) << "inline expectations of " << path_ << " do not match.\nexpected but "
                         << "not produced:\n"
                         << difference(want, got) << "produced but not expected:\n"
                         << difference(got, want);
    compare(check_output(r));
  }

  void run_format() {
    auto formatted = format_text(path_, text_);
    ASSERT_TRUE(formatted) << path_ << " must parse without errors to be a format case";
    compare(*formatted);
    if (auto expected = read_file(path_ + ".expected"); !expected.empty())
      expect_idempotent(expected, "the expected output");
  }

  void expect_idempotent(const std::string& text, const char* what) {
    auto once = format_text(path_, text);
    if (!once) return;
    auto twice = format_text(path_, *once);
    ASSERT_TRUE(twice) << "formatting " << what << " of " << path_ << " gives unparsable text:\n"
                       << *once;
    EXPECT_EQ(*once, *twice) << "formatting " << what << " of " << path_ << " is not idempotent:\n"
                             << line_diff(*once, *twice);
  }

  void compare(const std::string& actual) {
    fs::path expected_path = path_ + ".expected";
    bool exists = fs::exists(expected_path);
    std::string expected = exists ? read_file(expected_path) : std::string();
    if (exists && expected == actual) return;
    if (update_mode()) {
      write_file(expected_path, actual);
      ++g_rewritten;
      GTEST_SKIP() << "rewrote " << expected_path.string();
    }
    ASSERT_TRUE(exists) << expected_path.string() << " is missing; run with UPDATE_GOLDEN=1";
    ADD_FAILURE() << path_ << " differs from " << expected_path.string() << ":\n"
                  << line_diff(expected, actual);
  }

  std::string kind_;
  std::string path_;
  std::string text_;
};

std::vector<std::string> case_files(const std::string& kind) {
  std::vector<std::string> out;
  fs::path dir = fs::path("tests/golden") / kind;
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".task")
      out.push_back(entry.path().generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string test_name(const std::string& path) {
  std::string name = fs::path(path).stem().string();
  for (auto& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

void register_cases() {
  for (const char* kind : kKinds) {
    for (const auto& path : case_files(kind)) {
      std::string k = kind;
      testing::RegisterTest(kind, test_name(path).c_str(), nullptr, path.c_str(), __FILE__,
                            __LINE__,
                            [k, path]() -> testing::Test* { return new GoldenCase(k, path); });
    }
  }
}

// ---- Coverage of the code table ----------------------------------------------------------------

TEST(Coverage, EnoughCasesOfEachKind) {
  EXPECT_GE(case_files("parse").size(), 12u);
  EXPECT_GE(case_files("check").size(), 40u);
  EXPECT_GE(case_files("format").size(), 10u);
}

// Every code must be both expected inline and present in the expected output of a check case.
TEST(Coverage, EveryCodeIsProducedByACheckCase) {
  std::string expected_outputs, inline_codes;
  for (const auto& path : case_files("check")) {
    expected_outputs += read_file(path + ".expected");
    for (const auto& e : inline_expectations(path, read_file(path))) inline_codes += e.code + " ";
  }
  // Planning codes come from `coplan compile`: the compile goldens or the planner's unit tests.
  std::string planning;
  for (const char* dir : {"tests/golden/compile", "tests/unit"}) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      std::string name = entry.path().filename().string();
      bool compile_case = name.size() > 14 && name.substr(name.size() - 14) == ".expected.json";
      if (compile_case || name.rfind("gtest_planner_", 0) == 0)
        planning += read_file(entry.path().string());
    }
  }
  // HDDL codes (E09xx) come from the HDDL reader, whose unit tests check each at its place.
  std::string hddl;
  for (const auto& entry : fs::directory_iterator("tests/unit")) {
    if (entry.path().filename().string().rfind("gtest_hddl_", 0) == 0)
      hddl += read_file(entry.path().string());
  }
  for (const auto& c : coplan::all_diagnostic_codes()) {
    std::string code(c.code);
    if (code.rfind("E09", 0) == 0) {
      EXPECT_NE(hddl.find("\"" + code + "\""), std::string::npos)
          << code << " (" << c.title << ") is produced by no HDDL unit test";
      continue;
    }
    if (coplan::is_planning_code(code)) {
      EXPECT_NE(planning.find("\"" + code + "\""), std::string::npos)
          << code << " (" << c.title << ") is produced by no compile case or planner test";
      continue;
    }
    EXPECT_NE(expected_outputs.find("[" + code + "]: "), std::string::npos)
        << code << " (" << c.title << ") is produced by no check case";
    EXPECT_NE(inline_codes.find(code), std::string::npos)
        << code << " is not expected inline by any check case";
  }
}

TEST(Coverage, EveryCodeHasADocumentationPage) {
  for (const auto& c : coplan::all_diagnostic_codes()) {
    std::string code(c.code);
    fs::path page = fs::path("docs/errors") / (code + ".md");
    ASSERT_TRUE(fs::exists(page)) << page.string() << " is missing";
    std::string_view text = coplan::diagnostic_explanation(code);
    EXPECT_EQ(text, read_file(page)) << code << ": the embedded page is stale; rebuild";
    EXPECT_EQ(text.rfind("# " + code + ": ", 0), 0u)
        << code << ": the page must start with a title";
    // HDDL codes are shown in HDDL (their examples are checked by gtest_hddl_docs.cpp).
    const char* example = code.rfind("E09", 0) == 0 ? "```hddl" : "```coplan";
    EXPECT_NE(text.find(example), std::string_view::npos) << code << ": no example";
    EXPECT_GT(text.size(), 300u) << code << ": the explanation is too short";
  }
}

TEST(Diff, ShowsRemovedAndAddedLines) {
  std::string d = line_diff("a\nb\nc\n", "a\nx\nc\n");
  EXPECT_NE(d.find("-b\n"), std::string::npos) << d;
  EXPECT_NE(d.find("+x\n"), std::string::npos) << d;
  EXPECT_NE(d.find(" a\n"), std::string::npos) << d;
}

TEST(Expectations, ReadsAllThreeForms) {
  std::string text =
      "a; // expect: E0102, W0101\n// expect-next-line: E0001\nb;\n"
      "// expect-in: m.task:4: E0104\n";
  std::vector<Expectation> want{{"f.task", 1, "E0102"},
                                {"f.task", 1, "W0101"},
                                {"f.task", 3, "E0001"},
                                {"m.task", 4, "E0104"}};
  EXPECT_EQ(inline_expectations("f.task", text), want);
}

}  // namespace golden

int main(int argc, char** argv) {
  std::filesystem::current_path(COPLAN_SOURCE_DIR);
  testing::InitGoogleTest(&argc, argv);
  golden::register_cases();
  int status = RUN_ALL_TESTS();
  if (golden::g_rewritten > 0) {
    std::fprintf(stderr, "UPDATE_GOLDEN: rewrote %d expected file(s); review them with git diff\n",
                 golden::g_rewritten);
    return 1;
  }
  return status;
}

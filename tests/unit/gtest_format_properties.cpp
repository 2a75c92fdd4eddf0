// Properties of `coplan fmt` over seeded random variations of every task file of the repository
// (domains, standard library, golden inputs, format regressions, a generated domain): comments of
// every kind inserted at random token boundaries, white space and line breaks varied. For each
// variation x that parses:
//   1. fmt(fmt(x)) == fmt(x), and fmt(x) parses;
//   2. fmt(x) holds the text of every comment of x exactly once, in the same order;
//   3. check(fmt(x)) reports the same codes and messages as check(x) (positions may move);
//   4. fmt(x) parses to the same AST as x (the `ast::dump` text without positions).
// COPLAN_FMT_CASES=N runs N variations instead of the default; COPLAN_FMT_SEED=S changes the seed.
// A failing variation is shrunk (edits and declarations dropped while it still fails) and
// written next to the build as fmt_failure_<seed>.task, to be kept under tests/data/format/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "bench/task_generator.hpp"
#include "compiler/ast/dump.hpp"
#include "compiler/diagnostics/source.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/format/formatter.hpp"
#include "compiler/parser/parser.hpp"

namespace format_properties_test {

namespace fs = std::filesystem;

constexpr uint32_t kSeed = 20261217;
constexpr int kDefaultCases = 500;

struct Input {
  std::string path;  // absolute, so that the imports of the original resolve
  std::string text;
};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<coplan::ast::Module> parse_clean(coplan::SourceManager& sm, const std::string& path,
                                               const std::string& text) {
  if (text.find('\0') != std::string::npos || coplan::find_invalid_utf8(text)) return std::nullopt;
  uint32_t file = sm.add(path, text);
  coplan::DiagnosticSink sink;
  coplan::ast::Module m = coplan::parse_module(sm, file, sink);
  if (sink.has_errors()) return std::nullopt;
  return m;
}

std::optional<std::string> format(const std::string& path, const std::string& text) {
  coplan::SourceManager sm;
  auto m = parse_clean(sm, path, text);
  if (!m) return std::nullopt;
  return coplan::format_module(*m, sm.file(m->file).text);
}

// The AST dump without source positions.
std::string ast_text(const std::string& path, const std::string& text) {
  coplan::SourceManager sm;
  auto m = parse_clean(sm, path, text);
  if (!m) return "(does not parse)";
  std::ostringstream out;
  coplan::ast::dump(sm, *m, out);
  static const std::regex at(" @[0-9]+:[0-9]+-[0-9]+:[0-9]+");
  return std::regex_replace(out.str(), at, "");
}

std::vector<std::string> comment_texts(std::string_view text) {
  std::vector<std::string> out;
  for (const auto& c : coplan::scan_comments(text)) {
    std::string_view t = text.substr(c.begin, c.end - c.begin);
    if (!c.is_block) {
      while (!t.empty() && (t.back() == ' ' || t.back() == '\t' || t.back() == '\r'))
        t.remove_suffix(1);
    }
    out.emplace_back(t);
  }
  return out;
}

// Codes and messages of everything `coplan check` reports, sorted.
std::vector<std::string> diagnostics(const std::string& path, const std::string& text) {
  coplan::FrontEndOptions options;
  options.load.stdlib_dir = std::string(COPLAN_SOURCE_DIR) + "/stdlib";
  options.threads = 1;
  coplan::FrontEndResult r = coplan::run_front_end_texts({{path, text}}, options);
  std::vector<std::string> out;
  for (const auto& d : r.diagnostics.diagnostics()) out.push_back(d.code + " " + d.message);
  std::sort(out.begin(), out.end());
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += "    " + x + "\n";
  return s.empty() ? "    (none)\n" : s;
}

// What fails of the four properties for `x`, or "" when they hold (or x does not parse).
std::string failure(const std::string& path, const std::string& x, bool with_checks) {
  auto once = format(path, x);
  if (!once) return "";
  auto twice = format(path, *once);
  if (!twice) return "fmt(x) does not parse:\n" + *once;
  if (*twice != *once)
    return "fmt is not idempotent:\n--- fmt(x)\n" + *once + "--- fmt(fmt(x))\n" + *twice;
  if (comment_texts(x) != comment_texts(*once))
    return "fmt changes the comments:\n  x:\n" + joined(comment_texts(x)) + "  fmt(x):\n" +
           joined(comment_texts(*once));
  if (ast_text(path, x) != ast_text(path, *once))
    return "fmt changes the AST:\n--- x\n" + ast_text(path, x) + "--- fmt(x)\n" +
           ast_text(path, *once);
  if (with_checks) {
    auto a = diagnostics(path, x), b = diagnostics(path, *once);
    if (a != b)
      return "fmt changes the diagnostics:\n  x:\n" + joined(a) + "  fmt(x):\n" + joined(b);
  }
  return "";
}

// ---- Variations --------------------------------------------------------------------------------

struct Token {
  std::size_t begin, end;
};

// The tokens of `text`, past white space and comments.
std::vector<Token> tokens(const std::string& text) {
  auto comments = coplan::scan_comments(text);
  std::vector<Token> out;
  std::size_t c = 0, i = 0;
  auto name_char = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' ||
           static_cast<unsigned char>(ch) >= 0x80;
  };
  auto number_char = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '+';
  };
  while (i < text.size()) {
    if (c < comments.size() && comments[c].begin == i) {
      i = comments[c++].end;
    } else if (std::isspace(static_cast<unsigned char>(text[i]))) {
      ++i;
    } else {
      std::size_t b = i;
      if (text[i] == '"') {
        ++i;
        while (i < text.size() && text[i] != '"') i += text[i] == '\\' ? 2 : 1;
        ++i;
      } else if (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '-') {
        ++i;  // a number, `-0.5` or `1e-3`: one token
        while (i < text.size() && number_char(text[i])) ++i;
      } else if (name_char(text[i])) {
        while (i < text.size() && name_char(text[i])) ++i;
      } else if ((text[i] == '=' || text[i] == '!') && i + 1 < text.size() && text[i + 1] == '=') {
        i += 2;
      } else {
        ++i;
      }
      out.push_back({b, std::min(i, text.size())});
    }
  }
  return out;
}

// A change of the trivia between two tokens: gap `gap` (0: before the first token) gets
// `before` inserted at its start and `after` at its end, or its white space replaced.
struct Edit {
  std::size_t gap;
  std::string before, after;
  std::optional<std::string> replace;  // only for gaps without comments
};

std::string apply(const std::string& text, const std::vector<Token>& toks,
                  const std::vector<Edit>& edits) {
  std::vector<const Edit*> at(toks.size() + 1, nullptr);
  for (const auto& e : edits) at[e.gap] = &e;
  std::string out;
  std::size_t pos = 0;
  for (std::size_t g = 0; g <= toks.size(); ++g) {
    std::size_t gb = g == 0 ? 0 : toks[g - 1].end;
    std::size_t ge = g == toks.size() ? text.size() : toks[g].begin;
    out.append(text, pos, gb - pos);
    const Edit* e = at[g];
    if (!e) {
      out.append(text, gb, ge - gb);
    } else {
      out += e->before;
      out += e->replace ? *e->replace : text.substr(gb, ge - gb);
      out += e->after;
    }
    pos = ge;
  }
  return out;
}

const char* const kWords[] = {"note", "pre",   "effect {", "}",  "{",        ";",        "a, b",
                              "é ü",  "\"q\"", "*",        "/",  "==",       "x",        "(",
                              ")",    "do",    "given",    "42", "// inner", "/* nested"};

std::string comment_body(std::mt19937& rng, bool block) {
  std::string s;
  int n = static_cast<int>(rng() % 4);
  for (int i = 0; i < n; ++i) {
    s += (i ? " " : "") + std::string(kWords[rng() % std::size(kWords)]);
    if (block && rng() % 8 == 0) s += "\n   ";
  }
  return s;
}

std::string random_comment(std::mt19937& rng, bool& is_line) {
  switch (rng() % 6) {
    case 0:
    case 1:
    case 2:
      is_line = true;
      return "// " + comment_body(rng, false);
    case 3:
      is_line = true;
      return "///" + std::string(rng() % 2 ? " " : "") + comment_body(rng, false);
    default: {
      is_line = false;
      std::string body = comment_body(rng, true);
      return "/*" + std::string(rng() % 2 ? " " : "") + body + (rng() % 2 ? " */" : "*/");
    }
  }
}

std::string pick(std::mt19937& rng, std::initializer_list<const char*> options) {
  return *(options.begin() + rng() % options.size());
}

std::vector<Edit> random_edits(const std::string& text, const std::vector<Token>& toks,
                               std::mt19937& rng) {
  std::vector<Edit> edits;
  auto comments = coplan::scan_comments(text);
  double rate = 0.02 + 0.3 * std::uniform_real_distribution<double>(0, 1)(rng);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t g = 0; g <= toks.size(); ++g) {
    if (u(rng) >= rate) continue;
    std::size_t gb = g == 0 ? 0 : toks[g - 1].end;
    std::size_t ge = g == toks.size() ? text.size() : toks[g].begin;
    bool has_comment = std::any_of(comments.begin(), comments.end(),
                                   [&](const auto& c) { return c.begin >= gb && c.begin < ge; });
    Edit e{g, "", "", std::nullopt};
    if (rng() % 3 == 0 && !has_comment) {
      // Vary the white space; tokens that would run together keep one space.
      auto ends_word = [&](std::size_t at) {
        char c = text[at];
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '"' ||
               static_cast<unsigned char>(c) >= 0x80 || c == '=' || c == '!' || c == '.';
      };
      bool may_join =
          g > 0 && g < toks.size() && !ends_word(toks[g - 1].end - 1) && !ends_word(toks[g].begin);
      std::string ws =
          pick(rng, {" ", "\n", "  ", "\n\n", "\t", "\n    ", " \n", "\n\n\n  ", "\r\n"});
      if (may_join && rng() % 3 == 0) ws = "";
      if (g == 0 || g == toks.size()) ws = pick(rng, {"", "\n", "\n\n"});
      e.replace = ws;
    } else {
      bool is_line = false;
      std::string c = random_comment(rng, is_line);
      std::string lead = pick(rng, {"", " ", "\n", "\n\n", "  "});
      std::string trail = is_line ? pick(rng, {"\n", "\n\n", "\n  "}) : pick(rng, {"", " ", "\n"});
      if (rng() % 2) {
        e.before = lead + c + trail;
      } else {
        // At the end of the gap: after any comment already there, which a `//` one would end.
        for (const auto& k : comments)
          if (k.begin >= gb && k.end == ge && !k.is_block) lead = "\n" + lead;
        e.after = lead + c + trail;
      }
    }
    edits.push_back(std::move(e));
  }
  return edits;
}

// ---- Random formulas ----------------------------------------------------------------------------

// A random formula as the grammar allows it to be written: precedence left to the parser or
// spelled out, redundant parentheses, nested quantifiers, comparisons.
class FormulaWriter {
 public:
  explicit FormulaWriter(std::mt19937& rng) : rng_(rng) {}

  std::string any(int depth) {
    std::string s = conjunction(depth);
    for (int n = static_cast<int>(rng_() % 3); depth > 0 && n > 0 && rng_() % 2; --n)
      s += " or " + conjunction(depth);
    return s;
  }

 private:
  std::string conjunction(int depth) {
    std::string s = unary(depth);
    for (int n = static_cast<int>(rng_() % 3); depth > 0 && n > 0 && rng_() % 2; --n)
      s += " and " + unary(depth);
    return s;
  }

  std::string unary(int depth) {
    if (depth <= 0) return primary();
    switch (rng_() % 6) {
      case 0:
        return "not " + unary(depth - 1);
      case 1:
        return std::string(rng_() % 2 ? "forall" : "exists") + " (x: Part" +
               (rng_() % 2 ? ", y: Arm" : "") + ") " + unary(depth - 1);
      case 2:
      case 3:
        return "(" + any(depth - 1) + ")";
      default:
        return primary();
    }
  }

  std::string primary() {
    switch (rng_() % 7) {
      case 0:
        return "true";
      case 1:
        return "false";
      case 2:
        return "f(x) == g(y, x)";
      case 3:
        return "x != y";
      case 4:
        return "ready";
      default:
        return std::string(1, static_cast<char>('p' + rng_() % 4)) + "(x" +
               (rng_() % 2 ? ", y" : "") + ")";
    }
  }

  std::mt19937& rng_;
};

// ---- The corpus --------------------------------------------------------------------------------

std::vector<Input> corpus() {
  std::vector<fs::path> files;
  const fs::path root = COPLAN_SOURCE_DIR;
  for (const char* dir : {"domains", "stdlib"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / dir))
      if (e.is_regular_file() && e.path().extension() == ".task") files.push_back(e.path());
  }
  for (const char* dir :
       {"tests/golden/format", "tests/golden/parse", "tests/golden/check", "tests/data/format"}) {
    if (!fs::is_directory(root / dir)) continue;
    for (const auto& e : fs::directory_iterator(root / dir))
      if (e.is_regular_file() && e.path().extension() == ".task") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Input> out;
  for (const auto& f : files) {
    std::string text = read(f);
    if (format(f.string(), text)) out.push_back({f.string(), std::move(text)});
  }
  out.push_back(
      {(root / "domains/generated.task").string(), coplan::bench::generate_task_file(3000)});
  return out;
}

const std::vector<Input>& inputs() {
  static const std::vector<Input> all = corpus();
  return all;
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// Drops edits, then whole declarations, while `x` keeps failing.
std::string shrink(const Input& in, std::vector<Edit> edits, bool with_checks) {
  auto toks = tokens(in.text);
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t i = 0; i < edits.size(); ++i) {
      auto fewer = edits;
      fewer.erase(fewer.begin() + static_cast<std::ptrdiff_t>(i));
      if (!failure(in.path, apply(in.text, toks, fewer), with_checks).empty()) {
        edits = std::move(fewer);
        progress = true;
        --i;
      }
    }
  }
  std::string x = apply(in.text, toks, edits);
  for (bool progress = true; progress;) {
    progress = false;
    coplan::SourceManager sm;
    auto m = parse_clean(sm, in.path, x);
    if (!m || m->decls.size() < 2) break;
    for (std::size_t i = m->decls.size(); i-- > 0;) {
      std::size_t b = i == 0 ? 0 : m->decls[i].range.begin;
      std::size_t e = i + 1 < m->decls.size() ? m->decls[i + 1].range.begin : x.size();
      std::string cut = x.substr(0, b) + x.substr(e);
      if (!failure(in.path, cut, with_checks).empty()) {
        x = std::move(cut);
        progress = true;
        break;
      }
    }
  }
  return x;
}

// ---- Tests -------------------------------------------------------------------------------------

TEST(FormatProperties, CorpusIsLarge) {
  // Every domain and library file and the golden inputs take part.
  EXPECT_GE(inputs().size(), 20u);
}

TEST(FormatProperties, EveryCorpusFileAsItIs) {
  for (const auto& in : inputs()) EXPECT_EQ(failure(in.path, in.text, true), "") << in.path;
}

TEST(FormatProperties, RandomCommentsAndWhiteSpace) {
  const int cases = env_int("COPLAN_FMT_CASES", kDefaultCases);
  const uint32_t seed = static_cast<uint32_t>(env_int("COPLAN_FMT_SEED", kSeed));
  const auto& all = inputs();
  int failures = 0, checked = 0;
  for (int i = 0; i < cases && failures < 3; ++i) {
    std::mt19937 rng(seed + static_cast<uint32_t>(i));
    const Input& in = all[rng() % all.size()];
    auto toks = tokens(in.text);
    auto edits = random_edits(in.text, toks, rng);
    std::string x = apply(in.text, toks, edits);
    // The variation changes only trivia: it must still parse.
    ASSERT_TRUE(format(in.path, x))
        << "variation " << i << " of " << in.path << " does not parse:\n"
        << x;
    bool with_checks = i % 4 == 0;  // the front end is the slow part
    std::string why = failure(in.path, x, with_checks);
    ++checked;
    if (why.empty()) continue;
    ++failures;
    std::string small = shrink(in, edits, with_checks);
    fs::path keep = fs::current_path() / ("fmt_failure_" + std::to_string(seed + i) + ".task");
    std::ofstream(keep, std::ios::binary) << small;
    ADD_FAILURE() << "variation " << i << " (seed " << seed + i << ") of " << in.path << ": "
                  << failure(in.path, small, with_checks) << "\nshrunk input (" << keep.string()
                  << "):\n"
                  << small;
  }
  EXPECT_EQ(checked, cases);
}

TEST(FormatProperties, RandomFormulas) {
  // Formatting keeps the tree of every formula: the parentheses it drops are redundant, the ones
  // it keeps or adds are needed. Comments are inserted as in the other variations.
  const int cases = env_int("COPLAN_FMT_CASES", kDefaultCases);
  const uint32_t seed = static_cast<uint32_t>(env_int("COPLAN_FMT_SEED", kSeed)) ^ 0x5eedu;
  const std::string path = std::string(COPLAN_SOURCE_DIR) + "/domains/formulas.task";
  int failures = 0;
  for (int i = 0; i < cases && failures < 3; ++i) {
    std::mt19937 rng(seed + static_cast<uint32_t>(i));
    FormulaWriter w(rng);
    Input in{path, "operator o(x: Part, y: Arm) by y {\n  pre " + w.any(4) + ";\n  pre " +
                       w.any(2) + ";\n  effect {\n    when " + w.any(3) +
                       " {\n      done(x);\n    }\n  }\n}\n"};
    ASSERT_TRUE(format(in.path, in.text)) << "generated formula does not parse:\n" << in.text;
    auto toks = tokens(in.text);
    auto edits = i % 2 ? random_edits(in.text, toks, rng) : std::vector<Edit>{};
    std::string x = apply(in.text, toks, edits);
    std::string why = failure(path, x, false);
    if (why.empty()) continue;
    ++failures;
    std::string small = shrink(in, edits, false);
    fs::path keep =
        fs::current_path() / ("fmt_formula_failure_" + std::to_string(seed + i) + ".task");
    std::ofstream(keep, std::ios::binary) << small;
    ADD_FAILURE() << "formula case " << i << " (" << keep.string() << "): " << why
                  << "\nshrunk input:\n"
                  << small;
  }
}

}  // namespace format_properties_test

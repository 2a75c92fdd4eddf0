// Robustness of the front end: thousands of seeded mutants of the standard library and the
// stool domain (truncations, byte flips and insertions, token and line edits) must each be
// checked without a crash, an escaping exception or a hang; syntax errors must be reported as
// E000x; every diagnostic must point inside its file; and every mutant that parses must format
// idempotently.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <csignal>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "compiler/diagnostics/render.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/format/formatter.hpp"
#include "compiler/parser/parser.hpp"

namespace robustness_test {

namespace fs = std::filesystem;

constexpr uint32_t kSeed = 20261213;
constexpr int kMutants = 3000;

struct Source {
  std::string path;  // absolute, so that relative imports of the original resolve
  std::string text;
};

std::vector<Source> corpus() {
  std::vector<Source> out;
  for (const char* dir : {"stdlib", "domains/stool"}) {
    for (const auto& e : fs::directory_iterator(fs::path(COPLAN_SOURCE_DIR) / dir)) {
      if (e.path().extension() != ".task") continue;
      std::ifstream in(e.path(), std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      out.push_back({e.path().string(), s.str()});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Source& a, const Source& b) { return a.path < b.path; });
  return out;
}

// ---- Mutations ---------------------------------------------------------------------------------

using Rng = std::mt19937;

std::size_t pick(Rng& rng, std::size_t n) {
  return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
}

// Tokens as [begin, end) byte ranges: runs of word bytes, or single other non-space bytes.
std::vector<std::pair<std::size_t, std::size_t>> tokens(const std::string& t) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  auto word = [](unsigned char c) { return std::isalnum(c) || c == '_' || c >= 0x80; };
  for (std::size_t i = 0; i < t.size();) {
    auto c = static_cast<unsigned char>(t[i]);
    if (std::isspace(c)) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    if (word(c)) {
      while (j < t.size() && word(static_cast<unsigned char>(t[j]))) ++j;
    }
    out.emplace_back(i, j);
    i = j;
  }
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> lines(const std::string& t) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < t.size();) {
    std::size_t end = t.find('\n', i);
    end = end == std::string::npos ? t.size() : end + 1;
    out.emplace_back(i, end);
    i = end;
  }
  return out;
}

std::string remove(const std::string& t, std::pair<std::size_t, std::size_t> r) {
  return t.substr(0, r.first) + t.substr(r.second);
}

std::string duplicate(const std::string& t, std::pair<std::size_t, std::size_t> r) {
  return t.substr(0, r.second) + " " + t.substr(r.first, r.second - r.first) + t.substr(r.second);
}

std::string swap(const std::string& t, std::pair<std::size_t, std::size_t> a,
                 std::pair<std::size_t, std::size_t> b) {
  if (a.first > b.first) std::swap(a, b);
  if (a.second > b.first) return t;
  return t.substr(0, a.first) + t.substr(b.first, b.second - b.first) +
         t.substr(a.second, b.first - a.second) + t.substr(a.first, a.second - a.first) +
         t.substr(b.second);
}

// Applies one kind of mutation, chosen at random, and names it for failure messages.
std::string mutate(std::string t, Rng& rng, std::string& what) {
  auto toks = tokens(t);
  auto ls = lines(t);
  switch (pick(rng, 9)) {
    case 0:
      what += "truncate;";
      return t.substr(0, pick(rng, t.size() + 1));
    case 1:
      what += "flip;";
      if (!t.empty()) t[pick(rng, t.size())] ^= static_cast<char>(1u << pick(rng, 8));
      return t;
    case 2:
      what += "insert-byte;";
      return t.insert(pick(rng, t.size() + 1), 1, static_cast<char>(pick(rng, 256)));
    case 3:
      what += "delete-token;";
      return toks.empty() ? t : remove(t, toks[pick(rng, toks.size())]);
    case 4:
      what += "duplicate-token;";
      return toks.empty() ? t : duplicate(t, toks[pick(rng, toks.size())]);
    case 5:
      what += "swap-tokens;";
      return toks.empty() ? t : swap(t, toks[pick(rng, toks.size())], toks[pick(rng, toks.size())]);
    case 6:
      what += "delete-line;";
      return ls.empty() ? t : remove(t, ls[pick(rng, ls.size())]);
    case 7:
      what += "duplicate-line;";
      return ls.empty() ? t : duplicate(t, ls[pick(rng, ls.size())]);
    default:
      what += "swap-lines;";
      return ls.empty() ? t : swap(t, ls[pick(rng, ls.size())], ls[pick(rng, ls.size())]);
  }
}

// ---- Checking one mutant -----------------------------------------------------------------------

bool has_code_prefix(const coplan::DiagnosticSink& sink, std::string_view prefix) {
  for (const auto& d : sink.diagnostics()) {
    if (d.code.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

// Syntax errors as the parser alone sees them (or a file the loader must refuse as not UTF-8).
bool has_syntax_errors(const std::string& path, const std::string& text) {
  if (text.find('\0') != std::string::npos || coplan::find_invalid_utf8(text)) return true;
  coplan::SourceManager sm;
  coplan::DiagnosticSink sink;
  coplan::parse_module(sm, sm.add(path, text), sink);
  return sink.has_errors();
}

// Returns an empty string when the mutant is handled correctly, else what went wrong.
std::string check_mutant(const std::string& path, const std::string& text) {
  coplan::FrontEndResult r = coplan::run_front_end_texts({{path, text}});
  const auto& sm = r.program->sources;
  for (const auto& d : r.diagnostics.diagnostics()) {
    const auto& f = sm.file(d.range.file);
    if (d.range.begin > d.range.end || d.range.end > f.text.size())
      return d.code + " has a range outside " + f.path;
  }
  std::ostringstream rendered;
  coplan::render_text(sm, r.diagnostics, rendered);
  rendered << coplan::diagnostics_to_json(sm, r.diagnostics).dump()
           << coplan::diagnostics_to_sarif(sm, r.diagnostics).dump();
  if (has_syntax_errors(path, text) && !has_code_prefix(r.diagnostics, "E000"))
    return "syntax errors but no E000x diagnostic";
  return {};
}

std::string check_format(const std::string& path, const std::string& text) {
  if (has_syntax_errors(path, text)) return {};
  coplan::SourceManager sm;
  coplan::DiagnosticSink sink;
  auto module = coplan::parse_module(sm, sm.add(path, text), sink);
  std::string once = coplan::format_module(module, text);
  coplan::DiagnosticSink sink2;
  auto again = coplan::parse_module(sm, sm.add(path, once), sink2);
  if (sink2.has_errors()) return "formatted text does not parse:\n" + once;
  std::string twice = coplan::format_module(again, once);
  return once == twice ? std::string()
                       : "formatting is not idempotent:\n" + once + "\n---\n" + twice;
}

std::string run_guarded(const std::string& path, const std::string& text) {
  try {
    std::string problem = check_mutant(path, text);
    return problem.empty() ? check_format(path, text) : problem;
  } catch (const std::exception& e) {
    return std::string("exception escaped: ") + e.what();
  } catch (...) {
    return "unknown exception escaped";
  }
}

struct Mutant {
  std::string path;
  std::string what;  // the mutations applied, for failure messages
  std::string text;
};

std::vector<Mutant> mutants(const std::vector<Source>& sources) {
  Rng rng(kSeed);
  std::vector<Mutant> out;
  for (int i = 0; i < kMutants; ++i) {
    const Source& s = sources[pick(rng, sources.size())];
    Mutant m{s.path, "", s.text};
    for (std::size_t n = 1 + pick(rng, 3); n > 0; --n) m.text = mutate(m.text, rng, m.what);
    out.push_back(std::move(m));
  }
  return out;
}

// How a run of mutants [first, end) in a child process ended: at mutant `last`, with a
// signal (a crash, or SIGALRM for a hang) or a reported problem; `last == end` when all passed.
struct Outcome {
  std::size_t last = 0;
  int signal = 0;
  std::string problem;
};

[[noreturn]] void run_child(const std::vector<Mutant>& ms, std::size_t first, std::size_t end,
                            int fd) {
  for (std::size_t i = first; i < end; ++i) {
    std::string marker = std::to_string(i) + "\n";
    if (write(fd, marker.data(), marker.size()) < 0) _exit(3);
    alarm(10);  // a hang ends the child with SIGALRM
    std::string problem = run_guarded(ms[i].path, ms[i].text);
    if (!problem.empty()) {
      problem = "!" + problem;
      if (write(fd, problem.data(), problem.size()) < 0) _exit(3);
      _exit(0);
    }
  }
  _exit(0);
}

// Runs the mutants in a child process, so that a crash or a hang is reported with its mutant.
Outcome run_isolated(const std::vector<Mutant>& ms, std::size_t first, std::size_t end) {
  int fds[2];
  if (pipe(fds) != 0) return {first, 0, "pipe failed"};
  pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    run_child(ms, first, end, fds[1]);
  }
  close(fds[1]);
  std::string log;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) log.append(buf, n);
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  Outcome out;
  auto bang = log.find('!');
  if (bang != std::string::npos) out.problem = log.substr(bang + 1);
  std::string markers = log.substr(0, bang);
  auto nl = markers.rfind('\n', markers.size() >= 2 ? markers.size() - 2 : 0);
  std::string last = markers.substr(nl == std::string::npos ? 0 : nl + 1);
  out.last = last.empty() ? first : std::stoul(last);
  if (WIFSIGNALED(status)) out.signal = WTERMSIG(status);
  if (!out.signal && out.problem.empty()) out.last = end;
  return out;
}

std::string describe(std::size_t i, const Mutant& m) {
  return "seed " + std::to_string(kSeed) + ", mutant " + std::to_string(i) + " (" + m.what +
         " of " + m.path + "):\n" + m.text;
}

TEST(Robustness, SeededMutantsOfTheLibraryAndDomain) {
  auto sources = corpus();
  ASSERT_GE(sources.size(), 8u);
  auto ms = mutants(sources);
  int with_errors = 0;
  for (const auto& m : ms) with_errors += has_syntax_errors(m.path, m.text);
  for (std::size_t next = 0; next < ms.size();) {
    Outcome o = run_isolated(ms, next, std::min(ms.size(), next + 100));
    next = o.last + 1;
    if (o.last >= ms.size() || (!o.signal && o.problem.empty())) continue;
    const Mutant& m = ms[o.last];
    ASSERT_NE(o.signal, SIGALRM) << "hang (no result in 10 s), " << describe(o.last, m);
    ASSERT_EQ(o.signal, 0) << "crash with signal " << o.signal << ", " << describe(o.last, m);
    ASSERT_EQ(o.problem, "") << describe(o.last, m);
  }
  // The mutations must actually exercise error paths, not only harmless edits.
  EXPECT_GT(with_errors, kMutants / 3);
  EXPECT_LT(with_errors, kMutants);
}

TEST(Robustness, CheckCptSurvivesAParentWithoutValues) {
  // A table whose parent has no values once divided by zero listing the missing rows.
  std::vector<Mutant> ms{{"fpe.task", "none",
                          "type Part;\nbn H {\n  node O : Part;\n  node A { x, y } given O;\n"
                          "  cpt A probabilities { }\n}\n"}};
  Outcome o = run_isolated(ms, 0, 1);
  EXPECT_EQ(o.signal, 0);
  EXPECT_EQ(o.problem, "");
  EXPECT_EQ(o.last, 1u);
}

}  // namespace robustness_test

// A ';' missing at the end of a line. The invariant, over every shipped task file (domains/ and
// stdlib/) with one ';' that ends a line deleted at random:
//   - the first diagnostic of the file is an error, E0001, placed just after the token before
//     the deleted ';' (its line and column), with a fix-it that inserts ';' there, and applying
//     the fix-it gives back the intact file;
//   - no W0101 ("never used") appears that the intact file does not have.
// COPLAN_SEMI_CASES=N runs N cases instead of 300, COPLAN_SEMI_SEED=S other ones. A failing
// case is printed shrunk (lines removed while it still fails), to be kept under
// tests/data/missing_semicolon/, whose files are checked here too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "compiler/driver/frontend.hpp"
#include "compiler/parser/parser.hpp"

namespace missing_semicolon_test {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long env_number(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

bool inside(const std::vector<coplan::Comment>& comments, std::size_t at) {
  return std::any_of(comments.begin(), comments.end(),
                     [&](const coplan::Comment& c) { return c.begin <= at && at < c.end; });
}

// Offsets of the ';' that end their line: after it only white space or a comment.
std::vector<std::size_t> line_end_semicolons(const std::string& text) {
  auto comments = coplan::scan_comments(text);
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != ';' || inside(comments, i)) continue;
    std::size_t j = i + 1;
    while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
    if (j == text.size() || text[j] == '\n' || text[j] == '\r' || inside(comments, j))
      out.push_back(i);
  }
  return out;
}

// Where the token before `at` ends, back over white space and comments.
std::size_t token_end_before(const std::string& text, std::size_t at) {
  auto comments = coplan::scan_comments(text);
  std::size_t p = at;
  for (;;) {
    while (p > 0 && std::isspace(static_cast<unsigned char>(text[p - 1]))) --p;
    auto c = std::find_if(comments.begin(), comments.end(), [&](const coplan::Comment& k) {
      return p > 0 && k.begin <= p - 1 && p - 1 < k.end;
    });
    if (c == comments.end()) return p;
    p = c->begin;
  }
}

struct Outcome {
  std::string failure;  // empty: the invariant holds
};

std::multiset<std::string> unused_warnings(const coplan::FrontEndResult& r) {
  std::multiset<std::string> out;
  for (const auto& d : r.diagnostics.diagnostics()) {
    if (d.code == "W0101") out.insert(d.message);
  }
  return out;
}

// Checks the invariant for `intact` (the file at `path`) with the ';' at `semi` deleted.
std::string check_case(const std::string& path, const std::string& intact, std::size_t semi) {
  std::string broken = intact.substr(0, semi) + intact.substr(semi + 1);
  const std::size_t expected = token_end_before(broken, semi);
  coplan::FrontEndResult before = coplan::run_front_end_texts({{path, intact}});
  coplan::FrontEndResult after = coplan::run_front_end_texts({{path, broken}});
  const auto& sm = after.program->sources;
  // The intact file's own diagnostics (lints of a library checked alone) are not the deletion's.
  std::multiset<std::string> had;
  for (const auto& d : before.diagnostics.diagnostics()) had.insert(d.code + " " + d.message);
  const coplan::Diagnostic* first = nullptr;
  for (const auto& d : after.diagnostics.diagnostics()) {
    if (auto it = had.find(d.code + " " + d.message); it != had.end()) {
      had.erase(it);
      continue;
    }
    if (d.range.file < sm.size() && sm.file(d.range.file).path == path &&
        (!first || d.range.begin < first->range.begin))
      first = &d;
  }
  std::ostringstream why;
  auto where = [&](std::size_t at) {
    auto loc = sm.location(first ? first->range.file : 0, static_cast<uint32_t>(at));
    return std::to_string(loc.line) + ":" + std::to_string(loc.column);
  };
  if (!first) return "no diagnostic in the file";
  if (first->code != "E0001" || first->range.begin != expected) {
    why << "first diagnostic " << first->code << " at " << where(first->range.begin) << " ("
        << first->message << "), expected E0001 at " << where(expected);
    return why.str();
  }
  if (first->fixits.size() != 1 || first->fixits[0].replacement != ";" ||
      first->fixits[0].range.begin != expected || first->fixits[0].range.end != expected)
    return "no fix-it inserting ';' at " + where(expected);
  std::string fixed = broken.substr(0, expected) + ";" + broken.substr(expected);
  if (expected == semi && fixed != intact) return "the fix-it does not give back the file";
  auto was = unused_warnings(before);
  for (const auto& w : unused_warnings(after)) {
    if (was.count(w) == 0) return "new W0101: " + w;
  }
  return "";
}

// The kind of a failure: its text up to the first place or number.
std::string failure_kind(const std::string& failure) {
  return failure.substr(0, failure.find_first_of("0123456789'("));
}

// Removes lines other than the one holding the deleted ';' while the case still fails the same
// way.
std::string shrink(const std::string& path, std::string text, std::size_t& semi) {
  const std::string kind = failure_kind(check_case(path, text, semi));
  for (bool progress = true; progress;) {
    progress = false;
    std::size_t begin = 0;
    while (begin < text.size()) {
      std::size_t end = text.find('\n', begin);
      end = end == std::string::npos ? text.size() : end + 1;
      if (semi >= begin && semi < end) {
        begin = end;
        continue;
      }
      std::string smaller = text.substr(0, begin) + text.substr(end);
      std::size_t moved = semi > begin ? semi - (end - begin) : semi;
      std::string failure =
          smaller[moved] == ';' ? check_case(path, smaller, moved) : std::string();
      if (!failure.empty() && failure_kind(failure) == kind) {
        text = smaller;
        semi = moved;
        progress = true;
        continue;
      }
      begin = end;
    }
  }
  return text;
}

std::vector<fs::path> shipped_task_files() {
  std::vector<fs::path> out;
  for (const char* dir : {"domains", "stdlib"}) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(COPLAN_SOURCE_DIR) / dir)) {
      if (e.is_regular_file() && e.path().extension() == ".task") out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MissingSemicolon, ReportedAfterTheLastTokenOfItsLineWithoutUnusedKnockOns) {
  const long cases = env_number("COPLAN_SEMI_CASES", 300);
  std::mt19937 rng(static_cast<unsigned>(env_number("COPLAN_SEMI_SEED", 20261218)));
  std::vector<fs::path> files = shipped_task_files();
  ASSERT_GE(files.size(), 8u);
  std::vector<std::string> texts;
  std::vector<std::vector<std::size_t>> semis;
  for (const auto& f : files) {
    texts.push_back(slurp(f));
    semis.push_back(line_end_semicolons(texts.back()));
  }
  int failures = 0;
  for (long k = 0; k < cases && failures < 5; ++k) {
    std::size_t f = rng() % files.size();
    if (semis[f].empty()) continue;
    std::size_t semi = semis[f][rng() % semis[f].size()];
    std::string failure = check_case(files[f].string(), texts[f], semi);
    if (failure.empty()) continue;
    ++failures;
    std::size_t at = semi;
    std::string small = shrink(files[f].string(), texts[f], at);
    ADD_FAILURE() << files[f] << ", the ';' at byte " << semi << " deleted: " << failure
                  << "\nshrunk (keep it under tests/data/missing_semicolon/, with a first line "
                     "'// delete-semicolon-at: "
                  << at << "'):\n"
                  << small;
  }
}

// Kept cases: the first line says which byte's ';' to delete (counted in the file as stored).
TEST(MissingSemicolon, KeptCasesHoldTheInvariant) {
  fs::path dir = fs::path(COPLAN_SOURCE_DIR) / "tests" / "data" / "missing_semicolon";
  if (!fs::exists(dir)) GTEST_SKIP() << "no kept cases";
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".task") continue;
    std::string text = slurp(e.path());
    const std::string tag = "// delete-semicolon-at: ";
    ASSERT_EQ(text.rfind(tag, 0), 0u) << e.path();
    std::size_t semi = std::stoul(text.substr(tag.size()));
    ASSERT_LT(semi, text.size()) << e.path();
    ASSERT_EQ(text[semi], ';') << e.path();
    EXPECT_EQ(check_case(e.path().string(), text, semi), "") << e.path();
  }
}

// The invariant's own test: without a deletion the file is clean of E0001, and deleting a ';'
// that a line ends with is what the first test does.
TEST(MissingSemicolon, CandidatesEndTheirLines) {
  std::string text = "type A; // a\ntype B;\n/* ; */ type C;";
  std::vector<std::size_t> got = line_end_semicolons(text);
  EXPECT_EQ(got, (std::vector<std::size_t>{6, 19, text.size() - 1}));
  EXPECT_EQ(check_case("/nonexistent/x.task", text, 6), "");
}

}  // namespace missing_semicolon_test

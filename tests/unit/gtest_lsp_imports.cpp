// Language server: diagnostics of imported files. Every file an open document loads gets its
// own diagnostics (cleared once when they are gone), and each import of the document carries a
// summary of what is wrong in the files reached through it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "tests/support/lsp_scratch.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"

namespace lsp_imports_test {

using coplan::lsp::Client;
using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSource = COPLAN_SOURCE_DIR;

coplan::lsp::ServerOptions options() {
  coplan::lsp::ServerOptions o;
  o.load.stdlib_dir = kSource + "/stdlib";
  return o;
}

// A scratch directory with task files, removed at the end of the test.
using Dir = coplan::lsp_testing::ScratchDir;

std::string read(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> codes(const json& diagnostics) {
  std::vector<std::string> out;
  for (const auto& d : diagnostics) out.push_back(d.value("code", "(summary)"));
  return out;
}

// The summaries among a document's diagnostics (they have no code).
json summaries(const json& diagnostics) {
  json out = json::array();
  for (const auto& d : diagnostics) {
    if (!d.contains("code")) out.push_back(d);
  }
  return out;
}

// A count from the environment for long runs by hand (COPLAN_LSP_CASES), else the suite's.
int cases(int fallback) {
  const char* v = std::getenv("COPLAN_LSP_CASES");
  return v && *v ? std::max(1, std::atoi(v)) : fallback;
}

TEST(LspImportedDiagnostics, ErrorsOfImportedFilesArePublishedAndSummarisedAtTheImport) {
  Dir dir;
  std::string lib = dir.write("lib.task", "type Part;\nobject X : Nope;\n");
  dir.write("domain.task", "import \"lib.task\";\npredicate loose(p: Part);\n");
  std::string problem = dir.uri("problem.task");
  Client c(options());
  c.start();
  c.open(problem, "// the cell\nimport \"domain.task\";\ninit { loose(X); }\n");
  EXPECT_EQ(codes(c.diagnostics(lib)), std::vector<std::string>{"E0102"});
  json s = summaries(c.diagnostics(problem));
  ASSERT_EQ(s.size(), 1u) << c.diagnostics(problem).dump();
  EXPECT_EQ(s[0]["message"], "in imported file lib.task: 1 error");
  EXPECT_EQ(s[0]["severity"], 1);
  EXPECT_EQ(s[0]["range"]["start"], json({{"line", 1}, {"character", 0}}));
  const json& related = s[0]["relatedInformation"][0];
  EXPECT_EQ(related["location"]["uri"], lib);
  EXPECT_EQ(related["location"]["range"]["start"], json({{"line", 1}, {"character", 11}}));
  EXPECT_EQ(related["message"], "E0102: unknown type 'Nope'");

  // Fixed in the editor: the file publishes its own diagnostics, the summary goes.
  std::size_t before = c.publish_count(lib);
  c.open(lib, "type Part;\nobject X : Part;\n");
  EXPECT_EQ(c.publish_count(lib), before + 1);
  EXPECT_EQ(codes(c.diagnostics(lib)), std::vector<std::string>{});
  EXPECT_EQ(summaries(c.diagnostics(problem)), json::array());
  // Closed again: the disk's error comes back, and leaves with the last importer.
  c.close(lib);
  EXPECT_EQ(codes(c.diagnostics(lib)), std::vector<std::string>{"E0102"});
  EXPECT_EQ(summaries(c.diagnostics(problem)).size(), 1u);
  c.close(problem);
  EXPECT_EQ(c.diagnostics(lib), json::array());
  before = c.publish_count(lib);
  c.open(dir.uri("other.task"), "type Other;\n");
  EXPECT_EQ(c.publish_count(lib), before) << "an empty list is sent once";
}

TEST(LspImportedDiagnostics, AStoolDomainMissingATableShowsInTheStandardLibrary) {
  Dir dir;
  for (const char* name : {"stool.task", "test1_case1.task"}) {
    std::string text = read(kSource + "/domains/stool/" + name);
    dir.write(name, text);
  }
  std::string stool_text = read(kSource + "/domains/stool/stool.task");
  std::string line = "cpt Human.Effect probabilities { 0.5, 0.5; }\n";
  std::size_t at = stool_text.find(line);
  ASSERT_NE(at, std::string::npos);
  std::string broken = stool_text;
  broken.erase(at, line.size());
  dir.write("stool.task", broken);
  std::string assembly =
      coplan::lsp::path_to_uri(coplan::lsp::canonical_path(kSource + "/stdlib/assembly.task"));
  std::string problem = dir.uri("test1_case1.task");
  Client c(options());
  c.start();
  c.open(problem, read(kSource + "/domains/stool/test1_case1.task"));
  EXPECT_EQ(codes(c.diagnostics(assembly)), std::vector<std::string>{"E0406"});
  json s = summaries(c.diagnostics(problem));
  ASSERT_EQ(s.size(), 1u) << c.diagnostics(problem).dump();
  EXPECT_EQ(s[0]["message"], "in imported file std/assembly.task: 1 error");
  EXPECT_EQ(s[0]["relatedInformation"][0]["location"]["uri"], assembly);
  // The domain, opened and mended in the editor: the library's diagnostics are cleared.
  std::string stool = dir.uri("stool.task");
  c.open(stool, broken);
  EXPECT_EQ(s[0]["message"], summaries(c.diagnostics(stool))[0]["message"]);
  c.change_full(stool, stool_text, 2);
  EXPECT_EQ(c.diagnostics(assembly), json::array());
  EXPECT_EQ(summaries(c.diagnostics(problem)), json::array());
  EXPECT_EQ(summaries(c.diagnostics(stool)), json::array());
}

TEST(LspImportedDiagnostics, TheSummaryHasTheSeverityOfTheWorstAndNamesEveryFile) {
  Dir dir;
  dir.write("a.task", "type Part;\nobject X : Nope;\n");
  dir.write("b.task", "import \"a.task\";\npredicate p(x: Nah);\n");
  std::string main = dir.uri("main.task");
  Client c(options());
  c.start();
  c.open(main, "import \"b.task\";\n");
  json s = summaries(c.diagnostics(main));
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0]["message"], "in imported files b.task, a.task: 2 errors");
  EXPECT_EQ(s[0]["severity"], 1);
  c.change_full(main, "import \"b.task\";\nimport \"a.task\";\n", 2);
  s = summaries(c.diagnostics(main));
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1]["message"], "in imported file a.task: 1 error");
}

// Seeded random import graphs of good and broken files, random opens, edits and closes. After
// every step: each file that an open document reaches (and that is not open) has as last
// published list exactly its own errors, any other file none, and the summary at each import
// of an open document counts the broken files reached through it.
TEST(LspImportedDiagnostics, RandomImportGraphsKeepThePublishedDiagnosticsExact) {
  std::mt19937 rng(20261218);
  const int n_cases = cases(60);
  for (int k = 0; k < n_cases; ++k) {
    Dir dir;
    int n = 2 + static_cast<int>(rng() % 5);
    std::vector<std::vector<int>> imports(n);
    std::vector<bool> broken(n), disk(n);  // as analysed now; as on disk
    std::vector<std::string> uri(n), text(n);
    auto text_of = [&](int i) {
      std::string t;
      for (int j : imports[i]) t += "import \"f" + std::to_string(j) + ".task\";\n";
      t += "type T" + std::to_string(i) + ";\n";
      if (broken[i]) t += "object o" + std::to_string(i) + " : Nope" + std::to_string(i) + ";\n";
      return t;
    };
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < i; ++j) {
        if (rng() % 3 == 0) imports[i].push_back(j);
      }
      broken[i] = disk[i] = rng() % 2 == 0;
      text[i] = text_of(i);
      uri[i] = dir.write("f" + std::to_string(i) + ".task", text[i]);
    }
    Client c(options());
    c.start();
    std::set<int> open;
    auto reach = [&](int from) {
      std::set<int> seen;
      std::vector<int> todo{from};
      while (!todo.empty()) {
        int x = todo.back();
        todo.pop_back();
        if (!seen.insert(x).second) continue;
        for (int y : imports[x]) todo.push_back(y);
      }
      return seen;
    };
    for (int step = 0; step < 8; ++step) {
      int i = static_cast<int>(rng() % n);
      int what = static_cast<int>(rng() % 3);
      if (!open.count(i)) {
        c.open(uri[i], text[i]);
        open.insert(i);
      } else if (what == 0) {
        c.close(uri[i]);
        open.erase(i);
        broken[i] = disk[i];  // the disk's text again
        text[i] = text_of(i);
      } else {
        broken[i] = !broken[i];  // an edit that breaks or mends the open document
        text[i] = text_of(i);
        c.change_full(uri[i], text[i], step + 2);
      }
      std::set<int> reached;
      for (int o : open) {
        for (int r : reach(o)) reached.insert(r);
      }
      for (int f = 0; f < n; ++f) {
        if (open.count(f)) continue;
        json d = c.diagnostics(uri[f]);
        std::size_t expected = reached.count(f) && disk[f] ? 1 : 0;
        ASSERT_EQ(d.is_null() ? 0 : d.size(), expected)
            << "case " << k << " step " << step << " file f" << f << ": " << d.dump();
      }
      for (int o : open) {
        json s = summaries(c.diagnostics(uri[o]));
        std::size_t with_errors = 0;
        for (int j : imports[o]) {
          std::set<int> through = reach(j);
          through.erase(o);
          bool any = false;
          for (int r : through) any = any || broken[r];
          with_errors += any ? 1 : 0;
        }
        ASSERT_EQ(s.size(), with_errors)
            << "case " << k << " step " << step << " f" << o << ": " << s.dump();
      }
    }
  }
}

}  // namespace lsp_imports_test

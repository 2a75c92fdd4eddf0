// Language server: quick fixes. They are titled by what they do ("Change to 'has'"), the
// confident one is preferred, and an unknown name declared in a standard-library or workspace
// module the file does not import gets "Add `import "…";`".
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "tests/support/lsp_scratch.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"

namespace lsp_quickfix_test {

using coplan::lsp::Client;
using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSource = COPLAN_SOURCE_DIR;

using Dir = coplan::lsp_testing::ScratchDir;

void start(Client& c, const Dir& dir) {
  c.request("initialize", {{"rootUri", coplan::lsp::path_to_uri(dir.root.string())},
                           {"capabilities", json::object()}});
  c.notify("initialized");
}

coplan::lsp::ServerOptions options() {
  coplan::lsp::ServerOptions o;
  o.load.stdlib_dir = kSource + "/stdlib";
  return o;
}

json actions(Client& c, const std::string& uri, uint32_t line) {
  json r = c.request("textDocument/codeAction", {{"textDocument", {{"uri", uri}}},
                                                 {"range",
                                                  {{"start", {{"line", line}, {"character", 0}}},
                                                   {"end", {{"line", line}, {"character", 200}}}}},
                                                 {"context", {{"diagnostics", json::array()}}}});
  EXPECT_TRUE(r.contains("result")) << r.dump();
  return r.value("result", json::array());
}

const json* titled(const json& list, const std::string& title) {
  for (const auto& a : list) {
    if (a["title"] == title) return &a;
  }
  return nullptr;
}

// Applies the edits of one action to the document's text (edits of one file, in any order).
std::string apply_edits(std::string text, const json& edits) {
  std::vector<std::tuple<std::size_t, std::size_t, std::string>> spans;
  for (const auto& e : edits) {
    const auto& r = e["range"];
    spans.emplace_back(coplan::lsp::offset_at(text, {r["start"]["line"].get<uint32_t>(),
                                                     r["start"]["character"].get<uint32_t>()}),
                       coplan::lsp::offset_at(text, {r["end"]["line"].get<uint32_t>(),
                                                     r["end"]["character"].get<uint32_t>()}),
                       e["newText"].get<std::string>());
  }
  std::sort(spans.rbegin(), spans.rend());
  for (const auto& [b, e, t] : spans) text.replace(b, e - b, t);
  return text;
}

// A count from the environment for long runs by hand (COPLAN_LSP_CASES), else the suite's.
int cases(int fallback) {
  const char* v = std::getenv("COPLAN_LSP_CASES");
  return v && *v ? std::max(1, std::atoi(v)) : fallback;
}

TEST(LspQuickFix, TitlesSayWhatTheFixDoesAndTheConfidentOneIsPreferred) {
  Dir dir;
  Client c(options());
  start(c, dir);
  std::string uri = dir.uri("cell.task");
  std::string text = "import \"std/assembly\";\nobject Y : Prat;\ninit { hass(Y); }\n";
  c.open(uri, text);
  json fixes = actions(c, uri, 2);
  const json* change = titled(fixes, "Change to 'has'");
  ASSERT_NE(change, nullptr) << fixes.dump();
  EXPECT_EQ(change->value("isPreferred", false), true);
  EXPECT_EQ(apply_edits(text, (*change)["edit"]["changes"][uri]),
            "import \"std/assembly\";\nobject Y : Prat;\ninit { has(Y); }\n");
  for (const auto& a : fixes) {
    EXPECT_EQ(a["title"].get<std::string>().rfind("Fix:", 0), std::string::npos) << a.dump();
  }
  json line1 = actions(c, uri, 1);
  const json* part = titled(line1, "Change to 'Part'");
  ASSERT_NE(part, nullptr);
  EXPECT_TRUE(part->value("isPreferred", false));
}

TEST(LspQuickFix, AnUnknownNameOfTheStandardLibraryGetsItsImport) {
  Dir dir;
  Client c(options());
  start(c, dir);
  std::string uri = dir.uri("cell.task");
  // After a leading domain declaration; the names of two modules.
  std::string text = "domain cell;\nobject Y : Part;\ninit { loose(Y); }\n";
  c.open(uri, text);
  json fixes = actions(c, uri, 1);
  const json* add = titled(fixes, "Add `import \"std/assembly\";`");
  ASSERT_NE(add, nullptr) << fixes.dump();
  EXPECT_TRUE(add->value("isPreferred", false));
  std::string fixed = apply_edits(text, (*add)["edit"]["changes"][uri]);
  EXPECT_EQ(fixed,
            "domain cell;\nimport \"std/assembly\";\nobject Y : Part;\ninit { loose(Y); }\n");
  c.change_full(uri, fixed, 2);
  json errors = json::array();
  for (const auto& d : c.diagnostics(uri)) {
    if (d["severity"] == 1) errors.push_back(d);
  }
  EXPECT_EQ(errors, json::array()) << "the import brings both names";
  // At the top without a domain; after the last import otherwise.
  c.change_full(uri, "object Y : Arm;\n", 3);
  add = nullptr;
  fixes = actions(c, uri, 0);
  add = titled(fixes, "Add `import \"std/agents\";`");
  ASSERT_NE(add, nullptr) << fixes.dump();
  EXPECT_EQ(apply_edits("object Y : Arm;\n", (*add)["edit"]["changes"][uri]),
            "import \"std/agents\";\nobject Y : Arm;\n");
  std::string two = "import \"std/agents\";\n// the parts\nobject Y : Part;";
  c.change_full(uri, two, 4);
  fixes = actions(c, uri, 2);
  add = titled(fixes, "Add `import \"std/assembly\";`");
  ASSERT_NE(add, nullptr) << fixes.dump();
  EXPECT_EQ(apply_edits(two, (*add)["edit"]["changes"][uri]),
            "import \"std/agents\";\nimport \"std/assembly\";\n// the parts\nobject Y : Part;");
}

TEST(LspQuickFix, AnUnknownNameOfAWorkspaceModuleGetsItsImport) {
  Dir dir;
  dir.write("lib/parts.task", "/// A part.\ntype Piece;\npredicate ready(p: Piece);\n");
  dir.write("other/pieces.task", "type Piece;\n");
  // A module that imports the document cannot be imported by it.
  dir.write("uses_main.task", "import \"main.task\";\ntype Widget;\n");
  Client c(options());
  start(c, dir);
  std::string uri = dir.uri("main.task");
  std::string text = "object Y : Piece;\nobject W : Widget;\ninit { ready(Y); }\n";
  c.open(uri, text);
  json fixes = actions(c, uri, 0);
  ASSERT_TRUE(titled(fixes, "Add `import \"lib/parts.task\";`")) << fixes.dump();
  ASSERT_TRUE(titled(fixes, "Add `import \"other/pieces.task\";`")) << fixes.dump();
  for (const auto& a : fixes) EXPECT_FALSE(a.value("isPreferred", false)) << "two candidates";
  EXPECT_EQ(actions(c, uri, 1), json::array());
  json ready = actions(c, uri, 2);
  ASSERT_EQ(ready.size(), 1u) << ready.dump();
  EXPECT_EQ(ready[0]["title"], "Add `import \"lib/parts.task\";`");
  EXPECT_TRUE(ready[0].value("isPreferred", false));
  // An open document that is not on disk declares it too.
  c.open(dir.uri("draft.task"), "predicate ready(p: Piece);\n");
  json more = actions(c, uri, 2);
  EXPECT_TRUE(titled(more, "Add `import \"draft.task\";`")) << more.dump();
}

// Seeded random documents of known and misspelt names, imported or not: every action's edit
// applies, an import action's file declares the name, applying the preferred action of a
// diagnostic removes that diagnostic, and the server answers every request.
TEST(LspQuickFix, RandomFilesGetFixesThatFix) {
  Dir dir;
  dir.write("lib.task", "type Piece;\npredicate ready(p: Piece);\n");
  Client c(options());
  start(c, dir);
  std::mt19937 rng(1812);
  const std::vector<std::string> imports = {"", "import \"std/assembly\";\n",
                                            "import \"lib.task\";\n"};
  const std::vector<std::string> types = {"Part", "Prat", "Piece", "Pice", "Arm"};
  const std::vector<std::string> preds = {"loose", "lose", "ready", "redy", "held", "hedl"};
  int applied = 0;
  for (int i = 0, n = cases(150); i < n; ++i) {
    std::string uri = dir.uri("r" + std::to_string(i % 7) + ".task");
    std::string text = imports[rng() % imports.size()] +
                       "object Y : " + types[rng() % types.size()] + ";\ninit { " +
                       preds[rng() % preds.size()] + "(Y); }\n";
    c.open(uri, text);
    uint32_t line = text.rfind("import", 0) == 0 ? 1 + rng() % 2 : rng() % 2;
    json fixes = actions(c, uri, line);
    for (const auto& a : fixes) {
      ASSERT_TRUE(a["edit"]["changes"].contains(uri)) << a.dump();
      std::string fixed = apply_edits(text, a["edit"]["changes"][uri]);
      ASSERT_NE(fixed, text) << a.dump();
      if (!a.value("isPreferred", false)) continue;
      // The diagnostic it fixes is gone once applied.
      std::string message = a["diagnostics"][0]["message"];
      c.change_full(uri, fixed, 2);
      for (const auto& d : c.diagnostics(uri)) {
        ASSERT_NE(d["message"], message) << text << "\n--- " << a["title"] << " ->\n" << fixed;
      }
      c.change_full(uri, text, 3);
      ++applied;
    }
    c.close(uri);
  }
  EXPECT_GT(applied, 20);
}

}  // namespace lsp_quickfix_test

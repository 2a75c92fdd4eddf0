// Language server: document sync (full and incremental, UTF-16 positions), imports with open
// documents taking the place of files on disk, and the published diagnostics.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "compiler/diagnostics/codes.hpp"
#include "tests/support/lsp_scratch.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"

namespace lsp_sync_test {

using coplan::lsp::Client;
using nlohmann::json;
namespace fs = std::filesystem;

// A scratch directory with task files, removed at the end of the test.
using Dir = coplan::lsp_testing::ScratchDir;

const std::string& text_of(Client& c, const std::string& uri) {
  return c.server().documents().find(uri)->text;
}

// The codes of the diagnostics (the summaries at imports have none).
std::vector<std::string> codes(const json& diagnostics) {
  std::vector<std::string> out;
  for (const auto& d : diagnostics) {
    if (d.contains("code")) out.push_back(d["code"]);
  }
  return out;
}

// The errors alone (the lints warn about declarations no test uses).
json errors(const json& diagnostics) {
  json out = json::array();
  for (const auto& d : diagnostics) {
    if (d["severity"] == 1) out.push_back(d);
  }
  return out;
}

TEST(LspSync, FullChangesRepublishDiagnostics) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/full.task";
  c.open(uri, "type Part;\npredicate loose(p: Prt);\n");
  json d = errors(c.diagnostics(uri));
  ASSERT_EQ(d.size(), 1u) << d.dump();
  EXPECT_EQ(d[0]["code"], "E0102");
  EXPECT_EQ(d[0]["severity"], 1);
  EXPECT_EQ(d[0]["source"], "coplan");
  EXPECT_EQ(d[0]["range"]["start"], json({{"line", 1}, {"character", 19}}));
  EXPECT_EQ(d[0]["range"]["end"], json({{"line", 1}, {"character", 22}}));
  EXPECT_EQ(d[0]["codeDescription"]["href"], coplan::diagnostic_doc_url("E0102"));
  c.change_full(uri, "type Part;\npredicate loose(p: Part);\n", 2);
  EXPECT_EQ(errors(c.diagnostics(uri)), json::array());
  EXPECT_EQ(c.received().back()["params"]["version"], 2);
}

TEST(LspSync, IncrementalChangesCountUtf16Units) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/inc.task";
  // U+1F600 is 4 bytes and 2 UTF-16 units; é is 2 bytes and 1 unit.
  c.open(
      uri,
      "type Part;\n/* \xF0\x9F\x98\x80 */ object CF : Part;\n// caf\xC3\xA9\nobject X : Part;\n");
  c.change_range(uri, 1, 16, 1, 18, "LL", 2);
  EXPECT_EQ(
      text_of(c, uri),
      "type Part;\n/* \xF0\x9F\x98\x80 */ object LL : Part;\n// caf\xC3\xA9\nobject X : Part;\n");
  c.change_range(uri, 2, 7, 3, 0, " au lait\n", 3);  // after the é, across a line end
  EXPECT_EQ(text_of(c, uri),
            "type Part;\n/* \xF0\x9F\x98\x80 */ object LL : Part;\n// caf\xC3\xA9 au lait\nobject "
            "X : Part;\n");
  c.change_range(uri, 3, 7, 3, 8, "Y", 4);
  c.change_range(uri, 0, 0, 0, 0, "", 5);  // an empty edit
  EXPECT_EQ(text_of(c, uri),
            "type Part;\n/* \xF0\x9F\x98\x80 */ object LL : Part;\n// caf\xC3\xA9 au lait\nobject "
            "Y : Part;\n");
  EXPECT_EQ(c.diagnostics(uri), json::array());
}

TEST(LspSync, SeveralChangesApplyInOrder) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/multi.task";
  c.open(uri, "type A;\n");
  json range1 = {{"start", {{"line", 0}, {"character", 5}}},
                 {"end", {{"line", 0}, {"character", 6}}}};
  json range2 = {{"start", {{"line", 1}, {"character", 0}}},
                 {"end", {{"line", 1}, {"character", 0}}}};
  c.notify("textDocument/didChange",
           {{"textDocument", {{"uri", uri}, {"version", 2}}},
            {"contentChanges", json::array({{{"range", range1}, {"text", "Bee"}},
                                            {{"range", range2}, {"text", "type C : Bee;\n"}}})}});
  EXPECT_EQ(text_of(c, uri), "type Bee;\ntype C : Bee;\n");
}

TEST(LspSync, ChangesToUnknownDocumentsAreIgnored) {
  Client c;
  c.start();
  c.change_full("file:///tmp/never.task", "type T;", 2);
  c.change_range("file:///tmp/never.task", 5, 5, 9, 9, "x", 3);
  EXPECT_EQ(c.publish_count("file:///tmp/never.task"), 0u);
  EXPECT_EQ(c.server().documents().find("file:///tmp/never.task"), nullptr);
}

TEST(LspSync, PositionsPastTheEndClamp) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/clamp.task";
  c.open(uri, "type A;\n");
  c.change_range(uri, 0, 99, 7, 3, "\ntype B;", 2);
  EXPECT_EQ(text_of(c, uri), "type A;\ntype B;");
}

TEST(LspDiagnostics, NotesBecomeRelatedInformation) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/dup.task";
  c.open(uri, "type Part;\ntype Part;\n");
  json d = errors(c.diagnostics(uri));
  ASSERT_EQ(d.size(), 1u) << d.dump();
  EXPECT_EQ(d[0]["code"], "E0103");
  EXPECT_EQ(d[0]["range"]["start"]["line"], 1);
  ASSERT_EQ(d[0]["relatedInformation"].size(), 1u) << d.dump();
  const json& rel = d[0]["relatedInformation"][0];
  EXPECT_EQ(rel["message"], "previous declaration is here");
  EXPECT_EQ(rel["location"]["uri"], uri);
  EXPECT_EQ(rel["location"]["range"]["start"], json({{"line", 0}, {"character", 5}}));
}

TEST(LspDiagnostics, WarningsHaveSeverityTwo) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/warn.task";
  c.open(
      uri,
      "type Part;\npredicate p(x: Part);\noperator o(x: Part, y: Part) by x {\n  pre p(x);\n}\n");
  bool warning = false;
  for (const auto& d : c.diagnostics(uri)) {
    if (d["code"].get<std::string>()[0] == 'W') {
      warning = true;
      EXPECT_EQ(d["severity"], 2);
    }
  }
  EXPECT_TRUE(warning) << c.diagnostics(uri).dump();
}

TEST(LspDiagnostics, ClearedOnClose) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/close.task";
  c.open(uri, "type ;\n");
  EXPECT_FALSE(c.diagnostics(uri).empty());
  c.close(uri);
  EXPECT_EQ(c.diagnostics(uri), json::array());
}

TEST(LspDiagnostics, InvalidUtf8IsReportedAsE0003) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/bad.task";
  c.open(uri, "type A;\n// \xFF\xFE\ntype B;\n");
  json d = c.diagnostics(uri);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0]["code"], "E0003");
  EXPECT_EQ(d[0]["range"]["start"]["line"], 1);
  json r = c.request("textDocument/hover", coplan::lsp::at(uri, 0, 5));
  EXPECT_TRUE(r["result"].is_null());
  EXPECT_EQ(c.request("textDocument/formatting", {{"textDocument", {{"uri", uri}}}})["result"],
            json::array());
}

TEST(LspImports, OpenDocumentsOverrideDiskAndDependentsAreRechecked) {
  Dir dir;
  std::string lib = dir.write("lib.task", "type Part;\npredicate loose(p: Part);\n");
  std::string main =
      dir.write("main.task", "import \"lib.task\";\ninit { loose(X); }\nobject X : Part;\n");
  Client c;
  c.start();
  c.open(main, "import \"lib.task\";\nobject X : Part;\ninit { loose(X); }\n");
  EXPECT_EQ(c.diagnostics(main), json::array());
  // The library, opened and edited in the editor: main is checked against the open text.
  c.open(lib, "type Part;\npredicate loose(p: Part);\n");
  c.change_full(lib, "type Part;\npredicate free(p: Part);\n", 2);
  EXPECT_EQ(codes(c.diagnostics(main)), std::vector<std::string>{"E0102"});
  EXPECT_EQ(errors(c.diagnostics(lib)), json::array());
  c.change_range(lib, 1, 10, 1, 14, "loose", 3);
  EXPECT_EQ(c.diagnostics(main), json::array());
  // Closed: main is checked against the disk again.
  c.change_full(lib, "type Part;\n", 4);
  EXPECT_EQ(codes(c.diagnostics(main)), std::vector<std::string>{"E0102"});
  c.close(lib);
  EXPECT_EQ(c.diagnostics(main), json::array());
}

TEST(LspImports, TransitiveImportsAreRechecked) {
  Dir dir;
  std::string c_uri = dir.write("c.task", "type Part;\n");
  dir.write("b.task", "import \"c.task\";\npredicate loose(p: Part);\n");
  std::string a_uri = dir.write("a.task", "import \"b.task\";\n");
  Client c;
  c.start();
  c.open(a_uri, "import \"b.task\";\nobject X : Part;\ninit { loose(X); }\n");
  EXPECT_EQ(c.diagnostics(a_uri), json::array());
  c.open(c_uri, "type Part;\n");
  c.change_full(c_uri, "type Piece;\n", 2);
  std::vector<std::string> expected = {"E0102"};
  EXPECT_EQ(codes(c.diagnostics(a_uri)), expected) << c.diagnostics(a_uri).dump();
}

TEST(LspImports, ImportedErrorsGoToTheirFileWithASummaryAtTheImport) {
  Dir dir;
  std::string broken = dir.write("broken.task", "type Part;\npredicate p(x: Nope);\n");
  std::string main = dir.uri("main.task");
  Client c;
  c.start();
  c.open(main, "import \"broken.task\";\nobject X : Part;\n");
  ASSERT_EQ(c.diagnostics(main).size(), 1u) << c.diagnostics(main).dump();
  EXPECT_EQ(c.diagnostics(main)[0]["message"], "in imported file broken.task: 1 error");
  EXPECT_EQ(codes(c.diagnostics(broken)), std::vector<std::string>{"E0102"});
}

TEST(LspImports, StandardLibraryImportsResolve) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/uses_std.task";
  c.open(uri, "import \"std/assembly\";\nobject X : Part;\ninit { loose(X); }\n");
  EXPECT_EQ(c.diagnostics(uri), json::array()) << c.diagnostics(uri).dump();
  c.change_full(uri, "import \"std/nothing\";\n", 2);
  EXPECT_EQ(codes(c.diagnostics(uri)), std::vector<std::string>{"E0101"});
}

}  // namespace lsp_sync_test

// Language server: hover, definition, references, highlights, symbols, formatting, completion
// and rename, on a small domain with non-ASCII names and comments.
#include <gtest/gtest.h>

#include "compiler/driver/frontend.hpp"
#include "compiler/format/formatter.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"

namespace lsp_features_test {

using coplan::lsp::at;
using coplan::lsp::Client;
using nlohmann::json;

const char* const kUri = "file:///tmp/lsp-features/domain.task";

const std::string kDomain = R"(/// A part to assemble.
type Part;
type Place = { workspace, table };
kind Arm;
/* 😀 */ object CF : Part;
object café : Part;
agent left : Arm;
/// Where the part lies.
state position(p: Part) : Place;
/// The part is loose.
predicate loose(p: Part);
predicate holding(a: Arm, p: Part);
/// Grab a part.
operator get(a: Arm, p: Part) by a {
  pre loose(p) and position(p) == table;
  effect {
    holding(a, p);
    not loose(p);
  }
  variant Robot.Action given Effect = Got among { Grab, Pass };
}
/// Fetch a part.
task fetch(p: Part);
method fetch_one for fetch(p) {
  vars a: Arm;
  do {
    get(a, p);
  }
}
bn Robot {
  /// What the robot does.
  node Action { Grab, Pass } given Effect;
  node Effect { Got, Passed };
  cpt Effect probabilities { 0.5, 0.5; }
  cpt Action probabilities {
    Got: 0.9, 0.1;
    Passed: 0.2, 0.8;
  }
}
init {
  loose(CF);
  loose(café);
  position(CF) = table;
}
)";

// The LSP position of the n-th occurrence of `needle` (plus `shift` UTF-16 units).
json pos(const std::string& text, const std::string& needle, int n = 0, uint32_t shift = 0) {
  std::size_t at_byte = text.find(needle);
  while (n-- > 0) at_byte = text.find(needle, at_byte + 1);
  auto p = coplan::lsp::position_at(text, at_byte);
  return {{"line", p.line}, {"character", p.character + shift}};
}

json params_at(const std::string& text, const std::string& needle, int n = 0, uint32_t shift = 0) {
  return {{"textDocument", {{"uri", kUri}}}, {"position", pos(text, needle, n, shift)}};
}

class LspFeatures : public ::testing::Test {
 protected:
  void SetUp() override {
    c.start();
    c.open(kUri, kDomain);
    ASSERT_EQ(c.diagnostics(kUri), json::array()) << c.diagnostics(kUri).dump(1);
  }
  json result(const std::string& method, const json& params) {
    json r = c.request(method, params);
    EXPECT_TRUE(r.contains("result")) << r.dump();
    return r["result"];
  }
  std::string hover_text(const std::string& needle, int n = 0) {
    json h = result("textDocument/hover", params_at(kDomain, needle, n, 1));
    return h.is_null() ? "" : h["contents"]["value"].get<std::string>();
  }
  std::vector<std::string> labels(const std::string& text, const std::string& needle) {
    c.change_full(kUri, text, ++version);
    std::size_t b = text.rfind(needle) + needle.size();
    auto p = coplan::lsp::position_at(text, b);
    json r = result("textDocument/completion", at(kUri, p.line, p.character));
    std::vector<std::string> out;
    for (const auto& item : r["items"]) out.push_back(item["label"]);
    return out;
  }
  static bool has(const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  }
  Client c;
  long long version = 1;
};

TEST_F(LspFeatures, HoverShowsSignatureAndDocComment) {
  std::string h = hover_text("loose(CF)");
  EXPECT_NE(h.find("predicate loose(p: Part)"), std::string::npos) << h;
  EXPECT_NE(h.find("The part is loose."), std::string::npos) << h;
}

TEST_F(LspFeatures, HoverOnOperatorShowsPreconditionsAndEffects) {
  std::string h = hover_text("get(a, p)");
  EXPECT_NE(h.find("operator get(a: Arm, p: Part) by a"), std::string::npos) << h;
  EXPECT_NE(h.find("Grab a part."), std::string::npos) << h;
  EXPECT_NE(h.find("loose(p) and position(p) == table"), std::string::npos) << h;
  EXPECT_NE(h.find("holding(a, p);"), std::string::npos) << h;
  EXPECT_NE(h.find("not loose(p);"), std::string::npos) << h;
}

TEST_F(LspFeatures, HoverOnNodeShowsValuesAndParents) {
  std::string h = hover_text("Action given");
  EXPECT_NE(h.find("What the robot does."), std::string::npos) << h;
  EXPECT_NE(h.find("**values** Grab, Pass"), std::string::npos) << h;
  EXPECT_NE(h.find("**parents** Effect"), std::string::npos) << h;
}

TEST_F(LspFeatures, HoverOnVariableShowsItsType) {
  EXPECT_NE(hover_text("p) and").find("p: Part"), std::string::npos);
  std::string h = hover_text("p);\n  }\n}\nbn");  // the method argument, typed by the task
  EXPECT_NE(h.find("p: Part"), std::string::npos) << h;
}

TEST_F(LspFeatures, HoverAfterAnEmojiAndOnNonAsciiNames) {
  json h = result("textDocument/hover", at(kUri, 4, 16));  // CF: 18 bytes, 16 units in
  ASSERT_FALSE(h.is_null());
  EXPECT_NE(h["contents"]["value"].get<std::string>().find("object CF : Part"), std::string::npos);
  EXPECT_EQ(h["range"]["start"], json({{"line", 4}, {"character", 16}}));
  EXPECT_EQ(h["range"]["end"], json({{"line", 4}, {"character", 18}}));
  json d = result("textDocument/definition", params_at(kDomain, "café)"));
  EXPECT_EQ(d["range"]["start"], json({{"line", 5}, {"character", 7}}));
  EXPECT_EQ(d["range"]["end"], json({{"line", 5}, {"character", 11}}));
}

TEST_F(LspFeatures, DefinitionJumpsToTheDeclaration) {
  json d = result("textDocument/definition", params_at(kDomain, "loose(CF)"));
  EXPECT_EQ(d["uri"], kUri);
  EXPECT_EQ(d["range"]["start"], json({{"line", 10}, {"character", 10}}));
  d = result("textDocument/definition", params_at(kDomain, "CF)"));
  EXPECT_EQ(d["range"]["start"], json({{"line", 4}, {"character", 16}}));
  d = result("textDocument/definition", params_at(kDomain, "Got among"));
  EXPECT_EQ(d["range"]["start"], pos(kDomain, "Got,"));
  d = result("textDocument/definition", params_at(kDomain, "Action given Effect = "));
  EXPECT_EQ(d["range"]["start"], pos(kDomain, "Action {"));
  d = result("textDocument/definition", params_at(kDomain, "p) and"));
  EXPECT_EQ(d["range"]["start"], pos(kDomain, "p: Part) by"));
  EXPECT_TRUE(result("textDocument/definition", at(kUri, 1, 0))["result"].is_null());
}

TEST_F(LspFeatures, ReferencesHonourIncludeDeclaration) {
  json p = params_at(kDomain, "loose(p: Part)", 0, 0);
  p["context"] = {{"includeDeclaration", true}};
  EXPECT_EQ(result("textDocument/references", p).size(), 5u);
  p["context"]["includeDeclaration"] = false;
  json refs = result("textDocument/references", p);
  EXPECT_EQ(refs.size(), 4u);
  for (const auto& r : refs) EXPECT_NE(r["range"]["start"]["line"], 10);
}

TEST_F(LspFeatures, HighlightsMarkTheDeclarationAsWrite) {
  json h = result("textDocument/documentHighlight", params_at(kDomain, "a: Arm, p: Part) by"));
  ASSERT_EQ(h.size(), 3u) << h.dump();  // a: Arm, by a, holding(a, p)
  EXPECT_EQ(h[0]["kind"], 3);
  EXPECT_EQ(h[1]["kind"], 2);
}

TEST_F(LspFeatures, DocumentSymbolsAreHierarchical) {
  json s = result("textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}});
  auto find = [&](const std::string& name) {
    for (const auto& x : s) {
      if (x["name"] == name) return x;
    }
    return json();
  };
  json op = find("get");
  ASSERT_FALSE(op.is_null()) << s.dump();
  EXPECT_EQ(op["kind"], 12);
  ASSERT_EQ(op["children"].size(), 2u);
  EXPECT_EQ(op["children"][0]["name"], "a");
  EXPECT_EQ(op["children"][1]["detail"], "Part");
  json bn = find("Robot");
  ASSERT_EQ(bn["children"].size(), 2u);
  EXPECT_EQ(bn["children"][0]["name"], "Action");
  EXPECT_EQ(bn["children"][0]["children"].size(), 2u);
  EXPECT_EQ(find("Place")["children"].size(), 2u);
  EXPECT_EQ(find("CF")["selectionRange"]["start"], json({{"line", 4}, {"character", 16}}));
  EXPECT_FALSE(find("café").is_null());
  EXPECT_FALSE(find("fetch_one").is_null());
}

TEST_F(LspFeatures, FormattingUsesTheCanonicalFormatter) {
  json edits = result(
      "textDocument/formatting",
      {{"textDocument", {{"uri", kUri}}}, {"options", {{"tabSize", 2}, {"insertSpaces", true}}}});
  ASSERT_EQ(edits.size(), 1u);
  auto r = coplan::run_front_end_texts({{"x.task", kDomain}}, {});
  std::string expected = coplan::format_module(r.program->modules[0], kDomain);
  EXPECT_EQ(edits[0]["newText"], expected);
  EXPECT_EQ(edits[0]["range"]["start"], json({{"line", 0}, {"character", 0}}));
  c.change_full(kUri, expected, 2);
  EXPECT_EQ(result("textDocument/formatting", {{"textDocument", {{"uri", kUri}}}}), json::array());
}

TEST_F(LspFeatures, FormattingRefusesFilesWithSyntaxErrors) {
  c.change_full(kUri, "type Part\npredicate   p(x: Part);\n", 2);
  EXPECT_EQ(result("textDocument/formatting", {{"textDocument", {{"uri", kUri}}}}), json::array());
}

TEST_F(LspFeatures, CompletionAfterByOffersParameters) {
  auto l = labels(kDomain + "operator put(x: Arm, y: Part) by ", ") by ");
  EXPECT_TRUE(has(l, "x"));
  EXPECT_TRUE(has(l, "y"));
  EXPECT_FALSE(has(l, "loose"));
}

TEST_F(LspFeatures, CompletionInDoBlocksOffersTasksAndOperators) {
  std::string text = kDomain + "method m2 for fetch(p) {\n  do {\n    \n  }\n}\n";
  auto l = labels(text, "do {\n    ");
  EXPECT_TRUE(has(l, "get"));
  EXPECT_TRUE(has(l, "fetch"));
  EXPECT_FALSE(has(l, "loose"));
}

TEST_F(LspFeatures, CompletionAfterNetworkDotOffersNodes) {
  std::string text = kDomain + "task t2(p: Part) choose Robot.";
  auto l = labels(text, "choose Robot.");
  EXPECT_EQ(l, (std::vector<std::string>{"Action", "Effect"}));
}

TEST_F(LspFeatures, CompletionInFormulasOffersPredicatesAndVariables) {
  std::string text =
      kDomain + "operator put(x: Arm, y: Part) by x {\n  pre holding(x, y) and \n}\n";
  auto l = labels(text, "pre holding(x, y) and ");
  EXPECT_TRUE(has(l, "loose"));
  EXPECT_TRUE(has(l, "position"));
  EXPECT_TRUE(has(l, "x"));
  EXPECT_TRUE(has(l, "CF"));
  EXPECT_FALSE(has(l, "fetch"));
}

TEST_F(LspFeatures, CompletionAfterColonOffersTypes) {
  auto l = labels(kDomain + "predicate near(x: ", "near(x: ");
  EXPECT_TRUE(has(l, "Part"));
  EXPECT_TRUE(has(l, "Arm"));
  EXPECT_FALSE(has(l, "loose"));
}

TEST_F(LspFeatures, CompletionOffersKeywordsOfThePlace) {
  EXPECT_TRUE(has(labels(kDomain + "\n", kDomain), "operator"));
  auto l = labels(kDomain + "operator put(x: Arm) by x {\n  \n}\n", "by x {\n  ");
  EXPECT_TRUE(has(l, "pre"));
  EXPECT_TRUE(has(l, "effect"));
  EXPECT_FALSE(has(l, "operator"));
}

TEST_F(LspFeatures, PrepareRenameGivesTheNameRange) {
  json r = result("textDocument/prepareRename", params_at(kDomain, "loose(CF)", 0, 2));
  EXPECT_EQ(r["placeholder"], "loose");
  EXPECT_EQ(r["range"]["start"], pos(kDomain, "loose(CF)"));
  EXPECT_TRUE(result("textDocument/prepareRename", at(kUri, 0, 3)).is_null());  // a comment
}

TEST_F(LspFeatures, RenameEditsEveryOccurrence) {
  json p = params_at(kDomain, "loose(CF)");
  p["newName"] = "free";
  json edit = result("textDocument/rename", p);
  ASSERT_EQ(edit["changes"][kUri].size(), 5u) << edit.dump();
  for (const auto& e : edit["changes"][kUri]) EXPECT_EQ(e["newText"], "free");
}

TEST_F(LspFeatures, RenameRefusesInvalidNames) {
  json p = params_at(kDomain, "loose(CF)");
  for (const char* bad : {"", "and", "operator", "9lives", "a b"}) {
    p["newName"] = bad;
    json r = c.request("textDocument/rename", p);
    ASSERT_TRUE(r.contains("error")) << bad;
  }
  p["newName"] = "frei_ü";
  EXPECT_TRUE(c.request("textDocument/rename", p).contains("result"));
}

TEST(LspCrossFile, RenameAndReferencesCoverOpenDocumentsAndImports) {
  Client c;
  c.start();
  std::string lib = "file:///tmp/lsp-cross/lib.task", a = "file:///tmp/lsp-cross/a.task",
              b = "file:///tmp/lsp-cross/b.task";
  c.open(lib, "type Part;\npredicate loose(p: Part);\n");
  c.open(a, "import \"lib.task\";\nobject X : Part;\ninit { loose(X); }\n");
  c.open(b, "import \"lib.task\";\nobject Y : Part;\ninit { loose(Y); loose(Y); }\n");
  json p = at(a, 2, 8);
  p["newName"] = "free";
  json r = c.request("textDocument/rename", p)["result"];
  EXPECT_EQ(r["changes"][lib].size(), 1u) << r.dump();
  EXPECT_EQ(r["changes"][a].size(), 1u);
  EXPECT_EQ(r["changes"][b].size(), 2u);
  json q = at(lib, 1, 11);
  q["context"] = {{"includeDeclaration", false}};
  EXPECT_EQ(c.request("textDocument/references", q)["result"].size(), 3u);
  json d = c.request("textDocument/definition", at(b, 2, 9))["result"];
  EXPECT_EQ(d["uri"], lib);
  EXPECT_EQ(d["range"]["start"], json({{"line", 1}, {"character", 10}}));
}

TEST(LspCodeActions, FixItsBecomeQuickFixes) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/fix.task";
  c.open(uri, "type Part;\npredicate loose(p: Prat);\n");
  json r = c.request(
      "textDocument/codeAction",
      {{"textDocument", {{"uri", uri}}},
       {"range",
        {{"start", {{"line", 1}, {"character", 0}}}, {"end", {{"line", 1}, {"character", 30}}}}},
       {"context", {{"diagnostics", json::array()}}}});
  ASSERT_TRUE(r.contains("result")) << r.dump();
  for (const auto& action : r["result"]) {
    EXPECT_EQ(action["kind"], "quickfix");
    EXPECT_TRUE(action["edit"]["changes"].contains(uri));
  }
}

}  // namespace lsp_features_test

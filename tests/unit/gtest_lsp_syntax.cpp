// Language server: the requests answered from the syntax tree alone — folding ranges, document
// links on import paths, definition on an import path, semantic tokens — on a fixed document
// and, for their invariants, on seeded random edits of it.
#include <gtest/gtest.h>

#include <random>

#include "tests/support/lsp_scratch.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"

namespace lsp_syntax_test {

using coplan::lsp::Client;
using nlohmann::json;

std::size_t cases(std::size_t in_suite) {
  const char* env = std::getenv("COPLAN_LSP_CASES");
  return env ? std::strtoul(env, nullptr, 10) : in_suite;
}

const std::string kText = R"(// Two comment lines
// fold together.
import "std/assembly";
import "net.task";
import "missing";
/// Ready to mount.
predicate ready(p: Part,
                q: Part);
operator mount(a: Arm, p: Part) by a {
  pre ready(p, p) and holding(a, p);
  effect {
    not ready(p, p);
  }
  duration 2.5;
}
/* A block
   comment. */
bn Grip2 {
  node Done { Yes, No };
}
)";

json doc(const std::string& uri) {
  return {{"textDocument", {{"uri", uri}}}};
}

std::set<std::tuple<int, int, std::string>> folds(const json& result) {
  std::set<std::tuple<int, int, std::string>> out;
  for (const auto& r : result) {
    out.emplace(r["startLine"], r["endLine"], r.value("kind", ""));
  }
  return out;
}

TEST(LspSyntax, CapabilitiesAreAdvertised) {
  Client c;
  json caps = c.start()["result"]["capabilities"];
  EXPECT_EQ(caps["foldingRangeProvider"], true);
  EXPECT_EQ(caps["documentLinkProvider"]["resolveProvider"], false);
  EXPECT_EQ(caps["semanticTokensProvider"]["full"], true);
  EXPECT_EQ(caps["semanticTokensProvider"]["legend"]["tokenTypes"].size(),
            coplan::lsp::semantic_token_types().size());
}

TEST(LspSyntax, FoldingRanges) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/coplan-syntax/fold.task";
  c.open(uri, kText);
  auto f = folds(c.request("textDocument/foldingRange", doc(uri))["result"]);
  EXPECT_TRUE(f.count({0, 1, "comment"}));
  EXPECT_TRUE(f.count({2, 4, "imports"}));
  EXPECT_TRUE(f.count({6, 7, ""}));    // predicate ready over two lines
  EXPECT_TRUE(f.count({8, 13, ""}));   // operator mount, up to the line before its `}`
  EXPECT_TRUE(f.count({10, 11, ""}));  // effect { }
  EXPECT_TRUE(f.count({15, 16, "comment"}));
  EXPECT_TRUE(f.count({17, 18, ""}));
  for (const auto& [s, e, k] : f) EXPECT_LT(s, e);
}

TEST(LspSyntax, DocumentLinksAndDefinitionOfImports) {
  coplan::lsp_testing::ScratchDir dir;
  dir.write("net.task", "bn Grip { node Effect { Got, Lost }; }\n");
  std::string uri = dir.write("cell.task", kText);
  Client c;
  c.start();
  c.open(uri, kText);
  json links = c.request("textDocument/documentLink", doc(uri))["result"];
  ASSERT_EQ(links.size(), 2u) << links.dump();  // "missing" is not there
  EXPECT_EQ(links[0]["range"]["start"], json({{"line", 2}, {"character", 8}}));
  EXPECT_EQ(links[0]["range"]["end"], json({{"line", 2}, {"character", 20}}));
  EXPECT_NE(links[0]["target"].get<std::string>().find("assembly.task"), std::string::npos);
  EXPECT_EQ(links[1]["target"], dir.uri("net.task"));
  json def = c.request("textDocument/definition", coplan::lsp::at(uri, 3, 10))["result"];
  EXPECT_EQ(def["uri"], dir.uri("net.task"));
  EXPECT_EQ(def["range"]["start"], json({{"line", 0}, {"character", 0}}));
  EXPECT_TRUE(
      c.request("textDocument/definition", coplan::lsp::at(uri, 4, 10))["result"].is_null());
}

struct Token {
  uint32_t line, character, length, type, modifiers;
};

std::vector<Token> decode(const json& data) {
  std::vector<Token> out;
  uint32_t line = 0, character = 0;
  for (std::size_t i = 0; i + 4 < data.size(); i += 5) {
    uint32_t dl = data[i], dc = data[i + 1];
    line += dl;
    character = dl ? dc : character + dc;
    out.push_back({line, character, data[i + 2], data[i + 3], data[i + 4]});
  }
  return out;
}

std::string token_text(const std::string& text, const Token& t) {
  std::size_t b = coplan::lsp::offset_at(text, {t.line, t.character});
  std::size_t e = coplan::lsp::offset_at(text, {t.line, t.character + t.length});
  return text.substr(b, e - b);
}

std::string type_name(const Token& t) {
  return coplan::lsp::semantic_token_types().at(t.type);
}

TEST(LspSyntax, SemanticTokens) {
  Client c;
  c.start();
  std::string uri = "file:///tmp/coplan-syntax/tokens.task";
  c.open(uri, kText);
  json r = c.request("textDocument/semanticTokens/full", doc(uri))["result"];
  auto tokens = decode(r["data"]);
  std::map<std::string, std::string> kind_of;  // text -> type of its first token
  std::set<std::string> declared;
  for (const auto& t : tokens) {
    std::string text = token_text(kText, t);
    kind_of.emplace(text, type_name(t));
    if (t.modifiers & 1) declared.insert(text);
  }
  EXPECT_EQ(kind_of["import"], "keyword");
  EXPECT_EQ(kind_of["operator"], "keyword");
  EXPECT_EQ(kind_of["\"std/assembly\""], "string");
  EXPECT_EQ(kind_of["ready"], "function");
  EXPECT_EQ(kind_of["mount"], "function");
  EXPECT_EQ(kind_of["p"], "parameter");
  EXPECT_EQ(kind_of["2.5"], "number");
  EXPECT_EQ(kind_of["Grip2"], "namespace");
  EXPECT_EQ(kind_of["Done"], "property");
  EXPECT_EQ(kind_of["Yes"], "enumMember");
  EXPECT_EQ(kind_of["/// Ready to mount."], "comment");
  EXPECT_EQ(kind_of["   comment. */"], "comment");  // a block comment, one token per line
  EXPECT_TRUE(declared.count("mount"));
  EXPECT_TRUE(declared.count("Yes"));
}

// Random edits (bytes deleted, inserted, replaced) of a document.
std::string mutate(std::string text, std::mt19937& rng) {
  static const std::vector<std::string> pieces = {
      "\"", "\\", "\t", "é",  "😀",  "\xff", "x",         ";",   "}",    "{",
      "(",  ")",  "/*", "*/", "//", "\n",   "import \"", "0.5", "\r\n", "///"};
  int edits = 1 + static_cast<int>(rng() % 6);
  for (int e = 0; e < edits && !text.empty(); ++e) {
    std::size_t at = rng() % text.size();
    switch (rng() % 3) {
      case 0:
        text.erase(at, 1 + rng() % 12);
        break;
      case 1:
        text.insert(at, pieces[rng() % pieces.size()]);
        break;
      default:
        text.replace(at, 1, pieces[rng() % pieces.size()]);
    }
  }
  return text;
}

TEST(LspSyntax, RandomEditsKeepTheInvariants) {
  // Whatever the text: folds open before they close and lie inside the file; tokens are in
  // order, do not overlap, stay on their line and are of a type of the legend; no request
  // fails.
  std::mt19937 rng(4242);
  std::string uri = "file:///tmp/coplan-syntax/random.task";
  Client c;
  c.start();
  c.open(uri, kText);
  for (std::size_t n = 0; n < cases(300); ++n) {
    std::string text = mutate(kText, rng);
    c.change_full(uri, text, static_cast<long long>(n) + 2);
    uint32_t lines = coplan::lsp::position_at(text, text.size()).line;
    json f = c.request("textDocument/foldingRange", doc(uri));
    ASSERT_TRUE(f.contains("result")) << f.dump();
    for (const auto& r : f["result"]) {
      EXPECT_LT(r["startLine"].get<uint32_t>(), r["endLine"].get<uint32_t>());
      EXPECT_LE(r["endLine"].get<uint32_t>(), lines);
    }
    json s = c.request("textDocument/semanticTokens/full", doc(uri));
    ASSERT_TRUE(s.contains("result")) << s.dump();
    auto tokens = decode(s["result"]["data"]);
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      const Token& t = tokens[i];
      EXPECT_GT(t.length, 0u);
      EXPECT_LT(t.type, coplan::lsp::semantic_token_types().size());
      EXPECT_EQ(token_text(text, t).find('\n'), std::string::npos);
      if (i > 0) {
        const Token& p = tokens[i - 1];
        EXPECT_TRUE(p.line < t.line || p.character + p.length <= t.character) << text;
      }
    }
    ASSERT_TRUE(c.request("textDocument/documentLink", doc(uri)).contains("result"));
  }
}

}  // namespace lsp_syntax_test

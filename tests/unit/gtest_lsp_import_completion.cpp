// Language server: completion of module paths inside the string of an `import`: the standard
// library's modules as `std/…`, the workspace's and the open documents' relative to the file.
#include <gtest/gtest.h>

#include "tests/support/lsp_scratch.hpp"
#include "tools/lsp/client.hpp"

namespace lsp_import_completion_test {

using coplan::lsp::Client;
using nlohmann::json;

std::set<std::string> labels(const json& response) {
  std::set<std::string> out;
  for (const auto& item : response["result"]["items"]) out.insert(item["label"]);
  return out;
}

struct Workspace {
  coplan::lsp_testing::ScratchDir dir;
  Client c;
  std::string uri;

  explicit Workspace(const std::string& text) {
    dir.write("domain.task", "domain cell;\ntype Part;\n");
    dir.write("problems/one.task", "import \"../domain\";\n");
    uri = dir.write("cell.task", text);
    c.request("initialize", {{"processId", nullptr},
                             {"rootUri", coplan::lsp::path_to_uri(dir.root.string())},
                             {"capabilities", json::object()}});
    c.notify("initialized");
    c.open(uri, text);
  }
};

TEST(LspImportCompletion, ModulesAfterTheQuote) {
  Workspace w("import \"\n");
  json r = w.c.request("textDocument/completion", coplan::lsp::at(w.uri, 0, 8));
  auto l = labels(r);
  EXPECT_TRUE(l.count("std/assembly")) << r.dump();
  EXPECT_TRUE(l.count("domain"));
  EXPECT_TRUE(l.count("problems/one"));
  EXPECT_FALSE(l.count("cell"));  // not itself
  for (const auto& item : r["result"]["items"]) {
    EXPECT_EQ(item["textEdit"]["range"]["start"], json({{"line", 0}, {"character", 8}}));
    EXPECT_EQ(item["textEdit"]["newText"], item["label"]);
  }
}

TEST(LspImportCompletion, StandardLibraryAfterStd) {
  Workspace w("domain x;\n  import \"std/as\";\n");
  json r = w.c.request("textDocument/completion", coplan::lsp::at(w.uri, 1, 16));
  auto l = labels(r);
  ASSERT_FALSE(l.empty()) << r.dump();
  for (const auto& s : l) EXPECT_EQ(s.rfind("std/as", 0), 0u) << s;
  EXPECT_TRUE(l.count("std/assembly"));
  // The edit replaces what was typed since the quote.
  const json& edit = r["result"]["items"][0]["textEdit"];
  EXPECT_EQ(edit["range"]["start"], json({{"line", 1}, {"character", 10}}));
  EXPECT_EQ(edit["range"]["end"], json({{"line", 1}, {"character", 16}}));
}

TEST(LspImportCompletion, RelativeToTheImportingFile) {
  coplan::lsp_testing::ScratchDir dir;
  dir.write("domain.task", "domain cell;\n");
  std::string uri = dir.write("problems/two.task", "import \"\n");
  Client c;
  c.request("initialize", {{"processId", nullptr},
                           {"rootUri", coplan::lsp::path_to_uri(dir.root.string())},
                           {"capabilities", json::object()}});
  c.notify("initialized");
  c.open(uri, "import \"\n");
  auto l = labels(c.request("textDocument/completion", coplan::lsp::at(uri, 0, 8)));
  EXPECT_TRUE(l.count("../domain"));
}

TEST(LspImportCompletion, QuoteAndSlashTriggerNothingElsewhere) {
  Workspace w("// a comment /\ntype Part;\n");
  json params = coplan::lsp::at(w.uri, 0, 14);
  params["context"] = {{"triggerKind", 2}, {"triggerCharacter", "/"}};
  EXPECT_TRUE(labels(w.c.request("textDocument/completion", params)).empty());
}

}  // namespace lsp_import_completion_test

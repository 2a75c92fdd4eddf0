// Language server: completion by what the place expects — the values of a node after
// `given Node =` and after a method's `case`, and operators and tasks with a snippet of their
// parameters and their doc comment.
#include <gtest/gtest.h>

#include "tools/lsp/client.hpp"

namespace lsp_typed_completion_test {

using coplan::lsp::Client;
using nlohmann::json;

const std::string kUri = "file:///tmp/coplan-typed-completion/cell.task";

std::set<std::string> labels(const json& response) {
  std::set<std::string> out;
  for (const auto& item : response["result"]["items"]) out.insert(item["label"]);
  return out;
}

const json* item(const json& response, const std::string& label) {
  for (const auto& i : response["result"]["items"]) {
    if (i["label"] == label) return &i;
  }
  return nullptr;
}

json complete(Client& c, const std::string& text, uint32_t line, uint32_t character) {
  c.change_full(kUri, text, static_cast<long long>(c.received().size()) + 2);
  return c.request("textDocument/completion", coplan::lsp::at(kUri, line, character));
}

void start(Client& c, bool snippets) {
  json caps = json::object();
  if (snippets)
    caps = {{"textDocument", {{"completion", {{"completionItem", {{"snippetSupport", true}}}}}}}};
  c.request("initialize", {{"processId", nullptr}, {"capabilities", caps}});
  c.notify("initialized");
  c.open(kUri, "import \"std/assembly\";\n");
}

const std::string kHead = "import \"std/assembly\";\nobject CF, LF : Part;\n";

TEST(LspTypedCompletion, ValuesOfTheNodeAfterGivenNodeEquals) {
  Client c;
  start(c, false);
  // line 2
  auto l =
      labels(complete(c, kHead + "task t(p: Part) choose Human.Action given Effect = ", 2, 51));
  EXPECT_EQ(l, (std::set<std::string>{"Got", "Mounted"}));
  // A node whose values are the objects of a type: those, and the variables.
  l = labels(complete(
      c, kHead + "task t(p: Part) choose Human.Action given Effect = Got, ObjectId = ", 2, 67));
  EXPECT_TRUE(l.count("CF"));
  EXPECT_TRUE(l.count("LF"));
  EXPECT_TRUE(l.count("p"));
  EXPECT_FALSE(l.count("Got"));
  EXPECT_FALSE(l.count("get"));  // not every name
  // In an operator's variant.
  l = labels(complete(
      c, kHead + "operator g(a: Arm, p: Part) by a {\n  variant Robot.Action given Effect = ", 3,
      38));
  EXPECT_TRUE(l.count("HandedOver"));
  EXPECT_FALSE(l.count("Mounted"));  // Human's Effect, not Robot's
}

TEST(LspTypedCompletion, ValuesOfTheChosenNodeAfterCase) {
  Client c;
  start(c, false);
  std::string text = kHead +
                     "task t(p: Part) choose Human.Action given Effect = Got;\n"
                     "method m for t(p) case ";
  auto l = labels(complete(c, text, 3, 23));
  EXPECT_EQ(l, (std::set<std::string>{"Act", "Support"}));
}

TEST(LspTypedCompletion, OperatorsAndTasksWithSnippetsAndDocs) {
  Client c;
  start(c, true);
  std::string text = kHead +
                     "/// Prepare a part.\ntask prep(part: Part, other: Part);\n"
                     "method m for prep(p, q) {\n  do {\n    ";
  json r = complete(c, text, 7, 4);
  const json* t = item(r, "prep");
  ASSERT_NE(t, nullptr) << r.dump();
  EXPECT_EQ((*t)["insertText"], "prep(${1:part}, ${2:other})");
  EXPECT_EQ((*t)["insertTextFormat"], 2);
  EXPECT_NE((*t)["documentation"]["value"].get<std::string>().find("Prepare a part."),
            std::string::npos);
  const json* get = item(r, "get");
  ASSERT_NE(get, nullptr);
  EXPECT_EQ((*get)["insertTextFormat"], 2);
  EXPECT_EQ((*get)["insertText"].get<std::string>().rfind("get(${1:", 0), 0u);
  // Without snippet support: plain labels.
  Client plain;
  start(plain, false);
  json p = complete(plain, text, 7, 4);
  const json* pt = item(p, "prep");
  ASSERT_NE(pt, nullptr);
  EXPECT_FALSE(pt->contains("insertTextFormat"));
  EXPECT_TRUE(pt->contains("documentation"));
}

}  // namespace lsp_typed_completion_test

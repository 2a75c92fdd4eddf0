// Language server: inlay hints that name the columns of a CPT's rows.
#include <gtest/gtest.h>

#include <random>

#include "tools/lsp/client.hpp"

namespace lsp_inlay_test {

using coplan::lsp::Client;
using nlohmann::json;

const std::string kUri = "file:///tmp/coplan-inlay/cell.task";
const std::string kText = R"(import "std/assembly";
object CF : Part;
cpt Human.Effect probabilities { 0.5, 0.5; }
cpt Human.Action counts {
  CF, workspace, Got: 49, 2;
}
bn Local {
  node A { Yes, No };
  node B { Up, Down } given A;
  cpt B probabilities { Yes: 0.1, 0.9; No: 0.5, 0.5; }
}
)";

json hints(Client& c, uint32_t from, uint32_t to) {
  json params = {
      {"textDocument", {{"uri", kUri}}},
      {"range",
       {{"start", {{"line", from}, {"character", 0}}}, {"end", {{"line", to}, {"character", 0}}}}}};
  return c.request("textDocument/inlayHint", params);
}

std::vector<std::tuple<int, int, std::string>> flat(const json& r) {
  std::vector<std::tuple<int, int, std::string>> out;
  for (const auto& h : r["result"]) {
    out.emplace_back(h["position"]["line"], h["position"]["character"], h["label"]);
  }
  return out;
}

TEST(LspInlay, ColumnsOfCptRows) {
  Client c;
  json caps = c.start()["result"]["capabilities"];
  EXPECT_EQ(caps["inlayHintProvider"]["resolveProvider"], false);
  c.open(kUri, kText);
  auto h = flat(hints(c, 0, 12));
  using T = std::tuple<int, int, std::string>;
  std::vector<T> expected = {{2, 33, "Got:"},           {2, 38, "Mounted:"}, {4, 2, "ObjectId:"},
                             {4, 6, "ObjectPosition:"}, {4, 17, "Effect:"},  {4, 22, "Act:"},
                             {4, 26, "Support:"},       {9, 24, "A:"},       {9, 29, "Up:"},
                             {9, 34, "Down:"},          {9, 39, "A:"},       {9, 43, "Up:"},
                             {9, 48, "Down:"}};
  EXPECT_EQ(h, expected) << hints(c, 0, 12).dump();
  // Only the rows in the range.
  auto line4 = flat(hints(c, 4, 5));
  EXPECT_EQ(line4.size(), 5u);
}

TEST(LspInlay, NeverFailsOnRandomRanges) {
  Client c;
  c.start();
  c.open(kUri, kText);
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    std::string text = kText;
    text.erase(rng() % text.size(), rng() % 6);
    c.change_full(kUri, text, i + 2);
    json r = hints(c, rng() % 12, rng() % 14);
    ASSERT_TRUE(r.contains("result")) << r.dump();
  }
}

}  // namespace lsp_inlay_test

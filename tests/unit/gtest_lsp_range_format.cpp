// Language server: range formatting — the formatter's layout for the lines of a range only;
// the edits of the whole file's range give what `formatting` gives.
#include <gtest/gtest.h>

#include <random>

#include "tools/lsp/client.hpp"
#include "tools/lsp/text.hpp"

namespace lsp_range_format_test {

using coplan::lsp::Client;
using nlohmann::json;

const std::string kUri = "file:///tmp/coplan-range-format/cell.task";
const std::string kText =
    "type   Part;\n"
    "predicate   loose(p:Part);\n"
    "\n"
    "kind Arm;\n"
    "operator fix(a: Arm, p: Part) by a {\n"
    "pre loose(p);\n"
    "    effect { not loose(p); }\n"
    "duration 2;\n"
    "}\n"
    "task   t(p:Part);\n";

json range_params(uint32_t from, uint32_t to) {
  return {
      {"textDocument", {{"uri", kUri}}},
      {"range",
       {{"start", {{"line", from}, {"character", 0}}}, {"end", {{"line", to}, {"character", 0}}}}},
      {"options", {{"tabSize", 2}, {"insertSpaces", true}}}};
}

// Applies edits that do not overlap, last first.
std::string apply_edits(std::string text, const json& edits) {
  std::vector<std::tuple<std::size_t, std::size_t, std::string>> es;
  for (const auto& e : edits) {
    auto pos = [&](const json& p) {
      return coplan::lsp::offset_at(text,
                                    {p["line"].get<uint32_t>(), p["character"].get<uint32_t>()});
    };
    es.emplace_back(pos(e["range"]["start"]), pos(e["range"]["end"]),
                    e["newText"].get<std::string>());
  }
  std::sort(es.begin(), es.end());
  for (std::size_t i = 1; i < es.size(); ++i) {
    EXPECT_LE(std::get<1>(es[i - 1]), std::get<0>(es[i])) << "overlapping edits";
  }
  for (auto it = es.rbegin(); it != es.rend(); ++it) {
    text.replace(std::get<0>(*it), std::get<1>(*it) - std::get<0>(*it), std::get<2>(*it));
  }
  return text;
}

std::string formatted(Client& c) {
  json r = c.request("textDocument/formatting",
                     {{"textDocument", {{"uri", kUri}}}, {"options", {{"tabSize", 2}}}});
  return apply_edits(c.server().documents().find(kUri)->text, r["result"]);
}

TEST(LspRangeFormat, OnlyTheLinesOfTheRange) {
  Client c;
  json caps = c.start()["result"]["capabilities"];
  EXPECT_EQ(caps["documentRangeFormattingProvider"], true);
  c.open(kUri, kText);
  std::string whole = formatted(c);
  ASSERT_NE(whole, kText);
  // The first line only.
  std::string first =
      apply_edits(kText, c.request("textDocument/rangeFormatting", range_params(0, 1))["result"]);
  EXPECT_EQ(first.substr(0, first.find('\n') + 1), "type Part;\n");
  EXPECT_EQ(first.substr(first.find('\n') + 1), kText.substr(kText.find('\n') + 1));
  // The operator only: the task line keeps its spaces.
  std::string op =
      apply_edits(kText, c.request("textDocument/rangeFormatting", range_params(4, 9))["result"]);
  EXPECT_NE(op.find("type   Part;"), std::string::npos);
  EXPECT_NE(op.find("task   t(p:Part);"), std::string::npos);
  EXPECT_NE(op.find("  pre loose(p);"), std::string::npos) << op;
  // The whole file: as formatting.
  EXPECT_EQ(
      apply_edits(kText, c.request("textDocument/rangeFormatting", range_params(0, 10))["result"]),
      whole);
  // A file that does not parse: no edits.
  c.change_full(kUri, "type Part\npredicate (;\n", 2);
  EXPECT_EQ(c.request("textDocument/rangeFormatting", range_params(0, 2))["result"], json::array());
}

TEST(LspRangeFormat, RandomRangesComposeToTheWholeFormat) {
  // Formatting any range, then the whole file, gives the whole file formatted; the edits never
  // overlap.
  std::mt19937 rng(11);
  Client c;
  c.start();
  c.open(kUri, kText);
  std::string whole = formatted(c);
  for (int i = 0; i < 300; ++i) {
    uint32_t a = rng() % 11, b = rng() % 11;
    if (a > b) std::swap(a, b);
    c.change_full(kUri, kText, 2 * i + 2);
    std::string part =
        apply_edits(kText, c.request("textDocument/rangeFormatting", range_params(a, b))["result"]);
    c.change_full(kUri, part, 2 * i + 3);
    EXPECT_EQ(formatted(c), whole) << a << ".." << b;
  }
}

}  // namespace lsp_range_format_test

// Language server: signature help in the argument list of operators, tasks, predicates and
// state variables, with the active parameter following the commas.
#include <gtest/gtest.h>

#include <random>

#include "tools/lsp/client.hpp"

namespace lsp_signature_test {

using coplan::lsp::Client;
using nlohmann::json;

const std::string kUri = "file:///tmp/coplan-signature/cell.task";
const std::string kText = R"(import "std/assembly";
object CF : Part;
/// Ready to mount, or not.
predicate ready(p: Part, side: Part);
task prepare(p: Part, q: Part);
method prepare_it for prepare(p, q) {
  vars a: Arm;
  pre ready(p, /* , */ q);
  do {
    get(a, p);
  }
}
)";

json help(Client& c, uint32_t line, uint32_t character) {
  return c.request("textDocument/signatureHelp", coplan::lsp::at(kUri, line, character));
}

TEST(LspSignature, PredicateWithActiveParameter) {
  Client c;
  json caps = c.start()["result"]["capabilities"];
  EXPECT_EQ(caps["signatureHelpProvider"]["triggerCharacters"], json({"(", ","}));
  c.open(kUri, kText);
  json r = help(c, 7, 12)["result"];  // just after `ready(`
  ASSERT_TRUE(r.is_object()) << r.dump();
  const json& s = r["signatures"][0];
  EXPECT_EQ(s["label"], "predicate ready(p: Part, side: Part)");
  EXPECT_EQ(s["parameters"], json::parse(R"([{"label":"p: Part"},{"label":"side: Part"}])"));
  EXPECT_NE(s["documentation"]["value"].get<std::string>().find("Ready to mount"),
            std::string::npos);
  EXPECT_EQ(r["activeParameter"], 0);
  // After the comma (the one in the comment does not count).
  EXPECT_EQ(help(c, 7, 23)["result"]["activeParameter"], 1);
}

TEST(LspSignature, OperatorsOfTheStandardLibraryAndTasks) {
  Client c;
  c.start();
  c.open(kUri, kText);
  json r = help(c, 9, 11)["result"];  // get(a, |p)
  ASSERT_TRUE(r.is_object());
  EXPECT_EQ(r["signatures"][0]["label"].get<std::string>().rfind("operator get(", 0), 0u)
      << r.dump();
  EXPECT_EQ(r["activeParameter"], 1);
  json t = help(c, 5, 30)["result"];  // prepare(|p, q)
  ASSERT_TRUE(t.is_object());
  EXPECT_EQ(t["signatures"][0]["label"], "task prepare(p: Part, q: Part)");
  // Outside any call: nothing.
  EXPECT_TRUE(help(c, 1, 3)["result"].is_null());
  EXPECT_TRUE(help(c, 9, 14)["result"].is_null());  // after `get(a, p);`
}

TEST(LspSignature, NeverFailsOnRandomPositions) {
  Client c;
  c.start();
  c.open(kUri, kText);
  std::mt19937 rng(5);
  for (int i = 0; i < 300; ++i) {
    json r = help(c, rng() % 14, rng() % 40);
    ASSERT_TRUE(r.contains("result")) << r.dump();
    if (r["result"].is_object()) {
      const json& s = r["result"]["signatures"][0];
      EXPECT_LT(r["result"]["activeParameter"].get<std::size_t>(),
                std::max<std::size_t>(1, s["parameters"].size()));
    }
  }
}

}  // namespace lsp_signature_test

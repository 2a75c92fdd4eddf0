// JSON input with a NUL byte. The JSON library reads NUL as the end of its input, so without a
// check the text after it is dropped without a word (and the fault-script locator, reading the
// whole text, once looped on it until memory ran out). Invariant: every JSON reader of user input
// refuses a document with a NUL anywhere, naming it, and never reads a shorter document instead.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/backends/fault_script.hpp"
#include "runtime/backends/process.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/bn/paper_models.hpp"

namespace coplan {
namespace {

const std::string kFaultScript = R"js({
  "comment": "a grasp failure and a late error",
  "failures": [{"operator": "get(left_arm, CF)",
                  "attempts" : [1], "reason" : "grasp-missed"
}],
  "late_errors": [{"on_start": "orient(human, CF)", "delay": 1.5, "agent": "left_arm"}]
}
)js";

std::string with_nul_at(const std::string& text, std::size_t at) {
  std::string out = text;
  out.insert(out.begin() + static_cast<std::ptrdiff_t>(at), '\0');
  return out;
}

TEST(JsonNul, AFaultScriptWithANulAnywhereIsRefusedAndNamesIt) {
  std::mt19937 rng(20261217);
  for (int i = 0; i < 300; ++i) {
    std::size_t at = std::uniform_int_distribution<std::size_t>(0, kFaultScript.size())(rng);
    std::string error;
    auto script = backends::parse_fault_script(with_nul_at(kFaultScript, at), error, "f.json");
    ASSERT_FALSE(script) << "NUL at " << at << " was accepted";
    EXPECT_NE(error.find("NUL"), std::string::npos) << "at " << at << ": " << error;
  }
}

TEST(JsonNul, TheLocatorStopsOnTextTheJsonLibraryReadsOtherwise) {
  // A line comment ended by a carriage return, as the JSON library ends it.
  std::string error;
  auto script = backends::parse_fault_script("//note\r{\"failures\": []}\n", error, "f.json");
  ASSERT_TRUE(script) << error;
  // The shrunk fuzz input that used to loop: refused at once.
  std::string looped("//\r\"v\"\0\n[/]\n", 12);
  EXPECT_FALSE(backends::parse_fault_script(looped, error, "f.json"));
  EXPECT_NE(error.find("f.json:1:7"), std::string::npos) << error;
}

TEST(JsonNul, AModelFileWithANulAnywhereIsRefused) {
  bn::Network net = bn::human_affordance_model();
  const std::string text = bn::model_to_json(net);
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size())(rng);
    bn::Network target = bn::human_affordance_model();
    auto overlaid = bn::overlay_model(target, with_nul_at(text, at), "human.json");
    ASSERT_FALSE(overlaid) << "NUL at " << at << " was accepted";
    EXPECT_NE(overlaid.error().message.find("NUL"), std::string::npos);
    auto whole = bn::network_from_model(with_nul_at(text, at), "human.json");
    ASSERT_FALSE(whole) << "NUL at " << at << " was accepted";
  }
}

TEST(JsonNul, APlanFileWithANulAnywhereIsRefusedAtItsPlace) {
  std::ifstream in(std::string(COPLAN_SOURCE_DIR) +
                   "/tests/golden/compile/stool_test1_case1.expected.json");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  ASSERT_FALSE(text.empty());
  std::string error;
  ASSERT_TRUE(ir::read_plan_graph(text, error)) << error;
  std::mt19937 rng(11);
  for (int i = 0; i < 200; ++i) {
    std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size())(rng);
    ASSERT_FALSE(ir::read_plan_graph(with_nul_at(text, at), error)) << "NUL at " << at;
    EXPECT_NE(error.find("NUL"), std::string::npos) << error;
    EXPECT_NE(error.find("at line "), std::string::npos) << error;
  }
}

TEST(JsonNul, ABackendMessageWithANulIsMalformed) {
  exec::Plan plan;
  const std::string ready = R"js({"type":"ready","protocol":1})js";
  EXPECT_TRUE(backends::decode_backend_message(ready, plan, 0).error.empty());
  for (std::size_t at = 0; at <= ready.size(); ++at) {
    EXPECT_FALSE(backends::decode_backend_message(with_nul_at(ready, at), plan, 0).error.empty())
        << "NUL at " << at;
  }
}

}  // namespace
}  // namespace coplan

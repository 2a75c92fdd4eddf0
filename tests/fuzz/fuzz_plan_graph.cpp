// Fuzz target: the plan-graph reader (the JSON that `coplan compile` writes and `run` reads).
// Properties, for any input:
// - read_plan_graph returns a graph or an error message, never a crash or an exception;
// - an accepted graph passes validate(), and writing it and reading it back gives the same text.
#include "compiler/ir/plan_graph.hpp"
#include "tests/fuzz/fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(coplan::fuzz::as_text(data, size));
  std::string error;
  auto graph = coplan::ir::read_plan_graph(text, error);
  if (!graph) {
    if (error.empty()) coplan::fuzz::fail("a refused plan file has an error message", text);
    return 0;
  }
  if (std::string v = coplan::ir::validate(*graph); !v.empty()) {
    coplan::fuzz::fail("an accepted plan graph is valid", v);
  }
  std::string written = coplan::ir::write_plan_graph(*graph);
  std::string error2;
  auto again = coplan::ir::read_plan_graph(written, error2);
  if (!again) coplan::fuzz::fail("a written plan graph reads back", error2 + "\n" + written);
  if (coplan::ir::write_plan_graph(*again) != written) {
    coplan::fuzz::fail("writing a plan graph read back gives the same text", written);
  }
  return 0;
}

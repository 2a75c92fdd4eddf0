// `coplan graph`: reads a plan graph (validating it) and renders it for Graphviz or as JSON.
#include <fstream>
#include <iostream>
#include <sstream>

#include "compiler/ir/plan_graph.hpp"
#include "compiler/support/file_reader.hpp"
#include "compiler/support/file_io.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage = "coplan graph PLAN.json [--format dot|json] [-o OUT]";

int run_graph(Args args);
const Command kGraph{"graph", "", kUsage, nullptr};

int run_graph(Args args) {
  OptionParser opts(args);
  std::string format = opts.value("--format").value_or("dot");
  std::optional<std::string> out = opts.value("-o");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kGraph, opts.error());
  if (files.size() != 1) return usage_error(kGraph, "give one PLAN.json");
  if (format != "dot" && format != "json")
    return usage_error(kGraph, "--format must be dot or json");
  FileReadError failure;
  auto content = read_regular_file(files[0], kDefaultMaxFileBytes, failure);
  if (!content) {
    std::cerr << "coplan graph: cannot read " << files[0] << ": " << read_error_reason(failure)
              << "\n";
    return kExitUsage;
  }
  std::stringstream text(std::move(*content));
  std::string error;
  auto graph = ir::read_plan_graph(text.str(), error);
  if (!graph) {
    std::cerr << files[0] << ": invalid plan graph: " << error << "\n";
    return kExitErrors;
  }
  std::string rendered = format == "dot" ? ir::to_dot(*graph) : ir::write_plan_graph(*graph);
  if (!out || *out == "-") {
    std::cout << rendered;
    return kExitOk;
  }
  if (std::string error = write_file_atomic(*out, rendered); !error.empty()) {
    std::cerr << "coplan graph: " << error << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

COPLAN_COMMAND("graph", "render a plan graph for Graphviz (dot)", kUsage, run_graph);

}  // namespace
}  // namespace coplan::cli

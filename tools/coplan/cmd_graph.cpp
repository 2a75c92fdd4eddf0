// `coplan graph`: reads a plan graph (validating it) and draws it (docs/plan-graph.md,
// "Drawing"): DOT text, SVG or PNG rendered with Graphviz's library, or the JSON again.
#include <cctype>
#include <iostream>
#include <optional>
#include <string>

#include "compiler/ir/plan_graph.hpp"
#include "compiler/ir/plan_graph_dot.hpp"
#include "compiler/support/file_io.hpp"
#include "compiler/support/file_reader.hpp"
#include "runtime/report/graph_render.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {
namespace {

constexpr std::string_view kUsage =
    "coplan graph PLAN.json [-o OUT] [--format dot|svg|png|json] [--view plan|tree]";

constexpr OptionInfo kOptions[] = {
    {"-o", "OUT", "write to OUT (its extension .dot, .gv, .svg, .png or .json gives the format)"},
    {"--format", "dot|svg|png|json", "the output format (default: from -o, else dot)"},
    {"--view", "plan|tree", "plan: swim lanes and ordering (default); tree: the decomposition"},
};

int run_graph(Args args);
const Command kGraph{"graph", "", kUsage, nullptr};

constexpr std::string_view kFormats = "dot, svg, png, json";

std::optional<std::string> format_of_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::nullopt;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "gv") return "dot";
  if (ext == "dot" || ext == "svg" || ext == "png" || ext == "json") return ext;
  return std::nullopt;
}

int run_graph(Args args) {
  OptionParser opts(args);
  std::optional<std::string> format_option = opts.value("--format");
  std::string view = opts.value("--view").value_or("plan");
  std::optional<std::string> out = opts.value("-o");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kGraph, opts.error());
  if (files.size() != 1) return usage_error(kGraph, "give one PLAN.json");
  if (format_option && *format_option != "dot" && *format_option != "svg" &&
      *format_option != "png" && *format_option != "json") {
    return usage_error(kGraph,
                       "unknown --format '" + *format_option + "' (" + std::string(kFormats) + ")");
  }
  if (view != "plan" && view != "tree") {
    return usage_error(kGraph, "unknown --view '" + view + "' (plan, tree)");
  }
  std::string format = format_option.value_or("dot");
  if (out && *out != "-") {
    std::optional<std::string> named = format_of_name(*out);
    if (!format_option && !named) {
      return usage_error(kGraph, "cannot tell the format from the name " + *out +
                                     ": name it .dot, .gv, .svg, .png or .json, or give "
                                     "--format (" +
                                     std::string(kFormats) + ")");
    }
    if (format_option && named && *named != *format_option) {
      return usage_error(kGraph, "--format " + *format_option + " but " + *out + " is named as " +
                                     *named + "; give one of them");
    }
    if (!format_option) format = *named;
  }
  if (format == "json" && view != "plan") {
    return usage_error(kGraph, "--view draws the plan (dot, svg, png); json is the plan itself");
  }
  FileReadError failure;
  auto content = read_regular_file(files[0], kDefaultMaxFileBytes, failure);
  if (!content) {
    std::cerr << "coplan graph: cannot read " << files[0] << ": " << read_error_reason(failure)
              << "\n";
    return kExitUsage;
  }
  std::string error;
  auto graph = ir::read_plan_graph(*content, error);
  if (!graph) {
    std::cerr << files[0] << ": invalid plan graph: " << error << "\n";
    return kExitErrors;
  }
  std::string rendered;
  if (format == "json") {
    rendered = ir::write_plan_graph(*graph);
  } else {
    rendered = ir::to_dot(*graph, view == "tree" ? ir::DotView::tree : ir::DotView::plan);
    if (format != "dot") {
      auto image = report::render_dot(rendered, format, error);
      if (!image) {
        std::cerr << "coplan graph: " << files[0] << ": " << error << "\n";
        return kExitInternal;
      }
      rendered = std::move(*image);
    }
  }
  if (!out || *out == "-") {
    std::cout << rendered << std::flush;
    return kExitOk;
  }
  if (std::string e = write_file_atomic(*out, rendered); !e.empty()) {
    std::cerr << "coplan graph: " << e << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

COPLAN_COMMAND("graph", "draw a plan graph: DOT, SVG or PNG (Graphviz), or its JSON", kUsage,
               run_graph, kOptions);

}  // namespace
}  // namespace coplan::cli

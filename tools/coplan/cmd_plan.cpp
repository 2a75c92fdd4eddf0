// `coplan plan`: plans a problem and prints the plan as a table (or the plan graph as JSON).
#include <cstdio>
#include <iostream>

#include "compiler/ir/limits.hpp"
#include "compiler/ir/plan_graph.hpp"
#include "compiler/hddl/ipc_plan.hpp"
#include "runtime/executor/trace.hpp"
#include "tools/coplan/hddl_input.hpp"
#include "tools/coplan/options.hpp"

namespace coplan::cli {

std::optional<ir::PlanGraph> run_planning(const Command& command, OptionParser& opts,
                                          int& exit_code);

namespace {

constexpr std::string_view kUsage =
    "coplan plan [DOMAIN.task] PROBLEM.task [--format table|json|ipc] [--ambiguity ask|best|fail] "
    "[--problem NAME] [--max-depth N] [--max-steps N] [--time-limit SECONDS] [--models DIR] "
    "[--plans N] [--quiet] | coplan plan DOMAIN.hddl PROBLEM.hddl [--format table|json|ipc] "
    "[--max-depth N] [--max-steps N] [--time-limit SECONDS] [--quiet]";

int run_plan(Args args);
const Command kPlan{"plan", "", kUsage, nullptr};

std::string action_text(const ir::PlanNode& n) {
  std::string s = n.op + "(";
  for (std::size_t i = 0; i < n.params.size(); ++i) s += (i ? ", " : "") + n.params[i].second;
  return s + ")";
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s;
}

void print_table(const ir::PlanGraph& g) {
  std::vector<std::vector<std::string>> rows = {
      {"step", "agent", "action", "variant", "depends on"}};
  for (const auto& n : g.nodes) {
    std::vector<std::string> deps;
    for (const auto& e : g.edges) {
      if (e.to == n.id) deps.push_back(std::to_string(e.from));
    }
    rows.push_back({std::to_string(n.id), join(n.agents), action_text(n),
                    n.variant ? n.variant->value : "-", deps.empty() ? "-" : join(deps)});
  }
  std::vector<std::size_t> width(5, 0);
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  }
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t c = 0; c < r.size(); ++c) {
      line += r[c] + (c + 1 < r.size() ? std::string(width[c] - r[c].size() + 2, ' ') : "");
    }
    std::cout << line << "\n";
  }
  for (const auto& a : g.ask_points) {
    std::cout << "ask: " << a.task << ": " << a.network << "." << a.node << " chose " << a.chosen
              << " below the threshold " << a.threshold << "\n";
  }
  // The makespan to the microsecond, as a run reports it ("%g" would print 1000000.5 as 1e+06).
  char buf[64];
  std::snprintf(buf, sizeof buf, ", parallelism %.3g\n", g.parallelism);
  std::cout << "makespan " << exec::format_seconds(ir::seconds_to_micros(g.makespan)) << " s"
            << buf;
}

int run_plan(Args args) {
  OptionParser opts(args);
  std::string format = opts.value("--format").value_or("table");
  if (format != "table" && format != "json" && format != "ipc") {
    return usage_error(kPlan, "--format must be table, json or ipc");
  }
  int exit_code = kExitOk;
  // HDDL input: translated to a task file and planned as one (docs/hddl.md).
  if (OptionParser probe = opts; is_hddl_input(probe.positional())) {
    auto planned = run_hddl_planning(kPlan, opts, exit_code);
    if (!planned) return exit_code;
    if (format == "ipc") {
      std::string error;
      std::string text = hddl::write_ipc_plan(planned->graph, *planned->input.translation,
                                              *planned->input.domain, *planned->input.problem,
                                              error);
      if (!error.empty()) {
        std::cerr << "coplan plan: internal error: " << error << "\n";
        return kExitInternal;
      }
      std::cout << text;
    } else if (format == "json") {
      std::cout << ir::write_plan_graph(planned->graph);
    } else {
      print_table(planned->graph);
    }
    return kExitOk;
  }
  if (format == "ipc") {
    return usage_error(kPlan, "--format ipc is the plan format of HDDL problems: give DOMAIN.hddl "
                              "and PROBLEM.hddl");
  }
  auto graph = run_planning(kPlan, opts, exit_code);
  if (!graph) return exit_code;
  if (format == "json") {
    std::cout << ir::write_plan_graph(*graph);
  } else {
    print_table(*graph);
  }
  return kExitOk;
}

COPLAN_COMMAND("plan", "plan a problem and print the plan as a table", kUsage, run_plan);

}  // namespace
}  // namespace coplan::cli

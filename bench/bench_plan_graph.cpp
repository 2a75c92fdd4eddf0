// Benchmarks of the plan-file reader: read_plan_graph (the JSON read with its locating parser,
// which gives every number's path and line, then every field checked) against json::parse plus
// from_json (the same checks on a document built by nlohmann's own parser), and the derived
// figures in whole microseconds, on generated plans of N actions.
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>
#include <string>

#include "compiler/ir/plan_graph.hpp"

namespace coplan::ir {
namespace {

// N actions on two arms, each after the one two before it (its arm's previous action), with a
// few facts each: the shape of a planned assembly line.
PlanGraph generated_plan(int n) {
  PlanGraph g;
  g.domain = "line";
  g.problem = "line_n";
  g.agents = {{"arm1", "Arm", 0}, {"arm2", "Arm", 0}};
  g.tree.push_back({"assemble()", "by_line", -1});
  for (int i = 0; i < n; ++i) {
    PlanNode node;
    node.id = i;
    node.op = "mount";
    node.agents = {i % 2 ? "arm2" : "arm1"};
    node.params = {{"a", node.agents[0]}, {"p", "p" + std::to_string(i)}};
    node.duration = 1.5 + i % 7;
    node.pre = {{"loose(p" + std::to_string(i) + ")", "true"},
                {"free(" + node.agents[0] + ")", "true"}};
    node.effects = {{"mounted(p" + std::to_string(i) + ")", "true"}};
    node.parent = 0;
    g.nodes.push_back(std::move(node));
    if (i >= 2) g.edges.push_back({i - 2, i, static_cast<unsigned>(EdgeKind::resource)});
  }
  compute_derived(g);
  return g;
}

void BM_ReadPlanGraph(benchmark::State& state) {
  const std::string text = write_plan_graph(generated_plan(static_cast<int>(state.range(0))));
  std::string error;
  for (auto _ : state) benchmark::DoNotOptimize(read_plan_graph(text, error));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ReadPlanGraph)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_ReadPlanGraphNlohmannParse(benchmark::State& state) {
  const std::string text = write_plan_graph(generated_plan(static_cast<int>(state.range(0))));
  std::string error;
  for (auto _ : state) benchmark::DoNotOptimize(from_json(nlohmann::json::parse(text), error));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ReadPlanGraphNlohmannParse)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);

void BM_ComputeDerived(benchmark::State& state) {
  PlanGraph g = generated_plan(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    compute_derived(g);
    benchmark::DoNotOptimize(g.makespan);
  }
}
BENCHMARK(BM_ComputeDerived)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace coplan::ir

BENCHMARK_MAIN();

// Benchmarks of the plan compiler: the paper's stool problem, a generated N-part assembly line,
// and the blocks world (domains/blocks) on N random towers. The front end runs once outside the
// timed loop; each iteration lowers the problem, plans it and builds the plan graph.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <random>
#include <string>

#include "bench/task_generator.hpp"
#include "runtime/planner/lower.hpp"
#include "runtime/planner/planner.hpp"

namespace coplan::planner {
namespace {

void plan_loop(benchmark::State& state, const FrontEndResult& front) {
  if (front.diagnostics.has_errors()) {
    state.SkipWithError("front end failed");
    return;
  }
  std::size_t nodes = 0, edges = 0;
  for (auto _ : state) {
    DiagnosticSink sink;
    auto domain = lower_problem(front, 0, sink);
    auto graph = plan(*domain, PlanOptions{}, sink);
    if (!graph) {
      state.SkipWithError("planning failed");
      return;
    }
    nodes = graph->nodes.size();
    edges = graph->edges.size();
    benchmark::DoNotOptimize(graph);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["actions"] = static_cast<double>(nodes);
  state.counters["edges"] = static_cast<double>(edges);
  state.counters["peak_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}

FrontEndResult stool_front_end() {
  FrontEndOptions options;
  options.lints = false;
  return run_front_end({std::string(COPLAN_SOURCE_DIR) + "/domains/stool/test1_case1.task"},
                       options);
}

void BM_StoolCompile(benchmark::State& state) {
  plan_loop(state, stool_front_end());
}
BENCHMARK(BM_StoolCompile)->Unit(benchmark::kMicrosecond);

// The two halves of BM_StoolCompile: lowering the checked model, and planning the lowered domain.
void BM_StoolLower(benchmark::State& state) {
  auto front = stool_front_end();
  for (auto _ : state) {
    DiagnosticSink sink;
    auto domain = lower_problem(front, 0, sink);
    benchmark::DoNotOptimize(domain);
  }
}
BENCHMARK(BM_StoolLower)->Unit(benchmark::kMicrosecond);

void BM_StoolPlan(benchmark::State& state) {
  auto front = stool_front_end();
  DiagnosticSink sink;
  auto domain = lower_problem(front, 0, sink);
  if (!domain) {
    state.SkipWithError("lowering failed");
    return;
  }
  for (auto _ : state) {
    auto graph = plan(*domain, PlanOptions{}, sink);
    benchmark::DoNotOptimize(graph);
  }
}
BENCHMARK(BM_StoolPlan)->Unit(benchmark::kMicrosecond);

// N parts to mount; every other part lies in the bin, out of the worker's reach.
std::string assembly_problem(int n) {
  std::string s = R"task(domain line;
import "std/agents";
type Part;
type Place = { bin, bench };
agent arm1 : Arm;
agent arm2 : Arm;
agent worker : Person;
state position(p: Part) : Place;
predicate loose(p: Part);
predicate free(a: Arm);
predicate holding(a: Arm, p: Part);
predicate has(h: Person, p: Part);
predicate mounted(p: Part);
operator get(a: Arm, p: Part) by a {
  pre loose(p) and free(a) and position(p) == bin;
  effect { holding(a, p); not loose(p); not free(a); }
  duration 6;
}
operator pass(a: Arm, h: Person, p: Part) by a {
  pre holding(a, p);
  effect { has(h, p); not holding(a, p); free(a); }
  duration 5;
}
operator take(h: Person, p: Part) by h {
  pre loose(p) and position(p) == bench;
  effect { has(h, p); not loose(p); }
  duration 3;
}
operator mount(h: Person, p: Part) by h {
  pre has(h, p);
  effect { mounted(p); not has(h, p); }
  duration 8;
}
task attach(p: Part);
method attach_self for attach(p) {
  vars h: Person;
  pre position(p) == bench;
  do { take(h, p); mount(h, p); }
}
method attach_brought for attach(p) {
  vars a: Arm, h: Person;
  do { get(a, p); pass(a, h, p); mount(h, p); }
}
problem line_n for line {
)task";
  for (int i = 0; i < n; ++i) s += "  object p" + std::to_string(i) + " : Part;\n";
  s += "  init {\n    free(arm1);\n    free(arm2);\n";
  for (int i = 0; i < n; ++i) {
    std::string p = "p" + std::to_string(i);
    s += "    loose(" + p + ");\n    position(" + p + ") = " + (i % 2 ? "bench" : "bin") + ";\n";
  }
  s += "  }\n  tasks {\n";
  for (int i = 0; i < n; ++i) s += "    attach(p" + std::to_string(i) + ");\n";
  return s + "  }\n}\n";
}

void BM_AssemblyParts(benchmark::State& state) {
  FrontEndOptions options;
  options.lints = false;
  auto front = run_front_end_texts(
      {{"line.task", assembly_problem(static_cast<int>(state.range(0)))}}, options);
  plan_loop(state, front);
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_AssemblyParts)
    ->RangeMultiplier(10)
    ->Range(10, 10000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// N blocks in random towers with a random goal of towers (fixed seed).

void BM_Blocks(benchmark::State& state) {
  FrontEndOptions options;
  options.lints = false;
  auto front =
      run_front_end_texts({{"/tmp/random_blocks.task",
                            bench::generate_blocks_problem(
                                static_cast<int>(state.range(0)),
                                std::string(COPLAN_SOURCE_DIR) + "/domains/blocks/blocks.task")}},
                          options);
  plan_loop(state, front);
}
BENCHMARK(BM_Blocks)->Arg(10)->Arg(19)->Arg(100)->Arg(400)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace coplan::planner

BENCHMARK_MAIN();

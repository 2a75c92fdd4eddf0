// Benchmarks of `coplan report` on generated traces of 1000, 10000 and 100000 events
// (tests/support/report_traces.hpp: two arms and a person, failures and retries, timeouts,
// retractions, an ask point, a re-plan): reading the trace (BM_ReadRun), writing the HTML page
// from a run read (BM_HtmlReport) and both, as the command does (BM_Report). A plan of more
// actions than the report draws is left out of the page, so the figures are the report's own;
// BM_HtmlReportSmallPlanGraph adds the plan graph's Graphviz layout for a plan the report draws.
#include <benchmark/benchmark.h>

#include <map>
#include <string>

#include "runtime/report/html_report.hpp"
#include "runtime/report/run_record.hpp"
#include "tests/support/report_traces.hpp"

namespace coplan::report {
namespace {

const std::string& trace(std::size_t events) {
  static std::map<std::size_t, std::string> cache;
  auto it = cache.find(events);
  if (it == cache.end()) {
    it = cache.emplace(events, testing_report::generated_trace(events, 1).text).first;
  }
  return it->second;
}

void BM_ReadRun(benchmark::State& state) {
  const std::string& text = trace(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    std::string error;
    auto run = read_run(text, "bench.jsonl", error);
    if (!run) state.SkipWithError(error.c_str());
    benchmark::DoNotOptimize(run);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}

void BM_HtmlReport(benchmark::State& state) {
  std::string error;
  auto run = read_run(trace(static_cast<std::size_t>(state.range(0))), "bench.jsonl", error);
  if (!run) state.SkipWithError(error.c_str());
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string html = html_report({*run});
    bytes = html.size();
    benchmark::DoNotOptimize(html);
  }
  state.counters["html_bytes"] = static_cast<double>(bytes);
  state.counters["attempts"] = static_cast<double>(run ? run->attempts.size() : 0);
}

void BM_Report(benchmark::State& state) {
  const std::string& text = trace(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    std::string error;
    auto run = read_run(text, "bench.jsonl", error);
    if (!run) state.SkipWithError(error.c_str());
    std::string html = html_report({*run});
    benchmark::DoNotOptimize(html);
  }
}

void BM_HtmlReportSmallPlanGraph(benchmark::State& state) {
  std::string error;
  auto run = read_run(trace(1000), "bench.jsonl", error);  // 142 actions: drawn
  if (!run) state.SkipWithError(error.c_str());
  for (auto _ : state) {
    std::string html = html_report({*run});
    benchmark::DoNotOptimize(html);
  }
}

BENCHMARK(BM_ReadRun)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HtmlReport)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Report)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HtmlReportSmallPlanGraph)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace coplan::report

BENCHMARK_MAIN();

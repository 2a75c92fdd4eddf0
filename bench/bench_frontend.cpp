// Parse + check throughput of the front end on generated task files of 1, 10 and 100 MB.
// Reports MB/s (bytes_per_second) and the process's peak resident memory.
#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include "bench/task_generator.hpp"
#include "compiler/driver/frontend.hpp"
#include "compiler/parser/parser.hpp"

namespace {

double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

const std::string& input_of(std::size_t megabytes) {
  static std::string cached;
  static std::size_t cached_mb = 0;
  if (cached_mb != megabytes) {
    cached = coplan::bench::generate_task_file(megabytes << 20);
    cached_mb = megabytes;
  }
  return cached;
}

// Parse + check of the generated file of state.range(0) MB. Cold runs empty the arena's block
// pool first, so that every run pays for fresh memory, as `coplan check` in a new process does.
// `threads` 0 parses on every core, as `coplan check` does. Rates are of wall-clock time.
void parse_and_check(benchmark::State& state, bool cold, int threads = 0) {
  std::string_view root = COPLAN_SOURCE_DIR;
  const std::string& text = input_of(static_cast<std::size_t>(state.range(0)));
  coplan::FrontEndOptions options;
  options.load.stdlib_dir = std::string(root) + "/stdlib";
  options.threads = threads;
  std::size_t diagnostics = 0;
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      coplan::ast::Arena::release_pooled();
      state.ResumeTiming();
    }
    auto result = coplan::run_front_end_texts({{"generated.task", text}}, options);
    diagnostics = result.diagnostics.diagnostics().size();
    benchmark::DoNotOptimize(result.model.operators.size());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
  state.counters["diagnostics"] = static_cast<double>(diagnostics);
  state.counters["peak_rss_MB"] = peak_rss_mb();
  state.counters["input_MB"] = static_cast<double>(text.size()) / (1 << 20);
}

// The three input sizes, timed by the wall clock, three runs each.
void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
}

void BM_ParseAndCheck(benchmark::State& state) {
  parse_and_check(state, false);
}
BENCHMARK(BM_ParseAndCheck)->Apply(sizes);

void BM_ParseAndCheckCold(benchmark::State& state) {
  parse_and_check(state, true);
}
BENCHMARK(BM_ParseAndCheckCold)->Apply(sizes);

// The same on one thread: the sequential cost of the front end.
void BM_ParseAndCheckOneThread(benchmark::State& state) {
  parse_and_check(state, false, 1);
}
BENCHMARK(BM_ParseAndCheckOneThread)->Apply(sizes);

// Parse alone, on every core and on one thread (state.range(1)).
void BM_ParseOnly(benchmark::State& state) {
  const std::string& text = input_of(static_cast<std::size_t>(state.range(0)));
  coplan::SourceManager sm;
  uint32_t file = sm.add("generated.task", text);
  coplan::ParseOptions options;
  options.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    coplan::DiagnosticSink sink;
    auto module = coplan::parse_module(sm, file, sink, options);
    benchmark::DoNotOptimize(module.decls.size());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseOnly)
    ->Args({10, 0})
    ->Args({10, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

// Front end of large problems: a generated fleet problem of 1, 10 and 100 MB (about 34,000
// facts a megabyte, most of them state-variable assignments; bench/task_generator.hpp), read
// from a file as `coplan check` reads it.
//
// BM_ProblemCheck/<MB> is what `coplan check problem.task` does (the per-root linter's front
// end); BM_ProblemLower/<MB> is `coplan plan`'s front end: the front end without lints, then
// lowering to the planner's initial state. Each reports the rate (bytes_per_second, of wall
// time) and the peak memory of one run: the process's peak resident set is reset before each
// run (/proc/self/clear_refs), and `peak_bytes_per_input_byte` is the rise of the peak over the
// resident set before the run, over the size of the input. 100 MB runs once (about 10 s).
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench/task_generator.hpp"
#include "compiler/driver/frontend.hpp"
#include "runtime/planner/lower.hpp"

namespace {

namespace fs = std::filesystem;

// kB of a /proc/self/status line ("VmHWM:", "VmRSS:").
double status_kb(const char* key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::string(key).size()));
  }
  return 0;
}

// Resets the peak resident set to the current one (Linux 4.0 and later).
bool reset_peak() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.close();
  return static_cast<bool>(clear);
}

// The generated problem of `megabytes` MB, written once per process: its path and size.
std::pair<std::string, std::size_t> problem_file(std::size_t megabytes) {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("coplan_bench_problem_" + std::to_string(getpid()));
    fs::create_directories(d);
    std::ofstream(d / "fleet.task") << coplan::bench::fleet_domain();
    return d;
  }();
  fs::path path = dir / ("problem" + std::to_string(megabytes) + ".task");
  if (!fs::exists(path)) {
    std::ofstream(path) << coplan::bench::generate_fleet_problem(megabytes << 20, "fleet.task");
  }
  return {path.string(), static_cast<std::size_t>(fs::file_size(path))};
}

// Removes the generated files at exit.
struct Cleanup {
  ~Cleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("coplan_bench_problem_" + std::to_string(getpid())),
                   ec);
  }
} cleanup;

template <typename Run>
void measure(benchmark::State& state, Run run) {
  auto [path, bytes] = problem_file(static_cast<std::size_t>(state.range(0)));
  double peak_kb = 0, rise_kb = 0;
  std::size_t diagnostics = 0;
  for (auto _ : state) {
    state.PauseTiming();
    coplan::ast::Arena::release_pooled();  // every run pays for fresh memory, as a process does
    const bool reset = reset_peak();
    const double before = status_kb("VmRSS:");
    state.ResumeTiming();
    diagnostics = run(path);
    state.PauseTiming();
    peak_kb = status_kb("VmHWM:");
    if (reset) rise_kb = std::max(rise_kb, peak_kb - before);
    state.ResumeTiming();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["input_MB"] = static_cast<double>(bytes) / (1 << 20);
  state.counters["peak_rss_MB"] = peak_kb / 1024;
  state.counters["peak_bytes_per_input_byte"] = rise_kb * 1024 / static_cast<double>(bytes);
  state.counters["diagnostics"] = static_cast<double>(diagnostics);
}

coplan::FrontEndOptions options(bool lints) {
  coplan::FrontEndOptions o;
  o.load.stdlib_dir = std::string(COPLAN_SOURCE_DIR) + "/stdlib";
  o.lints = lints;
  return o;
}

void BM_ProblemCheck(benchmark::State& state) {
  measure(state, [](const std::string& path) {
    auto result = coplan::run_front_end_per_root({{path, std::nullopt}}, options(true));
    return result.diagnostics.diagnostics().size();
  });
}

void BM_ProblemLower(benchmark::State& state) {
  measure(state, [](const std::string& path) {
    auto front = coplan::run_front_end({path}, options(false));
    coplan::DiagnosticSink sink;
    int problem = coplan::planner::find_problem(front, "", sink);
    std::size_t facts = 0;
    if (problem >= 0) {
      auto domain = coplan::planner::lower_problem(front, problem, sink);
      if (domain) facts = domain->init.size();
    }
    benchmark::DoNotOptimize(facts);
    return front.diagnostics.diagnostics().size() + sink.diagnostics().size();
  });
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)->UseRealTime();
  b->Arg(1)->Iterations(3);
}

BENCHMARK(BM_ProblemCheck)->Apply(sizes);
BENCHMARK(BM_ProblemCheck)->Arg(10)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProblemCheck)->Arg(100)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProblemLower)->Apply(sizes);
BENCHMARK(BM_ProblemLower)->Arg(10)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProblemLower)->Arg(100)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

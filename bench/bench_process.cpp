// Process backend benchmarks: how long it takes to read what a program writes, from its ready
// message to the last message on the event loop -- one long line (up to the 1 MiB limit) and
// many short ones. Reading is linear: the time per byte stays flat as the line grows. Each
// iteration starts the program (`cat` of a prepared file), so a few milliseconds of start-up are
// included; compare sizes, not absolute figures.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "runtime/backends/process.hpp"
#include "runtime/executor/event_loop.hpp"
#include "runtime/executor/plan_builder.hpp"

namespace {

using namespace coplan;

std::string prepare(const std::string& name, std::size_t line_bytes, std::size_t lines) {
  std::string path = "/tmp/coplan_bench_process_" + std::to_string(getpid()) + "_" + name;
  std::ofstream out(path, std::ios::binary);
  out << "{\"type\":\"ready\"}\n";
  const std::string head = "{\"type\":\"note\",\"text\":\"";
  const std::string tail = "\"}\n";
  std::string text(line_bytes - head.size() - tail.size() + 1, 'x');
  for (std::size_t i = 0; i < lines; ++i) out << head << text << tail;
  return path;
}

void read_messages(benchmark::State& state, const std::string& path, std::size_t lines,
                   std::size_t bytes) {
  exec::PlanBuilder b;
  b.agent("left_arm");
  b.op("get", {"left_arm"}, {"CF"}, 1);
  exec::Plan plan = b.build();
  for (auto _ : state) {
    exec::EventLoop loop(exec::ClockMode::real_time);
    backends::ProcessOptions options;
    options.kill_grace = 0;
    backends::ProcessBackend backend("cat " + path + "; exec sleep 60", options);
    if (!backend.open(loop, plan).empty()) state.SkipWithError("cannot start the program");
    std::size_t notes = 0;
    while (notes < lines) {
      std::optional<exec::Event> e = loop.next();
      if (!e || e->kind != exec::EventKind::world) {
        state.SkipWithError("the program was lost");
        break;
      }
      ++notes;
    }
    backend.close();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  unlink(path.c_str());
}

void BM_ProcessOneLongLine(benchmark::State& state) {
  auto bytes = static_cast<std::size_t>(state.range(0));
  std::string path = prepare("long_" + std::to_string(bytes), bytes, 1);
  read_messages(state, path, 1, bytes);
}
BENCHMARK(BM_ProcessOneLongLine)
    ->Arg(64 << 10)
    ->Arg(256 << 10)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ProcessManyShortLines(benchmark::State& state) {
  auto lines = static_cast<std::size_t>(state.range(0));
  std::string path = prepare("short_" + std::to_string(lines), 100, lines);
  read_messages(state, path, lines, lines * 100);
}
BENCHMARK(BM_ProcessManyShortLines)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

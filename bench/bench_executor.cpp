// Executor benchmarks: dispatch latency under the real clock (completion event -> next operator
// started) and operator throughput under the virtual clock with the scripted backend.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"

namespace {

using namespace coplan;

exec::Plan chain(int n) {
  exec::PlanBuilder b;
  b.agent("left_arm").agent("right_arm");
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> pre;
    if (i > 0) pre.push_back("s" + std::to_string(i - 1));
    b.op("step", {i % 2 ? "right_arm" : "left_arm"}, {std::to_string(i)}, 0, pre,
         {"s" + std::to_string(i)});
  }
  return b.build();
}

// Completes every operator from the executor's thread as soon as it starts and records the time
// from posting the completion to the start of the next operator.
class EchoBackend : public exec::Backend {
 public:
  std::string name() const override { return "echo"; }
  std::string open(exec::EventLoop& loop, const exec::Plan&) override {
    loop_ = &loop;
    return "";
  }
  void start(const exec::Operator& op, int attempt) override {
    auto now = std::chrono::steady_clock::now();
    if (posted_)
      latencies.push_back(std::chrono::duration<double, std::micro>(now - *posted_).count());
    posted_ = std::chrono::steady_clock::now();
    loop_->post(exec::completion(op.id, attempt, true));
  }
  void cancel(int, int) override {}
  void ask(const exec::AskPoint&) override {}
  std::vector<double> latencies;

 private:
  exec::EventLoop* loop_ = nullptr;
  std::optional<std::chrono::steady_clock::time_point> posted_;
};

void BM_DispatchLatencyRealClock(benchmark::State& state) {
  exec::Plan plan = chain(200);
  std::vector<double> all;
  for (auto _ : state) {
    exec::EventLoop loop(exec::ClockMode::real_time);
    EchoBackend backend;
    (void)backend.open(loop, plan);
    exec::Trace trace;
    exec::Executor executor(plan, backend, loop, trace, {});
    benchmark::DoNotOptimize(executor.run());
    all.insert(all.end(), backend.latencies.begin(), backend.latencies.end());
  }
  std::sort(all.begin(), all.end());
  state.counters["median_us"] = all[all.size() / 2];
  state.counters["p99_us"] = all[all.size() * 99 / 100];
}
BENCHMARK(BM_DispatchLatencyRealClock)->Unit(benchmark::kMillisecond);

void BM_VirtualThroughput(benchmark::State& state) {
  exec::Plan plan = chain(static_cast<int>(state.range(0)));
  bool traced = state.range(1) != 0;
  for (auto _ : state) {
    exec::EventLoop loop(exec::ClockMode::virtual_time);
    backends::ScriptedBackend backend({}, 1);
    (void)backend.open(loop, plan);
    exec::Trace trace;
    trace.set_enabled(traced);
    exec::Executor executor(plan, backend, loop, trace, {});
    benchmark::DoNotOptimize(executor.run());
  }
  state.counters["ops_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VirtualThroughput)->Args({1000, 1})->Args({1000, 0})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

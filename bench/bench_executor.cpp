// Executor benchmarks: dispatch latency under the real clock (completion event -> next operator
// started), operator throughput under the virtual clock with the scripted backend, the time
// the planner-backed replanner takes to re-plan a task of the stool (Test 2 CASE II), and the
// fault campaign (runs per second and the count of each outcome).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/backends/scripted.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/executor/plan_builder.hpp"
#include "runtime/session/replanner.hpp"
#include "tests/support/fault_campaign.hpp"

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

// One re-planning of bring(RL) after get(left_arm, RL) failed: exclusion, search from the live
// state, conversion of the fragment into operators (the domain is lowered once, outside).
void BM_ReplanStoolTask(benchmark::State& state) {
  const std::string task = std::string(COPLAN_SOURCE_DIR) + "/domains/stool/test2_case2.task";
  auto compiled = planner::compile_files({task});
  if (!compiled.graph) {
    state.SkipWithError("the stool does not compile");
    return;
  }
  const exec::Plan plan = exec::plan_from_graph(*compiled.graph);
  int failed = plan.find_op("get(left_arm, RL)");
  std::vector<int> live(plan.facts.size(), plan.false_value());
  for (const exec::Atom& a : plan.initial) live[static_cast<std::size_t>(a.fact)] = a.value;
  session::PlannerReplanner replanner(planner::lower_files({task}));
  for (auto _ : state) {
    exec::Plan copy = plan;
    std::vector<std::string> subtask = copy.ops[static_cast<std::size_t>(failed)].path;
    subtask.pop_back();
    exec::ReplanRequest request{copy, failed, live, {}, subtask, "grasp-lost", {}, {}};
    auto r = replanner.replan(request);
    if (!r) state.SkipWithError("no re-plan");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ReplanStoolTask)->Unit(benchmark::kMicrosecond);

// The fault campaign of tests/unit/gtest_executor_faults.cpp, one generated case per iteration
// (each checked against the invariants; every eighth run twice, for the replay): 0 the stool on
// the scripted and simulator backends, 1 the chair and kitting domains on the scripted backend,
// 2 the process backend (real clock). Counters: runs/s, the count per outcome per backend and
// domain, and violations (which must be 0). COPLAN_FAULT_CASES=N runs N cases (iterations):
//   COPLAN_FAULT_CASES=20000 build/bench/bench_executor
//   --benchmark_filter='BM_FaultCampaign/campaign:0'
void BM_FaultCampaign(benchmark::State& state) {
  namespace fc = coplan::exec::fault_campaign;
  fc::Case (*const generators[])(std::uint64_t) = {fc::generate, fc::generate_domain,
                                                   fc::generate_process};
  auto* gen = generators[state.range(0)];
  fc::Tally tally;
  int next = 0;
  for (auto _ : state) fc::run_cases(gen, next++, 1, tally);
  state.counters["runs/s"] = benchmark::Counter(tally.cases, benchmark::Counter::kIsRate);
  for (const auto& [outcome, n] : tally.outcomes) state.counters[outcome] = n;
  state.counters["violations"] = tally.violations;
  if (!tally.first_violations.empty()) state.SkipWithError(tally.first_violations[0].c_str());
}
[[maybe_unused]] benchmark::internal::Benchmark* const kFaultCampaign = [] {
  auto* b = benchmark::RegisterBenchmark("BM_FaultCampaign", BM_FaultCampaign);
  b->ArgName("campaign")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
  if (const char* n = std::getenv("COPLAN_FAULT_CASES")) b->Iterations(std::atoi(n));
  return b;
}();

BENCHMARK_MAIN();

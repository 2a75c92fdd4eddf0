// Simulator throughput: full stool assemblies (Test 1 CASE I plan, IK and trajectories for every
// robot operator; optionally the simulated human's own choices) run by the executor on the sim
// backend under the virtual clock. Reports episodes per second and the speed-up over real time
// (simulated seconds per wall second).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "compiler/ir/plan_graph.hpp"
#include "runtime/executor/executor.hpp"
#include "runtime/kinematics/robot.hpp"
#include "runtime/planner/planner.hpp"
#include "runtime/sim/backend.hpp"

namespace {

using namespace coplan;

std::string stdlib_dir() {
  auto dir = kinematics::find_stdlib();
  return dir ? dir->string() : "stdlib";
}

planner::CompileResult compile_stool(const std::string& problem) {
  std::filesystem::path domains = std::filesystem::path(stdlib_dir()).parent_path() / "domains";
  return planner::compile_files({(domains / "stool" / problem).string()});
}

exec::Plan stool_plan(const std::string& problem) {
  auto r = compile_stool(problem);
  std::string error;
  auto plan = exec::parse_plan(r.graph ? ir::write_plan_graph(*r.graph) : "{}", error);
  return plan ? *plan : exec::Plan{};
}

// The fault script `coplan run` gives the simulator for task files: the domain's networks and
// the plan's choice points, so the simulated human samples their own choices.
std::string with_human(const std::string& problem) {
  auto r = compile_stool(problem);
  std::string error;
  std::string human = r.graph ? sim::human_model_text(r.front, *r.graph, error) : "";
  return human.empty() ? "" : sim::add_human_model("", human, error);
}

void run_episodes(benchmark::State& state, const std::string& problem, const std::string& faults) {
  exec::Plan plan = stool_plan(problem);
  std::string error;
  auto scene = sim::load_scene(stdlib_dir() + "/scenes/stool.json", error);
  auto parsed = sim::parse_sim_faults(faults, error);
  if (plan.ops.empty() || !scene || !parsed) {
    state.SkipWithError(("cannot set up: " + error).c_str());
    return;
  }
  double simulated = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    sim::SimBackend backend(*scene, *parsed, seed++);
    exec::EventLoop loop(exec::ClockMode::virtual_time);
    backend.open(loop, plan);
    exec::Trace trace;
    trace.set_enabled(false);
    exec::Executor executor(plan, backend, loop, trace, exec::ExecutorOptions{});
    exec::RunResult r = executor.run();
    simulated += static_cast<double>(r.summary.makespan) * 1e-6;
    benchmark::DoNotOptimize(r);
  }
  state.counters["episodes_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

void BM_StoolTest1Case1(benchmark::State& state) {
  run_episodes(state, "test1_case1.task", "");
}
void BM_StoolTest1Case2(benchmark::State& state) {
  run_episodes(state, "test1_case2.task", "");
}
void BM_StoolTest1Case1WithHuman(benchmark::State& state) {
  run_episodes(state, "test1_case1.task", with_human("test1_case1.task"));
}
void BM_StoolNoisyFailures(benchmark::State& state) {
  run_episodes(state, "test1_case1.task", R"({"sim": {"failure_probability": 0.05}})");
}

BENCHMARK(BM_StoolTest1Case1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoolTest1Case2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoolTest1Case1WithHuman)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoolNoisyFailures)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

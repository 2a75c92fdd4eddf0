// Kinematics benchmarks. The IK benchmarks follow the TRAC-IK protocol: random joint configurations
// within limits (seeded), their FK poses as targets, tolerance 1e-5, a 5 ms budget per target.
//   build/bench/bench_kinematics --benchmark_filter=Fk
//   build/bench/bench_kinematics --benchmark_filter=IkTracProtocol/10000
#include <benchmark/benchmark.h>

#include <random>

#include "runtime/kinematics/ik.hpp"
#include "runtime/kinematics/robot.hpp"
#include "runtime/kinematics/trajectory.hpp"

namespace coplan::kinematics {
namespace {

const UrdfModel& baxter_model() {
  static const UrdfModel model =
      load_urdf(std::string(COPLAN_SOURCE_DIR) + "/stdlib/robots/baxter/baxter.urdf");
  return model;
}

std::vector<std::vector<double>> random_configurations(const Chain& chain, int count,
                                                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> out(count, std::vector<double>(chain.dof()));
  for (auto& q : out) {
    for (int i = 0; i < chain.dof(); ++i) {
      const ChainJoint& j = chain.joints()[i];
      q[i] = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
    }
  }
  return out;
}

void BM_Fk(benchmark::State& state) {
  const Chain arm = baxter_arm(baxter_model(), Side::Left);
  const auto configs = random_configurations(arm, 1024, 1);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(arm.forward(configs[k++ & 1023]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Fk);

void BM_FkJacobian(benchmark::State& state) {
  const Chain arm = baxter_arm(baxter_model(), Side::Left);
  const auto configs = random_configurations(arm, 1024, 1);
  Pose tip;
  Jacobian j;
  size_t k = 0;
  for (auto _ : state) {
    arm.forward_jacobian(configs[k++ & 1023].data(), tip, j);
    benchmark::DoNotOptimize(j.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FkJacobian);

// One pass over `targets` configurations per benchmark iteration, both arms alternating.
void BM_IkTracProtocol(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  IkOptions options;
  options.timeout_ms = 5.0;
  const IkSolver left(baxter_arm(baxter_model(), Side::Left), options);
  const IkSolver right(baxter_arm(baxter_model(), Side::Right), options);
  const auto configs = random_configurations(left.chain(), count, 2024);
  std::vector<Pose> targets;
  for (int t = 0; t < count; ++t) {
    targets.push_back((t % 2 ? right : left).chain().forward(configs[t]));
  }
  int solved = 0, attempted = 0;
  double total_ms = 0, worst_ms = 0;
  for (auto _ : state) {
    for (int t = 0; t < count; ++t) {
      const IkResult r = (t % 2 ? right : left).solve(targets[t]);
      solved += r.solved() ? 1 : 0;
      ++attempted;
      total_ms += r.elapsed_ms;
      worst_ms = std::max(worst_ms, r.elapsed_ms);
    }
  }
  state.counters["solve_rate_pct"] = 100.0 * solved / attempted;
  state.counters["mean_ms"] = total_ms / attempted;
  state.counters["worst_ms"] = worst_ms;
  state.counters["targets"] = attempted;
}
BENCHMARK(BM_IkTracProtocol)->Arg(200)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_TrajectoryPlanAndSample(benchmark::State& state) {
  const Chain arm = baxter_arm(baxter_model(), Side::Left);
  const MotionLimits limits = MotionLimits::from_chain(arm);
  const auto configs = random_configurations(arm, 256, 3);
  size_t k = 0;
  for (auto _ : state) {
    const JointTrajectory t =
        JointTrajectory::plan(configs[k & 255], configs[(k + 1) & 255], limits);
    benchmark::DoNotOptimize(t.position(0.5 * t.duration()));
    ++k;
  }
}
BENCHMARK(BM_TrajectoryPlanAndSample);

}  // namespace
}  // namespace coplan::kinematics

BENCHMARK_MAIN();

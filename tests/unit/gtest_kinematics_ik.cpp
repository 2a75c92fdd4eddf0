// Inverse kinematics on Baxter's arms: solve rate, accuracy, limits, reach and determinism.
#include <gtest/gtest.h>

#include <random>

#include "runtime/kinematics/ik.hpp"
#include "runtime/kinematics/robot.hpp"

namespace coplan::kinematics::ik_test {
namespace {

const std::string kBaxterUrdf =
    std::string(COPLAN_SOURCE_DIR) + "/stdlib/robots/baxter/baxter.urdf";

std::vector<double> random_joints(const Chain& chain, std::mt19937_64& rng) {
  std::vector<double> q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    const ChainJoint& j = chain.joints()[i];
    q[i] = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
  }
  return q;
}

TEST(KinematicsIk, SolvesRandomReachableTargets) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  for (Side side : {Side::Left, Side::Right}) {
    // The simulator's budget: an iteration cap decides, not the wall clock, so the count of
    // solved targets is the same on any machine and under the sanitizers.
    IkOptions options;
    options.timeout_ms = 1e7;
    options.max_iterations = 1500;
    const IkSolver solver(baxter_arm(model, side), options);
    std::mt19937_64 rng(side == Side::Left ? 11 : 12);
    int solved = 0;
    const int n = 100;
    for (int t = 0; t < n; ++t) {
      const Pose target = solver.chain().forward(random_joints(solver.chain(), rng));
      const IkResult r = solver.solve(target);
      if (!r.solved()) {
        EXPECT_FALSE(r.message.empty());
        continue;
      }
      ++solved;
      EXPECT_TRUE(solver.chain().within_limits(r.joints));
      const PoseError e = pose_error(target, solver.chain().forward(r.joints));
      EXPECT_LE(e.position, options.position_tolerance);
      EXPECT_LE(e.orientation, options.orientation_tolerance);
      EXPECT_NEAR(e.position, r.position_error, 1e-12);
    }
    EXPECT_GE(solved, n * 99 / 100) << side_name(side);
  }
}

TEST(KinematicsIk, SeedAtSolutionConvergesImmediately) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  const IkSolver solver(baxter_arm(model, Side::Left));
  const std::vector<double> q = {0.3, -0.5, 0.7, 1.2, -0.4, 0.9, 0.2};
  const IkResult r = solver.solve(solver.chain().forward(q), q);
  ASSERT_TRUE(r.solved());
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.restarts, 0);
}

TEST(KinematicsIk, DeterministicForASeed) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  IkOptions options;
  options.timeout_ms = 1e6;
  options.max_iterations = 3000;  // the budget is counted in iterations, so timing cannot matter
  options.seed = 99;
  const IkSolver solver(baxter_arm(model, Side::Right), options);
  std::mt19937_64 rng(5);
  for (int t = 0; t < 10; ++t) {
    const Pose target = solver.chain().forward(random_joints(solver.chain(), rng));
    const IkResult a = solver.solve(target), b = solver.solve(target);
    EXPECT_EQ(a.joints, b.joints);
    EXPECT_EQ(a.iterations, b.iterations);
  }
}

TEST(KinematicsIk, ReportsOutOfReach) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  const IkSolver solver(baxter_arm(model, Side::Left));
  EXPECT_GT(solver.reach(), 1.0);
  EXPECT_LT(solver.reach(), 1.5);
  const IkResult r = solver.solve(Pose::translation({3.0, 0.5, 0.2}));
  EXPECT_EQ(r.status, IkStatus::OutOfReach);
  EXPECT_NE(r.message.find("unreachable"), std::string::npos) << r.message;
}

TEST(KinematicsIk, ReportsWhenBudgetRunsOut) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  IkOptions options;
  options.timeout_ms = 2;
  const IkSolver solver(baxter_arm(model, Side::Left), options);
  // Within reach of the bound but behind the robot's own body: no configuration reaches it.
  const IkResult r = solver.solve(Pose::translation({-0.6, -0.5, 0.0}));
  EXPECT_EQ(r.status, IkStatus::NotFound);
  EXPECT_NE(r.message.find("timed out"), std::string::npos) << r.message;
  EXPECT_TRUE(solver.chain().within_limits(r.joints));
  EXPECT_THROW(solver.solve(Pose(), std::vector<double>(3, 0.0)), KinematicsError);
}

}  // namespace
}  // namespace coplan::kinematics::ik_test

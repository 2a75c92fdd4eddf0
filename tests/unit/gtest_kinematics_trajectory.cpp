// Joint-space motion timing: trapezoidal/triangular profiles under scaled velocity limits.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/kinematics/robot.hpp"
#include "runtime/kinematics/trajectory.hpp"

namespace coplan::kinematics::trajectory_test {
namespace {

MotionLimits two_joint_limits() {
  MotionLimits limits;
  limits.velocity = {1.0, 2.0};
  limits.acceleration = {1.0, 1.0};
  limits.speed_ratio = 0.5;
  return limits;
}

TEST(KinematicsTrajectory, TrapezoidDurationAndSamples) {
  // Joint 0 moves 2 rad at <= 0.5 rad/s with 1 rad/s^2: ramps of 0.5 s (0.125 rad each), cruise 3.5
  // s.
  const JointTrajectory t =
      JointTrajectory::plan(std::vector{0.0, 0.0}, std::vector{2.0, -1.0}, two_joint_limits());
  EXPECT_TRUE(t.has_cruise());
  EXPECT_NEAR(t.duration(), 4.5, 1e-12);
  EXPECT_EQ(t.position(0.0), (std::vector{0.0, 0.0}));
  EXPECT_NEAR(t.position(t.duration())[0], 2.0, 1e-12);
  EXPECT_NEAR(t.position(t.duration())[1], -1.0, 1e-12);
  EXPECT_NEAR(t.position(0.5)[0], 0.125, 1e-12);
  EXPECT_NEAR(t.position(2.25)[0], 1.0, 1e-12);
  EXPECT_NEAR(t.velocity(2.0)[0], 0.5, 1e-12);
  EXPECT_NEAR(t.velocity(2.0)[1], -0.25, 1e-12);  // synchronised: the other joint slows down
  EXPECT_EQ(t.velocity(10.0)[0], 0.0);
}

TEST(KinematicsTrajectory, ShortMoveIsTriangular) {
  const JointTrajectory t =
      JointTrajectory::plan(std::vector{0.0, 0.0}, std::vector{0.1, 0.0}, two_joint_limits());
  EXPECT_FALSE(t.has_cruise());
  EXPECT_NEAR(t.duration(), 2 * std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(t.position(t.duration() / 2)[0], 0.05, 1e-12);
  EXPECT_LE(t.velocity(t.duration() / 2)[0], 0.5 + 1e-12);
}

TEST(KinematicsTrajectory, RespectsLimitsEverywhere) {
  const UrdfModel model =
      load_urdf(std::string(COPLAN_SOURCE_DIR) + "/stdlib/robots/baxter/baxter.urdf");
  const Chain arm = baxter_arm(model, Side::Left);
  const MotionLimits limits = MotionLimits::from_chain(arm);
  EXPECT_EQ(limits.velocity, (std::vector{1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0}));
  const std::vector<double> a = {0, 0, 0, 0, 0, 0, 0}, b = {1.0, -0.5, 2.0, 1.5, -3.0, 1.0, 2.5};
  const JointTrajectory t = JointTrajectory::plan(a, b, limits);
  EXPECT_GT(t.duration(), 2.0 / (0.3 * 1.5));
  const double dt = t.duration() / 500;
  for (int k = 0; k <= 500; ++k) {
    const std::vector<double> v = t.velocity(k * dt);
    for (size_t i = 0; i < v.size(); ++i)
      EXPECT_LE(std::abs(v[i]), 0.3 * limits.velocity[i] + 1e-9);
    if (k > 0) {
      const std::vector<double> p0 = t.position((k - 1) * dt), p1 = t.position(k * dt);
      for (size_t i = 0; i < v.size(); ++i) {
        EXPECT_LE(std::abs(p1[i] - p0[i]), 0.3 * limits.velocity[i] * dt + 1e-9);
      }
    }
  }
}

TEST(KinematicsTrajectory, NoMotionAndBadInput) {
  const JointTrajectory t =
      JointTrajectory::plan(std::vector{1.0}, std::vector{1.0}, MotionLimits{{1.0}, {}, 0.3, 2.0});
  EXPECT_EQ(t.duration(), 0.0);
  EXPECT_EQ(t.position(3.0), std::vector{1.0});
  EXPECT_THROW(JointTrajectory::plan(std::vector{1.0}, std::vector{1.0, 2.0},
                                     MotionLimits{{1.0}, {}, 0.3, 2.0}),
               KinematicsError);
  EXPECT_THROW(
      JointTrajectory::plan(std::vector{0.0}, std::vector{1.0}, MotionLimits{{1.0}, {}, 1.5}),
      KinematicsError);
  EXPECT_THROW(
      JointTrajectory::plan(std::vector{0.0}, std::vector{1.0}, MotionLimits{{0.0}, {}, 0.3, 2.0}),
      KinematicsError);
}

}  // namespace
}  // namespace coplan::kinematics::trajectory_test

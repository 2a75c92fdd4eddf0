// `coplan robot` numeric input: a quaternion that is not of unit norm, non-finite numbers, wrong
// joint counts and joints outside their limits are refused (exit 2), never silently adjusted; a
// seed outside the limits is clamped with a warning. The pose helper is checked directly too.
#include <gtest/gtest.h>

#include "tests/support/piped_run.hpp"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <random>
#include <string>

#include "runtime/kinematics/pose.hpp"

namespace coplan::kinematics::input_cli_test {
namespace {

using CliRun = coplan::testing_cli::PipedRun;

CliRun robot(const std::string& args) {
  return coplan::testing_cli::run_piped("robot " + args);
}

bool has(const CliRun& r, const std::string& part) {
  return r.out.find(part) != std::string::npos;
}

TEST(KinematicsInput, UnitQuaternionProblem) {
  EXPECT_EQ(unit_quaternion_problem({0, 0, 0, 1}), "");
  EXPECT_EQ(unit_quaternion_problem({0, 0, 0, 1 + 0.9e-6}), "");
  EXPECT_NE(unit_quaternion_problem({0, 0, 0, 1 + 1.1e-6}), "");
  EXPECT_NE(unit_quaternion_problem({0, 0, 0, 0}).find("is zero"), std::string::npos);
  EXPECT_NE(unit_quaternion_problem({0, 0, 0, std::nan("")}).find("not finite"), std::string::npos);
  const std::string two = unit_quaternion_problem({0, 0, 0, 2});
  EXPECT_NE(two.find("has norm 2, not 1 (tolerance 1e-06)"), std::string::npos) << two;
  EXPECT_NE(two.find("e.g. (0, 0, 0, 1)"), std::string::npos) << two;
  // Over random quaternions: accepted exactly when the norm is within the tolerance of 1.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> scale(1 - 4e-6, 1 + 4e-6);
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector4d q(g(rng), g(rng), g(rng), g(rng));
    q = q.normalized() * scale(rng);
    EXPECT_EQ(unit_quaternion_problem(q).empty(), std::fabs(q.norm() - 1) <= 1e-6) << i;
  }
}

TEST(KinematicsInput, NonUnitQuaternionIsRefused) {
  // Used to be normalised silently and solved.
  const CliRun r = robot("ik --arm left --pose 0.6,0.3,0.1,0,1,0,0.1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(has(r, "--pose: the quaternion (0, 1, 0, 0.1) has norm 1.00498756211, not 1"))
      << r.out;
  EXPECT_FALSE(has(r, "solved")) << r.out;
  const CliRun zero = robot("ik --arm left --pose 0.6,0.3,0.1,0,0,0,0");
  EXPECT_EQ(zero.code, 2) << zero.out;
  EXPECT_TRUE(has(zero, "the quaternion is zero")) << zero.out;
  // A unit quaternion is accepted (the solve time is not what this is about: generous enough
  // for a sanitizer build on a loaded machine).
  const CliRun unit = robot("ik --arm left --pose 0.7,0.3,0.1,0,1,0,0 --timeout-ms 5000");
  EXPECT_EQ(unit.code, 0) << unit.out;
}

TEST(KinematicsInput, NonFiniteAndMiscountedNumbersAreRefused) {
  for (const char* args :
       {"fk --arm left --joints 0,0,0,0,0,0,inf", "fk --arm left --joints 0,0,0,0,0,0,nan",
        "fk --arm left --joints 0,0,0,0,0,0,1e999", "ik --arm left --pose 0.6,0.3,0.1,0,1,0",
        "ik --arm left --pose 0.6,0.3,nan,0,1,0,0", "fk --arm left --joints 0,0,0,0,0,0,0,0",
        "fk --arm left --joints 0,0,0,0,0,0,",
        "ik --arm left --pose 0.6,0.3,0.1,0,1,0,0 --seed 1e30",
        "move --arm left --from 0,0,0,0,0,0,0 --to 0,0,0,0,0,0,0.1 --speed-ratio 2",
        "move --arm left --from 0,0,0,0,0,0,0 --to 0,0,0,0,0,0,0.1 --acceleration 0",
        "fk --arm left --joints 0,0,0,0,0,0,0 --tool-offset inf"}) {
    const CliRun r = robot(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_TRUE(has(r, "coplan robot ")) << args << "\n" << r.out;
  }
}

TEST(KinematicsInput, JointsOutsideTheLimitsAreRefused) {
  const CliRun fk = robot("fk --arm left --joints 0,0,0,0,0,0,3.1");
  EXPECT_EQ(fk.code, 2) << fk.out;
  EXPECT_TRUE(has(fk, "--joints: left_w2 = 3.1 is outside its limits [-3.059, 3.059]")) << fk.out;
  const CliRun move = robot("move --arm left --from 0,0,0,-0.1,0,0,0 --to 0,0,0,0,0,0,0");
  EXPECT_EQ(move.code, 2) << move.out;
  EXPECT_TRUE(has(move, "--from: left_e1 = -0.1 is outside its limits [-0.05, 2.618]")) << move.out;
  // At the limits is fine, also as `info` prints them (1.70168 for 1.70167993878).
  EXPECT_EQ(robot("fk --arm left --joints 1.70167993878,0,0,0,0,0,-3.059").code, 0);
  EXPECT_EQ(robot("fk --arm left --joints 1.70168,0,0,0,0,0,-3.059").code, 0);
  EXPECT_EQ(robot("fk --arm left --joints 1.701685,0,0,0,0,0,-3.059").code, 0);
  EXPECT_EQ(robot("fk --arm left --joints 1.70169,0,0,0,0,0,-3.059").code, 2);
  // A seed is a starting point: clamped into the limits, with a warning.
  const CliRun ik =
      robot("ik --arm left --pose 0.7,0.3,0.1,0,1,0,0 --timeout-ms 50 --seed-joints 0,0,0,0,0,0,9");
  EXPECT_EQ(ik.code, 0) << ik.out;
  EXPECT_TRUE(has(ik,
                  "warning: --seed-joints: left_w2 = 9 is outside its limits [-3.059, 3.059]; "
                  "the search starts from 3.059"))
      << ik.out;
}

}  // namespace
}  // namespace coplan::kinematics::input_cli_test

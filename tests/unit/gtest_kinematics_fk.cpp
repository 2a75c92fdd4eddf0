// Forward kinematics checked against transforms composed by hand from Baxter's published joint
// facts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "runtime/kinematics/chain.hpp"
#include "runtime/kinematics/fast_math.hpp"
#include "runtime/kinematics/robot.hpp"

namespace coplan::kinematics::fk_test {
namespace {

const std::string kBaxterUrdf =
    std::string(COPLAN_SOURCE_DIR) + "/stdlib/robots/baxter/baxter.urdf";

using M3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;

M3 rot_x(double a) {
  M3 r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
M3 rot_y(double a) {
  M3 r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
M3 rot_z(double a) {
  M3 r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

struct Frame {
  M3 r = M3::Identity();
  V3 p = V3::Zero();
  // this * (translate(xyz) * Rz(yaw) Ry(pitch) Rx(roll))
  void then(const V3& xyz, double roll, double pitch, double yaw) {
    p += r * xyz;
    r = r * rot_z(yaw) * rot_y(pitch) * rot_x(roll);
  }
  void turn_z(double q) { r = r * rot_z(q); }
};

// Baxter's arm, written out joint by joint (torso_t0 is the identity).
Frame baxter_by_hand(bool left, const double q[7], double past_hand) {
  const double h = 1.57079632679;
  Frame f;
  f.then(V3(0.024645, left ? 0.219645 : -0.219645, 0.118588), 0, 0, left ? 0.7854 : -0.7854);
  f.then(V3(0.055695, 0, 0.011038), 0, 0, 0);
  f.turn_z(q[0]);
  f.then(V3(0.069, 0, 0.27035), -h, 0, 0);
  f.turn_z(q[1]);
  f.then(V3(0.102, 0, 0), h, 0, h);
  f.turn_z(q[2]);
  f.then(V3(0.069, 0, 0.26242), -h, -h, 0);
  f.turn_z(q[3]);
  f.then(V3(0.10359, 0, 0), h, 0, h);
  f.turn_z(q[4]);
  f.then(V3(0.01, 0, 0.2707), -h, -h, 0);
  f.turn_z(q[5]);
  f.then(V3(0.115975, 0, 0), h, 0, h);
  f.turn_z(q[6]);
  f.then(V3(0, 0, 0.11355 + past_hand), 0, 0, 0);
  return f;
}

const double kLower[7] = {-1.70167993878, -2.147,         -3.05417993878, -0.05,
                          -3.059,         -1.57079632679, -3.059};
const double kUpper[7] = {1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059};

TEST(KinematicsFk, MatchesHandComposition) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  std::vector<std::vector<double>> poses = {
      {0, 0, 0, 0, 0, 0, 0},
      std::vector<double>(kLower, kLower + 7),
      std::vector<double>(kUpper, kUpper + 7),
      {0.3, -0.5, 0.7, 1.2, -0.4, 0.9, 0.2},
      {-1.2, 0.8, -2.5, 0.1, 2.9, -1.3, 1.7},
  };
  for (bool left : {true, false}) {
    for (double offset : {0.0, 0.025, kBaxterElectricGripperOffset}) {
      const Chain arm = baxter_arm(model, left ? Side::Left : Side::Right, offset);
      for (const auto& q : poses) {
        const Frame expected = baxter_by_hand(left, q.data(), offset);
        const Pose got = arm.forward(q);
        EXPECT_LT((got.position - expected.p).norm(), 1e-9);
        EXPECT_LT((got.rotation - expected.r).norm(), 1e-9);
      }
    }
  }
}

// Reference positions of `*_gripper` (0.025 m past the hand), computed separately from the URDF.
TEST(KinematicsFk, GripperLinkReferencePositions) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  const Chain left = Chain::extract(model, "base", "left_gripper");
  const Chain right = Chain::extract(model, "base", "right_gripper");
  const std::vector<double> zero(7, 0.0), upper(kUpper, kUpper + 7);
  EXPECT_LT(
      (left.forward(zero).position - V3(0.815139432058, 1.010142335723, 0.320976000003)).norm(),
      1e-9);
  EXPECT_LT(
      (right.forward(zero).position - V3(0.81513943207, -1.010142335712, 0.320976000003)).norm(),
      1e-9);
  std::vector<double> mixed = upper;
  mixed[2] = kLower[2];
  mixed[6] = kLower[6];
  EXPECT_LT(
      (left.forward(mixed).position - V3(-0.330399341317, 0.628644436404, 0.36451035849)).norm(),
      1e-9);
  EXPECT_LT(
      (right.forward(mixed).position - V3(0.433645740552, 0.135397838976, 0.36451035849)).norm(),
      1e-9);
}

TEST(KinematicsFk, ToolOffsetEqualsGripperLink) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  const Chain tool = baxter_arm(model, Side::Left, kBaxterUrdfEndpointOffset);
  const Chain link = Chain::extract(model, "base", "left_gripper");
  const std::vector<double> q = {0.3, -0.5, 0.7, 1.2, -0.4, 0.9, 0.2};
  EXPECT_LT((tool.forward(q).position - link.forward(q).position).norm(), 1e-12);
  EXPECT_EQ(tool.tip(), "left_endpoint");
}

TEST(KinematicsFk, JacobianMatchesFiniteDifferences) {
  const UrdfModel model = load_urdf(kBaxterUrdf);
  const Chain arm = baxter_arm(model, Side::Right);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q(7);
    for (int i = 0; i < 7; ++i)
      q[i] = std::uniform_real_distribution<double>(kLower[i], kUpper[i])(rng);
    Pose tip;
    Jacobian j;
    arm.forward_jacobian(q.data(), tip, j);
    EXPECT_LT((tip.position - arm.forward(q).position).norm(), 1e-15);
    const double h = 1e-6;
    for (int i = 0; i < 7; ++i) {
      std::vector<double> qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose a = arm.forward(qp), b = arm.forward(qm);
      const V3 v = (a.position - b.position) / (2 * h);
      const V3 w = rotation_log(a.rotation * b.rotation.transpose()) / (2 * h);
      EXPECT_LT((v - j.col(i).head<3>()).norm(), 1e-7);
      EXPECT_LT((w - j.col(i).tail<3>()).norm(), 1e-7);
    }
  }
}

// Arbitrary axes (Rodrigues), prismatic and continuous joints.
TEST(KinematicsFk, GeneralJointTypes) {
  const UrdfModel m = parse_urdf(R"(<robot name="g">
    <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
    <joint name="j1" type="continuous"><parent link="a"/><child link="b"/>
      <origin xyz="0 0 1" rpy="0.1 0.2 0.3"/><axis xyz="1 1 0"/></joint>
    <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
      <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1"/></joint>
    <joint name="j3" type="fixed"><parent link="c"/><child link="d"/><origin xyz="0 0 0.2"/></joint>
  </robot>)");
  const Chain chain = Chain::extract(m, "a", "d");
  ASSERT_EQ(chain.dof(), 2);
  EXPECT_TRUE(std::isinf(chain.joints()[0].lower));
  const std::vector<double> q = {0.7, 0.4};
  const V3 axis = V3(1, 1, 0).normalized();
  const M3 r1 =
      rotation_from_rpy(V3(0.1, 0.2, 0.3)) * Eigen::AngleAxisd(0.7, axis).toRotationMatrix();
  const V3 expected = V3(0, 0, 1) + r1 * (V3(0.5, 0, 0) + V3(0, 0.4, 0) + V3(0, 0, 0.2));
  const Pose got = chain.forward(q);
  EXPECT_LT((got.position - expected).norm(), 1e-12);
  EXPECT_LT((got.rotation - r1).norm(), 1e-12);
  Pose tip;
  Jacobian j;
  chain.forward_jacobian(q.data(), tip, j);
  EXPECT_LT((j.col(1).head<3>() - r1 * V3::UnitY()).norm(), 1e-12);
  EXPECT_TRUE(j.col(1).tail<3>().isZero());
}

TEST(KinematicsFk, QuaternionRoundTrip) {
  const Pose p = Pose::from_xyz_rpy(V3(1, 2, 3), V3(0.3, -1.2, 2.5));
  const Eigen::Vector4d q = p.quaternion_xyzw();
  EXPECT_GE(q[3], 0);
  const Pose back = Pose::from_position_quaternion(p.position, q);
  EXPECT_LT((back.rotation - p.rotation).norm(), 1e-12);
  EXPECT_NEAR(rotation_log(rot_x(3.1)).norm(), 3.1, 1e-12);
  EXPECT_NEAR(rotation_log(rot_y(std::numbers::pi)).norm(), std::numbers::pi, 1e-9);
}

}  // namespace
}  // namespace coplan::kinematics::fk_test

namespace coplan::kinematics::fk_test {
namespace {

TEST(KinematicsFk, FastSinCosMatchesLibrary) {
  double worst = 0;
  for (double x = -40; x <= 40; x += 1.7e-3) {
    double s = 0, c = 0;
    detail::sin_cos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 1e-15);
  double s = 0, c = 0;
  detail::sin_cos(1e9, s, c);
  EXPECT_EQ(s, std::sin(1e9));
}

}  // namespace
}  // namespace coplan::kinematics::fk_test

// URDF loading: the shipped Baxter description, error reporting, and agreement with a full URDF.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "runtime/kinematics/robot.hpp"
#include "runtime/kinematics/urdf.hpp"

namespace coplan::kinematics::urdf_test {
namespace {

const std::string kShippedBaxter =
    std::string(COPLAN_SOURCE_DIR) + "/stdlib/robots/baxter/baxter.urdf";

TEST(KinematicsUrdf, ShippedBaxterHasBothArms) {
  const UrdfModel model = load_urdf(kShippedBaxter);
  EXPECT_EQ(model.name, "baxter");
  for (const char* side : {"left", "right"}) {
    for (const char* j : {"_s0", "_s1", "_e0", "_e1", "_w0", "_w1", "_w2"}) {
      const UrdfJoint* joint = model.joint(std::string(side) + j);
      ASSERT_NE(joint, nullptr) << side << j;
      EXPECT_EQ(joint->type, JointType::Revolute);
      EXPECT_TRUE(joint->has_limits);
      EXPECT_GT(joint->velocity, 0);
    }
    EXPECT_TRUE(model.has_link(std::string(side) + "_hand"));
    EXPECT_TRUE(model.has_link(std::string(side) + "_gripper"));
  }
  const UrdfJoint* s1 = model.joint("left_s1");
  EXPECT_DOUBLE_EQ(s1->lower, -2.147);
  EXPECT_DOUBLE_EQ(s1->upper, 1.047);
  EXPECT_DOUBLE_EQ(s1->velocity, 1.5);
  EXPECT_DOUBLE_EQ(model.joint("right_w2")->velocity, 4.0);
  EXPECT_NEAR(s1->origin.position.z(), 0.27035, 1e-15);
}

TEST(KinematicsUrdf, ArmChainIsSevenJointsFromBase) {
  const UrdfModel model = load_urdf(kShippedBaxter);
  const Chain arm = Chain::extract(model, "base", "right_hand");
  ASSERT_EQ(arm.dof(), 7);
  const char* names[] = {"right_s0", "right_s1", "right_e0", "right_e1",
                         "right_w0", "right_w1", "right_w2"};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(arm.joints()[i].name, names[i]);
  // The torso and mount transforms are folded into s0's origin; the hand offset is the tip offset.
  EXPECT_NEAR(arm.tip_offset().position.z(), 0.11355, 1e-15);
  EXPECT_NEAR(arm.joints()[0].origin.position.z(), 0.118588 + 0.011038, 1e-12);
}

TEST(KinematicsUrdf, ChainErrors) {
  const UrdfModel model = load_urdf(kShippedBaxter);
  EXPECT_THROW(Chain::extract(model, "base", "no_such_link"), KinematicsError);
  EXPECT_THROW(Chain::extract(model, "left_hand", "right_hand"), KinematicsError);
  EXPECT_THROW(Chain::extract(model, "left_hand", "base"), KinematicsError);
}

int error_line(const std::string& xml) {
  try {
    parse_urdf(xml, "test.urdf");
  } catch (const UrdfError& e) {
    EXPECT_NE(std::string(e.what()).find("test.urdf:"), std::string::npos) << e.what();
    return e.line();
  }
  ADD_FAILURE() << "no error for:\n" << xml;
  return -1;
}

TEST(KinematicsUrdf, MalformedInputReportsLine) {
  EXPECT_EQ(error_line("<robot name='r'>\n<link name='a'>\n</robot>\n"), 2);  // unclosed <link>
  EXPECT_EQ(error_line("<robot>\n<link name='a'/>\n<link name='b'/>\n"
                       "<joint name='j' type='revolute'>\n<parent link='a'/><child link='b'/>\n"
                       "<limit lower='x' upper='1' velocity='1'/>\n</joint>\n</robot>"),
            6);
  EXPECT_EQ(error_line("<robot>\n<link name='a'/>\n<link name='b'/>\n"
                       "<joint name='j' type='hinge'>\n<parent link='a'/><child link='b'/>\n"
                       "</joint>\n</robot>"),
            4);
  EXPECT_EQ(error_line("<robot>\n<link name='a'/>\n"
                       "<joint name='j' type='fixed'>\n<parent link='a'/><child link='zz'/>\n"
                       "</joint>\n</robot>"),
            3);
  EXPECT_EQ(error_line("<robot>\n<link name='a'/>\n<link name='b'/>\n"
                       "<joint name='j' type='fixed'>\n<parent link='a'/><child link='b'/>\n"
                       "<origin xyz='1 2'/>\n</joint>\n</robot>"),
            6);
  EXPECT_EQ(error_line("<robot>\n<link name='a'/>\n<link name='a'/>\n</robot>"), 3);
  EXPECT_EQ(error_line("<model/>"), 1);
  EXPECT_THROW(load_urdf("/nonexistent/robot.urdf"), UrdfError);
}

TEST(KinematicsUrdf, ParsesOptionalPartsAndIgnoresTheRest) {
  const UrdfModel m = parse_urdf(R"(<robot name="r">
    <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    <link name="a"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
    <link name="b"/>
    <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
      <axis xyz="0 2 0"/><limit velocity="3"/></joint>
    <transmission name="t"/>
  </robot>)");
  ASSERT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.joints[0].type, JointType::Continuous);
  EXPECT_TRUE(m.joints[0].axis.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(m.joints[0].velocity, 3);
  EXPECT_TRUE(m.joints[0].origin.position.isZero());
}

TEST(KinematicsUrdf, StdlibIsFound) {
  const std::filesystem::path p = resolve_robot_description("baxter");
  EXPECT_TRUE(std::filesystem::exists(p)) << p;
  EXPECT_THROW(resolve_robot_description("no_such_robot"), UrdfError);
}

// The shipped description must carry the same kinematics as Rethink's full URDF.
TEST(KinematicsUrdf, ShippedMatchesFullBaxterUrdf) {
  const std::filesystem::path full =
      std::filesystem::path(COPLAN_SOURCE_DIR) / "../shared/data/baxter/baxter.urdf";
  if (!std::filesystem::exists(full)) GTEST_SKIP() << "full Baxter URDF not present: " << full;
  const UrdfModel ours = load_urdf(kShippedBaxter);
  const UrdfModel theirs = load_urdf(full);
  std::mt19937_64 rng(7);
  for (const char* tip : {"left_gripper", "right_gripper", "left_hand", "right_lower_elbow"}) {
    const Chain a = Chain::extract(ours, "base", tip);
    const Chain b = Chain::extract(theirs, "base", tip);
    ASSERT_EQ(a.dof(), b.dof()) << tip;
    for (int i = 0; i < a.dof(); ++i) {
      EXPECT_EQ(a.joints()[i].name, b.joints()[i].name);
      EXPECT_EQ(a.joints()[i].lower, b.joints()[i].lower);
      EXPECT_EQ(a.joints()[i].upper, b.joints()[i].upper);
      EXPECT_EQ(a.joints()[i].velocity, b.joints()[i].velocity);
    }
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<double> q(a.dof());
      for (int i = 0; i < a.dof(); ++i) {
        q[i] =
            std::uniform_real_distribution<double>(a.joints()[i].lower, a.joints()[i].upper)(rng);
      }
      const Pose pa = a.forward(q), pb = b.forward(q);
      EXPECT_LT((pa.position - pb.position).norm(), 1e-12) << tip;
      EXPECT_LT((pa.rotation - pb.rotation).norm(), 1e-12) << tip;
    }
  }
}

}  // namespace
}  // namespace coplan::kinematics::urdf_test

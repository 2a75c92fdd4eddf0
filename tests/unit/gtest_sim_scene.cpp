// The simulator's scene file: loading the shipped stool scene, clear errors for bad scenes, and
// reachability of the places by each arm computed with IK.
#include <gtest/gtest.h>

#include "runtime/sim/backend.hpp"
#include "runtime/sim/scene.hpp"

namespace coplan::sim {
namespace {

const std::string kStoolScene = std::string(COPLAN_SOURCE_DIR) + "/stdlib/scenes/stool.json";

Scene stool_scene() {
  std::string error;
  auto s = load_scene(kStoolScene, error);
  EXPECT_TRUE(s) << error;
  return s ? *s : Scene{};
}

std::string error_of(const std::string& text) {
  std::string error;
  EXPECT_FALSE(parse_scene(text, error));
  return error;
}

TEST(SimScene, LoadsTheStoolScene) {
  Scene s = stool_scene();
  ASSERT_EQ(s.arms.size(), 2u);
  ASSERT_EQ(s.parts.size(), 4u);
  EXPECT_EQ(s.arm("left_arm")->gripper.type, GripperType::vacuum);
  EXPECT_EQ(s.arm("right_arm")->gripper.type, GripperType::electric);
  EXPECT_EQ(s.part("CF")->marker, 11);
  EXPECT_TRUE(s.pose("hand_over.left_arm"));
  EXPECT_DOUBLE_EQ(s.speed_ratio, 0.3);
  EXPECT_DOUBLE_EQ(s.human.times.at("mount"), 8.0);
}

TEST(SimScene, BadScenesSayWhereAndWhat) {
  EXPECT_EQ(error_of("{"),
            "scene: not valid JSON: syntax error while parsing object key - unexpected end of "
            "input; expected string literal");
  EXPECT_EQ(error_of(R"({"parts": []})"), "scene: missing 'arms'");
  const std::string arm =
      R"({"agent": "left_arm", "side": "left", "gripper": {"type": "electric"}})";
  EXPECT_EQ(error_of(R"({"arms": [)" + arm + R"(], "parts": [{"id": "CF", "marker": 1,
                "slots": {"table": [1, 2]}}]})"),
            "parts[0].slots.table: expected [x, y, z]");
  EXPECT_EQ(error_of(R"({"arms": [{"agent": "a", "side": "up", "gripper": {"type": "electric"}}],
                "parts": []})"),
            "arms[0].side: expected \"left\" or \"right\", got \"up\"");
  EXPECT_EQ(error_of(R"({"arms": [{"agent": "a", "side": "left", "gripper": {"type": "glue"}}],
                "parts": []})"),
            "arms[0].gripper.type: expected \"electric\" or \"vacuum\", got \"glue\"");
  EXPECT_EQ(error_of(R"({"speed_ratio": 2, "arms": []})"), "speed_ratio: expected (0, 1]");
  EXPECT_EQ(error_of(R"({"arms": [)" + arm + R"(], "parts": [
                {"id": "CF", "marker": 1, "slots": {"table": [0, 0, 0]}},
                {"id": "LL", "marker": 1, "slots": {"table": [0, 0, 0]}}]})"),
            "parts[1].marker: duplicate marker");
  EXPECT_EQ(error_of(R"({"arms": [)" + arm + R"(], "human": {"time_noise": 1.5},
                "parts": [{"id": "CF", "marker": 1, "slots": {"table": [0, 0, 0]}}]})"),
            "human.time_noise: expected a fraction below 1");
}

TEST(SimScene, MissingFileNamesThePath) {
  std::string error;
  EXPECT_FALSE(load_scene("/nonexistent/scene.json", error));
  EXPECT_EQ(error, "/nonexistent/scene.json: cannot read");
}

TEST(SimScene, OnlyTheLeftArmReachesTheSideTable) {
  SimBackend sim(stool_scene(), SimFaults{}, 1);
  for (const std::string part : {"CF", "LL", "RL", "TO"}) {
    EXPECT_TRUE(sim.reaches("left_arm", part, "table")) << part;
    EXPECT_FALSE(sim.reaches("right_arm", part, "table")) << part;
    EXPECT_TRUE(sim.reaches("left_arm", part, "workspace")) << part;
    EXPECT_TRUE(sim.reaches("right_arm", part, "workspace")) << part;
  }
}

// The paper's cell (stool_paper): the parts' table lies in front of the robot, within reach of
// both arms and out of the person's.
TEST(SimScene, InThePapersCellBothArmsReachTheTable) {
  std::string error;
  auto s = load_scene(resolve_scene("stool_paper"), error);
  ASSERT_TRUE(s) << error;
  SimBackend sim(*s, SimFaults{}, 1);
  for (const std::string part : {"CF", "LL", "RL", "TO"}) {
    EXPECT_TRUE(sim.reaches("left_arm", part, "table")) << part;
    EXPECT_TRUE(sim.reaches("right_arm", part, "table")) << part;
    double d = (s->part(part)->slots.at("table") - s->human.position).norm();
    EXPECT_GT(d, s->human.reach) << part;
    double w = (s->part(part)->slots.at("workspace") - s->human.position).norm();
    EXPECT_LT(w, s->human.reach) << part;
  }
}

TEST(SimScene, EveryNamedPoseIsReachableByItsArm) {
  Scene s = stool_scene();
  SimBackend sim(s, SimFaults{}, 1);
  EXPECT_TRUE(sim.arm("left_arm")->reaches(*s.pose("hand_over.left_arm")));
  EXPECT_TRUE(sim.arm("right_arm")->reaches(*s.pose("hand_over.right_arm")));
  for (const std::string name :
       {"pass", "pass.PassLeft", "pass.PassRight", "hold", "hold.HoldSide", "hold.HoldCenter"}) {
    EXPECT_TRUE(sim.arm("left_arm")->reaches(*s.pose(name))) << name;
    EXPECT_TRUE(sim.arm("right_arm")->reaches(*s.pose(name))) << name;
  }
}

}  // namespace
}  // namespace coplan::sim

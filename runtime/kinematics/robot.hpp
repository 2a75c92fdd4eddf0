// Robot descriptions shipped with Coplan and the arm chains built from them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "runtime/kinematics/chain.hpp"
#include "runtime/kinematics/urdf.hpp"

namespace coplan::kinematics {

// Distance along the hand z axis from `*_hand` to the gripper endpoint.
inline constexpr double kBaxterElectricGripperOffset =
    0.1577;                                                  // electric gripper fingertip (default)
inline constexpr double kBaxterSuctionGripperOffset = 0.08;  // suction cup
inline constexpr double kBaxterUrdfEndpointOffset = 0.025;   // `*_gripper` link of the URDF

// The stdlib directory: $COPLAN_STDLIB if set, else `stdlib` next to or above the running
// executable, else the source tree's stdlib. Returns nullopt if none exists.
std::optional<std::filesystem::path> find_stdlib();

// `name` is a shipped robot ("baxter" -> stdlib/robots/baxter/baxter.urdf) or a path to a URDF
// file. Throws UrdfError if it resolves to nothing readable.
std::filesystem::path resolve_robot_description(std::string_view name);

enum class Side { Left, Right };

std::optional<Side> parse_side(std::string_view text);
std::string_view side_name(Side side);

// Baxter link names of one arm.
struct BaxterArmLinks {
  std::string base = "base";
  std::string hand;      // left_hand / right_hand: the frame the tool offset is measured from
  std::string endpoint;  // name given to the tool frame: left_endpoint / right_endpoint
};
BaxterArmLinks baxter_arm_links(Side side);

// The arm chain from `base` to `*_hand` (7 joints s0..w2), extended by `tool_offset` metres along
// the hand z axis. The tip frame is named `*_endpoint` (or `*_hand` for a zero offset).
Chain baxter_arm(const UrdfModel& model, Side side,
                 double tool_offset = kBaxterElectricGripperOffset);

// A chain with its tip pushed `tool_offset` metres along the tip z axis.
Chain with_tool_offset(const Chain& chain, double tool_offset, std::string tip_name);

}  // namespace coplan::kinematics

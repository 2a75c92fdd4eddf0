// The simulated cell (docs/simulator.md): the robot and its grippers, the places (the human's
// workspace, the robot's side table), the parts with their marker ids and a slot per place, the
// hand-over, pass and hold poses, the human's position, reach and action times, and the
// perception noise. Read from a JSON scene file.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/kinematics/pose.hpp"

namespace coplan::sim {

using kinematics::Pose;

enum class GripperType { electric, vacuum };

struct GripperSpec {
  GripperType type = GripperType::electric;
  double close_time = 0.5;        // s
  double open_time = 0.3;         // s
  double miss_probability = 0.0;  // a grasp closes on nothing
};

struct ArmSpec {
  std::string agent;  // plan agent name, e.g. "left_arm"
  std::string side;   // "left" / "right"
  GripperSpec gripper;
  std::vector<double> home;  // initial joints (7)
};

// A spare of a part: another piece with a marker of its own. A place it gives no slot for is the
// part's slot there, so a spare without slots lies where the part started.
struct SpareSpec {
  int marker = 0;
  std::map<std::string, Eigen::Vector3d> slots;
};

struct PartSpec {
  std::string id;  // plan object name, e.g. "CF"
  int marker = 0;
  std::map<std::string, Eigen::Vector3d> slots;  // place -> position of the part (base frame)
  std::vector<SpareSpec> spares;  // pieces that replace it, in order, when one is found broken

  // Piece 0 is the part itself, piece k >= 1 its k-th spare.
  int marker_of(int piece) const;
  // The position of `piece` at `place`, or nullptr when neither it nor the part has that slot.
  const Eigen::Vector3d* slot(int piece, std::string_view place) const;
};

struct HumanSpec {
  std::string agent = "human";
  Eigen::Vector3d position{1.45, 0.0, -0.1};  // where the person stands (base frame)
  double reach = 0.95;                        // m, from `position`
  std::map<std::string, double> times;        // take, orient, mount: seconds
  double pull_delay = 0.6;                    // s, from the arm arriving to the pull on the part
  double notice_delay = 2.0;                  // s, from touching a broken part to the button
  double time_noise = 0.0;  // each action time is scaled by 1 + U(-time_noise, time_noise)
  std::string model;        // model file of the person's preferences ("" = the domain's network)
};

struct PerceptionSpec {
  double position_noise = 0.002;  // m, standard deviation per axis
  double detect_time = 0.2;       // s, to find a marker before an approach
};

struct Scene {
  std::string robot = "baxter";  // shipped robot name or URDF path
  double speed_ratio = 0.3;
  double approach_height = 0.10;  // m, pre-grasp height above the grasp point
  double grasp_height = 0.02;     // m, grasp point above the part position
  double variant_offset = 0.04;   // m, GrabLeft/GrabRight shift along y
  std::vector<ArmSpec> arms;
  std::vector<PartSpec> parts;
  std::map<std::string, Pose> poses;  // named poses: "hand_over.left_arm", "pass.PassLeft", ...
  HumanSpec human;
  PerceptionSpec perception;
  Eigen::Vector3d bin{1.20, 0.60, -0.40};  // the discard bin, where broken pieces end

  const ArmSpec* arm(std::string_view agent) const;
  const PartSpec* part(std::string_view id) const;
  const Pose* pose(std::string_view name) const;
};

// Parses a scene; on failure returns nullopt and sets `error` to "<where>: <what>", e.g.
// "parts[1].slots.table: expected [x, y, z]", or with `file` to "FILE:LINE:COL: <where>: <what>".
// Unknown keys are errors ("arms[0].gripen: unknown key 'gripen'; did you mean 'gripper'?").
std::optional<Scene> parse_scene(std::string_view text, std::string& error,
                                 const std::string& file = "");
std::optional<Scene> load_scene(const std::string& path, std::string& error);
// stdlib/scenes/<name>.json when `name` has no '/' and no ".json", else the path itself.
std::string resolve_scene(const std::string& name);

// Grippers pointing down (the hand z axis along -z of the base frame).
Pose downward(const Eigen::Vector3d& position);

}  // namespace coplan::sim

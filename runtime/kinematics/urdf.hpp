// URDF reader: the link tree and the joints' kinematic facts (origin, axis, limits). Visual,
// collision, inertial and transmission elements are ignored, so full robot descriptions load as
// well.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/kinematics/pose.hpp"

namespace coplan::kinematics {

// A malformed or inconsistent description. what() reads "SOURCE:LINE: message" (LINE omitted if
// unknown).
class UrdfError : public std::runtime_error {
 public:
  UrdfError(const std::string& source, int line, const std::string& message);
  int line() const { return line_; }

 private:
  int line_;
};

enum class JointType { Fixed, Revolute, Continuous, Prismatic, Floating, Planar };

std::string_view joint_type_name(JointType type);

struct UrdfJoint {
  std::string name;
  JointType type = JointType::Fixed;
  std::string parent;
  std::string child;
  Pose origin;  // child frame (at zero position) in the parent link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // unit vector in the joint frame
  bool has_limits = false;
  double lower = 0;     // rad or m
  double upper = 0;     // rad or m
  double velocity = 0;  // rad/s or m/s; 0 when not given
  int line = 0;
};

struct UrdfModel {
  std::string name;
  std::string source;  // file name or "<string>", for messages
  std::vector<std::string> links;
  std::vector<UrdfJoint> joints;

  bool has_link(std::string_view link) const;
  // The joint whose child is `link`, or nullptr for the root.
  const UrdfJoint* parent_joint(std::string_view link) const;
  const UrdfJoint* joint(std::string_view name) const;
};

// Parses URDF text. Throws UrdfError with a line number on malformed XML, missing or bad
// attributes, unknown links, duplicate names, links with two parents or a tree with no single root.
UrdfModel parse_urdf(std::string_view xml, const std::string& source = "<string>");

// Reads and parses a file; throws UrdfError if it cannot be read.
UrdfModel load_urdf(const std::filesystem::path& path);

}  // namespace coplan::kinematics

// A serial kinematic chain between two links of a URDF tree, with fast forward kinematics and the
// geometric Jacobian. Fixed joints are folded into the transform of the next moving joint (or the
// tip).
#pragma once

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/kinematics/pose.hpp"
#include "runtime/kinematics/urdf.hpp"

namespace coplan::kinematics {

// Chains longer than this are rejected; it keeps joint vectors and Jacobians off the heap.
inline constexpr int kMaxDof = 16;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;

class KinematicsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ChainJoint {
  std::string name;
  std::string child_link;  // the link this joint moves
  JointType type = JointType::Revolute;
  Pose origin;  // from the previous moving joint's child frame, fixed joints folded in
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0;  // -inf/+inf for continuous joints
  double upper = 0;
  double velocity = 0;  // 0 when the URDF gives none
};

class Chain {
 public:
  Chain() = default;

  // The chain from `base` to `tip`; `base` must be an ancestor of `tip`. Throws KinematicsError for
  // unknown links, unrelated links and floating or planar joints on the way.
  static Chain extract(const UrdfModel& model, std::string_view base, std::string_view tip);

  const std::string& base() const { return base_; }
  const std::string& tip() const { return tip_; }
  int dof() const { return static_cast<int>(joints_.size()); }
  const std::vector<ChainJoint>& joints() const { return joints_; }
  // Fixed transform from the last moving joint's child frame to the tip frame.
  const Pose& tip_offset() const { return tip_offset_; }

  // A copy whose tip frame is moved by `tool` (expressed in the current tip frame).
  Chain with_tool(const Pose& tool, std::string tip_name) const;

  // Pose of the tip in the base frame. `q` holds dof() joint positions.
  Pose forward(const double* q) const;
  Pose forward(std::span<const double> q) const { return forward(q.data()); }
  // Tip pose and the geometric Jacobian (rows: linear velocity, then angular velocity, base frame).
  void forward_jacobian(const double* q, Pose& tip, Jacobian& jacobian) const;

  bool within_limits(std::span<const double> q, double tolerance = 1e-12) const;
  JointVector lower_limits() const;
  JointVector upper_limits() const;

 private:
  enum class Motion { RotateZ, Rotate, Slide };
  // A joint's fixed origin and motion, stored as plain row-major arrays for the FK loop.
  struct Segment {
    double rotation[9];
    double position[3];
    double axis[3];
    Motion motion;
  };
  // Running frame of the FK loop (row-major rotation, position).
  struct Frame {
    double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double p[3] = {0, 0, 0};
  };
  static Segment make_segment(const Pose& origin, const Eigen::Vector3d& axis, Motion motion);
  void rebuild_segments();
  // f <- f * origin * motion; `sc` holds sin and cos of a rotation angle, `q` a slide distance.
  static void apply_segment(const Segment& s, double q, const double sc[2], Frame& f);
  // Sines and cosines of all joint angles, computed up front so they overlap in the pipeline.
  void joint_sin_cos(const double* q, double (*sc)[2]) const;
  Pose finish(const Frame& f) const;

  std::string base_;
  std::string tip_;
  std::vector<ChainJoint> joints_;
  Pose tip_offset_;
  std::vector<Segment> segments_;
  Segment tip_segment_{};
};

}  // namespace coplan::kinematics

// Rigid transforms used throughout the kinematics library: a rotation matrix and a translation.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace coplan::kinematics {

// Pose of a child frame in a parent frame: p_parent = rotation * p_child + position.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();

  static Pose identity() { return {}; }
  static Pose translation(const Eigen::Vector3d& p) { return {Eigen::Matrix3d::Identity(), p}; }
  // URDF convention: fixed-axis roll about x, then pitch about y, then yaw about z (R = Rz*Ry*Rx).
  static Pose from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
  // Quaternion given as (x, y, z, w); it is normalised. Input from users is checked with
  // unit_quaternion_problem() first, so that a mistyped quaternion is not silently rescaled.
  static Pose from_position_quaternion(const Eigen::Vector3d& p, const Eigen::Vector4d& xyzw);

  Pose operator*(const Pose& child) const {
    return {rotation * child.rotation, position + rotation * child.position};
  }
  Pose inverse() const {
    Eigen::Matrix3d rt = rotation.transpose();
    return {rt, -(rt * position)};
  }
  // Unit quaternion (x, y, z, w) with w >= 0.
  Eigen::Vector4d quaternion_xyzw() const;
};

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

// A quaternion that is meant to be a rotation must have a norm within this of 1.
inline constexpr double kUnitQuaternionTolerance = 1e-6;

// Empty when (x, y, z, w) is finite and its norm is within `tolerance` of 1; otherwise what is
// wrong with it, e.g. "the quaternion (0, 0, 0, 2) has norm 2, not 1 (tolerance 1e-06); ...".
std::string unit_quaternion_problem(const Eigen::Vector4d& xyzw,
                                    double tolerance = kUnitQuaternionTolerance);

// Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r);

// Distance between two poses: position in metres and rotation angle in radians.
struct PoseError {
  double position = 0;
  double orientation = 0;
};
PoseError pose_error(const Pose& a, const Pose& b);

}  // namespace coplan::kinematics

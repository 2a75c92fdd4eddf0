#include "runtime/kinematics/pose.hpp"

#include <cmath>
#include <cstdio>

namespace coplan::kinematics {

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  const double cr = std::cos(rpy.x()), sr = std::sin(rpy.x());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  Eigen::Matrix3d r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return r;
}

Pose Pose::from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  return {rotation_from_rpy(rpy), xyz};
}

Pose Pose::from_position_quaternion(const Eigen::Vector3d& p, const Eigen::Vector4d& xyzw) {
  Eigen::Quaterniond q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  q.normalize();
  return {q.toRotationMatrix(), p};
}

std::string unit_quaternion_problem(const Eigen::Vector4d& xyzw, double tolerance) {
  char text[256];
  if (!xyzw.allFinite()) {
    std::snprintf(text, sizeof text, "the quaternion (%.10g, %.10g, %.10g, %.10g) is not finite",
                  xyzw[0], xyzw[1], xyzw[2], xyzw[3]);
    return text;
  }
  const double norm = xyzw.norm();
  if (std::fabs(norm - 1.0) <= tolerance) return {};
  const Eigen::Vector4d unit = norm > 0 ? Eigen::Vector4d(xyzw / norm) : Eigen::Vector4d::Zero();
  if (norm > 0) {
    std::snprintf(text, sizeof text,
                  "the quaternion (%.10g, %.10g, %.10g, %.10g) has norm %.12g, not 1 (tolerance "
                  "%g); give a unit quaternion x,y,z,w, e.g. (%.9g, %.9g, %.9g, %.9g)",
                  xyzw[0], xyzw[1], xyzw[2], xyzw[3], norm, tolerance, unit[0], unit[1], unit[2],
                  unit[3]);
  } else {
    std::snprintf(text, sizeof text,
                  "the quaternion is zero; give a unit quaternion x,y,z,w, e.g. 0,0,0,1 for no "
                  "rotation");
  }
  return text;
}

Eigen::Vector4d Pose::quaternion_xyzw() const {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return {q.x(), q.y(), q.z(), q.w()};
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d w(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const double s = 0.5 * w.norm();         // sin(angle)
  const double c = 0.5 * (r.trace() - 1);  // cos(angle)
  const double angle = std::atan2(s, c);
  if (s > 1e-6) return w * (angle / (2 * s));
  if (c > 0) return 0.5 * w;  // small angle: angle/sin(angle) ~ 1
  // Angle close to pi: the axis is the dominant column of (R + I) / 2.
  Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

PoseError pose_error(const Pose& a, const Pose& b) {
  return {(a.position - b.position).norm(),
          rotation_log(a.rotation * b.rotation.transpose()).norm()};
}

}  // namespace coplan::kinematics

#include "runtime/kinematics/chain.hpp"

#include "runtime/kinematics/fast_math.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coplan::kinematics {

namespace {

// Joints from `base` down to `tip`, in order from the base.
std::vector<const UrdfJoint*> joints_between(const UrdfModel& model, std::string_view base,
                                             std::string_view tip) {
  for (std::string_view link : {base, tip}) {
    if (!model.has_link(link)) throw KinematicsError("unknown link '" + std::string(link) + "'");
  }
  std::vector<const UrdfJoint*> path;
  std::string_view link = tip;
  while (link != base) {
    const UrdfJoint* joint = model.parent_joint(link);
    if (!joint) {
      throw KinematicsError("link '" + std::string(base) + "' is not an ancestor of '" +
                            std::string(tip) + "'");
    }
    path.push_back(joint);
    link = joint->parent;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

ChainJoint moving_joint(const UrdfJoint& j, const Pose& before) {
  ChainJoint c;
  c.name = j.name;
  c.child_link = j.child;
  c.type = j.type;
  c.origin = before * j.origin;
  c.axis = j.axis;
  c.velocity = j.velocity;
  if (j.type == JointType::Continuous) {
    c.lower = -std::numeric_limits<double>::infinity();
    c.upper = std::numeric_limits<double>::infinity();
  } else {
    c.lower = j.lower;
    c.upper = j.upper;
  }
  return c;
}

}  // namespace

Chain Chain::extract(const UrdfModel& model, std::string_view base, std::string_view tip) {
  Chain chain;
  chain.base_ = base;
  chain.tip_ = tip;
  Pose pending;  // fixed transforms since the last moving joint
  for (const UrdfJoint* j : joints_between(model, base, tip)) {
    switch (j->type) {
      case JointType::Fixed:
        pending = pending * j->origin;
        break;
      case JointType::Revolute:
      case JointType::Continuous:
      case JointType::Prismatic:
        chain.joints_.push_back(moving_joint(*j, pending));
        pending = Pose();
        break;
      default:
        throw KinematicsError(
            "joint '" + j->name + "' is " + std::string(joint_type_name(j->type)) +
            "; only fixed, revolute, continuous and prismatic joints are supported");
    }
  }
  if (chain.dof() > kMaxDof) {
    throw KinematicsError("chain has " + std::to_string(chain.dof()) + " joints; at most " +
                          std::to_string(kMaxDof) + " are supported");
  }
  chain.tip_offset_ = pending;
  chain.rebuild_segments();
  return chain;
}

Chain Chain::with_tool(const Pose& tool, std::string tip_name) const {
  Chain out = *this;
  out.tip_ = std::move(tip_name);
  out.tip_offset_ = tip_offset_ * tool;
  out.rebuild_segments();
  return out;
}

Chain::Segment Chain::make_segment(const Pose& origin, const Eigen::Vector3d& axis, Motion motion) {
  Segment s{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s.rotation[3 * i + j] = origin.rotation(i, j);
    s.position[i] = origin.position[i];
    s.axis[i] = axis[i];
  }
  s.motion = motion;
  return s;
}

void Chain::rebuild_segments() {
  segments_.clear();
  for (const ChainJoint& j : joints_) {
    Motion motion = Motion::Rotate;
    if (j.type == JointType::Prismatic) {
      motion = Motion::Slide;
    } else if (j.axis == Eigen::Vector3d::UnitZ()) {
      motion = Motion::RotateZ;
    }
    segments_.push_back(make_segment(j.origin, j.axis, motion));
  }
  tip_segment_ = make_segment(tip_offset_, Eigen::Vector3d::Zero(), Motion::Slide);
}

[[gnu::always_inline]] inline void Chain::apply_segment(const Segment& s, double q,
                                                        const double sc[2], Frame& f) {
  detail::mul_add3(f.r, s.position, f.p);
  double r[9];
  detail::mul3(f.r, s.rotation, r);
  switch (s.motion) {
    case Motion::RotateZ: {
      const double sn = sc[0], c = sc[1];
      for (int i = 0; i < 9; i += 3) {
        f.r[i] = c * r[i] + sn * r[i + 1];
        f.r[i + 1] = c * r[i + 1] - sn * r[i];
        f.r[i + 2] = r[i + 2];
      }
      break;
    }
    case Motion::Rotate: {
      // Rodrigues: R(axis, q) = I + sin(q) K + (1 - cos(q)) K^2, K the cross-product matrix of
      // axis.
      const double sn = sc[0], c = sc[1];
      const double x = s.axis[0], y = s.axis[1], z = s.axis[2], v = 1 - c;
      const double rot[9] = {c + v * x * x,      v * x * y - sn * z, v * x * z + sn * y,
                             v * x * y + sn * z, c + v * y * y,      v * y * z - sn * x,
                             v * x * z - sn * y, v * y * z + sn * x, c + v * z * z};
      detail::mul3(r, rot, f.r);
      break;
    }
    case Motion::Slide: {
      for (int i = 0; i < 9; ++i) f.r[i] = r[i];
      const double d[3] = {s.axis[0] * q, s.axis[1] * q, s.axis[2] * q};
      detail::mul_add3(r, d, f.p);
      break;
    }
  }
}

Pose Chain::finish(const Frame& f) const {
  Frame t = f;
  const double none[2] = {0, 1};
  apply_segment(tip_segment_, 0.0, none, t);
  Pose out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.rotation(i, j) = t.r[3 * i + j];
    out.position[i] = t.p[i];
  }
  return out;
}

void Chain::joint_sin_cos(const double* q, double (*sc)[2]) const {
  const size_t n = segments_.size();
  for (size_t i = 0; i < n; ++i) detail::sin_cos(q[i], sc[i][0], sc[i][1]);
}

Pose Chain::forward(const double* q) const {
  Frame f;
  double sc[kMaxDof][2];
  joint_sin_cos(q, sc);
  const size_t n = segments_.size();
  for (size_t i = 0; i < n; ++i) apply_segment(segments_[i], q[i], sc[i], f);
  return finish(f);
}

void Chain::forward_jacobian(const double* q, Pose& tip, Jacobian& jacobian) const {
  const int n = dof();
  jacobian.resize(6, n);
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof> origins(3, n), axes(3, n);
  Frame f;
  double sc[kMaxDof][2];
  joint_sin_cos(q, sc);
  for (int i = 0; i < n; ++i) {
    const Segment& s = segments_[i];
    apply_segment(s, q[i], sc[i], f);
    // The joint axis is fixed in the joint's child frame; for a revolute joint the child frame's
    // origin lies on it.
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(f.r);
    axes.col(i) = r * Eigen::Map<const Eigen::Vector3d>(s.axis);
    origins.col(i) = Eigen::Map<const Eigen::Vector3d>(f.p);
  }
  tip = finish(f);
  for (int i = 0; i < n; ++i) {
    if (segments_[i].motion == Motion::Slide) {
      jacobian.col(i).head<3>() = axes.col(i);
      jacobian.col(i).tail<3>().setZero();
    } else {
      jacobian.col(i).head<3>() = axes.col(i).cross(tip.position - origins.col(i));
      jacobian.col(i).tail<3>() = axes.col(i);
    }
  }
}

bool Chain::within_limits(std::span<const double> q, double tolerance) const {
  if (static_cast<int>(q.size()) != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!(q[i] >= joints_[i].lower - tolerance && q[i] <= joints_[i].upper + tolerance))
      return false;
  }
  return true;
}

JointVector Chain::lower_limits() const {
  JointVector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].lower;
  return v;
}

JointVector Chain::upper_limits() const {
  JointVector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].upper;
  return v;
}

}  // namespace coplan::kinematics

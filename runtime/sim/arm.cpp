#include "runtime/sim/arm.hpp"

#include <algorithm>

namespace coplan::sim {

namespace {

kinematics::IkOptions sim_ik_options() {
  kinematics::IkOptions o;
  o.timeout_ms = 2000;      // generous: the iteration cap decides, so runs are deterministic
  o.max_iterations = 1500;  // an unreachable pose costs a few milliseconds
  o.position_tolerance = 1e-4;
  o.orientation_tolerance = 1e-3;
  return o;
}

kinematics::Side side_of(const ArmSpec& spec) {
  return kinematics::parse_side(spec.side).value_or(kinematics::Side::Left);
}

std::vector<double> middle_of(const kinematics::Chain& chain) {
  std::vector<double> q;
  for (const auto& j : chain.joints()) q.push_back(0.5 * (j.lower + j.upper));
  return q;
}

}  // namespace

SimArm::SimArm(const kinematics::UrdfModel& model, const ArmSpec& spec, double speed_ratio)
    : spec_(spec),
      ik_(kinematics::baxter_arm(model, side_of(spec),
                                 spec.gripper.type == GripperType::vacuum
                                     ? kinematics::kBaxterSuctionGripperOffset
                                     : kinematics::kBaxterElectricGripperOffset),
          sim_ik_options()),
      limits_(kinematics::MotionLimits::from_chain(ik_.chain(), speed_ratio)),
      joints_(spec.home.empty() ? middle_of(ik_.chain()) : spec.home) {}

Move SimArm::plan(const Pose& target) const {
  Move m;
  kinematics::IkResult r = ik_.solve(target, joints_);
  if (!r.solved()) {
    m.message = r.message;
    return m;
  }
  m.ok = true;
  m.duration = kinematics::JointTrajectory::plan(joints_, r.joints, limits_).duration();
  m.goal = std::move(r.joints);
  return m;
}

void SimArm::set_joints(std::vector<double> q) {
  queue_.clear();
  joints_ = std::move(q);
}

Move SimArm::move_to(const Pose& target, double at) {
  Move m;
  kinematics::IkResult r = ik_.solve(target, joints_);
  if (!r.solved()) {
    m.message = r.message;
    return m;
  }
  auto trajectory = kinematics::JointTrajectory::plan(joints_, r.joints, limits_);
  m.ok = true;
  m.duration = trajectory.duration();
  m.goal = std::move(r.joints);
  if (!queue_.empty()) {
    const Segment& last = queue_.back();
    at = std::max(at, last.start + last.trajectory.duration());
  }
  queue_.push_back({at, std::move(trajectory)});
  joints_ = m.goal;
  return m;
}

std::vector<double> SimArm::joints_at(double t) const {
  for (const Segment& s : queue_) {
    if (t < s.start) return s.trajectory.start();
    if (t < s.start + s.trajectory.duration()) return s.trajectory.position(t - s.start);
  }
  return joints_;
}

bool SimArm::moving_at(double t) const {
  return std::any_of(queue_.begin(), queue_.end(), [t](const Segment& s) {
    return t >= s.start && t < s.start + s.trajectory.duration();
  });
}

void SimArm::stop(double t) {
  joints_ = joints_at(t);
  queue_.clear();
}

Pose SimArm::tool_pose() const {
  return ik_.chain().forward(joints_);
}

}  // namespace coplan::sim

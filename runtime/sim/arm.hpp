// One simulated Baxter arm: its chain, an IK solver with a deterministic iteration budget, the
// velocity limits scaled by the speed ratio, and the current joint positions. A move solves IK
// seeded from the current joints and times a trapezoidal joint-space trajectory to the solution.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "runtime/kinematics/ik.hpp"
#include "runtime/kinematics/robot.hpp"
#include "runtime/kinematics/trajectory.hpp"
#include "runtime/sim/scene.hpp"

namespace coplan::sim {

struct Move {
  bool ok = false;
  double duration = 0;  // s
  std::vector<double> goal;
  std::string message;  // why IK failed
};

class SimArm {
 public:
  SimArm(const kinematics::UrdfModel& model, const ArmSpec& spec, double speed_ratio);

  const ArmSpec& spec() const { return spec_; }
  const std::vector<double>& joints() const { return joints_; }
  void set_joints(std::vector<double> q) { joints_ = std::move(q); }
  // Plans a move to `target` from the current joints without moving.
  Move plan(const Pose& target) const;
  // Plans and, when it succeeds, moves (the joints become the goal).
  Move move_to(const Pose& target);
  bool reaches(const Pose& target) const { return plan(target).ok; }
  Pose tool_pose() const;
  const kinematics::MotionLimits& limits() const { return limits_; }

 private:
  ArmSpec spec_;
  kinematics::IkSolver ik_;
  kinematics::MotionLimits limits_;
  std::vector<double> joints_;
};

}  // namespace coplan::sim

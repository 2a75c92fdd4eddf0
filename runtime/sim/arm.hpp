// One simulated Baxter arm: its chain, an IK solver with a deterministic iteration budget, the
// velocity limits scaled by the speed ratio, and its joint positions over time. A move solves IK
// seeded from where the arm will be when it starts, and queues a trapezoidal joint-space
// trajectory to the solution at a given (virtual) time, so the joints follow the profile: a stop
// at any time leaves the arm where the profile has it then, and the next move starts there.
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
  // Where the arm is once its queued motions are over (the start of the next move).
  const std::vector<double>& joints() const { return joints_; }
  void set_joints(std::vector<double> q);
  // Plans a move to `target` from joints() without moving.
  Move plan(const Pose& target) const;
  // Plans and, when it succeeds, queues the motion to start at `at` seconds (or when the queued
  // motions end, if later); joints() becomes the goal.
  Move move_to(const Pose& target, double at = 0);
  // Joint positions at time `t` along the queued motions.
  std::vector<double> joints_at(double t) const;
  // Whether a queued motion is under way at `t`.
  bool moving_at(double t) const;
  // Stops the arm at time `t` where its motion has it; later queued motions are dropped.
  void stop(double t);
  bool reaches(const Pose& target) const { return plan(target).ok; }
  Pose tool_pose() const;
  const kinematics::MotionLimits& limits() const { return limits_; }

 private:
  struct Segment {
    double start = 0;  // s
    kinematics::JointTrajectory trajectory;
  };

  ArmSpec spec_;
  kinematics::IkSolver ik_;
  kinematics::MotionLimits limits_;
  std::vector<double> joints_;
  std::vector<Segment> queue_;  // in time order, not overlapping
};

}  // namespace coplan::sim

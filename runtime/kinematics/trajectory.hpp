// Joint-space motion timing: a straight line in joint space with a trapezoidal velocity profile
// (triangular when the move is too short to reach cruise speed). All joints start and arrive
// together; the slowest joint relative to its limits sets the pace.
#pragma once

#include <span>
#include <vector>

#include "runtime/kinematics/chain.hpp"

namespace coplan::kinematics {

struct MotionLimits {
  std::vector<double> velocity;       // per joint, rad/s (or m/s), from the URDF
  std::vector<double> acceleration;   // per joint, rad/s^2; empty = default_acceleration for all
  double speed_ratio = 0.3;           // fraction of the velocity limits used (Baxter SDK default)
  double default_acceleration = 2.0;  // rad/s^2, when the description gives no acceleration limits

  // Velocity limits of the chain's joints; joints without one get `fallback_velocity`.
  static MotionLimits from_chain(const Chain& chain, double speed_ratio = 0.3,
                                 double fallback_velocity = 1.0);
};

class JointTrajectory {
 public:
  // Throws KinematicsError on size mismatches, non-positive limits or a speed ratio outside (0, 1].
  static JointTrajectory plan(std::span<const double> start, std::span<const double> goal,
                              const MotionLimits& limits);

  double duration() const { return duration_; }
  // Whether the profile reaches its cruise speed (trapezoid) or not (triangle).
  bool has_cruise() const { return cruise_time_ > 0; }
  const std::vector<double>& start() const { return start_; }
  const std::vector<double>& goal() const { return goal_; }

  // Joint positions and velocities at time t (clamped into [0, duration]).
  std::vector<double> position(double t) const;
  std::vector<double> velocity(double t) const;
  // Path parameter in [0, 1] and its time derivative.
  double progress(double t) const;
  double progress_rate(double t) const;

 private:
  std::vector<double> start_;
  std::vector<double> goal_;
  double peak_rate_ = 0;  // ds/dt at cruise (or at the apex of a triangle)
  double accel_ = 0;      // d2s/dt2 during the ramps
  double ramp_time_ = 0;  // duration of each ramp
  double cruise_time_ = 0;
  double duration_ = 0;
};

}  // namespace coplan::kinematics

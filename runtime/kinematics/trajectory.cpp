#include "runtime/kinematics/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coplan::kinematics {

MotionLimits MotionLimits::from_chain(const Chain& chain, double speed_ratio,
                                      double fallback_velocity) {
  MotionLimits limits;
  limits.speed_ratio = speed_ratio;
  for (const ChainJoint& j : chain.joints()) {
    limits.velocity.push_back(j.velocity > 0 ? j.velocity : fallback_velocity);
  }
  return limits;
}

namespace {

void check_limits(std::span<const double> start, std::span<const double> goal,
                  const MotionLimits& limits) {
  const size_t n = start.size();
  if (goal.size() != n || limits.velocity.size() != n ||
      (!limits.acceleration.empty() && limits.acceleration.size() != n)) {
    throw KinematicsError("trajectory: start, goal and limits must have the same number of joints");
  }
  if (!(limits.speed_ratio > 0 && limits.speed_ratio <= 1)) {
    throw KinematicsError("trajectory: the speed ratio must be in (0, 1]");
  }
  for (size_t i = 0; i < n; ++i) {
    const double a =
        limits.acceleration.empty() ? limits.default_acceleration : limits.acceleration[i];
    if (!(limits.velocity[i] > 0) || !(a > 0)) {
      throw KinematicsError("trajectory: velocity and acceleration limits must be positive");
    }
    if (!std::isfinite(start[i]) || !std::isfinite(goal[i])) {
      throw KinematicsError("trajectory: joint positions must be finite");
    }
  }
}

}  // namespace

JointTrajectory JointTrajectory::plan(std::span<const double> start, std::span<const double> goal,
                                      const MotionLimits& limits) {
  check_limits(start, goal, limits);
  JointTrajectory t;
  t.start_.assign(start.begin(), start.end());
  t.goal_.assign(goal.begin(), goal.end());
  // The path s in [0, 1] maps to start + s * (goal - start); joint i bounds ds/dt by v_i / |d_i|
  // and d2s/dt2 by a_i / |d_i|. The tightest joint sets both bounds.
  double rate = std::numeric_limits<double>::infinity();
  double accel = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < start.size(); ++i) {
    const double d = std::abs(goal[i] - start[i]);
    if (d == 0) continue;
    const double a =
        limits.acceleration.empty() ? limits.default_acceleration : limits.acceleration[i];
    rate = std::min(rate, limits.speed_ratio * limits.velocity[i] / d);
    accel = std::min(accel, a / d);
  }
  if (!std::isfinite(rate)) return t;  // no motion
  t.accel_ = accel;
  if (rate * rate / accel >= 1.0) {  // triangle: ramps meet before cruise speed is reached
    t.ramp_time_ = std::sqrt(1.0 / accel);
    t.peak_rate_ = accel * t.ramp_time_;
  } else {
    t.ramp_time_ = rate / accel;
    t.peak_rate_ = rate;
    t.cruise_time_ = (1.0 - rate * t.ramp_time_) / rate;
  }
  t.duration_ = 2 * t.ramp_time_ + t.cruise_time_;
  return t;
}

double JointTrajectory::progress(double t) const {
  if (duration_ <= 0) return 1.0;
  t = std::clamp(t, 0.0, duration_);
  const double ramp_s = 0.5 * accel_ * ramp_time_ * ramp_time_;
  if (t < ramp_time_) return 0.5 * accel_ * t * t;
  if (t <= ramp_time_ + cruise_time_) return ramp_s + peak_rate_ * (t - ramp_time_);
  const double left = duration_ - t;
  return 1.0 - 0.5 * accel_ * left * left;
}

double JointTrajectory::progress_rate(double t) const {
  if (duration_ <= 0 || t <= 0 || t >= duration_) return 0.0;
  if (t < ramp_time_) return accel_ * t;
  if (t <= ramp_time_ + cruise_time_) return peak_rate_;
  return accel_ * (duration_ - t);
}

std::vector<double> JointTrajectory::position(double t) const {
  const double s = progress(t);
  std::vector<double> q(start_.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = start_[i] + s * (goal_[i] - start_[i]);
  return q;
}

std::vector<double> JointTrajectory::velocity(double t) const {
  const double rate = progress_rate(t);
  std::vector<double> v(start_.size());
  for (size_t i = 0; i < v.size(); ++i) v[i] = rate * (goal_[i] - start_[i]);
  return v;
}

}  // namespace coplan::kinematics

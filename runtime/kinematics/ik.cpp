#include "runtime/kinematics/ik.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace coplan::kinematics {

std::string_view ik_status_name(IkStatus status) {
  switch (status) {
    case IkStatus::Solved:
      return "solved";
    case IkStatus::OutOfReach:
      return "out_of_reach";
    case IkStatus::NotFound:
      return "not_found";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
using Vector6 = Eigen::Matrix<double, 6, 1>;

double chain_reach(const Chain& chain) {
  double reach = chain.tip_offset().position.norm();
  const auto& joints = chain.joints();
  for (size_t i = 0; i < joints.size(); ++i) {
    if (i > 0) reach += joints[i].origin.position.norm();
    if (joints[i].type == JointType::Prismatic) {
      reach += std::max(std::abs(joints[i].lower), std::abs(joints[i].upper));
    }
  }
  return reach;
}

// Finite sampling range for a joint (continuous joints get one turn).
double sample_lower(double lower) {
  return std::isfinite(lower) ? lower : -std::numbers::pi;
}
double sample_upper(double upper) {
  return std::isfinite(upper) ? upper : std::numbers::pi;
}

// Twist-like error that takes `reached` to `target`: position difference and rotation vector.
Vector6 pose_delta(const Pose& target, const Pose& reached) {
  Vector6 e;
  e.head<3>() = target.position - reached.position;
  e.tail<3>() = rotation_log(target.rotation * reached.rotation.transpose());
  return e;
}

// One search: state shared by the descents of a solve call.
class IkSearch {
 public:
  IkSearch(const IkSolver& solver, const JointVector& lower, const JointVector& upper,
           const Pose& target)
      : chain_(solver.chain()),
        opt_(solver.options()),
        lower_(lower),
        upper_(upper),
        target_(target),
        rng_(opt_.seed),
        start_(Clock::now()),
        deadline_(start_ + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double, std::milli>(opt_.timeout_ms))) {}

  IkResult run(JointVector q);

 private:
  enum class Outcome { Converged, Stagnated, OutOfBudget };
  Outcome descend(JointVector& q);
  bool converged(const Vector6& e) const {
    return e.head<3>().norm() <= opt_.position_tolerance &&
           e.tail<3>().norm() <= opt_.orientation_tolerance;
  }
  bool out_of_budget() const {
    if (opt_.max_iterations > 0 && iterations_ >= opt_.max_iterations) return true;
    return Clock::now() >= deadline_;
  }
  void remember(const JointVector& q, const Vector6& e);
  static JointVector damped_step(const Jacobian& j, const Vector6& e, double lambda);
  void step(const Jacobian& j, const Vector6& e, double lambda, JointVector& q) const;
  JointVector random_configuration();
  IkResult finish(IkStatus status, const JointVector& q);

  const Chain& chain_;
  const IkOptions& opt_;
  const JointVector& lower_;
  const JointVector& upper_;
  const Pose& target_;
  std::mt19937_64 rng_;
  Clock::time_point start_;
  Clock::time_point deadline_;
  int iterations_ = 0;
  int restarts_ = 0;
  JointVector best_q_;
  double best_cost_ = INFINITY;
};

void IkSearch::remember(const JointVector& q, const Vector6& e) {
  const double cost = e.squaredNorm();
  if (cost < best_cost_) {
    best_cost_ = cost;
    best_q_ = q;
  }
}

// Damped least squares with the damping tied to the error (large steps shrink far from the goal,
// Gauss-Newton near it), clamping into the limits after each step.
IkSearch::Outcome IkSearch::descend(JointVector& q) {
  Pose reached;
  Jacobian j;
  double attempt_best = INFINITY;
  int since_progress = 0;
  for (int it = 0; it < opt_.attempt_iterations; ++it) {
    chain_.forward_jacobian(q.data(), reached, j);
    const Vector6 e = pose_delta(target_, reached);
    remember(q, e);
    if (converged(e)) return Outcome::Converged;
    if (out_of_budget()) return Outcome::OutOfBudget;
    ++iterations_;
    const double cost = e.squaredNorm();
    if (cost < 0.99 * attempt_best) {
      attempt_best = cost;
      since_progress = 0;
    } else if (++since_progress >= 6) {
      return Outcome::Stagnated;
    }
    const double lambda = 0.5 * cost + opt_.damping * std::min(1.0, std::sqrt(cost));
    step(j, e, lambda, q);
  }
  return Outcome::Stagnated;
}

JointVector IkSearch::damped_step(const Jacobian& j, const Vector6& e, double lambda) {
  Eigen::Matrix<double, 6, 6> a = j * j.transpose();
  a.diagonal().array() += lambda;
  return j.transpose() * a.llt().solve(e);
}

// Joints that the step would push past a limit are held at that limit, and the remaining joints
// take a second step that makes up for them (a one-pass active set); then everything is clamped.
void IkSearch::step(const Jacobian& j, const Vector6& e, double lambda, JointVector& q) const {
  JointVector next = q + damped_step(j, e, lambda);
  Jacobian free = j;
  Vector6 rest = e;
  bool blocked = false;
  bool held_at_limit[kMaxDof] = {};
  for (int i = 0; i < q.size(); ++i) {
    if (next[i] >= lower_[i] && next[i] <= upper_[i]) continue;
    const double held = std::clamp(next[i], lower_[i], upper_[i]);
    rest -= j.col(i) * (held - q[i]);
    free.col(i).setZero();
    next[i] = held;
    held_at_limit[i] = true;
    blocked = true;
  }
  if (blocked) {
    const JointVector again = damped_step(free, rest, lambda);
    for (int i = 0; i < q.size(); ++i) {
      if (!held_at_limit[i]) next[i] = q[i] + again[i];
    }
  }
  q = next.cwiseMax(lower_).cwiseMin(upper_);
}

JointVector IkSearch::random_configuration() {
  JointVector q(chain_.dof());
  for (int i = 0; i < chain_.dof(); ++i) {
    std::uniform_real_distribution<double> d(sample_lower(lower_[i]), sample_upper(upper_[i]));
    q[i] = d(rng_);
  }
  return q;
}

IkResult IkSearch::finish(IkStatus status, const JointVector& q) {
  IkResult r;
  r.status = status;
  r.joints.assign(q.data(), q.data() + q.size());
  const PoseError err = pose_error(target_, chain_.forward(q.data()));
  r.position_error = err.position;
  r.orientation_error = err.orientation;
  r.iterations = iterations_;
  r.restarts = restarts_;
  r.elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  return r;
}

std::string limit_note(const Chain& chain, const std::vector<double>& q) {
  std::string names;
  for (int i = 0; i < chain.dof(); ++i) {
    const ChainJoint& j = chain.joints()[i];
    const double margin = 1e-6;
    if (q[i] <= j.lower + margin || q[i] >= j.upper - margin) {
      names += (names.empty() ? "" : ", ") + j.name;
    }
  }
  return names.empty() ? "" : "; the closest configuration is held at the joint limits of " + names;
}

IkResult IkSearch::run(JointVector q) {
  best_q_ = q;
  while (true) {
    const Outcome outcome = descend(q);
    if (outcome == Outcome::Converged) return finish(IkStatus::Solved, q);
    if (outcome == Outcome::OutOfBudget) break;
    q = random_configuration();
    ++restarts_;
  }
  IkResult r = finish(IkStatus::NotFound, best_q_);
  const bool timed_out = !(opt_.max_iterations > 0 && iterations_ >= opt_.max_iterations);
  char text[240];
  std::snprintf(text, sizeof text,
                "%s after %.3g ms (%d iterations, %d restarts) without meeting the tolerance; "
                "closest: position error %.3g m, orientation error %.3g rad",
                timed_out ? "timed out" : "iteration budget used up", r.elapsed_ms, r.iterations,
                r.restarts, r.position_error, r.orientation_error);
  r.message = text + limit_note(chain_, r.joints);
  return r;
}

}  // namespace

IkSolver::IkSolver(Chain chain, IkOptions options)
    : chain_(std::move(chain)),
      options_(options),
      lower_(chain_.lower_limits()),
      upper_(chain_.upper_limits()),
      reach_(chain_reach(chain_)) {}

IkResult IkSolver::solve(const Pose& target, std::span<const double> seed) const {
  const int n = chain_.dof();
  if (!seed.empty() && static_cast<int>(seed.size()) != n) {
    throw KinematicsError("seed has " + std::to_string(seed.size()) + " joints; the chain has " +
                          std::to_string(n));
  }
  JointVector q(n);
  for (int i = 0; i < n; ++i) {
    const double mid = 0.5 * (sample_lower(lower_[i]) + sample_upper(upper_[i]));
    q[i] = seed.empty() ? mid : std::clamp(seed[i], lower_[i], upper_[i]);
  }
  IkSearch search(*this, lower_, upper_, target);
  if (n > 0) {
    const double distance = (target.position - chain_.joints()[0].origin.position).norm();
    if (distance > reach_ + options_.position_tolerance) {
      IkResult r;
      r.status = IkStatus::OutOfReach;
      r.joints.assign(q.data(), q.data() + n);
      char text[160];
      std::snprintf(text, sizeof text,
                    "unreachable: the target is %.4f m from the first joint (%s), beyond the arm's "
                    "reach of %.4f m",
                    distance, chain_.joints()[0].name.c_str(), reach_);
      r.message = text;
      return r;
    }
  }
  return search.run(q);
}

}  // namespace coplan::kinematics

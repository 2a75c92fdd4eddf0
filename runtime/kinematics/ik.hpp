// Inverse kinematics for a Chain: damped least squares (Levenberg-Marquardt) with joint-limit
// clamping, random restarts on stagnation, and a wall-clock budget.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/kinematics/chain.hpp"

namespace coplan::kinematics {

struct IkOptions {
  double timeout_ms = 5.0;              // wall-clock budget per solve
  double position_tolerance = 1e-5;     // m, Euclidean distance
  double orientation_tolerance = 1e-5;  // rad, rotation angle between target and reached frame
  std::uint64_t seed = 1;               // random restarts are drawn from this seed (per solve call)
  int max_iterations = 0;       // total iteration cap over all restarts; 0 = time budget only
  int attempt_iterations = 60;  // iterations of one descent before it counts as stagnated
  double damping = 1e-4;        // damping floor far from the goal; fades with the error
};

enum class IkStatus {
  Solved,
  OutOfReach,  // the target is farther from the first joint than the chain can stretch
  NotFound,    // the budget ran out (time or iterations) without meeting the tolerance
};

std::string_view ik_status_name(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::NotFound;
  std::vector<double> joints;    // the solution, or the closest configuration found
  double position_error = 0;     // m
  double orientation_error = 0;  // rad
  int iterations = 0;
  int restarts = 0;
  double elapsed_ms = 0;
  std::string message;  // why no solution was found; empty when solved

  bool solved() const { return status == IkStatus::Solved; }
};

class IkSolver {
 public:
  explicit IkSolver(Chain chain, IkOptions options = {});

  const Chain& chain() const { return chain_; }
  const IkOptions& options() const { return options_; }
  // Upper bound on the distance from the first joint's origin to the tip.
  double reach() const { return reach_; }

  // Solves for `target` (tip pose in the base frame). The first descent starts at `seed` (clamped
  // into the limits) or, if empty, at the middle of the joint ranges. Deterministic for given
  // options unless the time budget cuts the search. Throws KinematicsError if seed has the wrong
  // size.
  IkResult solve(const Pose& target, std::span<const double> seed = {}) const;

 private:
  Chain chain_;
  IkOptions options_;
  JointVector lower_;
  JointVector upper_;
  double reach_ = 0;
};

}  // namespace coplan::kinematics

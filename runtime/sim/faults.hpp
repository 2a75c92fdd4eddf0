// Fault injection for the simulator. The fault script of the scripted backend (failures of
// given attempts, late error buttons, feedback, force events, answers) is read as is; its "sim"
// object adds faults that act on the simulated world: vacuum openings, broken parts, the kill
// button and a per-action failure probability (docs/simulator.md).
#pragma once

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/backends/fault_script.hpp"
#include "runtime/sim/human.hpp"

namespace coplan::sim {

// The vacuum gripper of `arm` opens at `at` seconds, or `delay` seconds after an operator
// matching `on_start` starts (on the listed attempts; empty = every attempt). `detected`: the
// robot notices the loss (the running operator fails with grasp-lost); otherwise only the
// human sees the part fall and presses the error button on that arm.
struct VacuumOpen {
  std::string arm;
  double at = -1;
  std::string on_start;
  std::vector<int> attempts;
  double delay = 0;
  bool detected = true;
};

struct SimFaults {
  backends::FaultScript script;
  std::vector<VacuumOpen> vacuum;
  std::set<std::string> broken;        // parts with the right marker and the wrong shape
  double kill_at = -1;                 // s; the kill button stops the robot
  double failure_probability = 0;      // every robot action fails with this probability
  std::optional<double> grasp_miss;    // overrides every gripper's miss probability
  std::optional<double> notice_delay;  // overrides the scene's human.notice_delay
  HumanModel human;                    // sim.human: the domain's networks, choice points, model
};

std::optional<SimFaults> parse_sim_faults(std::string_view text, std::string& error);

}  // namespace coplan::sim

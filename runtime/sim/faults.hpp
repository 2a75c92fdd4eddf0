// Fault injection for the simulator. The fault script of the scripted backend (failures of
// given attempts, late error buttons, feedback, force events, answers) is read as is; its "sim"
// object adds faults that act on the simulated world: vacuum openings, broken parts, the kill
// button and a per-action failure probability (docs/simulator.md). The whole script is checked
// input (runtime/backends/json_input.hpp): unknown keys and bad values are errors with their
// line and column, check_sim_faults checks what it names against the plan and the scene, and
// unfired_sim_entries tells which of its entries never fired in a run.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/backends/fault_script.hpp"
#include "runtime/sim/human.hpp"
#include "runtime/sim/scene.hpp"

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
  std::string where;  // JSON location ("sim.vacuum_open[0]")
};

struct SimFaults {
  backends::FaultScript script;
  std::string scene = "stool";  // sim.scene: a stdlib scene name or a path
  bool scene_given = false;     // sim.scene was written (else the plan may pick the scene)
  std::vector<VacuumOpen> vacuum;
  std::set<std::string> broken;          // parts with the right marker and the wrong shape
  std::vector<std::string> broken_list;  // the same, in the order of sim.broken (for messages)
  double kill_at = -1;                   // s; the kill button stops the robot
  double failure_probability = 0;        // every robot action fails with this probability
  std::optional<double> grasp_miss;      // overrides every gripper's miss probability
  std::optional<double> notice_delay;    // overrides the scene's human.notice_delay
  HumanModel human;                      // sim.human: the domain's networks, choice points, model
};

// With `file`, errors read "FILE:LINE:COL: sim.vacuum_open[0].arm: ...".
std::optional<SimFaults> parse_sim_faults(std::string_view text, std::string& error,
                                          const std::string& file = "");

// What the script's sim part names, checked against the plan and the scene: arms of the vacuum
// openings, their operators (backends::check_operator), broken parts, the person's model file.
std::vector<backends::ScriptIssue> check_sim_faults(const SimFaults& faults, const exec::Plan& plan,
                                                    const Scene& scene,
                                                    const backends::ReplanDomain* replan);

// The sim entries (vacuum openings, broken parts, the kill button) that never fired in `run`;
// adds their number to `entries`.
std::vector<backends::Unfired> unfired_sim_entries(const SimFaults& faults,
                                                   const backends::RunRecord& run, int& entries);

}  // namespace coplan::sim

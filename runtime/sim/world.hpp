// The simulated world's state: where each part is (on a slot of a place, in an arm's gripper,
// in the human's hands, mounted), whether an arm holds it up in the workspace, whether it is
// broken, and which arm and operator grasped it last.
#pragma once

#include <map>
#include <string>

#include "runtime/sim/scene.hpp"

namespace coplan::sim {

enum class Holder { slot, arm, human, mounted };

struct PartState {
  std::string id;
  Holder holder = Holder::slot;
  std::string place;   // slot: the place it lies at
  std::string by;      // arm or human agent holding it
  std::string origin;  // the place it started at (a dropped part falls back there)
  bool held = false;   // held up in the workspace by `by`
  bool broken = false;
  std::string lost_from;  // the arm it fell from unnoticed (the arm still acts as if holding it)
  std::string grasp_arm;
  int grasp_op = -1;
};

struct World {
  std::map<std::string, PartState> parts;

  PartState* part(const std::string& id);
  // The part an agent holds, or nullptr.
  PartState* held_by(const std::string& agent);
  void put_on_slot(PartState& p, const std::string& place);
  // Whether `agent` holds the part, or lost it without noticing.
  static bool believes_holding(const PartState& p, const std::string& agent);
  static bool holds(const PartState& p, const std::string& agent);
};

}  // namespace coplan::sim

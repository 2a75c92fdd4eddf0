// The simulated world's state: where each part is (on a slot of a place, in an arm's gripper,
// in the human's hands, mounted), whether an arm holds it up in the workspace, whether it is
// broken, and which arm and operator grasped it last. A part is one piece at a time: the
// scene's piece, or one of its spares once the pieces before it were found broken and put in
// the discard bin (`World::bin`).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "runtime/sim/scene.hpp"

namespace coplan::sim {

// `discarded`: in the discard bin. A part whose pieces are all discarded stays so (no piece of
// it is left to fetch). `bench`: set down on the workbench by the person who oriented it in
// their hands (the domain's `placed`), where they work on it; no arm fetches it from there.
enum class Holder { slot, arm, human, mounted, discarded, bench };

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
  int piece = 0;   // 0: the scene's part, k >= 1: its k-th spare (PartSpec::spares)
  int marker = 0;  // the piece's fiducial marker
};

struct World {
  std::map<std::string, PartState> parts;
  std::vector<PartState> bin;  // discarded pieces, in the order they were thrown away

  // Puts the part's current piece in the bin and gives the part its next spare, lying on that
  // spare's slot of the place the part started at. Returns false when the part has no spare
  // left: the part is then discarded and nothing of it can be fetched.
  bool discard(PartState& p, const PartSpec& spec);

  PartState* part(const std::string& id);
  // The part an agent holds, or nullptr.
  PartState* held_by(const std::string& agent);
  void put_on_slot(PartState& p, const std::string& place);
  // Whether `agent` holds the part, or lost it without noticing.
  static bool believes_holding(const PartState& p, const std::string& agent);
  static bool holds(const PartState& p, const std::string& agent);
};

}  // namespace coplan::sim

// Events delivered to the executor: operator completions, timeouts, world events from the
// backend's channels (error buttons, force interaction, preference feedback, answers), a lost
// backend, and stop requests.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "runtime/executor/plan.hpp"

namespace coplan::exec {

enum class WorldKind {
  error_button,  // the human pressed the error button on `agent` (optionally naming `op`)
  force,         // a force pattern on `agent`: "release", the person pulling a passed part
  preference,    // preference feedback: given `given`, the user prefers `value` of network.node
  answer,        // the answer `value` to the ask point `task`
  note,          // free text from the backend (`value`), traced as is
};

struct WorldEvent {
  WorldKind kind = WorldKind::note;
  std::string agent;  // error_button, force
  int op = -1;        // error_button: the operator reported wrong, when known
  std::string network, node, value, task;
  std::vector<std::pair<std::string, std::string>> given;
};

enum class EventKind { completed, timeout, world, backend_lost, stop };

struct Event {
  EventKind kind = EventKind::stop;
  int op = -1;
  int attempt = 0;
  bool ok = false;
  std::string reason;  // failure reason code, or the backend-lost message
  WorldEvent world;
};

// A joint operation of a robot arm and the person (`pass(a, h, p) by a, h`) completes on the
// person's release: the arm waits at its pose until the person pulls the part (a `force` event
// "release" on the arm), then opens the gripper. It is the first robot agent of such an
// operator that feels the pull; -1 when the operator is not one.
inline int release_arm(const Plan& plan, const Operator& op) {
  int arm = -1;
  bool person = false;
  for (int a : op.agents) {
    if (plan.is_human(a)) {
      person = true;
    } else if (arm < 0) {
      arm = a;
    }
  }
  return person ? arm : -1;
}

inline bool completes_on_release(const Plan& plan, const Operator& op) {
  return release_arm(plan, op) >= 0;
}

// The force pattern of the person's pull.
inline constexpr const char* kReleasePattern = "release";

inline Event completion(int op, int attempt, bool ok, std::string reason = {}) {
  Event e;
  e.kind = EventKind::completed;
  e.op = op;
  e.attempt = attempt;
  e.ok = ok;
  e.reason = std::move(reason);
  return e;
}

inline Event world_event(WorldEvent w) {
  Event e;
  e.kind = EventKind::world;
  e.world = std::move(w);
  return e;
}

inline Event backend_lost(std::string message) {
  Event e;
  e.kind = EventKind::backend_lost;
  e.reason = std::move(message);
  return e;
}

}  // namespace coplan::exec

// Fault scripts drive the scripted backend (schema in docs/backends.md): operator durations,
// which attempt of which operator fails with which reason or hangs, late errors (error button)
// at given times or after a given operator starts, preference feedback, force events and the
// human's answers at ask points. Operators are named by label ("get(left_arm, CF)"), by operator
// name ("get") or "*".
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/executor/event.hpp"

namespace coplan::backends {

using exec::Micros;

struct ScriptedFailure {
  std::string op;
  std::string variant;        // only when the operator runs in this variant ("" = any)
  std::vector<int> attempts;  // empty: every attempt
  std::string reason = "failed";
  double after = -1;  // seconds after the start; < 0: at the nominal end
  bool hang = false;  // never completes (the executor's timeout catches it)
};

// A world event at a time, or `delay` seconds after `on_start` starts (its first attempt, or the
// attempt given by `on_attempt`).
struct ScriptedEvent {
  double at = -1;
  std::string on_start;
  int on_attempt = 1;
  double delay = 0;
  exec::WorldEvent event;
  std::string op;  // error button: the operator the human reports (label), if any
};

struct FaultScript {
  double jitter = 0;  // durations vary by +-jitter (fraction), drawn from the run's seed
  std::map<std::string, double> durations;  // seconds, by label or name
  std::vector<ScriptedFailure> failures;
  std::vector<ScriptedEvent> events;
  std::map<std::string, std::string> answers;  // ask point task -> answer
  double answer_delay = 1.0;
};

std::optional<FaultScript> parse_fault_script(std::string_view text, std::string& error);
std::optional<FaultScript> load_fault_script(const std::string& path, std::string& error);

}  // namespace coplan::backends

// The readable live log of `coplan run`: one line per trace event that matters to a person
// watching the run (operators starting, succeeding, failing, retractions, ask points and
// answers, error buttons, feedback, re-planning, the end), with the run's time stamp (virtual
// or real seconds since the start). Agent-busy and world-state lines are left to the trace.
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <string_view>

namespace coplan::exec {

class LiveLog {
 public:
  explicit LiveLog(std::ostream& out) : out_(out) {}
  // One trace line (JSON); prints its readable form, if it has one.
  void add(std::string_view trace_line);
  // The readable form of a trace line, or "" for lines the log skips.
  std::string format(std::string_view trace_line);

 private:
  struct OpInfo {
    std::string agents, variant;
  };
  std::ostream& out_;
  std::map<long long, OpInfo> ops_;
};

}  // namespace coplan::exec

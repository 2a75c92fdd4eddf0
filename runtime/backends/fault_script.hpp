// Fault scripts drive the scripted backend (schema in docs/backends.md): operator durations,
// which attempt of which operator fails with which reason or hangs, late errors (error button)
// at given times or after a given operator starts, preference feedback, force events and the
// human's answers at ask points. Operators are named by label ("get(left_arm, CF)"), by operator
// name ("get"), by id or "*".
//
// A fault script is checked input: unknown keys, wrong types and out-of-range values are errors
// with the file, line and column (json_input.hpp); check_fault_script then checks every operator,
// agent and ask point it names against the plan, and unfired_entries tells, after a run, which
// entries never fired.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/backends/json_input.hpp"
#include "runtime/executor/event.hpp"
#include "runtime/executor/plan.hpp"

namespace coplan::planner {
struct Domain;
}

namespace coplan::backends {

using exec::Micros;

struct ScriptedFailure {
  std::string op;
  std::string variant;        // only when the operator runs in this variant ("" = any)
  std::vector<int> attempts;  // empty: every attempt
  std::string reason = "failed";
  double after = -1;  // seconds after the start; < 0: at the nominal end
  bool hang = false;  // never completes (the executor's timeout catches it)
  std::string where;  // JSON location ("failures[0]")
};

// A world event at a time, or `delay` seconds after `on_start` starts (its first attempt, or the
// attempt given by `on_attempt`).
struct ScriptedEvent {
  double at = -1;
  std::string on_start;
  int on_attempt = 1;
  double delay = 0;
  exec::WorldEvent event;
  std::string op;      // error button: the operator the human reports (label), if any
  bool never = false;  // force: the person never takes the part of this attempt of `on_start`
  std::string where;   // JSON location ("late_errors[1]")
};

struct FaultScript {
  double jitter = 0;  // durations vary by +-jitter (fraction), drawn from the run's seed
  std::map<std::string, double> durations;  // seconds, by label or name
  std::vector<ScriptedFailure> failures;
  std::vector<ScriptedEvent> events;
  std::map<std::string, std::string> answers;  // ask point task -> answer
  double answer_delay = 1.0;
  bool has_sim = false;  // a "sim" object (read by the simulator only)
  // Line and column of every entry in the file, by JSON location ("durations.get").
  std::map<std::string, TextPos> positions;

  TextPos position(const std::string& where) const;
};

// The top-level keys of a fault script, and the reader of everything but "sim" (throws
// InputError). parse_fault_script reads a text; with `file`, errors carry FILE:LINE:COL.
FaultScript read_fault_script(const nlohmann::json& root, const JsonInput& input);
std::optional<FaultScript> parse_fault_script(std::string_view text, std::string& error,
                                              const std::string& file = "");
std::optional<FaultScript> load_fault_script(const std::string& path, std::string& error);

// "get(left_arm,CF)" and "get( left_arm , CF )" as the plan writes labels: "get(left_arm, CF)".
std::string canonical_label(std::string_view pattern);

// --- checks against the plan ---------------------------------------------------------------

struct ScriptIssue {
  bool error = true;  // false: a warning
  std::string where;  // JSON location
  std::string message;
};

// What a re-plan could put into the plan: every operator of the domain with, per parameter, the
// objects it takes, and which agents may perform it.
struct ReplanDomain {
  struct Op {
    std::string name;
    std::vector<std::string> params;
    std::vector<std::vector<std::string>> objects;  // per parameter
  };
  std::vector<Op> ops;
  std::vector<std::string> objects;
};
ReplanDomain replan_domain(const planner::Domain& domain);

// An operator named by a fault script (label, name, id or "*") that no operator of the plan
// matches is an error, or a warning that names why it may still match when `replan` is given and
// a re-plan could produce it. Agents must be agents of the plan; answers must name an ask point
// and one of its outcomes.
std::vector<ScriptIssue> check_operator(const std::string& pattern, const std::string& where,
                                        const exec::Plan& plan, const ReplanDomain* replan);
std::vector<ScriptIssue> check_agent(const std::string& agent, const std::string& where,
                                     const exec::Plan& plan);
std::vector<ScriptIssue> check_fault_script(const FaultScript& script, const exec::Plan& plan,
                                            const ReplanDomain* replan);
// "FILE:LINE:COL: error: WHERE: MESSAGE" ("warning" for warnings).
std::string format_issue(const std::string& file, TextPos pos, const ScriptIssue& issue);

// --- what fired ----------------------------------------------------------------------------

// What a run did, read back from its trace (docs/trace.md): every operator attempt that started,
// the ask points asked and the time the run ended.
struct RunRecord {
  struct Start {
    double t = 0;
    exec::Operator op;  // id, name, label, variant (what the matching looks at)
    std::vector<std::string> args;
    int attempt = 1;
  };
  struct Failed {
    int op = -1, attempt = 1;
    std::string reason;
  };
  std::vector<Start> starts;
  std::vector<Failed> failed;  // operator_failed lines
  std::vector<std::string> asked;
  double end = 0;
};
RunRecord run_record(std::string_view trace);

struct Unfired {
  std::string where;
  std::string why;
};
// The entries that never fired (an operator that never started, a time after the end of the
// run, an ask point never asked, a failure another entry took first or whose attempt ended
// otherwise -- cancelled, or timed out first). Durations, failures,
// hangs, events and answers count as entries; `entries` is set to their number.
std::vector<Unfired> unfired_entries(const FaultScript& script, const RunRecord& run, int& entries);

}  // namespace coplan::backends

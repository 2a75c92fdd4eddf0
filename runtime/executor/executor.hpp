// The controller of concurrent execution and on-line planning (docs/runtime.md).
//
// The pending list starts as the plan's operators in order. After every event the list is
// scanned in order: an operator starts when its agents are free and not claimed by an earlier
// pending operator (each agent keeps the plan's order), its dependencies are done and its ground
// preconditions hold in the live world state. Otherwise it waits for the next event. A success
// marks the operator done and applies its effects; a failure reschedules it at the top of the
// list until it has failed `attempts` times, after which the plan fails or, with
// OnExhausted::replan, the Replanner replaces the affected sub-task. A late error (an operator
// that already succeeded is reported wrong) retracts its effects and those of every operator that
// causally depended on it, and re-executes it; the backend is told what was undone
// (Backend::retract). Operators that go back to the list never stand before one they depend on
// (a plan edge, or the writer of a precondition when they last started), so a retraction cannot
// leave the plan unable to progress. A lost backend fails the run. The run ends when the list is
// empty and nothing is running.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "runtime/executor/backend.hpp"
#include "runtime/executor/event_loop.hpp"
#include "runtime/executor/plan.hpp"
#include "runtime/executor/preferences.hpp"
#include "runtime/executor/trace.hpp"

namespace coplan::exec {

enum class OnExhausted { fail, replan };

struct ExecutorOptions {
  double timeout_factor = 3.0;     // timeout = max(duration * factor, min_timeout)
  Micros min_timeout = 2'000'000;  // 2 s
  int max_attempts = 0;            // > 0 overrides every operator's own limit
  OnExhausted on_exhausted = OnExhausted::fail;
  int max_replans = 10;  // per run; then exhaustion fails the plan
};

// What a replanner sees: the plan so far (it may intern new facts and values), the operator
// that could not be completed (-1 for an answer), the live world state (value index per fact),
// the pending list and the running operators. `subtask` is the decomposition path down to the
// task to re-plan: the failed operator's path minus its method, or an ask point's path and
// task. `reason` is the last failure reason, or "answer" with the person's `outcome`.
struct ReplanRequest {
  Plan& plan;
  int failed = -1;
  std::vector<int> state;
  std::vector<int> pending;
  std::vector<std::string> subtask;
  std::string reason;
  std::string outcome;
  std::vector<int> running;
};

// Pending operators to drop, and new operators (ids, labels assigned by the executor: the k-th
// added gets id plan.ops.size() + k; deps may name existing operators) that are put at the top
// of the list in the given order, with the ask points of the new part of the plan.
struct Replacement {
  std::vector<int> drop;
  std::vector<Operator> add;
  std::vector<AskPoint> asks;
  std::string task;  // the task that was re-planned (for the trace)
};

class Replanner {
 public:
  virtual ~Replanner() = default;
  virtual std::optional<Replacement> replan(const ReplanRequest& request) = 0;
  // Why the last replan() found nothing, for the trace; empty when it cannot say.
  virtual std::string why_not() const { return ""; }
};

enum class RunStatus { completed, failed, interrupted };
std::string to_string(RunStatus s);

struct AgentSummary {
  std::string name;
  Micros busy = 0;
  double utilisation = 0;
};

struct Summary {
  Micros makespan = 0;
  std::vector<AgentSummary> agents;
  int operators_done = 0;
  int attempts = 0;
  int failures = 0;
  int retractions = 0;
  int replans = 0;
  Micros human_idle = 0;
};

struct RunResult {
  RunStatus status = RunStatus::completed;
  std::string report;  // why the plan failed or stopped; empty on success
  Summary summary;
};

class Executor {
 public:
  Executor(Plan plan, Backend& backend, EventLoop& loop, Trace& trace, ExecutorOptions options);

  void set_replanner(Replanner* replanner) { replanner_ = replanner; }
  void set_preferences(PreferenceLearner* learner) { preferences_ = learner; }
  // Runs the plan to its end. The backend must already be open.
  RunResult run();
  // Thread-safe: asks a running run() to cancel what is running and stop.
  void stop();

  const Plan& plan() const { return plan_; }
  const std::vector<int>& state() const { return state_; }

 private:
  enum class Phase { pending, running, done, dropped };
  struct OpState {
    Phase phase = Phase::pending;
    int attempt = 0;       // executions started
    int failures = 0;      // counted against the attempt limit
    bool tainted = false;  // running while an operator it relied on was retracted
    int cause = -1;        // the retracted operator that sent it back to the list
    int ask = -1;          // ask point that must be answered first
    bool pulled = false;   // a pass: the person's pull released the part in this attempt
    int variant_ask = -1;  // ask point of its own variant, answered before it starts
    bool pressed = false;  // the person pressed the error button on it
    Micros started = 0;
    TimerId timeout;
    std::vector<int> supporters;   // writers of its preconditions when it started
    std::vector<int> pre_writers;  // the writer of each precondition (-1: initial state)
    std::vector<int> after;        // retracted operators it must follow back into the list
    std::vector<int> replaced_by;  // dropped by re-planning: the operators added in its place
    std::vector<std::string> reasons;
  };
  enum class AskPhase { open, waiting, answered };

  void add_op_state(const Operator& op);
  bool stands_for(int x, int p) const;
  bool after_in_plan(int x, int y) const;
  void wait_behind(int id, const std::vector<int>& group);
  void dispatch();
  bool ready(const Operator& op);
  bool preconditions_hold(const Operator& op) const;
  bool waits_for_held_back(const Operator& op) const;
  bool gate_on_ask(const Operator& op);
  bool ask_answered(int ask);
  void confirm_choices();
  void learn(const std::string& from, const std::string& network, const std::string& node,
             const std::vector<std::pair<std::string, std::string>>& given,
             const std::string& value, double weight);
  void start(int id);
  void handle(const Event& event);
  void on_completed(const Event& event);
  void on_timeout(const Event& event);
  void on_world(const WorldEvent& w);
  void on_error_button(const WorldEvent& w);
  void on_force(const WorldEvent& w);
  void on_answer(const WorldEvent& w);
  void on_preference(const WorldEvent& w);
  void on_backend_lost(const std::string& message);
  void end_running(int id);
  void succeeded(int id);
  void failed(int id, const std::string& reason);
  void reschedule(int id);
  void exhausted(int id);
  bool try_replan(int id, const std::string& reason);
  void replan_answer(std::size_t ask, const std::string& value);
  std::vector<int> running_ops() const;
  std::vector<int> apply_replacement(Replacement r);
  std::vector<int> assumed_state() const;
  void late_failure(int id);
  void lost_grasp(int id, int grasp, const std::string& reason);
  std::vector<int> retract_with_dependents(int id, int cause, const std::string& why);
  std::vector<int> dependents_of(int id) const;
  bool relies_on(int id, const std::vector<int>& group) const;
  void rebuild_world(int cause);
  void apply_effects(int id);
  void set_fact(int fact, int value, int writer, int cause);
  void put_back(int id);
  bool follows(int id, int p) const;
  void put_back_at_top(const std::vector<int>& group);
  void keep_order();
  void put_back_tainted(int id, const std::string& why);
  void tell_backend(std::vector<int> undone);
  int attribute_press(int agent) const;
  int grasp_of_held(int agent) const;
  int grasp_of(int fact) const;
  int grasp_lost_by(int id) const;
  int last_done_by(int agent) const;
  int running_on(int agent) const;
  void cancel_running(const std::string& why);
  void fail_plan(const std::string& report);
  std::string blocked_report() const;
  void finish_summary(RunResult& result);
  TraceLine line(std::string_view event) const { return TraceLine(loop_.now(), event); }
  const Operator& op(int id) const { return plan_.ops[static_cast<std::size_t>(id)]; }
  OpState& st(int id) { return ops_[static_cast<std::size_t>(id)]; }
  const OpState& st(int id) const { return ops_[static_cast<std::size_t>(id)]; }
  int max_attempts(int id) const;
  std::vector<std::string> agent_names(const Operator& op) const;

  Plan plan_;
  Backend& backend_;
  EventLoop& loop_;
  Trace& trace_;
  ExecutorOptions options_;
  Replanner* replanner_ = nullptr;
  PreferenceLearner* preferences_ = nullptr;

  std::vector<OpState> ops_;
  std::vector<int> pending_;
  std::vector<int> done_order_;
  std::vector<int> state_, writer_;
  std::vector<int> agent_op_;  // running operator per agent, -1 when free
  std::vector<Micros> agent_busy_;
  std::vector<char> claimed_;
  std::vector<AskPhase> asks_;
  int running_ = 0;
  int asks_waiting_ = 0;
  std::vector<std::string> disagreements_;  // "network|node|given" of preference feedback
  bool finished_ = false;
  RunResult result_;
};

}  // namespace coplan::exec

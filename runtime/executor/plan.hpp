// The executor's own view of a plan: operator instances with their agents, ground preconditions
// and effects as indexed atoms (fact index = value index), nominal durations, attempt limits and
// dependencies. It is read from the plan-graph JSON (docs/plan-graph.md) and is the only place the
// executor couples to the planner's output.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coplan::ir {
struct PlanGraph;
struct PlanNode;
}  // namespace coplan::ir

namespace coplan::exec {

using Micros = std::int64_t;  // all executor times, in microseconds

// A ground fact with a value: state[fact] == value. Facts and values are indices into
// Plan::facts and Plan::values.
struct Atom {
  int fact = 0;
  int value = 0;
  bool operator==(const Atom&) const = default;
};

struct Operator {
  int id = 0;
  std::string name;   // operator name, e.g. "get"
  std::string label;  // ground form, e.g. "get(left_arm, CF)"
  std::vector<int> agents;
  std::vector<std::pair<std::string, std::string>> params;  // name, object
  std::vector<Atom> pre, effects;
  Micros duration = 1'000'000;
  int attempts = 3;
  std::vector<int> deps;          // operators that must be done first (plan edges)
  std::vector<std::string> path;  // decomposition path: task -> method -> ...
  std::string variant;            // chosen variant value, if any (e.g. "HoldSide")
  // The variant's query, for learning from it: network, node and evidence (empty when the plan
  // does not record them).
  std::string variant_network = {}, variant_node = {};
  std::vector<std::pair<std::string, std::string>> variant_given = {};
};

struct AskPoint {
  std::string task;  // e.g. "bring(LL)"
  std::string network, node, chosen;
  std::map<std::string, double> candidates;
  std::vector<std::string> path;  // decomposition path down to (not including) the task
  int op = -1;  // a variant's ask point: the operator whose variant is asked; -1: a choose
  std::vector<std::pair<std::string, std::string>> given = {};  // the query's evidence
};

// A task the plan's networks chose (its `choose` query): what a completed run confirms.
struct Choice {
  std::string task;               // e.g. "bring(LL)"
  std::vector<std::string> path;  // down to the task and its method: the prefix of its operators'
  std::string network, node, value;
  std::vector<std::pair<std::string, std::string>> given;
};

struct Plan {
  std::string domain, problem;
  std::vector<std::string> agents, agent_kinds;
  std::vector<std::string> facts, values;
  std::vector<Atom> initial;  // facts not listed start as "false"
  std::vector<Operator> ops;  // ids are indices
  std::vector<AskPoint> asks;
  std::vector<Choice> choices;

  int intern_fact(std::string_view name);
  int intern_value(std::string_view name);
  int find_agent(std::string_view name) const;  // -1 when unknown
  int find_op(std::string_view label) const;    // by label or id text; -1 when unknown
  bool is_human(int agent) const;
  int false_value() const { return 0; }  // values[0] is always "false"
  int true_value() const { return 1; }   // values[1] is always "true"

 private:
  std::map<std::string, int, std::less<>> fact_index_, value_index_;
};

Plan make_empty_plan();
// Ground label of an operator: name(param values...).
std::string make_label(const std::string& name,
                       const std::vector<std::pair<std::string, std::string>>& params);

// The executor's plan of a validated plan graph (ir::read_plan_graph).
Plan plan_from_graph(const ir::PlanGraph& graph);
// One plan-graph node as an operator of `plan` (its facts and values interned). Fails when an
// agent is not one of the plan's.
std::optional<Operator> operator_from_node(Plan& plan, const ir::PlanGraph& graph,
                                           const ir::PlanNode& node, std::string& error);

// Reads the plan-graph JSON text with ir::read_plan_graph. On failure returns nullopt and sets
// `error` with the JSON location of the problem ("nodes[2].agents: unknown agent 'x'").
std::optional<Plan> parse_plan(std::string_view text, std::string& error);
std::optional<Plan> load_plan(const std::string& path, std::string& error);

}  // namespace coplan::exec

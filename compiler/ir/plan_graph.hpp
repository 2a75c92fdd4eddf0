// The plan graph: the compiled, concurrent form of a plan that the runtime executes without the
// task files. Nodes are operator instances; edges order them. The JSON form is documented in
// docs/plan-graph.md; read_plan_graph validates everything it reads.
#pragma once

#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

namespace coplan::ir {

inline constexpr int kPlanGraphVersion = 2;
inline constexpr const char* kPlanGraphFormat = "coplan-plan-graph";

// One ground fact and its value: "true"/"false" for predicates, an object for state variables.
struct FactValue {
  std::string fact;  // e.g. "holding(left_arm, CF)" or "position(CF)"
  std::string value;
};

struct Variant {
  std::string network, node, value;
  std::map<std::string, double> posterior;  // over the allowed values (the `among` list)
  std::map<std::string, std::string> given = {};  // the query's evidence: node -> value
};

// One task of the decomposition tree: the task call as planned, the method that decomposed it and
// the task whose method called it. Stored once however many actions it is above.
struct TaskEntry {
  std::string task;    // e.g. "attach_legs(CF, LL, RL)"
  std::string method;  // empty when no method decomposed it
  int parent = -1;     // index into PlanGraph::tree, always below this entry's own; -1 at a root
  // A task chosen by a network (`choose`): the query's network, node and evidence, and the
  // outcome the plan follows (the `case` of its method). Empty network for other tasks.
  std::string choice_network = {}, choice_node = {}, choice_value = {};
  std::map<std::string, std::string> choice_given = {};
};

struct PlanNode {
  int id = 0;
  std::string op;
  std::vector<std::string> agents;
  std::vector<std::pair<std::string, std::string>> params;  // name, object
  std::optional<Variant> variant;
  double duration = 1;
  int attempts = 3;
  std::vector<FactValue> pre;      // facts the planner relied on, with their values
  std::vector<FactValue> effects;  // facts set by the action
  int parent = -1;  // PlanGraph::tree entry whose method produced it; -1: a root action
};

enum class EdgeKind { sequence = 1, causal = 2, resource = 4, interference = 8 };

struct PlanEdge {
  int from = 0, to = 0;
  unsigned kinds = 0;  // bit set of EdgeKind
};

struct AskPoint {
  std::string task;  // e.g. "bring(LL)"
  std::string network, node;
  std::string chosen;
  double threshold = 0;
  std::map<std::string, double> candidates;  // outcome -> probability
  int parent = -1;  // PlanGraph::tree entry whose method made the query; -1: a root task
  // For a variant's ask point: the node whose variant is asked (`task` is its action, e.g.
  // "hand_over(left_arm, right_arm, CF)"); -1 for a task's `choose` query.
  int action = -1;
  std::map<std::string, std::string> given = {};  // the query's evidence: node -> value
};

struct AgentInfo {
  std::string name, kind;
  double busy = 0;  // sum of nominal durations
};

struct PlanGraph {
  std::string domain, problem;
  std::vector<AgentInfo> agents;
  std::vector<FactValue> initial_state;
  std::vector<TaskEntry> tree;  // the decomposition tree, parents before children
  std::vector<PlanNode> nodes;  // ids 0..n-1 in a valid execution order
  std::vector<PlanEdge> edges;
  std::vector<AskPoint> ask_points;
  // Derived by compute_derived().
  double makespan = 0;
  std::vector<int> critical_path;
  double parallelism = 0;  // total busy time / makespan
};

std::string to_string(EdgeKind k);

// The decomposition from the root down to tree entry `entry` (included): task call, method, task
// call, method, ...; empty for -1.
std::vector<std::string> path_of(const PlanGraph& g, int entry);

// Removes edges implied by other paths; merges duplicate edges (their kinds are united).
void reduce_edges(PlanGraph& g);
// Makespan and critical path under nominal durations, per-agent busy time, parallelism.
void compute_derived(PlanGraph& g);

nlohmann::json to_json(const PlanGraph& g);
std::string write_plan_graph(const PlanGraph& g);  // JSON text, 2-space indented, trailing newline

// Parses and validates; on failure returns nullopt and sets `error` to a message with the JSON
// location ("nodes[3].duration: ...").
std::optional<PlanGraph> from_json(const nlohmann::json& j, std::string& error);
std::optional<PlanGraph> read_plan_graph(const std::string& text, std::string& error);
// Structural checks: ids, edge ends, acyclicity, agents. Empty string when valid.
std::string validate(const PlanGraph& g);

// Drawing the graph for Graphviz: compiler/ir/plan_graph_dot.hpp.

}  // namespace coplan::ir

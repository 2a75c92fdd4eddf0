#include "runtime/executor/plan.hpp"

#include <algorithm>
#include <cmath>

#include "compiler/ir/limits.hpp"
#include "compiler/ir/plan_graph.hpp"
#include "runtime/executor/file_io.hpp"

namespace coplan::exec {

int Plan::intern_fact(std::string_view name) {
  auto it = fact_index_.find(name);
  if (it != fact_index_.end()) return it->second;
  int id = static_cast<int>(facts.size());
  facts.emplace_back(name);
  fact_index_.emplace(std::string(name), id);
  return id;
}

int Plan::intern_value(std::string_view name) {
  auto it = value_index_.find(name);
  if (it != value_index_.end()) return it->second;
  int id = static_cast<int>(values.size());
  values.emplace_back(name);
  value_index_.emplace(std::string(name), id);
  return id;
}

int Plan::find_agent(std::string_view name) const {
  for (std::size_t i = 0; i < agents.size(); ++i) {
    if (agents[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int Plan::find_op(std::string_view label) const {
  for (const Operator& op : ops) {
    if (op.label == label || std::to_string(op.id) == label) return op.id;
  }
  return -1;
}

bool Plan::is_human(int agent) const {
  const std::string& kind = agent_kinds[static_cast<std::size_t>(agent)];
  return kind == "human" || kind == "Person" || kind == "person";
}

Plan make_empty_plan() {
  Plan plan;
  plan.intern_value("false");
  plan.intern_value("true");
  return plan;
}

std::string make_label(const std::string& name,
                       const std::vector<std::pair<std::string, std::string>>& params) {
  std::string out = name + "(";
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (i) out += ", ";
    out += params[i].second;
  }
  return out + ")";
}

std::optional<Operator> operator_from_node(Plan& plan, const ir::PlanGraph& graph,
                                           const ir::PlanNode& node, std::string& error) {
  Operator op;
  op.id = node.id;
  op.name = node.op;
  for (const std::string& name : node.agents) {
    int agent = plan.find_agent(name);
    if (agent < 0) {
      error = "nodes[" + std::to_string(node.id) + "].agents: unknown agent '" + name + "'";
      return std::nullopt;
    }
    op.agents.push_back(agent);
  }
  op.params = node.params;
  op.label = make_label(op.name, op.params);
  op.duration = ir::seconds_to_micros(node.duration);
  op.attempts = node.attempts;
  for (const ir::FactValue& f : node.pre) {
    op.pre.push_back({plan.intern_fact(f.fact), plan.intern_value(f.value)});
  }
  for (const ir::FactValue& f : node.effects) {
    op.effects.push_back({plan.intern_fact(f.fact), plan.intern_value(f.value)});
  }
  op.path = ir::path_of(graph, node.parent);
  if (node.variant) {
    op.variant = node.variant->value;
    op.variant_network = node.variant->network;
    op.variant_node = node.variant->node;
    op.variant_given.assign(node.variant->given.begin(), node.variant->given.end());
  }
  return op;
}

Plan plan_from_graph(const ir::PlanGraph& g) {
  Plan plan = make_empty_plan();
  plan.domain = g.domain;
  plan.problem = g.problem;
  for (const ir::AgentInfo& a : g.agents) {
    plan.agents.push_back(a.name);
    plan.agent_kinds.push_back(a.kind);
  }
  for (const ir::FactValue& f : g.initial_state) {
    plan.initial.push_back({plan.intern_fact(f.fact), plan.intern_value(f.value)});
  }
  std::string error;
  for (const ir::PlanNode& n : g.nodes) plan.ops.push_back(*operator_from_node(plan, g, n, error));
  for (const ir::PlanEdge& e : g.edges)
    plan.ops[static_cast<std::size_t>(e.to)].deps.push_back(e.from);
  for (Operator& op : plan.ops) std::sort(op.deps.begin(), op.deps.end());
  for (std::size_t e = 0; e < g.tree.size(); ++e) {
    const ir::TaskEntry& t = g.tree[e];
    if (t.choice_network.empty()) continue;
    plan.choices.push_back({t.task, ir::path_of(g, static_cast<int>(e)), t.choice_network,
                            t.choice_node, t.choice_value,
                            {t.choice_given.begin(), t.choice_given.end()}});
  }
  for (const ir::AskPoint& a : g.ask_points) {
    plan.asks.push_back({a.task, a.network, a.node, a.chosen, a.candidates,
                         ir::path_of(g, a.parent), a.action,
                         std::vector<std::pair<std::string, std::string>>(a.given.begin(),
                                                                          a.given.end())});
  }
  return plan;
}

std::optional<Plan> parse_plan(std::string_view text, std::string& error) {
  auto graph = ir::read_plan_graph(std::string(text), error);
  if (!graph) return std::nullopt;
  return plan_from_graph(*graph);
}

std::optional<Plan> load_plan(const std::string& path, std::string& error) {
  auto text = exec::read_text_file(path, error);
  if (!text) return std::nullopt;
  auto plan = parse_plan(*text, error);
  if (!plan) error = path + ": " + error;
  return plan;
}

}  // namespace coplan::exec

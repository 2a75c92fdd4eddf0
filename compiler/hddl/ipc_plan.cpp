#include "compiler/hddl/ipc_plan.hpp"

#include <map>

namespace coplan::hddl {

namespace {

struct Call {
  std::string name;
  std::vector<std::string> args;
};

// "deliver(package_0, city_loc_2)" as the planner writes a task of the decomposition tree.
Call parse_call(const std::string& text) {
  Call c;
  auto open = text.find('(');
  c.name = text.substr(0, open);
  if (open == std::string::npos) return c;
  std::string inner = text.substr(open + 1, text.size() - open - 2);
  std::size_t at = 0;
  while (at < inner.size()) {
    auto comma = inner.find(", ", at);
    c.args.push_back(inner.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) break;
    at = comma + 2;
  }
  return c;
}

}  // namespace

std::string write_ipc_plan(const ir::PlanGraph& graph, const Translation& t, const Domain& domain,
                           const Problem& problem, std::string& error) {
  auto hddl_of = [&](const NameMap& m, const std::string& coplan) -> std::string {
    auto it = m.to_hddl.find(coplan);
    if (it == m.to_hddl.end()) {
      if (error.empty())
        error = "the plan names '" + coplan + "', which the translation did not make";
      return coplan;
    }
    return it->second;
  };
  // Primitive actions first, numbered from 0 in the order of the plan; the goal check is not one.
  std::map<int, int> action_id;  // graph node -> plan id
  std::string out = "==>\n";
  int next = 0;
  for (const auto& n : graph.nodes) {
    // Neither the goal check nor the action of an empty method is an action of the domain.
    if ((n.op == t.goal_operator && !t.goal_operator.empty()) || n.op == t.empty_operator) continue;
    action_id[n.id] = next;
    out += std::to_string(next++) + " " + hddl_of(t.actions, n.op);
    for (std::size_t i = 1; i < n.params.size(); ++i)
      out += " " + hddl_of(t.objects, n.params[i].second);
    out += "\n";
  }
  const int first_task = next;
  auto entry_id = [&](int e) { return first_task + e; };
  // Children of each tree entry (-1: the root), abstract and primitive apart, in plan order.
  std::map<int, std::vector<int>> entries, actions;
  for (std::size_t e = 0; e < graph.tree.size(); ++e)
    entries[graph.tree[e].parent].push_back(static_cast<int>(e));
  for (const auto& n : graph.nodes) {
    if (action_id.count(n.id)) actions[n.parent].push_back(action_id[n.id]);
  }
  // The ids of the subtasks `subs`, in their order, from the children of `parent`.
  auto children = [&](int parent, const std::vector<Subtask>& subs) {
    std::vector<int> ids;
    std::size_t ei = 0, ai = 0;
    for (const auto& s : subs) {
      bool primitive = t.actions.to_coplan.count(s.task.text) > 0;
      auto& list = primitive ? actions[parent] : entries[parent];
      std::size_t& i = primitive ? ai : ei;
      if (i >= list.size()) {
        if (error.empty()) error = "the plan lacks a subtask '" + s.task.text + "'";
        return ids;
      }
      ids.push_back(primitive ? list[i] : entry_id(list[i]));
      ++i;
    }
    if ((ei != entries[parent].size() || ai != actions[parent].size()) && error.empty()) {
      error = "the plan has more subtasks than the method";
    }
    return ids;
  };
  std::map<std::string, const Method*> methods;
  for (const auto& m : domain.methods) methods[m.name.text] = &m;
  out += "root";
  for (int id : children(-1, problem.htn)) out += " " + std::to_string(id);
  out += "\n";
  for (std::size_t e = 0; e < graph.tree.size(); ++e) {
    const auto& entry = graph.tree[e];
    Call c = parse_call(entry.task);
    if (entry.method.empty()) {
      if (error.empty()) error = "task " + entry.task + " has no method in the plan";
      continue;
    }
    std::string method = hddl_of(t.methods, entry.method);
    out += std::to_string(entry_id(static_cast<int>(e))) + " " + hddl_of(t.tasks, c.name);
    for (const auto& a : c.args) out += " " + hddl_of(t.objects, a);
    out += " -> " + method;
    auto m = methods.find(method);
    if (m == methods.end()) {
      if (error.empty()) error = "unknown method '" + method + "'";
      continue;
    }
    for (int id : children(static_cast<int>(e), m->second->subtasks))
      out += " " + std::to_string(id);
    out += "\n";
  }
  out += "<==\n";
  if (!error.empty()) return {};
  return out;
}

}  // namespace coplan::hddl

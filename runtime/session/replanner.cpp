#include "runtime/session/replanner.hpp"

#include <algorithm>
#include <set>

namespace coplan::session {

namespace {

std::vector<ir::FactValue> live_state(const exec::Plan& plan, const std::vector<int>& state) {
  std::vector<ir::FactValue> out;
  for (std::size_t f = 0; f < state.size() && f < plan.facts.size(); ++f) {
    out.push_back({plan.facts[f], plan.values[static_cast<std::size_t>(state[f])]});
  }
  return out;
}

bool under(const std::vector<std::string>& path, const std::vector<std::string>& prefix,
           std::size_t n) {
  return path.size() >= n && std::equal(prefix.begin(), prefix.begin() + n, path.begin());
}

}  // namespace

std::string stuck_after(const exec::Plan& plan, const std::vector<int>& state,
                        const std::vector<int>& pending, const exec::Replacement& r) {
  const int base = static_cast<int>(plan.ops.size());
  auto op_of = [&](int id) -> const exec::Operator& {
    return id < base ? plan.ops[static_cast<std::size_t>(id)]
                     : r.add[static_cast<std::size_t>(id - base)];
  };
  std::vector<int> list;
  for (std::size_t k = 0; k < r.add.size(); ++k) list.push_back(base + static_cast<int>(k));
  for (int id : pending) {
    if (std::find(r.drop.begin(), r.drop.end(), id) == r.drop.end()) list.push_back(id);
  }
  std::vector<int> world = state;
  auto value = [&](int fact) {
    auto f = static_cast<std::size_t>(fact);
    return f < world.size() ? world[f] : plan.false_value();
  };
  std::set<int> left(list.begin(), list.end());
  while (!list.empty()) {
    std::set<int> claimed;
    auto ready = [&](const exec::Operator& o) {
      for (int a : o.agents) {
        if (claimed.count(a)) return false;
      }
      for (int d : o.deps) {
        if (left.count(d)) return false;
      }
      return std::all_of(o.pre.begin(), o.pre.end(),
                         [&](const exec::Atom& a) { return value(a.fact) == a.value; });
    };
    auto next = std::find_if(list.begin(), list.end(), [&](int id) {
      const exec::Operator& o = op_of(id);
      if (ready(o)) return true;
      claimed.insert(o.agents.begin(), o.agents.end());
      return false;
    });
    if (next == list.end()) break;
    for (const exec::Atom& a : op_of(*next).effects) {
      auto f = static_cast<std::size_t>(a.fact);
      if (f >= world.size()) world.resize(f + 1, plan.false_value());
      world[f] = a.value;
    }
    left.erase(*next);
    list.erase(next);
  }
  if (list.empty()) return "";
  const exec::Operator& o = op_of(list.front());
  std::string out = (o.label.empty() ? exec::make_label(o.name, o.params) : o.label) + " waits for";
  std::size_t shown = 0;
  for (const exec::Atom& a : o.pre) {
    if (value(a.fact) == a.value) continue;
    out += std::string(shown++ ? "," : "") + " " + plan.facts[static_cast<std::size_t>(a.fact)] +
           "=" + plan.values[static_cast<std::size_t>(a.value)];
  }
  for (int d : o.deps) {
    if (left.count(d)) out += std::string(shown++ ? "," : "") + " " + op_of(d).label;
  }
  if (!shown) out += " an agent another waiting operator keeps";
  return out;
}

PlannerReplanner::PlannerReplanner(planner::LoweredFiles files, planner::PlanOptions options)
    : files_(std::move(files)), options_(std::move(options)) {}

std::optional<exec::Replacement> PlannerReplanner::replan(const exec::ReplanRequest& request) {
  const exec::Plan& plan = request.plan;
  if (request.failed >= 0) {
    const exec::Operator& failed = plan.ops[static_cast<std::size_t>(request.failed)];
    if (!hooks_.excluded(failed.label, failed.variant)) {
      hooks_.exclude.push_back({failed.label, failed.variant});
    }
  } else if (!request.subtask.empty()) {
    hooks_.outcomes[request.subtask.back()] = request.outcome;
  }
  last_error_.clear();
  std::vector<ir::FactValue> state = live_state(plan, request.state);
  // Paths alternate task, method, task, ...: tasks sit at even indices.
  for (std::size_t level = request.subtask.size(); level >= 1; level = level > 2 ? level - 2 : 0) {
    if (auto r = replan_level(request, level, state)) return r;
  }
  return std::nullopt;
}

// Re-plans the task at subtask[level - 1], unless one of its operators is still running.
std::optional<exec::Replacement> PlannerReplanner::replan_level(
    const exec::ReplanRequest& request, std::size_t level,
    const std::vector<ir::FactValue>& state) {
  exec::Plan& plan = request.plan;
  const auto& prefix = request.subtask;
  const std::string& task = prefix[level - 1];
  for (int id : request.running) {
    if (under(plan.ops[static_cast<std::size_t>(id)].path, prefix, level)) return std::nullopt;
  }
  DiagnosticSink sink;
  auto graph = planner::replan(*files_.domain, {state, task, hooks_}, options_, sink);
  if (!graph) {
    if (last_error_.empty() && !sink.diagnostics().empty()) {
      // The planner's message and its deepest failure (the last note), which names the
      // precondition or binding that stopped it.
      const Diagnostic& d = sink.diagnostics().front();
      last_error_ = task + ": " + d.message;
      if (!d.notes.empty()) last_error_ += "; " + d.notes.back().message;
    }
    return std::nullopt;
  }
  exec::Replacement r;
  r.task = task;
  for (int id : request.pending) {
    if (under(plan.ops[static_cast<std::size_t>(id)].path, prefix, level)) r.drop.push_back(id);
  }
  std::vector<std::string> above(prefix.begin(), prefix.begin() + static_cast<long>(level) - 1);
  const int base = static_cast<int>(plan.ops.size());
  std::string error;
  for (const ir::PlanNode& node : graph->nodes) {
    auto op = exec::operator_from_node(plan, *graph, node, error);
    if (!op) {
      last_error_ = task + ": " + error;
      return std::nullopt;
    }
    op->path.insert(op->path.begin(), above.begin(), above.end());
    r.add.push_back(std::move(*op));
  }
  for (const ir::PlanEdge& e : graph->edges) {
    r.add[static_cast<std::size_t>(e.to)].deps.push_back(base + e.from);
  }
  // The fragment was planned for the task alone; the rest of the list was planned for the world
  // the old fragment would have left. Taken only when both fit together, else the enclosing task.
  if (std::string stuck = require_fit_ ? stuck_after(plan, request.state, request.pending, r) : "";
      !stuck.empty()) {
    if (last_error_.empty())
      last_error_ = task + ": the rest of the plan could not follow: " + stuck;
    return std::nullopt;
  }
  for (const ir::AskPoint& a : graph->ask_points) {
    std::vector<std::string> path = above;
    std::vector<std::string> below = ir::path_of(*graph, a.parent);
    path.insert(path.end(), below.begin(), below.end());
    r.asks.push_back({a.task,
                      a.network,
                      a.node,
                      a.chosen,
                      a.candidates,
                      path,
                      a.action >= 0 ? base + a.action : -1,
                      {a.given.begin(), a.given.end()}});
  }
  return r;
}

}  // namespace coplan::session

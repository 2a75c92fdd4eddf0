#include "runtime/planner/replan.hpp"

#include <algorithm>
#include <utility>

#include "runtime/planner/lower.hpp"

namespace coplan::planner {

namespace {

struct Ground {
  std::string name;
  std::vector<std::string> args;
};

// "holding(left_arm, CF)" -> holding, [left_arm, CF]; nullopt when it is not of that form.
std::optional<Ground> split_ground(const std::string& text) {
  auto open = text.find('(');
  if (open == std::string::npos || text.empty() || text.back() != ')') return std::nullopt;
  Ground g{text.substr(0, open), {}};
  std::string inner = text.substr(open + 1, text.size() - open - 2);
  std::size_t at = 0;
  while (at < inner.size()) {
    std::size_t comma = inner.find(',', at);
    if (comma == std::string::npos) comma = inner.size();
    std::string arg = inner.substr(at, comma - at);
    arg.erase(0, arg.find_first_not_of(' '));
    arg.erase(arg.find_last_not_of(' ') + 1);
    if (arg.empty()) return std::nullopt;
    g.args.push_back(arg);
    at = comma + 1;
  }
  return g;
}

template <typename T>
int find_named(const std::vector<T>& items, const std::string& name) {
  auto it = std::find_if(items.begin(), items.end(), [&](const T& x) { return x.name == name; });
  return it == items.end() ? -1 : static_cast<int>(it - items.begin());
}

std::optional<std::vector<int>> objects_of(const Domain& d, const std::vector<std::string>& names) {
  std::vector<int> out;
  for (const auto& n : names) {
    int o = find_named(d.objects, n);
    if (o < 0) return std::nullopt;
    out.push_back(o);
  }
  return out;
}

// The live state as initial facts; "" or what the domain does not know.
std::string to_init(const Domain& d, const std::vector<ir::FactValue>& state,
                    std::vector<InitFact>& out) {
  for (const auto& f : state) {
    if (f.value == "false" || f.value == "none") continue;
    auto g = split_ground(f.fact);
    int pred = g ? find_named(d.predicates, g->name) : -1;
    auto args = g ? objects_of(d, g->args) : std::nullopt;
    if (pred < 0 || !args) return "unknown fact '" + f.fact + "'";
    const Predicate& p = d.predicates[static_cast<std::size_t>(pred)];
    if (static_cast<int>(args->size()) != p.arity) return "wrong arity in '" + f.fact + "'";
    int value = 1;
    if (p.is_state) {
      value = find_named(d.objects, f.value);
      if (value < 0) return "unknown value '" + f.value + "' of " + f.fact;
    } else if (f.value != "true") {
      return "value '" + f.value + "' of " + f.fact + " is not true or false";
    }
    out.push_back({pred, std::move(*args), value});
  }
  return "";
}

// The root of the re-planning search: one call of the task.
std::optional<Step> task_call(const Domain& d, const std::string& task, std::string& error) {
  auto g = split_ground(task);
  int t = g ? find_named(d.tasks, g->name) : -1;
  auto args = g ? objects_of(d, g->args) : std::nullopt;
  if (t < 0 || !args) {
    error = "unknown task '" + task + "'";
    return std::nullopt;
  }
  if (args->size() != d.tasks[static_cast<std::size_t>(t)].param_types.size()) {
    error = "wrong number of arguments in '" + task + "'";
    return std::nullopt;
  }
  Step call;
  call.kind = Step::Kind::Call;
  call.callee = t;
  for (int o : *args) {
    Term term;
    term.kind = Term::Kind::Const;
    term.index = o;
    call.args.push_back(term);
  }
  return call;
}

}  // namespace

std::optional<ir::PlanGraph> replan(Domain& domain, const ReplanQuery& query,
                                    const PlanOptions& options, DiagnosticSink& sink) {
  std::vector<InitFact> init;
  std::string error = to_init(domain, query.state, init);
  std::optional<Step> root;
  if (error.empty()) root = task_call(domain, query.task, error);
  if (!root) {
    sink.report("E0605", domain.problem_range, "cannot re-plan " + query.task + ": " + error);
    return std::nullopt;
  }
  std::swap(domain.init, init);
  std::swap(domain.root, *root);
  auto result = search(domain, options, query.hooks, sink);
  std::optional<ir::PlanGraph> graph;
  if (result) graph = build_graph(domain, *result);
  std::swap(domain.init, init);
  std::swap(domain.root, *root);
  return graph;
}

LoweredFiles lower_files(const std::vector<std::string>& paths, const PlanOptions& options) {
  LoweredFiles out;
  FrontEndOptions fe;
  fe.lints = false;
  out.front = run_front_end(paths, fe);
  auto& sink = out.front.diagnostics;
  if (out.front.io_error || sink.has_errors()) return out;
  int problem = find_problem(out.front, options.problem, sink);
  if (problem >= 0) out.domain = lower_for_planning(out.front, problem, options, sink);
  return out;
}

}  // namespace coplan::planner

#include "runtime/executor/plan_builder.hpp"

#include <cmath>
#include <stdexcept>

#include "compiler/ir/limits.hpp"

namespace coplan::exec {

namespace {

Atom parse_condition(Plan& plan, const std::string& condition) {
  if (!condition.empty() && condition[0] == '!') {
    return {plan.intern_fact(condition.substr(1)), plan.false_value()};
  }
  auto eq = condition.rfind('=');
  if (eq == std::string::npos) return {plan.intern_fact(condition), plan.true_value()};
  return {plan.intern_fact(condition.substr(0, eq)), plan.intern_value(condition.substr(eq + 1))};
}

}  // namespace

PlanBuilder::PlanBuilder() : plan_(make_empty_plan()) {}

PlanBuilder& PlanBuilder::agent(const std::string& name, const std::string& kind) {
  plan_.agents.push_back(name);
  plan_.agent_kinds.push_back(kind);
  return *this;
}

Atom PlanBuilder::atom(const std::string& condition) {
  return parse_condition(plan_, condition);
}

PlanBuilder& PlanBuilder::init(const std::string& condition) {
  plan_.initial.push_back(atom(condition));
  return *this;
}

Operator make_operator(Plan& plan, const std::string& name, const std::vector<std::string>& agents,
                       const std::vector<std::string>& params, double seconds,
                       const std::vector<std::string>& pre,
                       const std::vector<std::string>& effects) {
  Operator o;
  o.id = static_cast<int>(plan.ops.size());
  o.name = name;
  for (const std::string& a : agents) {
    int id = plan.find_agent(a);
    if (id < 0) throw std::invalid_argument("unknown agent " + a);
    o.agents.push_back(id);
  }
  for (std::size_t i = 0; i < params.size(); ++i) {
    o.params.emplace_back("p" + std::to_string(i), params[i]);
  }
  o.label = make_label(name, o.params);
  if (!ir::valid_duration(seconds)) {
    throw std::invalid_argument("duration of " + name + " must be 0 to 1e7 seconds");
  }
  o.duration = ir::seconds_to_micros(seconds);
  for (const std::string& c : pre) o.pre.push_back(parse_condition(plan, c));
  for (const std::string& c : effects) o.effects.push_back(parse_condition(plan, c));
  return o;
}

int PlanBuilder::op(const std::string& name, const std::vector<std::string>& agents,
                    const std::vector<std::string>& params, double seconds,
                    const std::vector<std::string>& pre, const std::vector<std::string>& effects) {
  plan_.ops.push_back(make_operator(plan_, name, agents, params, seconds, pre, effects));
  return plan_.ops.back().id;
}

PlanBuilder& PlanBuilder::after(int from, int to) {
  plan_.ops[static_cast<std::size_t>(to)].deps.push_back(from);
  return *this;
}

PlanBuilder& PlanBuilder::path(int id, std::vector<std::string> path) {
  plan_.ops[static_cast<std::size_t>(id)].path = std::move(path);
  return *this;
}

PlanBuilder& PlanBuilder::attempts(int id, int attempts) {
  plan_.ops[static_cast<std::size_t>(id)].attempts = attempts;
  return *this;
}

PlanBuilder& PlanBuilder::ask(const std::string& task, const std::string& chosen) {
  plan_.asks.push_back({task, "human", "Action", chosen, {}, {}});
  return *this;
}

}  // namespace coplan::exec

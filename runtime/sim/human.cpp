#include "runtime/sim/human.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "runtime/bn/model_file.hpp"
#include "runtime/planner/domain.hpp"
#include "runtime/planner/lower.hpp"
#include "runtime/sim/input_error.hpp"

namespace coplan::sim {

using nlohmann::json;

namespace {

// "bring(LL)" -> {"bring", {"LL"}}; "attach_legs(CF, LL, RL)" -> three arguments.
std::pair<std::string, std::vector<std::string>> split_call(const std::string& call) {
  auto open = call.find('(');
  if (open == std::string::npos) return {call, {}};
  std::vector<std::string> args;
  std::string inner = call.substr(open + 1, call.size() - open - 2);
  std::size_t at = 0;
  while (!inner.empty() && at <= inner.size()) {
    std::size_t comma = inner.find(',', at);
    std::string arg = inner.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    while (!arg.empty() && arg.front() == ' ') arg.erase(arg.begin());
    while (!arg.empty() && arg.back() == ' ') arg.pop_back();
    args.push_back(arg);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return {call.substr(0, open), args};
}

// Evaluates evidence terms of a task's query: slots are the task's parameters.
class Evaluator {
 public:
  Evaluator(const planner::Domain& d, const std::map<std::string, std::string>& state)
      : d_(d), state_(state) {}

  std::string object(const planner::Term& t, const std::vector<std::string>& args) const {
    using K = planner::Term::Kind;
    if (t.kind == K::Var) {
      return t.index >= 0 && static_cast<std::size_t>(t.index) < args.size()
                 ? args[static_cast<std::size_t>(t.index)]
                 : std::string();
    }
    if (t.kind == K::Const) return t.index >= 0 ? name(t.index) : std::string();
    std::string fact = d_.predicates[static_cast<std::size_t>(t.index)].name + "(";
    for (std::size_t i = 0; i < t.args.size(); ++i) {
      fact += (i ? ", " : "") + object(t.args[i], args);
    }
    auto it = state_.find(fact + ")");
    return it == state_.end() ? std::string() : it->second;
  }

  std::string name(int object) const { return d_.objects[static_cast<std::size_t>(object)].name; }

 private:
  const planner::Domain& d_;
  const std::map<std::string, std::string>& state_;
};

int object_index(const planner::Domain& d, const std::string& name) {
  for (std::size_t i = 0; i < d.objects.size(); ++i) {
    if (d.objects[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

// The ground evidence of a query for a task call, or nullopt when a term has no value.
std::optional<std::vector<std::pair<std::string, std::string>>> evidence_of(
    const planner::Domain& d, const planner::Query& q, const std::vector<std::string>& args,
    const std::map<std::string, std::string>& state) {
  const bn::Network& net = d.networks[static_cast<std::size_t>(q.network)];
  Evaluator eval(d, state);
  std::vector<std::pair<std::string, std::string>> given;
  for (std::size_t i = 0; i < q.evidence_nodes.size(); ++i) {
    const bn::Node& node = net.node(q.evidence_nodes[i]);
    int value = q.fixed[i];
    if (value < 0) {
      int o = object_index(d, eval.object(q.evidence[i], args));
      if (o < 0 || i >= q.maps.size() || static_cast<std::size_t>(o) >= q.maps[i].size()) {
        return std::nullopt;
      }
      value = q.maps[i][static_cast<std::size_t>(o)];
    }
    if (value < 0) return std::nullopt;
    given.emplace_back(node.name, node.values[static_cast<std::size_t>(value)]);
  }
  return given;
}

const planner::Task* find_task(const planner::Domain& d, const std::string& name) {
  for (const planner::Task& t : d.tasks) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// The outcome a method stands for ("" for a method without `case`).
std::string case_of(const planner::Domain& d, const planner::Task& task,
                    const std::string& method) {
  const bn::Network& net = d.networks[static_cast<std::size_t>(task.choose->network)];
  for (int m : task.methods) {
    const planner::Method& md = d.methods[static_cast<std::size_t>(m)];
    if (md.name != method || md.case_value < 0) continue;
    return net.node(task.choose->node).values[static_cast<std::size_t>(md.case_value)];
  }
  return "";
}

std::optional<HumanChoice> make_choice(const planner::Domain& d, const std::string& call,
                                       const std::string& method,
                                       const std::map<std::string, std::string>& state) {
  auto [name, args] = split_call(call);
  const planner::Task* task = find_task(d, name);
  if (!task || !task->choose) return std::nullopt;
  std::string planned = case_of(d, *task, method);
  auto given = evidence_of(d, *task->choose, args, state);
  if (planned.empty() || !given) return std::nullopt;
  const bn::Network& net = d.networks[static_cast<std::size_t>(task->choose->network)];
  HumanChoice c;
  c.task = call;
  c.network = net.name();
  c.node = net.node(task->choose->node).name;
  c.given = std::move(*given);
  c.planned = std::move(planned);
  return c;
}

json choice_json(const HumanChoice& c) {
  json given = json::object();
  for (const auto& [k, v] : c.given) given[k] = v;
  return {{"task", c.task}, {"network", c.network}, {"node", c.node},
          {"given", given}, {"planned", c.planned}, {"ops", c.ops}};
}

std::string text_at(const json& j, const char* key, const std::string& at) {
  if (!j.contains(key) || !j[key].is_string())
    throw InputError(at + "." + key, "expected a string");
  return j[key].get<std::string>();
}

HumanChoice choice_from_json(const json& j, const std::string& at) {
  if (!j.is_object()) throw InputError(at, "expected an object");
  HumanChoice c;
  c.task = text_at(j, "task", at);
  c.network = text_at(j, "network", at);
  c.node = text_at(j, "node", at);
  c.planned = text_at(j, "planned", at);
  if (j.contains("given")) {
    if (!j["given"].is_object()) throw InputError(at + ".given", "expected {node: value}");
    for (const auto& [k, v] : j["given"].items()) {
      if (!v.is_string()) throw InputError(at + ".given." + k, "expected a string");
      c.given.emplace_back(k, v.get<std::string>());
    }
  }
  if (!j.contains("ops") || !j["ops"].is_array()) {
    throw InputError(at + ".ops", "expected a list of operator ids");
  }
  for (const json& o : j["ops"]) {
    if (!o.is_number_integer()) throw InputError(at + ".ops", "expected a list of operator ids");
    c.ops.push_back(o.get<int>());
  }
  return c;
}

}  // namespace

std::vector<HumanChoice> plan_choices(const planner::Domain& domain, const ir::PlanGraph& graph) {
  std::map<std::string, std::string> state;
  for (const ir::FactValue& f : graph.initial_state) state[f.fact] = f.value;
  std::vector<HumanChoice> out;
  std::vector<int> choice(graph.tree.size(),
                          -2);  // tree entry -> choice index (-1: none; -2: unseen)
  std::vector<int> chain;
  for (const ir::PlanNode& n : graph.nodes) {
    chain.clear();
    for (int e = n.parent; e >= 0; e = graph.tree[static_cast<std::size_t>(e)].parent)
      chain.push_back(e);
    for (auto e = chain.rbegin(); e != chain.rend(); ++e) {
      const ir::TaskEntry& t = graph.tree[static_cast<std::size_t>(*e)];
      int& c = choice[static_cast<std::size_t>(*e)];
      if (c == -2) {
        c = -1;
        if (t.method.empty()) continue;
        if (auto made = make_choice(domain, t.task, t.method, state)) {
          c = static_cast<int>(out.size());
          out.push_back(std::move(*made));
        }
      }
      if (c >= 0) out[static_cast<std::size_t>(c)].ops.push_back(n.id);
    }
    for (const ir::FactValue& f : n.effects) state[f.fact] = f.value;
  }
  return out;
}

json human_to_json(const HumanModel& m) {
  json nets = json::array();
  for (const bn::Network& n : m.networks) nets.push_back(json::parse(bn::model_to_json(n)));
  json choices = json::array();
  for (const HumanChoice& c : m.choices) choices.push_back(choice_json(c));
  json j = {{"networks", nets}, {"choices", choices}};
  if (!m.model.empty()) j["model"] = m.model;
  return j;
}

bn::Result<bn::Network> network_from_model(const json& model) {
  return bn::network_from_model(model.dump(), "");
}

std::optional<HumanModel> human_from_json(const json& j, std::string& error) {
  HumanModel m;
  try {
    if (!j.is_object()) throw InputError("sim.human", "expected an object");
    if (j.contains("model")) m.model = text_at(j, "model", "sim.human");
    const json nets = j.value("networks", json::array());
    if (!nets.is_array()) throw InputError("sim.human.networks", "expected a list of models");
    for (std::size_t i = 0; i < nets.size(); ++i) {
      auto net = network_from_model(nets[i]);
      if (!net) {
        throw InputError("sim.human.networks[" + std::to_string(i) + "]", net.error().message);
      }
      m.networks.push_back(std::move(*net));
    }
    const json choices = j.value("choices", json::array());
    if (!choices.is_array()) throw InputError("sim.human.choices", "expected a list");
    for (std::size_t i = 0; i < choices.size(); ++i) {
      m.choices.push_back(
          choice_from_json(choices[i], "sim.human.choices[" + std::to_string(i) + "]"));
    }
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
  return m;
}

std::string human_model_text(const FrontEndResult& front, const ir::PlanGraph& graph,
                             std::string& error) {
  DiagnosticSink sink;
  int problem = planner::find_problem(front, graph.problem, sink);
  auto domain = problem < 0 ? nullptr : planner::lower_problem(front, problem, sink);
  if (!domain) {
    error = "sim: cannot lower problem '" + graph.problem + "' for the simulated human";
    return "";
  }
  HumanModel m;
  for (const bn::Network& n : domain->networks) m.networks.push_back(n);
  m.choices = plan_choices(*domain, graph);
  return human_to_json(m).dump();
}

std::string add_human_model(const std::string& faults_text, const std::string& human_text,
                            std::string& error) {
  json faults =
      faults_text.empty() ? json::object() : json::parse(faults_text, nullptr, false, true);
  if (!faults.is_object() || (faults.contains("sim") && !faults["sim"].is_object())) {
    error = "fault script: expected a JSON object with an object \"sim\"";
    return "";
  }
  json derived = json::parse(human_text);
  json& human = faults["sim"]["human"];
  if (human.is_null()) human = json::object();
  if (!human.is_object()) {
    error = "fault script: sim.human: expected an object";
    return "";
  }
  for (const char* key : {"networks", "choices"}) {
    if (!human.contains(key)) human[key] = derived[key];
  }
  return faults.dump() + "\n";
}

}  // namespace coplan::sim

#include "runtime/sim/human.hpp"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/model_file.hpp"
#include "runtime/executor/file_io.hpp"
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
  backends::check_keys(j, at, {"task", "network", "node", "given", "planned", "ops"});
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

HumanModel read_human_model(const json& j, const std::string& at) {
  backends::check_keys(j, at, {"comment", "networks", "choices", "model"});
  HumanModel m;
  m.model = backends::string_value(j, "model", at, "");
  const json& nets = backends::array_value(j, "networks", at);
  for (std::size_t i = 0; i < nets.size(); ++i) {
    std::string where = backends::element(backends::member(at, "networks"), i);
    check_model_json(nets[i], where);
    auto net = network_from_model(nets[i]);
    if (!net) throw InputError(where, net.error().message);
    m.networks.push_back(std::move(*net));
  }
  const json& choices = backends::array_value(j, "choices", at);
  for (std::size_t i = 0; i < choices.size(); ++i) {
    m.choices.push_back(
        choice_from_json(choices[i], backends::element(backends::member(at, "choices"), i)));
  }
  return m;
}

std::optional<HumanModel> human_from_json(const json& j, std::string& error) {
  try {
    return read_human_model(j, "sim.human");
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

void check_model_json(const json& model, const std::string& at) {
  using backends::check_keys;
  using backends::element;
  using backends::member;
  check_keys(model, at, {"comment", "format", "version", "network", "nodes"});
  (void)backends::string_value(model, "format", at, "");
  (void)backends::string_value(model, "network", at);
  if (model.contains("version") && !model["version"].is_number_integer()) {
    throw InputError(member(at, "version"), "expected a whole number (1)");
  }
  if (!model.contains("nodes")) throw InputError(at, "missing 'nodes'");
  const json& nodes = backends::array_value(model, "nodes", at);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    std::string n = element(member(at, "nodes"), i);
    check_keys(nodes[i], n, {"comment", "name", "values", "parents", "counts", "probabilities"});
    (void)backends::string_value(nodes[i], "name", n);
    for (const char* key : {"values", "parents"}) {
      const json& list = backends::array_value(nodes[i], key, n);
      for (std::size_t k = 0; k < list.size(); ++k) {
        if (!list[k].is_string()) {
          throw InputError(element(member(n, key), k), "expected a name (a string)");
        }
      }
    }
    if (nodes[i].contains("counts") && nodes[i].contains("probabilities")) {
      throw InputError(member(n, "counts"), "give either 'counts' or 'probabilities', not both");
    }
    for (const char* key : {"counts", "probabilities"}) {
      const json& rows = backends::array_value(nodes[i], key, n);
      for (std::size_t r = 0; r < rows.size(); ++r) {
        std::string row = element(member(n, key), r);
        if (!rows[r].is_array()) throw InputError(row, "expected a row of numbers");
        for (std::size_t k = 0; k < rows[r].size(); ++k) {
          const json& x = rows[r][k];
          if (!x.is_number() || !std::isfinite(x.get<double>()) || x.get<double>() < 0) {
            throw InputError(element(row, k), "expected a number >= 0");
          }
        }
      }
    }
  }
}

bool check_model_file(const std::string& path, std::string& error) {
  auto text = exec::read_text_file(path, error);
  if (!text) {
    error = "the person's model file: " + error;
    return false;
  }
  return backends::read_json_input(
      *text, path, "model file",
      [](const backends::JsonInput& in) { check_model_json(in.root(), ""); }, error);
}

bn::Result<std::string> sample_outcome(const bn::Network& net, const HumanChoice& c, double u) {
  auto node = net.node_id(c.node);
  if (!node) return node.error();
  auto evidence = bn::make_evidence(net, c.given);
  if (!evidence) return evidence.error();
  auto post = bn::Engine(net).posterior(*node, *evidence);
  if (!post) return post.error();
  double sum = 0;
  std::size_t pick = post->size() - 1;
  for (std::size_t v = 0; v < post->size(); ++v) {
    sum += (*post)[v];
    if (u < sum) {
      pick = v;
      break;
    }
  }
  return net.node(*node).values[pick];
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

// --- the force interaction ----------------------------------------------------------------

std::optional<double> pull_time(const HumanSpec& person, const Eigen::Vector3d& pass_at,
                                double arrives) {
  if ((pass_at - person.position).norm() > person.reach) return std::nullopt;
  return arrives + person.pull_delay;
}

}  // namespace coplan::sim

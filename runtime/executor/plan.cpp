#include "runtime/executor/plan.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace coplan::exec {

using nlohmann::json;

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

namespace {

struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& at, const std::string& message) {
  throw ParseError(at + ": " + message);
}

const json& member(const json& j, const char* key, const std::string& at) {
  if (!j.is_object()) fail(at, "expected an object");
  auto it = j.find(key);
  if (it == j.end()) fail(at, std::string("missing '") + key + "'");
  return *it;
}

std::string text(const json& j, const char* key, const std::string& at) {
  const json& v = member(j, key, at);
  if (!v.is_string()) fail(at + "." + key, "expected a string");
  return v.get<std::string>();
}

double number(const json& j, const char* key, const std::string& at) {
  const json& v = member(j, key, at);
  if (!v.is_number()) fail(at + "." + key, "expected a number");
  return v.get<double>();
}

const json& array(const json& j, const char* key, const std::string& at) {
  const json& v = member(j, key, at);
  if (!v.is_array()) fail(at + "." + key, "expected an array");
  return v;
}

std::string index_at(const std::string& at, const char* key, std::size_t i) {
  return at + "." + key + "[" + std::to_string(i) + "]";
}

std::vector<Atom> read_atoms(Plan& plan, const json& j, const char* key, const std::string& at) {
  std::vector<Atom> out;
  const json& a = array(j, key, at);
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string where = index_at(at, key, i);
    out.push_back({plan.intern_fact(text(a[i], "fact", where)),
                   plan.intern_value(text(a[i], "value", where))});
  }
  return out;
}

std::vector<std::string> read_strings(const json& j, const char* key, const std::string& at) {
  std::vector<std::string> out;
  const json& a = array(j, key, at);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_string()) fail(index_at(at, key, i), "expected a string");
    out.push_back(a[i].get<std::string>());
  }
  return out;
}

void read_agents(Plan& plan, const json& j) {
  const json& a = array(j, "agents", "plan");
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string at = index_at("plan", "agents", i);
    plan.agents.push_back(text(a[i], "name", at));
    plan.agent_kinds.push_back(text(a[i], "kind", at));
  }
}

void read_params(Operator& op, const json& j, const std::string& at) {
  const json& a = array(j, "params", at);
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string where = index_at(at, "params", i);
    op.params.emplace_back(text(a[i], "name", where), text(a[i], "value", where));
  }
}

Operator read_op(Plan& plan, const json& j, std::size_t index) {
  std::string at = "nodes[" + std::to_string(index) + "]";
  Operator op;
  op.id = static_cast<int>(number(j, "id", at));
  if (op.id != static_cast<int>(index)) fail(at + ".id", "ids must be 0..n-1 in order");
  op.name = text(j, "operator", at);
  for (const std::string& name : read_strings(j, "agents", at)) {
    int agent = plan.find_agent(name);
    if (agent < 0) fail(at + ".agents", "unknown agent '" + name + "'");
    op.agents.push_back(agent);
  }
  if (op.agents.empty()) fail(at + ".agents", "an operator needs at least one agent");
  read_params(op, j, at);
  op.label = make_label(op.name, op.params);
  double seconds = number(j, "duration", at);
  if (!(seconds >= 0) || !std::isfinite(seconds)) fail(at + ".duration", "must be >= 0");
  op.duration = static_cast<Micros>(std::llround(seconds * 1e6));
  op.attempts = j.contains("attempts") ? static_cast<int>(number(j, "attempts", at)) : 3;
  if (op.attempts < 1) fail(at + ".attempts", "must be >= 1");
  op.pre = read_atoms(plan, j, "pre", at);
  op.effects = read_atoms(plan, j, "effects", at);
  if (j.contains("path")) op.path = read_strings(j, "path", at);
  if (j.contains("variant")) op.variant = text(j["variant"], "value", at + ".variant");
  return op;
}

void read_edges(Plan& plan, const json& j) {
  if (!j.contains("edges")) return;
  const json& a = array(j, "edges", "plan");
  int n = static_cast<int>(plan.ops.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string at = index_at("plan", "edges", i);
    int from = static_cast<int>(number(a[i], "from", at));
    int to = static_cast<int>(number(a[i], "to", at));
    if (from < 0 || from >= n || to < 0 || to >= n || from == to) fail(at, "bad edge ends");
    if (from > to) fail(at, "edges must follow the node order (from < to)");
    plan.ops[static_cast<std::size_t>(to)].deps.push_back(from);
  }
}

void read_asks(Plan& plan, const json& j) {
  if (!j.contains("ask_points")) return;
  const json& a = array(j, "ask_points", "plan");
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string at = index_at("plan", "ask_points", i);
    AskPoint ask{text(a[i], "task", at),
                 text(a[i], "network", at),
                 text(a[i], "node", at),
                 text(a[i], "chosen", at),
                 {}};
    for (auto& [value, p] : member(a[i], "candidates", at).items()) {
      ask.candidates[value] = p.get<double>();
    }
    plan.asks.push_back(std::move(ask));
  }
}

Plan read_plan(const json& j) {
  Plan plan = make_empty_plan();
  if (j.contains("domain")) plan.domain = text(j, "domain", "plan");
  if (j.contains("problem")) plan.problem = text(j, "problem", "plan");
  read_agents(plan, j);
  if (j.contains("initial_state")) plan.initial = read_atoms(plan, j, "initial_state", "plan");
  const json& nodes = array(j, "nodes", "plan");
  for (std::size_t i = 0; i < nodes.size(); ++i) plan.ops.push_back(read_op(plan, nodes[i], i));
  read_edges(plan, j);
  read_asks(plan, j);
  return plan;
}

}  // namespace

std::optional<Plan> parse_plan(std::string_view text, std::string& error) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    error = "plan: not valid JSON";
    return std::nullopt;
  }
  try {
    return read_plan(j);
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

std::optional<Plan> load_plan(const std::string& path, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot read";
    return std::nullopt;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto plan = parse_plan(buffer.str(), error);
  if (!plan) error = path + ": " + error;
  return plan;
}

}  // namespace coplan::exec

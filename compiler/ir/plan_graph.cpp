#include "compiler/ir/plan_graph.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <tuple>

#include "compiler/ir/limits.hpp"
#include "compiler/support/json_text.hpp"

namespace coplan::ir {

using nlohmann::json;

std::string to_string(EdgeKind k) {
  switch (k) {
    case EdgeKind::sequence:
      return "sequence";
    case EdgeKind::causal:
      return "causal";
    case EdgeKind::resource:
      return "resource";
    case EdgeKind::interference:
      return "interference";
  }
  return "?";
}

std::vector<std::string> path_of(const PlanGraph& g, int entry) {
  std::size_t length = 0;
  for (int e = entry; e >= 0; e = g.tree[static_cast<std::size_t>(e)].parent)
    length += g.tree[static_cast<std::size_t>(e)].method.empty() ? 1 : 2;
  std::vector<std::string> out(length);
  for (int e = entry; e >= 0; e = g.tree[static_cast<std::size_t>(e)].parent) {
    const TaskEntry& t = g.tree[static_cast<std::size_t>(e)];
    if (!t.method.empty()) out[--length] = t.method;
    out[--length] = t.task;
  }
  return out;
}

namespace {

constexpr EdgeKind kAllKinds[] = {EdgeKind::sequence, EdgeKind::causal, EdgeKind::resource,
                                  EdgeKind::interference};

std::vector<std::vector<int>> successors(const PlanGraph& g) {
  std::vector<std::vector<int>> out(g.nodes.size());
  for (const auto& e : g.edges) out[static_cast<std::size_t>(e.from)].push_back(e.to);
  for (auto& s : out) std::sort(s.begin(), s.end());
  return out;
}

// Marks (with `stamp`) every node reachable from `start` whose id is at most `bound`.
void mark_reachable(const std::vector<std::vector<int>>& out, int start, int bound, int stamp,
                    std::vector<int>& mark, std::vector<int>& stack) {
  stack.assign(1, start);
  mark[static_cast<std::size_t>(start)] = stamp;
  while (!stack.empty()) {
    int v = stack.back();
    stack.pop_back();
    for (int w : out[static_cast<std::size_t>(v)]) {
      if (w > bound) break;
      if (mark[static_cast<std::size_t>(w)] == stamp) continue;
      mark[static_cast<std::size_t>(w)] = stamp;
      stack.push_back(w);
    }
  }
}

void merge_duplicates(PlanGraph& g) {
  std::sort(g.edges.begin(), g.edges.end(), [](const PlanEdge& a, const PlanEdge& b) {
    return a.from != b.from ? a.from < b.from : a.to < b.to;
  });
  std::vector<PlanEdge> merged;
  for (const auto& e : g.edges) {
    if (!merged.empty() && merged.back().from == e.from && merged.back().to == e.to) {
      merged.back().kinds |= e.kinds;
    } else {
      merged.push_back(e);
    }
  }
  g.edges = std::move(merged);
}

}  // namespace

// Edges go from lower to higher ids, so ids are a topological order. For each node the direct
// successors are visited in id order; one already reachable through an earlier successor is
// redundant.
void reduce_edges(PlanGraph& g) {
  merge_duplicates(g);
  auto out = successors(g);
  std::vector<int> mark(g.nodes.size(), -1), stack;
  std::vector<PlanEdge> kept;
  for (std::size_t first = 0; first < g.edges.size();) {
    const int u = g.edges[first].from;
    std::size_t last = first;
    while (last < g.edges.size() && g.edges[last].from == u) ++last;
    const int bound = g.edges[last - 1].to;
    for (std::size_t i = first; i < last; ++i) {
      const int w = g.edges[i].to;
      if (mark[static_cast<std::size_t>(w)] == u) continue;
      kept.push_back(g.edges[i]);
      mark_reachable(out, w, bound, u, mark, stack);
    }
    first = last;
  }
  g.edges = std::move(kept);
}

namespace {

// Saturating, so that an out-of-range graph (refused by validate) still gets finite figures.
std::int64_t add_micros(std::int64_t a, std::int64_t b) {
  std::int64_t sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) return b > 0 ? INT64_MAX : INT64_MIN;
  return sum;
}

double to_seconds(std::int64_t us) {
  return static_cast<double>(us) / static_cast<double>(kMicrosPerSecond);
}

}  // namespace

// In whole microseconds, as the executor counts: the makespan of the graph is the one a run with
// nominal durations reports, to the microsecond.
void compute_derived(PlanGraph& g) {
  const std::size_t n = g.nodes.size();
  std::vector<std::int64_t> duration(n), start(n, 0);
  for (std::size_t v = 0; v < n; ++v) duration[v] = seconds_to_micros(g.nodes[v].duration);
  std::vector<int> via(n, -1);
  std::vector<PlanEdge> edges = g.edges;
  std::sort(edges.begin(), edges.end(), [](const PlanEdge& a, const PlanEdge& b) {
    return a.to != b.to ? a.to < b.to : a.from < b.from;
  });
  for (const auto& e : edges) {
    const auto from = static_cast<std::size_t>(e.from);
    const auto to = static_cast<std::size_t>(e.to);
    if (from >= n || to >= n) continue;  // refused by validate
    const std::int64_t t = add_micros(start[from], duration[from]);
    if (via[to] == -1 || t > start[to]) {
      start[to] = t;
      via[to] = e.from;
    }
  }
  std::int64_t makespan = 0;
  int last = -1;
  double total = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const std::int64_t end = add_micros(start[v], duration[v]);
    total += to_seconds(duration[v]) * static_cast<double>(g.nodes[v].agents.size());
    if (last == -1 || end > makespan) makespan = end, last = static_cast<int>(v);
  }
  g.makespan = to_seconds(makespan);
  g.critical_path.clear();
  for (int v = last; v != -1; v = via[static_cast<std::size_t>(v)]) g.critical_path.push_back(v);
  std::reverse(g.critical_path.begin(), g.critical_path.end());
  std::vector<std::int64_t> busy(g.agents.size(), 0);
  for (std::size_t v = 0; v < n; ++v) {
    for (const auto& name : g.nodes[v].agents) {
      for (std::size_t a = 0; a < g.agents.size(); ++a) {
        if (g.agents[a].name == name) busy[a] = add_micros(busy[a], duration[v]);
      }
    }
  }
  for (std::size_t a = 0; a < g.agents.size(); ++a) g.agents[a].busy = to_seconds(busy[a]);
  g.parallelism = makespan > 0 ? total / g.makespan : 0;
}

namespace {

json facts_to_json(const std::vector<FactValue>& facts) {
  json out = json::array();
  for (const auto& f : facts) out.push_back({{"fact", f.fact}, {"value", f.value}});
  return out;
}

json kinds_to_json(unsigned kinds) {
  json out = json::array();
  for (EdgeKind k : kAllKinds) {
    if (kinds & static_cast<unsigned>(k)) out.push_back(to_string(k));
  }
  return out;
}

json node_to_json(const PlanNode& n) {
  json params = json::array();
  for (const auto& [name, value] : n.params) params.push_back({{"name", name}, {"value", value}});
  json j = {{"id", n.id},
            {"operator", n.op},
            {"agents", n.agents},
            {"params", params},
            {"duration", n.duration},
            {"attempts", n.attempts},
            {"pre", facts_to_json(n.pre)},
            {"effects", facts_to_json(n.effects)}};
  if (n.parent >= 0) j["parent"] = n.parent;
  if (n.variant) {
    j["variant"] = {{"network", n.variant->network},
                    {"node", n.variant->node},
                    {"value", n.variant->value},
                    {"posterior", n.variant->posterior}};
    if (!n.variant->given.empty()) j["variant"]["given"] = n.variant->given;
  }
  return j;
}

}  // namespace

json to_json(const PlanGraph& g) {
  json agents = json::array(), nodes = json::array(), edges = json::array(), asks = json::array();
  for (const auto& a : g.agents)
    agents.push_back({{"name", a.name}, {"kind", a.kind}, {"busy", a.busy}});
  for (const auto& n : g.nodes) nodes.push_back(node_to_json(n));
  for (const auto& e : g.edges) {
    edges.push_back({{"from", e.from}, {"to", e.to}, {"kinds", kinds_to_json(e.kinds)}});
  }
  for (const auto& a : g.ask_points) {
    asks.push_back({{"task", a.task},
                    {"network", a.network},
                    {"node", a.node},
                    {"chosen", a.chosen},
                    {"threshold", a.threshold},
                    {"candidates", a.candidates}});
    if (a.parent >= 0) asks.back()["parent"] = a.parent;
    if (a.action >= 0) asks.back()["action"] = a.action;
    if (!a.given.empty()) asks.back()["given"] = a.given;
  }
  json tree = json::array();
  for (std::size_t i = 0; i < g.tree.size(); ++i) {
    const TaskEntry& t = g.tree[i];
    tree.push_back({{"id", i}, {"task", t.task}});
    if (!t.method.empty()) tree.back()["method"] = t.method;
    if (t.parent >= 0) tree.back()["parent"] = t.parent;
    if (!t.choice_network.empty()) {
      tree.back()["choice"] = {{"network", t.choice_network},
                               {"node", t.choice_node},
                               {"value", t.choice_value},
                               {"given", t.choice_given}};
    }
  }
  return {{"format", kPlanGraphFormat},
          {"version", kPlanGraphVersion},
          {"domain", g.domain},
          {"problem", g.problem},
          {"agents", agents},
          {"initial_state", facts_to_json(g.initial_state)},
          {"tree", tree},
          {"nodes", nodes},
          {"edges", edges},
          {"ask_points", asks},
          {"makespan", g.makespan},
          {"critical_path", g.critical_path},
          {"parallelism", g.parallelism}};
}

std::string write_plan_graph(const PlanGraph& g) {
  return to_json(g).dump(2) + "\n";
}

// ---- Reading ------------------------------------------------------------------------------------

namespace {

struct ReadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A number as the message shows it: "1e+300", "2.9", "-1".
std::string number_text(double v) {
  char buf[40];
  for (int digits : {15, 17}) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;  // the shortest of the two that reads back
  }
  return buf;
}

// Where a field is: "nodes[2].duration"; fields of the top level are named alone.
std::string field_path(const std::string& where, const std::string& key) {
  return where == "plan graph" ? key : where + "." + key;
}

const json& field(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object()) throw ReadError(where + ": expected an object");
  auto it = j.find(key);
  if (it == j.end()) throw ReadError(where + ": missing field '" + key + "'");
  return *it;
}

std::string get_string(const json& j, const std::string& key, const std::string& where) {
  const json& v = field(j, key, where);
  if (!v.is_string()) throw ReadError(field_path(where, key) + ": expected a string");
  return v.get<std::string>();
}

// A number from `lo` to `hi` (JSON numbers are finite: the parser refuses overflow).
double get_number(const json& j, const std::string& key, const std::string& where, double lo,
                  double hi, const std::string& range) {
  const json& v = field(j, key, where);
  if (!v.is_number()) throw ReadError(field_path(where, key) + ": expected a number");
  const double x = v.get<double>();
  if (!(x >= lo && x <= hi)) {
    throw ReadError(field_path(where, key) + ": " + number_text(x) + " is out of range (" + range +
                    ")");
  }
  return x;
}

// A whole number from `lo` to `hi`: 2.9 or 2.0 is not one, nor 4294967296 where an int is meant.
int get_int(const json& v, const std::string& at, long long lo = 0, long long hi = INT_MAX) {
  if (!v.is_number_integer()) {
    if (v.is_number()) {
      throw ReadError(at + ": expected a whole number, not " + number_text(v.get<double>()));
    }
    throw ReadError(at + ": expected an integer");
  }
  // Bounds within int's range; non-negative integers are read as unsigned, the others as signed.
  const bool fits = v.is_number_unsigned()
                        ? v.get<unsigned long long>() <= static_cast<unsigned long long>(hi) &&
                              static_cast<long long>(v.get<unsigned long long>()) >= lo
                        : v.get<long long>() >= lo && v.get<long long>() <= hi;
  if (!fits) {
    throw ReadError(at + ": " + v.dump() + " is out of range (a whole number from " +
                    std::to_string(lo) + " to " + std::to_string(hi) + ")");
  }
  return static_cast<int>(v.get<long long>());
}

int get_int(const json& j, const std::string& key, const std::string& where, long long lo = 0,
            long long hi = INT_MAX) {
  return get_int(field(j, key, where), field_path(where, key), lo, hi);
}

const json& get_array(const json& j, const std::string& key, const std::string& where) {
  const json& v = field(j, key, where);
  if (!v.is_array()) throw ReadError(field_path(where, key) + ": expected an array");
  return v;
}

std::vector<std::string> get_strings(const json& j, const std::string& key,
                                     const std::string& where) {
  std::vector<std::string> out;
  const json& a = get_array(j, key, where);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_string()) {
      throw ReadError(where + "." + key + "[" + std::to_string(i) + "]: expected a string");
    }
    out.push_back(a[i].get<std::string>());
  }
  return out;
}

std::map<std::string, double> get_distribution(const json& j, const std::string& key,
                                               const std::string& where) {
  const json& v = field(j, key, where);
  if (!v.is_object()) throw ReadError(where + "." + key + ": expected an object");
  std::map<std::string, double> out;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (!it->is_number() || it->get<double>() < 0 || it->get<double>() > 1) {
      throw ReadError(where + "." + key + "." + it.key() + ": expected a probability (0 to 1)" +
                      (it->is_number() ? ", not " + number_text(it->get<double>()) : ""));
    }
    out[it.key()] = it->get<double>();
  }
  return out;
}

std::vector<FactValue> get_facts(const json& j, const std::string& key, const std::string& where) {
  std::vector<FactValue> out;
  const json& a = get_array(j, key, where);
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string at = where + "." + key + "[" + std::to_string(i) + "]";
    out.push_back({get_string(a[i], "fact", at), get_string(a[i], "value", at)});
  }
  return out;
}

// "given": a query's evidence, node -> value; absent in plans written before it was recorded.
std::map<std::string, std::string> get_given(const json& j, const std::string& where) {
  std::map<std::string, std::string> out;
  if (!j.contains("given")) return out;
  const json& g = j["given"];
  if (!g.is_object()) throw ReadError(where + ".given: expected an object");
  for (auto it = g.begin(); it != g.end(); ++it) {
    if (!it->is_string()) throw ReadError(where + ".given." + it.key() + ": expected a string");
    out[it.key()] = it->get<std::string>();
  }
  return out;
}

// "parent": absent at the root, else an index into the tree (range-checked by validate).
int get_parent(const json& j, const std::string& where) {
  if (!j.contains("parent")) return -1;
  const json& p = j["parent"];
  if (p.is_number_integer() && !p.is_number_unsigned() && p.get<long long>() < 0)
    throw ReadError(where + ".parent: expected a tree index (0 or more)");
  return get_int(j, "parent", where);
}

// Version 1 stored every node's whole decomposition path; version 2 stores the tree once. A
// version 1 graph is read by rebuilding the tree from the paths, sharing common prefixes.
class TreeFromPaths {
 public:
  explicit TreeFromPaths(std::vector<TaskEntry>& tree) : tree_(tree) {}
  int entry(const std::vector<std::string>& path) {
    int parent = -1;
    for (std::size_t k = 0; k < path.size(); k += 2) {
      TaskEntry t{path[k], k + 1 < path.size() ? path[k + 1] : "", parent};
      auto [it, added] =
          index_.try_emplace(std::tie(t.parent, t.task, t.method), static_cast<int>(tree_.size()));
      if (added) tree_.push_back(std::move(t));
      parent = it->second;
    }
    return parent;
  }

 private:
  std::vector<TaskEntry>& tree_;
  std::map<std::tuple<int, std::string, std::string>, int> index_;
};

std::vector<TaskEntry> read_tree(const json& j) {
  std::vector<TaskEntry> tree;
  const json& a = get_array(j, "tree", "plan graph");
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string at = "tree[" + std::to_string(i) + "]";
    if (get_int(a[i], "id", at) != static_cast<int>(i)) {
      throw ReadError(at + ".id: expected " + std::to_string(i));
    }
    TaskEntry t{get_string(a[i], "task", at), "", get_parent(a[i], at)};
    if (a[i].contains("method")) t.method = get_string(a[i], "method", at);
    if (a[i].contains("choice")) {
      const json& c = a[i]["choice"];
      const std::string ca = at + ".choice";
      if (!c.is_object()) throw ReadError(ca + ": expected an object");
      t.choice_network = get_string(c, "network", ca);
      t.choice_node = get_string(c, "node", ca);
      t.choice_value = get_string(c, "value", ca);
      t.choice_given = get_given(c, ca);
    }
    tree.push_back(std::move(t));
  }
  return tree;
}

PlanNode read_node(const json& j, const std::string& at) {
  PlanNode n;
  n.id = get_int(j, "id", at);
  n.op = get_string(j, "operator", at);
  n.agents = get_strings(j, "agents", at);
  const json& params = get_array(j, "params", at);
  for (std::size_t i = 0; i < params.size(); ++i) {
    std::string p = at + ".params[" + std::to_string(i) + "]";
    n.params.emplace_back(get_string(params[i], "name", p), get_string(params[i], "value", p));
  }
  n.duration = get_number(j, "duration", at, 0, kMaxDurationSeconds,
                          "seconds, 0 to 10000000 (about 116 days)");
  n.attempts = get_int(j, "attempts", at, 1, kMaxAttempts);
  n.pre = get_facts(j, "pre", at);
  n.effects = get_facts(j, "effects", at);
  n.parent = get_parent(j, at);
  if (j.contains("variant")) {
    const json& v = j["variant"];
    std::string p = at + ".variant";
    n.variant =
        Variant{get_string(v, "network", p), get_string(v, "node", p), get_string(v, "value", p),
                get_distribution(v, "posterior", p), get_given(v, p)};
  }
  return n;
}

PlanEdge read_edge(const json& j, const std::string& at) {
  PlanEdge e{get_int(j, "from", at), get_int(j, "to", at), 0};
  for (const std::string& k : get_strings(j, "kinds", at)) {
    auto it = std::find_if(std::begin(kAllKinds), std::end(kAllKinds),
                           [&](EdgeKind x) { return to_string(x) == k; });
    if (it == std::end(kAllKinds)) throw ReadError(at + ".kinds: unknown edge kind '" + k + "'");
    e.kinds |= static_cast<unsigned>(*it);
  }
  if (e.kinds == 0) throw ReadError(at + ".kinds: an edge needs at least one kind");
  return e;
}

AskPoint read_ask(const json& j, const std::string& at) {
  AskPoint a;
  a.task = get_string(j, "task", at);
  a.network = get_string(j, "network", at);
  a.node = get_string(j, "node", at);
  a.chosen = get_string(j, "chosen", at);
  a.threshold = get_number(j, "threshold", at, 0, 1, "a probability, 0 to 1");
  a.candidates = get_distribution(j, "candidates", at);
  a.parent = get_parent(j, at);
  if (j.contains("action")) a.action = get_int(j, "action", at);
  a.given = get_given(j, at);
  return a;
}

PlanGraph read_graph(const json& j) {
  if (!j.is_object()) throw ReadError("plan graph: expected a JSON object");
  if (get_string(j, "format", "plan graph") != kPlanGraphFormat) {
    throw ReadError("format: this is not a Coplan plan graph");
  }
  int version = get_int(j, "version", "plan graph", INT_MIN, INT_MAX);
  if (version != 1 && version != kPlanGraphVersion) {
    throw ReadError("version: plan graph version " + std::to_string(version) +
                    " is not supported (this build reads versions 1 to " +
                    std::to_string(kPlanGraphVersion) + "; recompile the plan)");
  }
  PlanGraph g;
  g.domain = get_string(j, "domain", "plan graph");
  g.problem = get_string(j, "problem", "plan graph");
  const json& agents = get_array(j, "agents", "plan graph");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    std::string at = "agents[" + std::to_string(i) + "]";
    g.agents.push_back(
        {get_string(agents[i], "name", at), get_string(agents[i], "kind", at),
         get_number(agents[i], "busy", at, 0, kMaxPlanWorkSeconds, "seconds, 0 to 1e12")});
  }
  g.initial_state = get_facts(j, "initial_state", "plan graph");
  if (version >= 2) g.tree = read_tree(j);
  TreeFromPaths from_paths(g.tree);
  const json& nodes = get_array(j, "nodes", "plan graph");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    std::string at = "nodes[" + std::to_string(i) + "]";
    g.nodes.push_back(read_node(nodes[i], at));
    if (version == 1) g.nodes.back().parent = from_paths.entry(get_strings(nodes[i], "path", at));
  }
  const json& edges = get_array(j, "edges", "plan graph");
  for (std::size_t i = 0; i < edges.size(); ++i) {
    g.edges.push_back(read_edge(edges[i], "edges[" + std::to_string(i) + "]"));
  }
  const json& asks = get_array(j, "ask_points", "plan graph");
  for (std::size_t i = 0; i < asks.size(); ++i) {
    std::string at = "ask_points[" + std::to_string(i) + "]";
    g.ask_points.push_back(read_ask(asks[i], at));
    if (version == 1)
      g.ask_points.back().parent = from_paths.entry(get_strings(asks[i], "path", at));
  }
  g.makespan =
      get_number(j, "makespan", "plan graph", 0, kMaxPlanWorkSeconds, "seconds, 0 to 1e12");
  const json& path = get_array(j, "critical_path", "plan graph");
  for (std::size_t i = 0; i < path.size(); ++i) {
    g.critical_path.push_back(get_int(path[i], "critical_path[" + std::to_string(i) + "]"));
  }
  g.parallelism = get_number(j, "parallelism", "plan graph", 0, std::numeric_limits<double>::max(),
                             "0 or more");
  return g;
}

std::string validate_node(const PlanGraph& g, std::size_t i) {
  const PlanNode& n = g.nodes[i];
  std::string at = "nodes[" + std::to_string(i) + "]";
  if (n.id != static_cast<int>(i)) return at + ".id: expected " + std::to_string(i);
  if (!valid_duration(n.duration)) {
    return at + ".duration: " + number_text(n.duration) +
           " is out of range (seconds, 0 to 10000000 (about 116 days))";
  }
  if (n.attempts < 1 || n.attempts > kMaxAttempts) {
    return at + ".attempts: " + std::to_string(n.attempts) +
           " is out of range (a whole number from 1 to 1000)";
  }
  if (n.agents.empty()) return at + ".agents: an action needs an agent";
  if (n.parent >= static_cast<int>(g.tree.size())) {
    return at + ".parent: refers to a tree entry that does not exist";
  }
  for (const auto& name : n.agents) {
    bool known = std::any_of(g.agents.begin(), g.agents.end(),
                             [&](const AgentInfo& a) { return a.name == name; });
    if (!known) return at + ".agents: unknown agent '" + name + "'";
  }
  return "";
}

}  // namespace

std::string validate(const PlanGraph& g) {
  for (std::size_t i = 0; i < g.tree.size(); ++i) {
    // Parents come first, which also rules out cycles in the tree.
    if (g.tree[i].parent >= static_cast<int>(i)) {
      return "tree[" + std::to_string(i) + "].parent: must name an earlier entry of the tree";
    }
  }
  double work = 0;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    if (std::string e = validate_node(g, i); !e.empty()) return e;
    work += g.nodes[i].duration * g.nodes[i].attempts;
  }
  if (work > kMaxPlanWorkSeconds) {
    return "nodes: the plan's work (the sum of duration × attempts) is " + number_text(work) +
           " s, more than the largest, 1e12 s";
  }
  for (std::size_t i = 0; i < g.agents.size(); ++i) {
    const double busy = g.agents[i].busy;
    if (!(busy >= 0 && busy <= kMaxPlanWorkSeconds)) {
      return "agents[" + std::to_string(i) + "].busy: " + number_text(busy) +
             " is out of range (seconds, 0 to 1e12)";
    }
  }
  if (!(g.makespan >= 0 && g.makespan <= kMaxPlanWorkSeconds)) {
    return "makespan: " + number_text(g.makespan) + " is out of range (seconds, 0 to 1e12)";
  }
  if (!(g.parallelism >= 0 && std::isfinite(g.parallelism))) {
    return "parallelism: " + number_text(g.parallelism) + " is out of range (0 or more)";
  }
  for (std::size_t i = 0; i < g.ask_points.size(); ++i) {
    if (!(g.ask_points[i].threshold >= 0 && g.ask_points[i].threshold <= 1)) {
      return "ask_points[" + std::to_string(i) +
             "].threshold: " + number_text(g.ask_points[i].threshold) +
             " is out of range (a probability, 0 to 1)";
    }
  }
  const int n = static_cast<int>(g.nodes.size());
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    const PlanEdge& e = g.edges[i];
    std::string at = "edges[" + std::to_string(i) + "]";
    if (e.from < 0 || e.from >= n || e.to < 0 || e.to >= n) {
      return at + ": refers to a node that does not exist";
    }
    // Node ids are an execution order, so every edge points forward; this also rules out cycles.
    if (e.from >= e.to) return at + ": edges must go from an earlier to a later node (cycle?)";
  }
  for (std::size_t i = 0; i < g.ask_points.size(); ++i) {
    if (g.ask_points[i].parent >= static_cast<int>(g.tree.size())) {
      return "ask_points[" + std::to_string(i) +
             "].parent: refers to a tree entry that does not exist";
    }
    if (g.ask_points[i].action >= n) {
      return "ask_points[" + std::to_string(i) + "].action: refers to a node that does not exist";
    }
  }
  for (int v : g.critical_path) {
    if (v < 0 || v >= n) return "critical_path: refers to a node that does not exist";
  }
  return "";
}

std::optional<PlanGraph> from_json(const json& j, std::string& error) {
  try {
    PlanGraph g = read_graph(j);
    error = validate(g);
    if (!error.empty()) return std::nullopt;
    return g;
  } catch (const ReadError& e) {
    error = e.what();
  } catch (const json::exception& e) {
    error = e.what();
  }
  return std::nullopt;
}

namespace {

// Builds the document like json::parse and keeps the JSON path of the value being read, so that a
// number too large for a double ("duration": 1e400, which nlohmann refuses without a position)
// is reported with its field and its line and column.
class LocatingParser {
 public:
  LocatingParser(json& out, const std::string& text) : dom_(out, false), text_(text) {}

  bool null() { return value(), dom_.null(); }
  bool boolean(bool b) { return value(), dom_.boolean(b); }
  bool number_integer(json::number_integer_t v) { return value(), dom_.number_integer(v); }
  bool number_unsigned(json::number_unsigned_t v) { return value(), dom_.number_unsigned(v); }
  bool number_float(json::number_float_t v, const std::string& s) {
    return value(), dom_.number_float(v, s);
  }
  bool string(std::string& s) { return value(), dom_.string(s); }
  bool binary(json::binary_t& b) { return value(), dom_.binary(b); }
  bool start_object(std::size_t n) {
    value();
    path_.push_back({false, -1, {}});
    return dom_.start_object(n);
  }
  bool key(std::string& k) {
    path_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    path_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    value();
    path_.push_back({true, -1, {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    path_.pop_back();
    return dom_.end_array();
  }

  template <class Exception>
  bool parse_error(std::size_t offset, const std::string& token, const Exception& e) {
    if (e.id == 406) {
      // Number overflow: `offset` is just past the number.
      const std::size_t begin = std::min(text_.size(), offset - std::min(offset, token.size()));
      std::size_t line = 1, column = 1;
      for (std::size_t i = 0; i < begin; ++i) {
        if (text_[i] == '\n') {
          ++line, column = 1;
        } else if ((static_cast<unsigned char>(text_[i]) & 0xC0) != 0x80) {
          ++column;
        }
      }
      error = where(true) + ": number " + token +
              " is out of range (too large for a number) at line " + std::to_string(line) +
              ", column " + std::to_string(column);
    } else {
      // what() is "[json.exception.parse_error.101] parse error at line L, column C: ...".
      std::string what = e.what();
      auto bracket = what.find("] ");
      error = "not valid JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2));
    }
    return false;
  }

  std::string error;

 private:
  struct Level {
    bool array;
    long index;
    std::string key;
  };

  void value() {
    if (!path_.empty() && path_.back().array) ++path_.back().index;
  }

  // The path of the value being read; `pending`: its array index is not counted yet.
  std::string where(bool pending) const {
    std::string out;
    for (std::size_t i = 0; i < path_.size(); ++i) {
      const Level& l = path_[i];
      if (l.array) {
        out += "[" + std::to_string(l.index + (pending && i + 1 == path_.size() ? 1 : 0)) + "]";
      } else {
        out += (out.empty() ? "" : ".") + l.key;
      }
    }
    return out.empty() ? "plan graph" : out;
  }

  nlohmann::detail::json_sax_dom_parser<json> dom_;
  const std::string& text_;
  std::vector<Level> path_;
};

}  // namespace

std::optional<PlanGraph> read_plan_graph(const std::string& text, std::string& error) {
  if (std::size_t nul = json_nul_offset(text); nul != std::string::npos) {
    TextPosition at = text_position(text, nul);
    error = json_nul_message() + " at line " + std::to_string(at.line) + ", column " +
            std::to_string(at.column);
    return std::nullopt;
  }
  json j;
  LocatingParser parser(j, text);
  if (!json::sax_parse(text, &parser) || !parser.error.empty()) {
    error = parser.error.empty() ? "not valid JSON" : parser.error;
    return std::nullopt;
  }
  return from_json(j, error);
}

}  // namespace coplan::ir

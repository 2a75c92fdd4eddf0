// From a linear plan with its decomposition tree to the plan graph. The planned order is
// deordered: an edge is kept only where the plan needs it, i.e. causal and interference edges from
// the facts each action read and wrote and resource edges from each agent's order of work; the
// order in which method bodies are written is no wait (it remains the dispatch order, the node
// ids). Then transitive reduction and derived figures. Every topological order of the result
// reads the same value of every fact as the planned order and ends in the same state.
#include <algorithm>
#include <tuple>

#include "runtime/planner/search.hpp"

namespace coplan::planner {

namespace {

using Edges = std::vector<ir::PlanEdge>;

void add_edge(Edges& edges, int from, int to, ir::EdgeKind kind) {
  if (from != to) edges.push_back({from, to, static_cast<unsigned>(kind)});
}

// One read or write of a fact by an action, in plan order.
struct FactEvent {
  int pred;
  std::uint64_t key;
  int seq;  // position in plan order: actions in order, each one's reads before its writes
  int action;
  bool write;
};

// Read after write: causal. Write after read and write after write: interference, so that any
// order the graph allows sees the same facts as the planned order. The events of each fact are
// grouped by sorting, which keeps this to one allocation however many facts there are.
void data_edges(const SearchResult& r, Edges& edges) {
  std::vector<FactEvent> events;
  for (std::size_t i = 0; i < r.actions.size(); ++i) {
    const int a = static_cast<int>(i);
    for (const auto& f : r.actions[i].reads)
      events.push_back({f.pred, f.key, static_cast<int>(events.size()), a, false});
    for (const auto& f : r.actions[i].writes)
      events.push_back({f.pred, f.key, static_cast<int>(events.size()), a, true});
  }
  std::sort(events.begin(), events.end(), [](const FactEvent& x, const FactEvent& y) {
    return std::tie(x.pred, x.key, x.seq) < std::tie(y.pred, y.key, y.seq);
  });
  std::vector<int> readers;
  for (std::size_t at = 0; at < events.size();) {
    int writer = -1;
    readers.clear();
    std::size_t end = at;
    for (; end < events.size() && events[end].pred == events[at].pred &&
           events[end].key == events[at].key;
         ++end) {
      const FactEvent& e = events[end];
      if (!e.write) {
        if (writer >= 0) add_edge(edges, writer, e.action, ir::EdgeKind::causal);
        if (readers.empty() || readers.back() != e.action) readers.push_back(e.action);
        continue;
      }
      for (int reader : readers) add_edge(edges, reader, e.action, ir::EdgeKind::interference);
      if (writer >= 0) add_edge(edges, writer, e.action, ir::EdgeKind::interference);
      writer = e.action;
      readers.clear();
    }
    at = end;
  }
}

void resource_edges(const Domain& d, const SearchResult& r, Edges& edges) {
  std::vector<int> last(d.objects.size(), -1);
  for (std::size_t i = 0; i < r.actions.size(); ++i) {
    const Action& a = r.actions[i];
    for (int p : d.operators[static_cast<std::size_t>(a.op)].performers) {
      auto agent = static_cast<std::size_t>(r.pool[static_cast<std::size_t>(a.args_at + p)]);
      if (last[agent] >= 0)
        add_edge(edges, last[agent], static_cast<int>(i), ir::EdgeKind::resource);
      last[agent] = static_cast<int>(i);
    }
  }
}

std::string value_text(const Domain& d, int pred, int value) {
  if (!d.predicates[static_cast<std::size_t>(pred)].is_state)
    return value == kAbsent ? "false" : "true";
  return value == kAbsent ? "none" : d.objects[static_cast<std::size_t>(value)].name;
}

// The fact's text from its key (a mixed-radix number over the objects, last argument fastest).
std::string ground_key(const Domain& d, int pred, std::uint64_t key) {
  const Predicate& p = d.predicates[static_cast<std::size_t>(pred)];
  const std::uint64_t radix = std::max<std::uint64_t>(1, d.objects.size());
  std::uint64_t scale = 1;
  for (int i = 1; i < p.arity; ++i) scale *= radix;
  std::string s = p.name;
  s += '(';
  for (int i = 0; i < p.arity; ++i, scale = std::max<std::uint64_t>(1, scale / radix)) {
    if (i) s += ", ";
    s += d.objects[static_cast<std::size_t>((key / scale) % radix)].name;
  }
  s += ')';
  return s;
}

// Each fact once. Reads keep the first value read (every read sees the state before the action);
// writes keep the last one, the value the action leaves (`p; when c { not p; }` with c true sets
// p, as deletes go first).
std::vector<ir::FactValue> fact_values(const Domain& d, const std::vector<FactRef>& facts,
                                       bool last_wins) {
  std::vector<ir::FactValue> out;
  out.reserve(facts.size());
  for (std::size_t i = 0; i < facts.size(); ++i) {
    const FactRef& f = facts[i];
    auto same = [&](const FactRef& g) { return g.pred == f.pred && g.key == f.key; };
    bool other =
        last_wins
            ? std::any_of(facts.begin() + static_cast<std::ptrdiff_t>(i) + 1, facts.end(), same)
            : std::any_of(facts.begin(), facts.begin() + static_cast<std::ptrdiff_t>(i), same);
    if (other) continue;
    out.push_back({ground_key(d, f.pred, f.key), value_text(d, f.pred, f.value)});
  }
  return out;
}

// The plan graph's decomposition tree: one entry per task call that some action or ask point is
// below, numbered in order of first use (parents first), each built once.
class TreeEntries {
 public:
  TreeEntries(const Domain& d, const SearchResult& r, std::vector<ir::TaskEntry>& out)
      : d_(d), r_(r), out_(out), entry_(r.tree.size(), kNone) {}

  // The entry of the nearest task call above search tree node `v`; -1 when there is none.
  int above(int v) {
    int call = nearest_call(r_.tree[static_cast<std::size_t>(v)].parent);
    if (call < 0) return -1;
    // Walk up to the first call that already has an entry, then number the chain top-down.
    chain_.clear();
    for (int c = call; c >= 0 && entry_[static_cast<std::size_t>(c)] == kNone;
         c = nearest_call(r_.tree[static_cast<std::size_t>(c)].parent)) {
      chain_.push_back(c);
    }
    for (auto it = chain_.rbegin(); it != chain_.rend(); ++it) add(*it);
    return entry_[static_cast<std::size_t>(call)];
  }

  // The entry of task call `v` itself; -1 when nothing is below it.
  int entry_of(int v) const {
    const int e = entry_[static_cast<std::size_t>(v)];
    return e == kNone ? -1 : e;
  }

  // The text of task call `v`, e.g. "attach_legs(CF, LL, RL)".
  std::string text(int v) const {
    return call_text(d_, r_.tree[static_cast<std::size_t>(v)], r_.pool);
  }

 private:
  static constexpr int kNone = -2;

  int nearest_call(int v) const {
    while (v >= 0 && r_.tree[static_cast<std::size_t>(v)].kind != Step::Kind::Call)
      v = r_.tree[static_cast<std::size_t>(v)].parent;
    return v;
  }

  void add(int v) {
    const TreeNode& t = r_.tree[static_cast<std::size_t>(v)];
    int parent = nearest_call(t.parent);
    ir::TaskEntry e{text(v),
                    t.method >= 0 ? d_.methods[static_cast<std::size_t>(t.method)].name : "",
                    parent >= 0 ? entry_[static_cast<std::size_t>(parent)] : -1};
    entry_[static_cast<std::size_t>(v)] = static_cast<int>(out_.size());
    out_.push_back(std::move(e));
  }

  const Domain& d_;
  const SearchResult& r_;
  std::vector<ir::TaskEntry>& out_;
  std::vector<int> entry_;  // search tree node -> plan graph tree entry
  std::vector<int> chain_;
};

// A query's evidence by name, node -> value, from the value index of each evidence node.
std::map<std::string, std::string> given_of(const bn::Network& net, const Query& q,
                                            const std::vector<int>& evidence) {
  std::map<std::string, std::string> out;
  for (std::size_t e = 0; e < evidence.size() && e < q.evidence_nodes.size(); ++e) {
    const bn::Node& en = net.node(q.evidence_nodes[e]);
    const int v = evidence[e];
    if (v >= 0 && v < static_cast<int>(en.values.size()))
      out[en.name] = en.values[static_cast<std::size_t>(v)];
  }
  return out;
}

ir::PlanNode plan_node(const Domain& d, const SearchResult& r, std::size_t i, TreeEntries& tree) {
  const Action& a = r.actions[i];
  const Operator& op = d.operators[static_cast<std::size_t>(a.op)];
  ir::PlanNode n;
  n.id = static_cast<int>(i);
  n.op = op.name;
  auto arg = [&](std::size_t p) {
    return d.objects[static_cast<std::size_t>(r.pool[static_cast<std::size_t>(a.args_at) + p])]
        .name;
  };
  for (int p : op.performers) n.agents.push_back(arg(static_cast<std::size_t>(p)));
  for (std::size_t p = 0; p < op.param_names.size(); ++p)
    n.params.emplace_back(op.param_names[p], arg(p));
  n.duration = op.duration;
  n.attempts = op.attempts;
  n.pre = fact_values(d, a.reads, false);
  n.effects = fact_values(d, a.writes, true);
  n.parent = tree.above(a.tree);
  if (op.variant) {
    const bn::Network& net = d.networks[static_cast<std::size_t>(op.variant->network)];
    const bn::Node& node = net.node(op.variant->node);
    ir::Variant v{net.name(), node.name, node.values[static_cast<std::size_t>(a.variant)], {}, {}};
    std::vector<int> among = op.variant->among;
    if (among.empty())
      for (int k = 0; k < net.cardinality(op.variant->node); ++k) among.push_back(k);
    for (std::size_t k = 0; k < among.size(); ++k) {
      v.posterior[node.values[static_cast<std::size_t>(among[k])]] = a.posterior[k];
    }
    v.given = given_of(net, *op.variant, a.evidence);
    n.variant = std::move(v);
  }
  return n;
}

ir::AskPoint ask_point(const Domain& d, const SearchResult& r, const AskRecord& ask,
                       TreeEntries& tree) {
  const TreeNode& t = r.tree[static_cast<std::size_t>(ask.tree)];
  const Query& q = ask.action >= 0 ? *d.operators[static_cast<std::size_t>(t.callee)].variant
                                   : *d.tasks[static_cast<std::size_t>(t.callee)].choose;
  const bn::Network& net = d.networks[static_cast<std::size_t>(q.network)];
  const bn::Node& node = net.node(q.node);
  ir::AskPoint out;
  out.task = tree.text(ask.tree);
  out.network = net.name();
  out.node = node.name;
  out.chosen = node.values[static_cast<std::size_t>(ask.chosen)];
  out.threshold = q.threshold;
  if (ask.action >= 0) {
    // Over the allowed variants only.
    std::vector<int> among = q.among;
    if (among.empty())
      for (int k = 0; k < net.cardinality(q.node); ++k) among.push_back(k);
    for (std::size_t k = 0; k < among.size() && k < ask.probabilities.size(); ++k)
      out.candidates[node.values[static_cast<std::size_t>(among[k])]] = ask.probabilities[k];
  } else {
    for (std::size_t v = 0; v < ask.probabilities.size(); ++v)
      out.candidates[node.values[v]] = ask.probabilities[v];
  }
  out.given = given_of(net, q, ask.evidence);
  out.parent = tree.above(ask.tree);
  out.action = ask.action;
  return out;
}

void describe_state(const Domain& d, ir::PlanGraph& g) {
  for (std::size_t o = 0; o < d.objects.size(); ++o) {
    const Object& obj = d.objects[o];
    bool listed =
        obj.type >= 0 &&
        std::find(d.types[static_cast<std::size_t>(obj.type)].objects.begin(),
                  d.types[static_cast<std::size_t>(obj.type)].objects.end(),
                  static_cast<int>(o)) != d.types[static_cast<std::size_t>(obj.type)].objects.end();
    if (obj.is_agent && listed)
      g.agents.push_back({obj.name, d.types[static_cast<std::size_t>(obj.type)].name, 0});
  }
  for (const auto& f : d.init) {
    g.initial_state.push_back({ground(d, f.pred, f.args), value_text(d, f.pred, f.value)});
  }
}

}  // namespace

ir::PlanGraph build_graph(const Domain& d, const SearchResult& r) {
  ir::PlanGraph g;
  g.domain = d.domain_name;
  g.problem = d.problem_name;
  describe_state(d, g);
  TreeEntries tree(d, r, g.tree);
  g.nodes.reserve(r.actions.size());
  for (std::size_t i = 0; i < r.actions.size(); ++i) g.nodes.push_back(plan_node(d, r, i, tree));
  data_edges(r, g.edges);
  resource_edges(d, r, g.edges);
  ir::reduce_edges(g);
  for (const auto& ask : r.asks) g.ask_points.push_back(ask_point(d, r, ask, tree));
  for (const ChoiceRecord& c : r.choices) {
    const int e = tree.entry_of(c.tree);
    const TreeNode& t = r.tree[static_cast<std::size_t>(c.tree)];
    if (e < 0 || t.method < 0) continue;
    const int outcome = d.methods[static_cast<std::size_t>(t.method)].case_value;
    const Query& q = *d.tasks[static_cast<std::size_t>(t.callee)].choose;
    if (outcome < 0) continue;
    const bn::Network& net = d.networks[static_cast<std::size_t>(q.network)];
    ir::TaskEntry& entry = g.tree[static_cast<std::size_t>(e)];
    entry.choice_network = net.name();
    entry.choice_node = net.node(q.node).name;
    entry.choice_value = net.node(q.node).values[static_cast<std::size_t>(outcome)];
    entry.choice_given = given_of(net, q, c.evidence);
  }
  ir::compute_derived(g);
  return g;
}

}  // namespace coplan::planner

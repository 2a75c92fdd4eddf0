#include "runtime/planner/search.hpp"

#include <algorithm>
#include <cmath>

namespace coplan::planner {

std::string ground(const Domain& d, int pred, const std::vector<int>& args) {
  std::string s = d.predicates[static_cast<std::size_t>(pred)].name;
  s += '(';
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (i) s += ", ";
    s += d.objects[static_cast<std::size_t>(args[i])].name;
  }
  s += ')';
  return s;
}

std::string call_text(const Domain& d, const TreeNode& node, const std::vector<int>& pool) {
  std::string s = node.is_operator ? d.operators[static_cast<std::size_t>(node.callee)].name
                                   : d.tasks[static_cast<std::size_t>(node.callee)].name;
  s += '(';
  for (int i = 0; i < node.nargs; ++i) {
    if (i) s += ", ";
    s += d.objects[static_cast<std::size_t>(pool[static_cast<std::size_t>(node.args_at + i)])].name;
  }
  s += ')';
  return s;
}

namespace {

// A search that cannot go on (limit reached, BN query impossible, ambiguity under --ambiguity
// fail); the diagnostic is already reported.
struct Abort {};

struct Item {
  const Step* step;
  int tree;
};

struct Cell {
  Item item;
  int next;
};

struct Marks {
  std::size_t trail, cells, pool, tree, actions, asks;
};

// Why one method of a task did not work out.
struct Attempt {
  int method = -1;
  int failed = -1;    // first precondition conjunct that failed, -1 if some binding held
  std::string below;  // for methods that applied: the failure underneath
  SourceRange below_range;
};

struct Choice {
  int cell = -1;
  Marks marks{};
  std::vector<int> methods;
  std::size_t at = 0;
  bool started = false;
  std::vector<std::vector<int>> cands;
  std::vector<int> idx, env;
  int failed = -1;
  bool applied = false;
  std::vector<Attempt> attempts;
  std::string outcome;  // the BN outcome that selected the methods, for reports
  bool cycle = false;   // the task repeats an open ancestor with no action in between
  std::vector<int> evidence;  // of the task's `choose` query
};

struct Failure {
  std::size_t progress = 0;
  std::string task;
  SourceRange range;
  std::vector<Attempt> attempts;
  std::string outcome;
  int tree = -1;
  bool cycle = false;
};

class Search {
 public:
  Search(const Domain& d, const PlanOptions& o, const SearchHooks* hooks, DiagnosticSink& sink)
      : d_(d), options_(o), hooks_(hooks), sink_(sink) {}

  std::optional<SearchResult> run();
  bool find_plan();

 private:
  void record_choices();
  // ---- evaluation ----
  int value(const Term& t, const std::vector<int>& env,
            std::vector<FactRef>* reads = nullptr) const;
  bool holds(const Formula& f, std::vector<int>& env, std::vector<FactRef>* reads) const;
  bool quantified(const Formula& f, std::size_t i, std::vector<int>& env,
                  std::vector<FactRef>* reads) const;
  bool atom_key(int pred, const std::vector<Term>& args, const std::vector<int>& env,
                std::uint64_t& key, std::vector<FactRef>* reads = nullptr) const;
  int read(int pred, std::uint64_t key, std::vector<FactRef>* reads) const;
  void collect(const Effect& e, std::vector<int>& env, std::vector<FactRef>& out,
               std::vector<FactRef>& reads) const;
  void collect_forall(const Effect& e, std::size_t i, std::vector<int>& env,
                      std::vector<FactRef>& out, std::vector<FactRef>& reads) const;
  std::vector<double> posterior(const Query& q, const std::vector<int>& env, SourceRange site,
                                std::vector<int>* evidence = nullptr);

  // ---- agenda and tree ----
  int new_tree(int parent, const Step& s, const std::vector<int>& env);
  bool expand(const Step& body, int parent, const std::vector<int>& env, std::vector<Item>& out);
  void push_front(const std::vector<Item>& items, int rest);
  Marks marks() const;
  void restore(const Marks& m);

  // ---- steps ----
  bool apply_operator(const Item& item);
  bool performers_can(const Operator& op, const std::vector<int>& env, std::string& why) const;
  bool choose_variant(const Operator& op, const std::vector<int>& env, Action& a,
                      const Item& item, const std::string& label);
  int forced_outcome(const Query& q, const std::string& task) const;
  void open_task(int cell);
  bool repeats_open_ancestor(int tree) const;
  std::vector<int> candidate_methods(const Task& task, const TreeNode& node, Choice& c);
  bool advance(Choice& c);
  bool next_binding(Choice& c, const Method& m);
  bool level_holds(Choice& c, const Method& m, int level);
  void start_binding(Choice& c, const Method& m);
  bool backtrack();
  void note_failure(const Choice& c);
  void report_failure();
  std::vector<int> ordered(int type) const;
  std::vector<int> candidates(const Method& m, std::size_t level) const;
  int generator(const Method& m, std::size_t level) const;

  const Domain& d_;
  const PlanOptions& options_;
  const SearchHooks* hooks_;
  DiagnosticSink& sink_;
  State state_;
  SearchResult r_;
  std::vector<Cell> cells_;
  int agenda_ = -1;
  std::vector<Choice> choices_;
  std::vector<double> load_;
  std::vector<int> scratch_;
  std::vector<std::vector<char>> member_;  // [type][object]: the object has the type
  long long steps_ = 0;
  std::optional<Failure> best_;
  std::string last_op_failure_;
  SourceRange last_op_range_;
};

// ---- evaluation -------------------------------------------------------------------------------

// A state variable read inside a term (`clear(pos(b))`) is recorded like any other read, so that
// the plan graph orders the action after the writer of the value it used.
int Search::value(const Term& t, const std::vector<int>& env, std::vector<FactRef>* reads) const {
  if (t.kind == Term::Kind::Const) return t.index;
  if (t.kind == Term::Kind::Var) return env[static_cast<std::size_t>(t.index)];
  int args[8];
  if (t.args.size() > 8) return kAbsent;
  for (std::size_t i = 0; i < t.args.size(); ++i) {
    args[i] = value(t.args[i], env, reads);
    if (args[i] == kAbsent) return kAbsent;
  }
  return read(t.index, state_.key({args, t.args.size()}), reads);
}

bool Search::atom_key(int pred, const std::vector<Term>& args, const std::vector<int>& env,
                      std::uint64_t& key, std::vector<FactRef>* reads) const {
  int vals[8];
  if (args.size() > 8) return false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    vals[i] = value(args[i], env, reads);
    if (vals[i] == kAbsent) return false;
  }
  (void)pred;
  key = state_.key({vals, args.size()});
  return true;
}

int Search::read(int pred, std::uint64_t key, std::vector<FactRef>* reads) const {
  int v = state_.get(pred, key);
  if (reads) reads->push_back({pred, key, v});
  return v;
}

// Reads of state variables inside terms are recorded through the term's key.
bool Search::holds(const Formula& f, std::vector<int>& env, std::vector<FactRef>* reads) const {
  using K = Formula::Kind;
  switch (f.kind) {
    case K::True:
      return true;
    case K::False:
      return false;
    case K::Atom: {
      std::uint64_t key;
      if (!atom_key(f.pred, f.args, env, key, reads)) return false;
      return read(f.pred, key, reads) != kAbsent;
    }
    case K::Equal:
    case K::NotEqual: {
      auto side = [&](const Term& t) {
        if (t.kind != Term::Kind::Apply) return value(t, env);
        std::uint64_t key;
        if (!atom_key(t.index, t.args, env, key, reads)) return kAbsent;
        return read(t.index, key, reads);
      };
      int a = side(f.lhs), b = side(f.rhs);
      return (a == b) == (f.kind == K::Equal);
    }
    case K::Not:
      return !holds(f.children[0], env, reads);
    case K::And:
      for (const auto& c : f.children) {
        if (!holds(c, env, reads)) return false;
      }
      return true;
    case K::Or:
      for (const auto& c : f.children) {
        if (holds(c, env, reads)) return true;
      }
      return false;
    case K::Forall:
    case K::Exists:
      return quantified(f, 0, env, reads);
  }
  return false;
}

bool Search::quantified(const Formula& f, std::size_t i, std::vector<int>& env,
                        std::vector<FactRef>* reads) const {
  const bool all = f.kind == Formula::Kind::Forall;
  if (i == f.slots.size()) return holds(f.children[0], env, reads);
  int& slot = env[static_cast<std::size_t>(f.slots[i])];
  bool result = all;
  for (int o : d_.types[static_cast<std::size_t>(f.types[i])].objects) {
    slot = o;
    if (quantified(f, i + 1, env, reads) != all) {
      result = !all;
      break;
    }
  }
  slot = kAbsent;
  return result;
}

// The facts an effect sets; every fact it reads to decide that (a `when` condition, a state
// variable inside a term) goes to `reads`, since another order of the plan could set other facts.
void Search::collect(const Effect& e, std::vector<int>& env, std::vector<FactRef>& out,
                     std::vector<FactRef>& reads) const {
  using K = Effect::Kind;
  std::uint64_t key;
  switch (e.kind) {
    case K::Add:
    case K::Delete:
      if (atom_key(e.pred, e.args, env, key, &reads))
        out.push_back({e.pred, key, e.kind == K::Add ? 1 : kAbsent});
      return;
    case K::Assign:
      if (atom_key(e.pred, e.args, env, key, &reads))
        out.push_back({e.pred, key, value(e.value, env, &reads)});
      return;
    case K::When:
      if (!holds(e.condition, env, &reads)) return;
      for (const auto& b : e.body) collect(b, env, out, reads);
      return;
    case K::Forall:
      collect_forall(e, 0, env, out, reads);
      return;
  }
}

void Search::collect_forall(const Effect& e, std::size_t i, std::vector<int>& env,
                            std::vector<FactRef>& out, std::vector<FactRef>& reads) const {
  if (i == e.slots.size()) {
    for (const auto& b : e.body) collect(b, env, out, reads);
    return;
  }
  int& slot = env[static_cast<std::size_t>(e.slots[i])];
  for (int o : d_.types[static_cast<std::size_t>(e.types[i])].objects) {
    slot = o;
    collect_forall(e, i + 1, env, out, reads);
  }
  slot = kAbsent;
}

std::vector<double> Search::posterior(const Query& q, const std::vector<int>& env,
                                      SourceRange site, std::vector<int>* evidence) {
  const bn::Network& net = d_.networks[static_cast<std::size_t>(q.network)];
  int values[16];
  for (std::size_t i = 0; i < q.evidence_nodes.size() && i < 16; ++i) {
    if (q.fixed[i] >= 0) {
      values[i] = q.fixed[i];
      continue;
    }
    int o = value(q.evidence[i], env);
    values[i] = o == kAbsent ? -1 : q.maps[i][static_cast<std::size_t>(o)];
    if (values[i] < 0) {
      const auto& node = net.node(q.evidence_nodes[i]);
      sink_
          .report("E0605", site,
                  "cannot ask " + net.name() + "." + net.node(q.node).name + ": " +
                      (o == kAbsent ? std::string("the evidence for ") + node.name + " has no value"
                                    : "'" + d_.objects[static_cast<std::size_t>(o)].name +
                                          "' is not a value of " + node.name))
          .note("the query is here", q.range);
      throw Abort{};
    }
  }
  if (evidence) evidence->assign(values, values + std::min<std::size_t>(q.evidence_nodes.size(), 16));
  auto span =
      d_.queries[static_cast<std::size_t>(q.compiled)].posterior({values, q.evidence_nodes.size()});
  std::vector<double> out(span.begin(), span.end());
  if (std::all_of(out.begin(), out.end(), [](double p) { return p == 0; })) {
    sink_.report("E0605", site, "the evidence of this BN query is impossible (probability 0)")
        .note("the query is here", q.range);
    throw Abort{};
  }
  return out;
}

// ---- agenda and tree --------------------------------------------------------------------------

int Search::new_tree(int parent, const Step& s, const std::vector<int>& env) {
  TreeNode n;
  n.parent = parent;
  n.kind = s.kind;
  n.depth = parent < 0 ? 0 : r_.tree[static_cast<std::size_t>(parent)].depth + 1;
  if (s.kind == Step::Kind::Call) {
    n.is_operator = s.is_operator;
    n.callee = s.callee;
    n.args_at = static_cast<int>(r_.pool.size());
    n.nargs = static_cast<int>(s.args.size());
    for (const auto& a : s.args) r_.pool.push_back(value(a, env));
  }
  r_.tree.push_back(n);
  return static_cast<int>(r_.tree.size()) - 1;
}

// Creates the tree of a body and lists its calls in execution order. False when an argument
// has no value (a state variable without a value).
bool Search::expand(const Step& s, int parent, const std::vector<int>& env,
                    std::vector<Item>& out) {
  int node = new_tree(parent, s, env);
  if (s.kind == Step::Kind::Call) {
    const TreeNode& t = r_.tree.back();
    for (int i = 0; i < t.nargs; ++i) {
      if (r_.pool[static_cast<std::size_t>(t.args_at + i)] == kAbsent) return false;
    }
    out.push_back({&s, node});
    return true;
  }
  for (const auto& c : s.children) {
    if (!expand(c, node, env, out)) return false;
  }
  return true;
}

void Search::push_front(const std::vector<Item>& items, int rest) {
  int next = rest;
  for (auto it = items.rbegin(); it != items.rend(); ++it) {
    cells_.push_back({*it, next});
    next = static_cast<int>(cells_.size()) - 1;
  }
  agenda_ = next;
}

Marks Search::marks() const {
  return {state_.mark(),  cells_.size(),     r_.pool.size(),
          r_.tree.size(), r_.actions.size(), r_.asks.size()};
}

void Search::restore(const Marks& m) {
  state_.undo(m.trail);
  cells_.resize(m.cells);
  r_.pool.resize(m.pool);
  r_.tree.resize(m.tree);
  for (std::size_t a = m.actions; a < r_.actions.size(); ++a) {
    const Action& act = r_.actions[a];
    const Operator& op = d_.operators[static_cast<std::size_t>(act.op)];
    for (int p : op.performers) {
      load_[static_cast<std::size_t>(r_.pool[static_cast<std::size_t>(act.args_at + p)])] -=
          op.duration;
    }
  }
  r_.actions.resize(m.actions);
  r_.asks.resize(m.asks);
}

// ---- operators --------------------------------------------------------------------------------

bool Search::performers_can(const Operator& op, const std::vector<int>& env,
                            std::string& why) const {
  int self = static_cast<int>(&op - d_.operators.data());
  for (int p : op.performers) {
    const Object& a = d_.objects[static_cast<std::size_t>(env[static_cast<std::size_t>(p)])];
    if (!a.is_agent) {
      why = "'" + a.name + "' is not an agent";
      return false;
    }
    if (!a.can_all && std::find(a.can.begin(), a.can.end(), self) == a.can.end()) {
      why = "agent '" + a.name + "' cannot " + op.name;
      return false;
    }
  }
  return true;
}

// The most probable allowed variant that the hooks do not exclude; false when none is left.
// Below the variant's threshold (its probability normalised over the allowed values) the choice
// is ambiguous, as a `choose` is: an ask point, silence or E0604 as --ambiguity says.
bool Search::choose_variant(const Operator& op, const std::vector<int>& env, Action& a,
                            const Item& item, const std::string& label) {
  const Query& q = *op.variant;
  const SourceRange site = item.step->range;
  std::vector<int> evidence;
  std::vector<double> post = posterior(q, env, site, &evidence);
  std::vector<int> allowed = q.among;
  if (allowed.empty()) {
    for (std::size_t v = 0; v < post.size(); ++v) allowed.push_back(static_cast<int>(v));
  }
  const bn::Node& node = d_.networks[static_cast<std::size_t>(q.network)].node(q.node);
  int best = -1;
  for (int v : allowed) {
    a.posterior.push_back(post[static_cast<std::size_t>(v)]);
    if (hooks_ && hooks_->excluded(label, node.values[static_cast<std::size_t>(v)])) continue;
    if (best < 0 || post[static_cast<std::size_t>(v)] > post[static_cast<std::size_t>(best)]) {
      best = v;
    }
  }
  a.variant = best;
  if (best < 0) return false;
  double total = 0;
  for (double p : a.posterior) total += p;
  const double p_best = total > 0 ? post[static_cast<std::size_t>(best)] / total : 0;
  if (p_best < q.threshold && options_.ambiguity != Ambiguity::best) {
    const TreeNode& call = r_.tree[static_cast<std::size_t>(item.tree)];
    const bn::Network& net = d_.networks[static_cast<std::size_t>(q.network)];
    char p[32];
    std::snprintf(p, sizeof p, "%.3f", p_best);
    if (options_.ambiguity == Ambiguity::fail) {
      char t[32];
      std::snprintf(t, sizeof t, "%g", q.threshold);
      auto& diag = sink_.report("E0604", site,
                                "ambiguous variant for " + call_text(d_, call, r_.pool) + ": " +
                                    net.name() + "." + node.name + " = " +
                                    node.values[static_cast<std::size_t>(best)] + " (p = " + p +
                                    " among the allowed values) is below the threshold " + t);
      diag.note("the query is here", q.range);
      diag.note("use --ambiguity ask to record an ask point, or best to go on silently");
      throw Abort{};
    }
    std::vector<double> normalised;
    for (double v : a.posterior) normalised.push_back(total > 0 ? v / total : 0);
    r_.asks.push_back(
        {item.tree, best, std::move(normalised), static_cast<int>(r_.actions.size()), evidence});
  }
  a.evidence = std::move(evidence);
  return true;
}

bool Search::apply_operator(const Item& item) {
  const TreeNode& node = r_.tree[static_cast<std::size_t>(item.tree)];
  const Operator& op = d_.operators[static_cast<std::size_t>(node.callee)];
  std::vector<int>& env = scratch_;
  env.assign(static_cast<std::size_t>(op.slots), kAbsent);
  for (int i = 0; i < node.nargs; ++i)
    env[static_cast<std::size_t>(i)] = r_.pool[static_cast<std::size_t>(node.args_at + i)];
  std::string why;
  Action a;
  a.op = node.callee;
  a.args_at = node.args_at;
  a.tree = item.tree;
  if (!performers_can(op, env, why)) {
    last_op_failure_ = "operator " + call_text(d_, node, r_.pool) + ": " + why;
    last_op_range_ = item.step->range;
    return false;
  }
  for (const auto& c : op.pre) {
    if (!holds(c, env, &a.reads)) {
      last_op_failure_ = "operator " + call_text(d_, node, r_.pool) + ": precondition '" +
                         formula_text(d_, c) + "' does not hold";
      last_op_range_ = c.range;
      return false;
    }
  }
  if (hooks_ && !hooks_->exclude.empty()) {
    std::string label = call_text(d_, node, r_.pool);
    bool left = op.variant ? choose_variant(op, env, a, item, label)
                           : !hooks_->excluded(label, "");
    if (!left) {
      last_op_failure_ = "operator " + label + ": excluded after failing at run time";
      last_op_range_ = item.step->range;
      return false;
    }
  } else if (op.variant) {
    choose_variant(op, env, a, item, {});
  }
  for (const auto& e : op.effects) collect(e, env, a.writes, a.reads);
  std::stable_partition(a.writes.begin(), a.writes.end(),
                        [](const FactRef& w) { return w.value == kAbsent; });
  for (const auto& w : a.writes) state_.set(w.pred, w.key, w.value);
  for (int p : op.performers)
    load_[static_cast<std::size_t>(env[static_cast<std::size_t>(p)])] += op.duration;
  r_.actions.push_back(std::move(a));
  return true;
}

// ---- tasks and methods ------------------------------------------------------------------------

std::vector<int> Search::ordered(int type) const {
  std::vector<int> objs = d_.types[static_cast<std::size_t>(type)].objects;
  if (d_.types[static_cast<std::size_t>(type)].is_kind) {
    // Least-loaded agents first, so that work spreads over arms that can run in parallel.
    std::stable_sort(objs.begin(), objs.end(), [&](int a, int b) {
      return load_[static_cast<std::size_t>(a)] < load_[static_cast<std::size_t>(b)];
    });
  }
  return objs;
}

// A precondition conjunct `p(v)` checked at the level where v is bound (p a predicate of one
// argument, v of a type that is not an agent kind, whose candidates keep declaration order) must
// hold for every binding: v's candidates can be the objects p holds for. -1 when there is none.
int Search::generator(const Method& m, std::size_t level) const {
  const int type = m.var_types[level];
  if (d_.types[static_cast<std::size_t>(type)].is_kind) return -1;
  for (std::size_t i = 0; i < m.pre.size(); ++i) {
    const Formula& f = m.pre[i];
    if (m.level[i] != static_cast<int>(level) || f.kind != Formula::Kind::Atom) continue;
    if (d_.predicates[static_cast<std::size_t>(f.pred)].is_state || f.args.size() != 1) continue;
    const Term& arg = f.args[0];
    if (arg.kind == Term::Kind::Var && arg.index == m.var_slots[level]) return f.pred;
  }
  return -1;
}

// The candidates for a method variable, in the order the search tries them: from the indexed
// facts of a generator conjunct when there is one (the same objects that would pass it, in the
// same order), otherwise every object of the type.
std::vector<int> Search::candidates(const Method& m, std::size_t level) const {
  const int gen = generator(m, level);
  const int type = m.var_types[level];
  if (gen < 0) return ordered(type);
  const std::vector<char>& member = member_[static_cast<std::size_t>(type)];
  std::vector<int> out;
  for (int o : *state_.holders(gen)) {
    if (member[static_cast<std::size_t>(o)]) out.push_back(o);
  }
  return out;
}

std::vector<int> Search::candidate_methods(const Task& task, const TreeNode& node, Choice& c) {
  if (!task.choose) return task.methods;
  std::vector<int> env(r_.pool.begin() + node.args_at, r_.pool.begin() + node.args_at + node.nargs);
  const Query& q = *task.choose;
  const Step* call = cells_[static_cast<std::size_t>(c.cell)].item.step;
  std::vector<int> evidence;
  std::vector<double> post = posterior(q, env, call->range, &evidence);
  c.evidence = evidence;
  int best = static_cast<int>(std::max_element(post.begin(), post.end()) - post.begin());
  int forced = hooks_ ? forced_outcome(q, call_text(d_, node, r_.pool)) : -1;
  if (forced >= 0) best = forced;
  const bn::Network& net = d_.networks[static_cast<std::size_t>(q.network)];
  char p[32];
  std::snprintf(p, sizeof p, "%.3f", post[static_cast<std::size_t>(best)]);
  c.outcome = net.name() + "." + net.node(q.node).name + " = " +
              net.node(q.node).values[static_cast<std::size_t>(best)] + " (p = " + p + ")";
  if (forced < 0 && post[static_cast<std::size_t>(best)] < q.threshold) {
    if (options_.ambiguity == Ambiguity::fail) {
      auto& diag =
          sink_.report("E0604", call->range,
                       "ambiguous choice for " + call_text(d_, node, r_.pool) + ": " + c.outcome +
                           " is below the threshold " + std::to_string(q.threshold).substr(0, 4));
      diag.note("the query is here", q.range);
      diag.note("use --ambiguity ask to record an ask point, or best to go on silently");
      throw Abort{};
    }
    if (options_.ambiguity == Ambiguity::ask) {
      r_.asks.push_back(
          {cells_[static_cast<std::size_t>(c.cell)].item.tree, best, post, -1, std::move(evidence)});
    }
  }
  std::vector<int> out;
  for (int m : task.methods) {
    int cv = d_.methods[static_cast<std::size_t>(m)].case_value;
    if (cv == -1 || cv == best) out.push_back(m);
  }
  if (forced >= 0) return out;  // the person's answer is not second-guessed
  // The network ranks the outcomes; it does not make the others impossible. When every method
  // for the most probable one fails (the person would rather act, but the part is out of their
  // reach), the methods of the next outcomes are tried, most probable first.
  std::vector<int> rest;
  for (std::size_t v = 0; v < post.size(); ++v) {
    if (static_cast<int>(v) != best && post[v] > 0) rest.push_back(static_cast<int>(v));
  }
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) {
    return post[static_cast<std::size_t>(a)] > post[static_cast<std::size_t>(b)];
  });
  for (int v : rest) {
    bool any = false;
    for (int m : task.methods) {
      if (d_.methods[static_cast<std::size_t>(m)].case_value != v) continue;
      out.push_back(m);
      any = true;
    }
    if (!any) continue;
    std::snprintf(p, sizeof p, "%.3f", post[static_cast<std::size_t>(v)]);
    c.outcome +=
        ", then " + net.node(q.node).values[static_cast<std::size_t>(v)] + " (p = " + p + ")";
  }
  return out;
}

int Search::forced_outcome(const Query& q, const std::string& task) const {
  auto it = hooks_->outcomes.find(task);
  if (it == hooks_->outcomes.end()) return -1;
  const auto& values = d_.networks[static_cast<std::size_t>(q.network)].node(q.node).values;
  auto v = std::find(values.begin(), values.end(), it->second);
  return v == values.end() ? -1 : static_cast<int>(v - values.begin());
}

void Search::open_task(int cell) {
  const Item& item = cells_[static_cast<std::size_t>(cell)].item;
  const TreeNode& node = r_.tree[static_cast<std::size_t>(item.tree)];
  if (node.depth > options_.max_depth) {
    auto& diag = sink_.report("E0603", item.step->range,
                              "decomposition deeper than " + std::to_string(options_.max_depth) +
                                  " levels at task " + call_text(d_, node, r_.pool));
    diag.note(
        "a method keeps calling its own task with an action at every level; if the plan is "
        "really this deep, raise --max-depth");
    throw Abort{};
  }
  r_.tree[static_cast<std::size_t>(item.tree)].opened_at = r_.actions.size();
  Choice c;
  c.cell = cell;
  choices_.push_back(std::move(c));
  Choice& top = choices_.back();
  top.marks = marks();
  if (repeats_open_ancestor(item.tree)) {
    // Whatever this copy could plan, the ancestor can plan from the same state without it.
    top.cycle = true;
    last_op_failure_ = "task " + call_text(d_, node, r_.pool) +
                       " calls itself again before any action (a decomposition cycle without "
                       "progress)";
    last_op_range_ = item.step->range;
    return;
  }
  top.methods = candidate_methods(d_.tasks[static_cast<std::size_t>(node.callee)], node, top);
  top.marks.asks = r_.asks.size();
}

// Loop detection: an open ancestor with the same task and arguments, opened when as many actions
// had been planned as now, saw exactly this state (the state changes only through actions).
// Ancestors are opened in order, so only those opened at the current action count are compared.
bool Search::repeats_open_ancestor(int tree) const {
  const TreeNode& node = r_.tree[static_cast<std::size_t>(tree)];
  const auto args = r_.pool.begin() + node.args_at;
  for (int v = node.parent; v >= 0; v = r_.tree[static_cast<std::size_t>(v)].parent) {
    const TreeNode& a = r_.tree[static_cast<std::size_t>(v)];
    if (a.kind != Step::Kind::Call) continue;
    if (a.opened_at != node.opened_at) return false;
    if (a.is_operator || a.callee != node.callee || a.nargs != node.nargs) continue;
    if (std::equal(args, args + node.nargs, r_.pool.begin() + a.args_at)) return true;
  }
  return false;
}

void Search::start_binding(Choice& c, const Method& m) {
  const Item& item = cells_[static_cast<std::size_t>(c.cell)].item;
  const TreeNode& node = r_.tree[static_cast<std::size_t>(item.tree)];
  c.env.assign(static_cast<std::size_t>(m.slots), kAbsent);
  for (int i = 0; i < node.nargs; ++i) {
    c.env[static_cast<std::size_t>(i)] = r_.pool[static_cast<std::size_t>(node.args_at + i)];
  }
  c.cands.clear();
  for (std::size_t l = 0; l < m.var_types.size(); ++l) c.cands.push_back(candidates(m, l));
  c.idx.assign(m.var_slots.size(), -1);
  c.failed = -1;
  c.applied = false;
}

bool Search::level_holds(Choice& c, const Method& m, int level) {
  for (std::size_t i = 0; i < m.pre.size(); ++i) {
    if (m.level[i] != level) continue;
    if (!holds(m.pre[i], c.env, nullptr)) {
      if (c.failed == -1 || static_cast<int>(i) < c.failed) c.failed = static_cast<int>(i);
      return false;
    }
  }
  return true;
}

// The next binding of the method's variables, in candidate order, checking each precondition
// conjunct as soon as the variables it needs are bound.
bool Search::next_binding(Choice& c, const Method& m) {
  const int k = static_cast<int>(m.var_slots.size());
  int level;
  if (!c.started) {
    c.started = true;
    start_binding(c, m);
    if (!level_holds(c, m, -1)) return false;
    if (k == 0) return true;
    level = 0;
  } else {
    if (k == 0) return false;
    level = k - 1;
  }
  while (level >= 0) {
    auto l = static_cast<std::size_t>(level);
    int& i = c.idx[l];
    int& slot = c.env[static_cast<std::size_t>(m.var_slots[l])];
    if (++i >= static_cast<int>(c.cands[l].size())) {
      i = -1;
      slot = kAbsent;
      --level;
      continue;
    }
    slot = c.cands[l][static_cast<std::size_t>(i)];
    if (!level_holds(c, m, level)) continue;
    if (level == k - 1) return true;
    ++level;
  }
  return false;
}

bool Search::advance(Choice& c) {
  const Cell cell = cells_[static_cast<std::size_t>(c.cell)];
  while (c.at < c.methods.size()) {
    const Method& m = d_.methods[static_cast<std::size_t>(c.methods[c.at])];
    while (next_binding(c, m)) {
      if (++steps_ > options_.max_steps) {
        sink_
            .report("E0603", cell.item.step->range,
                    "search stopped after " + std::to_string(options_.max_steps) + " steps")
            .note("the problem may have no plan; raise --max-steps to search longer");
        throw Abort{};
      }
      c.applied = true;
      r_.tree[static_cast<std::size_t>(cell.item.tree)].method = c.methods[c.at];
      std::vector<Item> items;
      if (expand(m.body, cell.item.tree, c.env, items)) {
        push_front(items, cell.next);
        return true;
      }
      restore(c.marks);
    }
    Attempt a{c.methods[c.at], c.applied ? -1 : c.failed, {}, {}};
    if (c.applied) a.below = last_op_failure_, a.below_range = last_op_range_;
    c.attempts.push_back(std::move(a));
    ++c.at;
    c.started = false;
  }
  return false;
}

void Search::note_failure(const Choice& c) {
  const Item& item = cells_[static_cast<std::size_t>(c.cell)].item;
  if (best_ && best_->progress >= c.marks.actions) return;
  Failure f;
  f.progress = c.marks.actions;
  f.task = call_text(d_, r_.tree[static_cast<std::size_t>(item.tree)], r_.pool);
  f.range = item.step->range;
  f.attempts = c.attempts;
  f.outcome = c.outcome;
  f.cycle = c.cycle;
  best_ = std::move(f);
}

bool Search::backtrack() {
  while (!choices_.empty()) {
    Choice& c = choices_.back();
    restore(c.marks);
    if (advance(c)) return true;
    note_failure(c);
    choices_.pop_back();
  }
  return false;
}

void Search::report_failure() {
  if (!best_) {
    sink_.report("E0602", last_op_range_, "no plan: " + last_op_failure_);
    return;
  }
  auto& diag = sink_.report("E0601", best_->range, "no way to do task " + best_->task);
  if (!best_->outcome.empty()) {
    diag.note("the methods tried are those for " + best_->outcome);
  }
  if (best_->cycle) {
    diag.note(
        "the task is already being decomposed and no action has been planned since: a "
        "decomposition cycle without progress");
  } else if (best_->attempts.empty()) {
    diag.note("no method of the task handles this case");
  }
  for (const auto& a : best_->attempts) {
    const Method& m = d_.methods[static_cast<std::size_t>(a.method)];
    if (a.failed >= 0) {
      const Formula& f = m.pre[static_cast<std::size_t>(a.failed)];
      diag.note("method '" + m.name + "': precondition '" + formula_text(d_, f) + "' does not hold",
                f.range);
    } else if (!a.below.empty()) {
      diag.note("method '" + m.name + "' applies, but its subtasks fail: " + a.below,
                a.below_range);
    } else {
      diag.note("method '" + m.name + "' applies, but its subtasks fail", m.range);
    }
  }
}

// Runs the agenda until it is empty (a plan: true) or no choice is left (false).
bool Search::find_plan() {
  while (agenda_ != -1) {
    const int cell = agenda_;
    const Item item = cells_[static_cast<std::size_t>(cell)].item;
    if (item.step->is_operator) {
      if (apply_operator(item)) {
        agenda_ = cells_[static_cast<std::size_t>(cell)].next;
        continue;
      }
      if (!backtrack()) return false;
      continue;
    }
    open_task(cell);
    if (advance(choices_.back())) continue;
    note_failure(choices_.back());
    choices_.pop_back();
    if (!backtrack()) return false;
  }
  return true;
}

// A complete plan's open choice points are its task calls: their `choose` evidence goes into
// the result, for the plan graph's tree (what the executor confirms at the end of a run).
void Search::record_choices() {
  r_.choices.clear();
  for (const Choice& c : choices_) {
    if (c.evidence.empty()) continue;
    r_.choices.push_back({cells_[static_cast<std::size_t>(c.cell)].item.tree, c.evidence});
  }
}

std::optional<SearchResult> Search::run() {
  std::vector<int> arities;
  for (const auto& p : d_.predicates) arities.push_back(p.arity);
  state_.init(arities, d_.objects.size());
  member_.assign(d_.types.size(), std::vector<char>(d_.objects.size(), 0));
  for (std::size_t t = 0; t < d_.types.size(); ++t) {
    for (int o : d_.types[t].objects) member_[t][static_cast<std::size_t>(o)] = 1;
  }
  load_.assign(d_.objects.size(), 0);
  for (const auto& f : d_.init) state_.set(f.pred, state_.key(f.args), f.value);
  std::vector<Item> items;
  expand(d_.root, -1, {}, items);
  push_front(items, -1);
  std::optional<SearchResult> best;
  double best_makespan = 0;
  try {
    for (int found = 1;; ++found) {
      if (!find_plan()) break;
      record_choices();
      if (options_.plans <= 1) return std::move(r_);
      // Compare complete plans: keep the first of the shortest makespans.
      const double makespan = build_graph(d_, r_).makespan;
      if (!best || makespan < best_makespan - 1e-9) best = r_, best_makespan = makespan;
      if (found >= options_.plans || !backtrack()) break;
    }
  } catch (const Abort&) {
    return std::nullopt;
  }
  if (best) return best;
  report_failure();
  return std::nullopt;
}

}  // namespace

bool SearchHooks::excluded(const std::string& op, const std::string& variant) const {
  return std::any_of(exclude.begin(), exclude.end(), [&](const Exclusion& e) {
    return e.op == op && (e.variant.empty() || e.variant == variant);
  });
}

std::optional<SearchResult> search(const Domain& d, const PlanOptions& options,
                                   DiagnosticSink& sink) {
  Search s(d, options, nullptr, sink);
  return s.run();
}

std::optional<SearchResult> search(const Domain& d, const PlanOptions& options,
                                   const SearchHooks& hooks, DiagnosticSink& sink) {
  Search s(d, options, &hooks, sink);
  return s.run();
}

}  // namespace coplan::planner

#include "runtime/planner/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <tuple>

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
  bool inside = true;  // the failure was under the method, not in a task that follows it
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
  std::string outcome;        // the BN outcome that selected the methods, for reports
  bool cycle = false;         // the task repeats an open ancestor with no action in between
  std::vector<int> evidence;  // of the task's `choose` query
  int parent_open = -1;       // the innermost task (choice index) open when this one opened
  // Per method of `methods`: how many outcomes the `choose` query finds more probable than the
  // method's case (0 for the most probable and for methods without a case); empty: all 0.
  std::vector<int> ranks;
};

// One task call on the way from the root to a failure.
struct Link {
  std::string call;
  std::string method;  // the method being tried, "" when none applied
  SourceRange range;
};

// The deepest point where the search failed so far: the most actions planned, then the
// deepest tree level; with the tasks open above it, root first.
struct FailPoint {
  std::size_t actions = 0;
  int depth = -1;
  std::string what;
  SourceRange range;
  std::vector<Link> chain;  // outer and inner ends only, when the chain is long
  std::size_t levels = 0;   // tasks open above the failure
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

// How a method's variables are bound: the binding levels in the order of how constrained the
// variables are, and for each precondition conjunct the level after which it can be checked.
struct BindOrder {
  std::vector<int> var;    // per level: the variable (index into var_slots) bound there
  std::vector<int> level;  // per conjunct: the last level it needs, -1 for none
  std::vector<int> gen;    // per level: a one-argument predicate the value must satisfy, or -1
};

class Search {
 public:
  Search(const Domain& d, const PlanOptions& o, const SearchHooks* hooks, DiagnosticSink& sink)
      : d_(d), options_(o), hooks_(hooks), sink_(sink) {}

  std::optional<SearchResult> run();
  std::optional<SearchResult> search_all();

  // Rounds of a state cycle the search may follow (-1: any number), and the budget spent by
  // the searches before this one (steps, and the clock's start when it is read).
  void resume(int cycle_rounds, long long steps, std::optional<double> start) {
    cycle_rounds_ = cycle_rounds, steps_ = steps, start_given_ = start;
  }
  long long steps() const { return steps_; }
  double start() const { return start_; }
  bool cut() const { return cut_; }          // a state cycle was cut: a larger bound may find more
  bool aborted() const { return aborted_; }  // stopped with an error already reported
  bool find_plan();

 private:
  void record_choices();
  int plan_fallbacks() const;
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
  bool choose_variant(const Operator& op, const std::vector<int>& env, Action& a, const Item& item,
                      const std::string& label);
  int forced_outcome(const Query& q, const std::string& task) const;
  void open_task(int cell);
  bool same_call(const TreeNode& a, const TreeNode& node) const;
  bool repeats_open_ancestor(int tree) const;
  int cycle_rounds(int tree) const;
  void cut_cycle(Choice& top, const Item& item, const char* why);
  std::vector<int> candidate_methods(const Task& task, const TreeNode& node, Choice& c);
  bool advance(Choice& c);
  bool next_binding(Choice& c, const Method& m);
  bool level_holds(Choice& c, const Method& m, int level);
  void start_binding(Choice& c, const Method& m);
  bool backtrack();
  void pop_choice();
  void note_failure(const Choice& c);
  void report_failure();
  void failed_at(int depth, const std::string& what, SourceRange range, const Choice* also);
  void explain_deepest(Diagnostic& diag) const;
  void fail_op(const TreeNode& node, std::string what, SourceRange range);
  std::vector<int> ordered(int type) const;
  std::vector<int> candidates(const Method& m, std::size_t level) const;
  void plan_bindings();
  void spend(const Step* site);
  void poll(bool done = false);
  double now() const;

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
  long long poll_steps_ = 1024;
  double start_ = 0;  // on the search's clock
  std::optional<double> start_given_;
  int cycle_rounds_ = -1;
  bool cut_ = false, aborted_ = false;
  int max_depth_ = 0;
  int depth_ = 0;                // of the task opened last, for progress reports
  std::vector<BindOrder> bind_;  // per method
  std::optional<Failure> best_;
  std::string last_op_failure_;
  SourceRange last_op_range_;
  int last_open_ = -1;  // innermost task open at the last failure (choice index)
  int open_top_ = -1;   // innermost task whose decomposition is under way (choice index)
  std::optional<FailPoint> deepest_;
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

std::vector<double> Search::posterior(const Query& q, const std::vector<int>& env, SourceRange site,
                                      std::vector<int>* evidence) {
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
  if (evidence)
    evidence->assign(values, values + std::min<std::size_t>(q.evidence_nodes.size(), 16));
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
      auto& diag =
          sink_.report("E0604", site,
                       "ambiguous variant for " + call_text(d_, call, r_.pool) + ": " + net.name() +
                           "." + node.name + " = " + node.values[static_cast<std::size_t>(best)] +
                           " (p = " + p + " among the allowed values) is below the threshold " + t);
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
  spend(item.step);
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
    fail_op(node, "operator " + call_text(d_, node, r_.pool) + ": " + why, item.step->range);
    return false;
  }
  for (const auto& c : op.pre) {
    if (!holds(c, env, &a.reads)) {
      fail_op(node,
              "operator " + call_text(d_, node, r_.pool) + ": precondition '" +
                  formula_text(d_, c) + "' does not hold",
              c.range);
      return false;
    }
  }
  if (hooks_ && !hooks_->exclude.empty()) {
    std::string label = call_text(d_, node, r_.pool);
    bool left = op.variant ? choose_variant(op, env, a, item, label) : !hooks_->excluded(label, "");
    if (!left) {
      fail_op(node, "operator " + label + ": excluded after failing at run time", item.step->range);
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

namespace {

void vars_of_term(const Term& t, const std::vector<int>& var_of_slot, std::vector<char>& out) {
  if (t.kind == Term::Kind::Var && t.index >= 0 && t.index < static_cast<int>(var_of_slot.size()) &&
      var_of_slot[static_cast<std::size_t>(t.index)] >= 0) {
    out[static_cast<std::size_t>(var_of_slot[static_cast<std::size_t>(t.index)])] = 1;
  }
  for (const auto& a : t.args) vars_of_term(a, var_of_slot, out);
}

void vars_of_formula(const Formula& f, const std::vector<int>& var_of_slot,
                     std::vector<char>& out) {
  for (const auto& a : f.args) vars_of_term(a, var_of_slot, out);
  vars_of_term(f.lhs, var_of_slot, out);
  vars_of_term(f.rhs, var_of_slot, out);
  for (const auto& c : f.children) vars_of_formula(c, var_of_slot, out);
}

}  // namespace

// The binding order of every method. A variable that a one-argument fact must hold for (a
// generator, `clear(b)`) takes its candidates from the facts: it is bound first when few
// objects hold it in the initial state. Then come variables whose binding lets a conjunct be
// checked at once, fewer candidates first; variables that no precondition mentions come last,
// since only the subtasks decide them. Ties keep the declaration order, so the order (and the
// plan) is that of the declaration when it is already the most constrained one.
void Search::plan_bindings() {
  std::vector<std::size_t> holders(d_.predicates.size(), 0);
  std::vector<std::vector<char>> seen(d_.predicates.size());
  for (const auto& f : d_.init) {
    const auto p = static_cast<std::size_t>(f.pred);
    if (f.args.size() != 1 || d_.predicates[p].is_state) continue;
    if (seen[p].empty()) seen[p].assign(d_.objects.size(), 0);
    const auto o = static_cast<std::size_t>(f.args[0]);
    if (!seen[p][o]) seen[p][o] = 1, ++holders[p];
  }
  bind_.assign(d_.methods.size(), {});
  for (std::size_t mi = 0; mi < d_.methods.size(); ++mi) {
    const Method& m = d_.methods[mi];
    const std::size_t k = m.var_slots.size();
    std::vector<int> var_of_slot(static_cast<std::size_t>(std::max(m.slots, 1)), -1);
    for (std::size_t v = 0; v < k; ++v)
      var_of_slot[static_cast<std::size_t>(m.var_slots[v])] = static_cast<int>(v);
    std::vector<std::vector<char>> uses(m.pre.size(), std::vector<char>(k, 0));
    std::vector<char> mentioned(k, 0);
    std::vector<int> gen(k, -1);
    std::vector<double> size(k, 0);
    for (std::size_t i = 0; i < m.pre.size(); ++i) {
      vars_of_formula(m.pre[i], var_of_slot, uses[i]);
      for (std::size_t v = 0; v < k; ++v) mentioned[v] |= uses[i][v];
    }
    for (std::size_t v = 0; v < k; ++v) {
      const Type& type = d_.types[static_cast<std::size_t>(m.var_types[v])];
      size[v] = static_cast<double>(type.objects.size());
      if (type.is_kind) continue;  // agents keep their least-loaded order
      for (std::size_t i = 0; i < m.pre.size(); ++i) {
        const Formula& f = m.pre[i];
        if (f.kind != Formula::Kind::Atom || f.args.size() != 1) continue;
        if (d_.predicates[static_cast<std::size_t>(f.pred)].is_state) continue;
        const Term& arg = f.args[0];
        if (arg.kind != Term::Kind::Var || arg.index != m.var_slots[v]) continue;
        gen[v] = f.pred;
        size[v] = std::min(size[v], static_cast<double>(holders[static_cast<std::size_t>(f.pred)]));
        break;
      }
    }
    BindOrder& order = bind_[mi];
    std::vector<char> bound(k, 0);
    for (std::size_t l = 0; l < k; ++l) {
      int pick = -1;
      std::tuple<int, int, double> best_key{};
      for (std::size_t v = 0; v < k; ++v) {
        if (bound[v]) continue;
        // Does binding v now complete a conjunct that mentions it?
        bool closes = false;
        for (std::size_t i = 0; i < m.pre.size() && !closes; ++i) {
          if (!uses[i][v]) continue;
          closes = true;
          for (std::size_t w = 0; w < k; ++w) {
            if (w != v && uses[i][w] && !bound[w]) closes = false;
          }
        }
        std::tuple<int, int, double> key{mentioned[v] ? 0 : 1, closes ? 0 : 1, size[v]};
        if (pick < 0 || key < best_key) pick = static_cast<int>(v), best_key = key;
      }
      bound[static_cast<std::size_t>(pick)] = 1;
      order.var.push_back(pick);
      order.gen.push_back(gen[static_cast<std::size_t>(pick)]);
    }
    std::vector<int> level_of(k, 0);
    for (std::size_t l = 0; l < k; ++l)
      level_of[static_cast<std::size_t>(order.var[l])] = static_cast<int>(l);
    for (std::size_t i = 0; i < m.pre.size(); ++i) {
      int level = -1;
      for (std::size_t v = 0; v < k; ++v) {
        if (uses[i][v]) level = std::max(level, level_of[v]);
      }
      order.level.push_back(level);
    }
  }
}

// The candidates for the variable bound at `level`, in the order the search tries them: from
// the indexed facts of its generator conjunct when there is one (the same objects that would
// pass it, in the same order), otherwise every object of the type.
std::vector<int> Search::candidates(const Method& m, std::size_t level) const {
  const BindOrder& order = bind_[static_cast<std::size_t>(&m - d_.methods.data())];
  const int gen = order.gen[level];
  const int type = m.var_types[static_cast<std::size_t>(order.var[level])];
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
      r_.asks.push_back({cells_[static_cast<std::size_t>(c.cell)].item.tree, best, post, -1,
                         std::move(evidence)});
    }
  }
  auto rank_of = [&](int v) {
    if (v < 0 || forced >= 0) return 0;
    return static_cast<int>(std::count_if(
        post.begin(), post.end(), [&](double p) { return p > post[static_cast<std::size_t>(v)]; }));
  };
  std::vector<int> out;
  for (int m : task.methods) {
    int cv = d_.methods[static_cast<std::size_t>(m)].case_value;
    if (cv == -1 || cv == best) out.push_back(m), c.ranks.push_back(rank_of(cv));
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
      c.ranks.push_back(rank_of(v));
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
  if (node.depth > max_depth_) {
    auto& diag = sink_.report("E0603", item.step->range,
                              "decomposition deeper than " + std::to_string(max_depth_) +
                                  " levels at task " + call_text(d_, node, r_.pool));
    if (options_.max_depth <= 0)
      diag.note(
          "the default limit follows the problem's size: 16 levels per object and "
          "initial fact, at least 10000");
    diag.note(
        "a method keeps calling its own task with an action at every level; if the plan is "
        "really this deep, raise --max-depth");
    explain_deepest(diag);
    throw Abort{};
  }
  r_.tree[static_cast<std::size_t>(item.tree)].opened_at = r_.actions.size();
  r_.tree[static_cast<std::size_t>(item.tree)].state_at = state_.hash();
  depth_ = node.depth;
  Choice c;
  c.cell = cell;
  c.parent_open = open_top_;
  choices_.push_back(std::move(c));
  Choice& top = choices_.back();
  top.marks = marks();
  if (repeats_open_ancestor(item.tree)) {
    // Whatever this copy could plan, the ancestor can plan from the same state without it.
    cut_cycle(top, item,
              " calls itself again before any action (a decomposition cycle without progress)");
    return;
  }
  if (cycle_rounds_ >= 0 && cycle_rounds(item.tree) > cycle_rounds_) {
    // Actions were planned since an open ancestor made the same call, and they led back to the
    // state it started from: one more round of the same cycle. Cut here; if the search then
    // fails, it is run again with more rounds allowed (see search()).
    cut_ = true;
    cut_cycle(top, item,
              " calls itself again in the state it started from (a cycle of actions that undo "
              "each other)");
    return;
  }
  top.methods = candidate_methods(d_.tasks[static_cast<std::size_t>(node.callee)], node, top);
  top.marks.asks = r_.asks.size();
  if (top.methods.empty()) {
    failed_at(node.depth + 1,
              "no method of task " + call_text(d_, node, r_.pool) + " handles this case" +
                  (top.outcome.empty() ? "" : " (" + top.outcome + ")"),
              item.step->range, &top);
  }
}

void Search::fail_op(const TreeNode& node, std::string what, SourceRange range) {
  last_op_failure_ = std::move(what);
  last_op_range_ = range;
  last_open_ = open_top_;
  failed_at(node.depth, last_op_failure_, range, nullptr);
}

// Keeps the failure if it is the deepest so far, with the chain of tasks open above it (and
// `also`, a task whose methods all failed to bind, which is not open).
void Search::failed_at(int depth, const std::string& what, SourceRange range, const Choice* also) {
  const std::size_t actions = r_.actions.size();
  if (deepest_ &&
      (deepest_->actions > actions || (deepest_->actions == actions && deepest_->depth >= depth)))
    return;
  FailPoint f;
  f.actions = actions;
  f.depth = depth;
  f.what = what;
  f.range = range;
  auto link = [&](const Choice& c, bool applied) {
    const Item& item = cells_[static_cast<std::size_t>(c.cell)].item;
    const TreeNode& node = r_.tree[static_cast<std::size_t>(item.tree)];
    Link l{call_text(d_, node, r_.pool), "", item.step->range};
    if (applied && node.method >= 0)
      l.method = d_.methods[static_cast<std::size_t>(node.method)].name;
    return l;
  };
  // Innermost first; long chains keep their outer and inner ends.
  constexpr std::size_t kInner = 6, kOuter = 3;
  std::vector<Link> inner, outer;
  std::vector<int> open;
  for (int j = open_top_; j >= 0; j = choices_[static_cast<std::size_t>(j)].parent_open)
    open.push_back(j);
  f.levels = open.size() + (also ? 1 : 0);
  if (also) inner.push_back(link(*also, false));
  for (std::size_t i = 0; i < open.size(); ++i) {
    const bool near = inner.size() < kInner, far = open.size() - i <= kOuter;
    if (!near && !far) continue;
    Link l = link(choices_[static_cast<std::size_t>(open[i])], true);
    (near ? inner : outer).push_back(std::move(l));
  }
  f.chain.assign(outer.rbegin(), outer.rend());
  f.chain.insert(f.chain.end(), inner.rbegin(), inner.rend());
  deepest_ = std::move(f);
}

// The deepest failure as notes: the tasks from the root down, then what failed.
void Search::explain_deepest(Diagnostic& diag) const {
  if (!deepest_) return;
  const FailPoint& f = *deepest_;
  const std::size_t shown = f.chain.size();
  for (std::size_t i = 0; i < shown; ++i) {
    const Link& l = f.chain[i];
    diag.note(
        "while planning " + l.call + (l.method.empty() ? "" : " with method '" + l.method + "'"),
        l.range);
    if (shown < f.levels && i + 1 < shown && i == 2 && f.levels > shown)
      diag.note("... " + std::to_string(f.levels - shown) + " more levels of tasks ...");
  }
  diag.note("the deepest failure, after " + std::to_string(f.actions) +
                (f.actions == 1 ? " action: " : " actions: ") + f.what,
            f.range);
}

// Loop detection: an open ancestor with the same task and arguments, opened when as many actions
// had been planned as now, saw exactly this state (the state changes only through actions).
// Ancestors are opened in order, so only those opened at the current action count are compared.
// Tree node `a` is a task call of the same task with the same arguments as `node`.
bool Search::same_call(const TreeNode& a, const TreeNode& node) const {
  return a.kind == Step::Kind::Call && !a.is_operator && a.callee == node.callee &&
         a.nargs == node.nargs &&
         std::equal(r_.pool.begin() + node.args_at, r_.pool.begin() + node.args_at + node.nargs,
                    r_.pool.begin() + a.args_at);
}

bool Search::repeats_open_ancestor(int tree) const {
  const TreeNode& node = r_.tree[static_cast<std::size_t>(tree)];
  for (int v = node.parent; v >= 0; v = r_.tree[static_cast<std::size_t>(v)].parent) {
    const TreeNode& a = r_.tree[static_cast<std::size_t>(v)];
    if (a.kind != Step::Kind::Call) continue;
    if (a.opened_at != node.opened_at) return false;
    if (same_call(a, node)) return true;
  }
  return false;
}

// How many open ancestors make the same call as tree node `tree` in the state it opened in (the
// nearest kCycleScan ancestors are looked at: a longer cycle is followed as any other branch).
int Search::cycle_rounds(int tree) const {
  constexpr int kCycleScan = 256;
  const TreeNode& node = r_.tree[static_cast<std::size_t>(tree)];
  int rounds = 0, seen = 0;
  for (int v = node.parent; v >= 0 && seen < kCycleScan;
       v = r_.tree[static_cast<std::size_t>(v)].parent, ++seen) {
    const TreeNode& a = r_.tree[static_cast<std::size_t>(v)];
    if (a.state_at == node.state_at && same_call(a, node)) ++rounds;
  }
  return rounds;
}

// Fails the task just opened without trying a method: it repeats an open ancestor (`why` says
// how, after the task's call).
void Search::cut_cycle(Choice& top, const Item& item, const char* why) {
  const TreeNode& node = r_.tree[static_cast<std::size_t>(item.tree)];
  top.cycle = true;
  last_op_failure_ = "task " + call_text(d_, node, r_.pool) + why;
  last_op_range_ = item.step->range;
  last_open_ = open_top_;
  failed_at(node.depth, last_op_failure_, last_op_range_, nullptr);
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
  const BindOrder& order = bind_[static_cast<std::size_t>(&m - d_.methods.data())];
  for (std::size_t i = 0; i < m.pre.size(); ++i) {
    if (order.level[i] != level) continue;
    if (!holds(m.pre[i], c.env, nullptr)) {
      if (c.failed == -1 || static_cast<int>(i) < c.failed) c.failed = static_cast<int>(i);
      return false;
    }
  }
  return true;
}

// The next binding of the method's variables, level by level in the binding order, checking
// each precondition conjunct as soon as the variables it needs are bound. Every value tried
// is a step of the search budget.
bool Search::next_binding(Choice& c, const Method& m) {
  const BindOrder& order = bind_[static_cast<std::size_t>(&m - d_.methods.data())];
  const Step* site = cells_[static_cast<std::size_t>(c.cell)].item.step;
  const int k = static_cast<int>(m.var_slots.size());
  int level;
  if (!c.started) {
    c.started = true;
    spend(site);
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
    const auto var = static_cast<std::size_t>(order.var[l]);
    int& slot = c.env[static_cast<std::size_t>(m.var_slots[var])];
    if (++i >= static_cast<int>(c.cands[l].size())) {
      i = -1;
      slot = kAbsent;
      --level;
      continue;
    }
    spend(site);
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
      c.applied = true;
      r_.tree[static_cast<std::size_t>(cell.item.tree)].method = c.methods[c.at];
      std::vector<Item> items;
      if (expand(m.body, cell.item.tree, c.env, items)) {
        push_front(items, cell.next);
        open_top_ = static_cast<int>(&c - choices_.data());
        return true;
      }
      restore(c.marks);
    }
    Attempt a{c.methods[c.at], c.applied ? -1 : c.failed, {}, {}};
    if (c.applied) {
      a.below = last_op_failure_, a.below_range = last_op_range_;
      // Under this task, or in a task after it (backtracking came back here through it)?
      const int self = static_cast<int>(&c - choices_.data());
      int j = last_open_;
      while (j > self) j = choices_[static_cast<std::size_t>(j)].parent_open;
      a.inside = j == self;
    } else if (c.failed >= 0) {
      const Formula& f = m.pre[static_cast<std::size_t>(c.failed)];
      failed_at(r_.tree[static_cast<std::size_t>(cell.item.tree)].depth + 1,
                "method '" + m.name + "' for " +
                    call_text(d_, r_.tree[static_cast<std::size_t>(cell.item.tree)], r_.pool) +
                    ": precondition '" + formula_text(d_, f) + "' does not hold" +
                    (m.var_slots.empty() ? "" : " for any binding"),
                f.range, &c);
    }
    c.attempts.push_back(std::move(a));
    ++c.at;
    c.started = false;
  }
  return false;
}

// One step of the search budget: a value tried for a method variable, a method without
// variables tried, or an operator applied.
void Search::spend(const Step* site) {
  if (++steps_ % poll_steps_ == 0) poll();
  if (steps_ <= options_.max_steps) return;
  auto& diag = sink_.report("E0603", site->range,
                            "search stopped after " + std::to_string(options_.max_steps) +
                                " steps, at depth " + std::to_string(depth_));
  explain_deepest(diag);
  diag.note("the problem may have no plan; raise --max-steps to search longer");
  throw Abort{};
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

// A failure under the popped task is also under the tasks open above it.
void Search::pop_choice() {
  const int self = static_cast<int>(choices_.size()) - 1;
  if (last_open_ == self) last_open_ = choices_.back().parent_open;
  if (open_top_ == self) open_top_ = choices_.back().parent_open;
  choices_.pop_back();
}

bool Search::backtrack() {
  while (!choices_.empty()) {
    Choice& c = choices_.back();
    restore(c.marks);
    open_top_ = c.parent_open;
    if (advance(c)) return true;
    note_failure(c);
    pop_choice();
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
      diag.note("method '" + m.name + "' applies, but " +
                    (a.inside ? "its subtasks fail: " : "what follows the task fails: ") + a.below,
                a.below_range);
    } else {
      diag.note("method '" + m.name + "' applies, but its subtasks fail", m.range);
    }
  }
  explain_deepest(diag);
}

// Runs the agenda until it is empty (a plan: true) or no choice is left (false).
bool Search::find_plan() {
  while (agenda_ != -1) {
    const int cell = agenda_;
    // The tasks whose decomposition ends before this cell are done.
    while (
        open_top_ >= 0 &&
        cells_[static_cast<std::size_t>(choices_[static_cast<std::size_t>(open_top_)].cell)].next ==
            cell)
      open_top_ = choices_[static_cast<std::size_t>(open_top_)].parent_open;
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
    pop_choice();
    if (!backtrack()) return false;
  }
  return true;
}

// A complete plan's open choice points are its task calls: their `choose` evidence goes into
// the result, for the plan graph's tree (what the executor confirms at the end of a run).
// How far the complete plan on the stack departs from the networks' choices: for each task
// chosen by a network, the number of outcomes more probable than the one its method handles.
int Search::plan_fallbacks() const {
  int sum = 0;
  for (const Choice& c : choices_) {
    if (c.at < c.ranks.size()) sum += c.ranks[c.at];
  }
  return sum;
}

void Search::record_choices() {
  r_.choices.clear();
  for (const Choice& c : choices_) {
    if (c.evidence.empty()) continue;
    r_.choices.push_back({cells_[static_cast<std::size_t>(c.cell)].item.tree, c.evidence});
  }
}

double Search::now() const {
  if (options_.clock) return options_.clock();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Every poll_steps steps: the time limit, and the progress report.
void Search::poll(bool done) {
  const bool timed = options_.time_limit > 0;
  if (!timed && !options_.progress) return;
  const double seconds = now() - start_;
  if (options_.progress) {
    SearchProgress p;
    p.steps = steps_;
    p.depth = depth_;
    p.seconds = seconds;
    p.done = done;
    options_.progress(p);
  }
  if (done || !timed || seconds < options_.time_limit) return;
  const Step* site = agenda_ >= 0 ? cells_[static_cast<std::size_t>(agenda_)].item.step : nullptr;
  char limit[32];
  std::snprintf(limit, sizeof limit, "%g", options_.time_limit);
  auto& diag =
      sink_.report("E0603", site ? site->range : d_.problem_range,
                   std::string("search stopped at the time limit of ") + limit + " s, after " +
                       std::to_string(steps_) + " steps at depth " + std::to_string(depth_));
  explain_deepest(diag);
  diag.note("the problem may have no plan; raise --time-limit to search longer");
  throw Abort{};
}

std::optional<SearchResult> Search::run() {
  poll_steps_ = std::max<long long>(1, options_.poll_steps);
  max_depth_ = options_.max_depth > 0 ? options_.max_depth : default_max_depth(d_);
  if (options_.time_limit > 0 || options_.progress) start_ = start_given_ ? *start_given_ : now();
  auto result = search_all();
  if (result || !cut_ || aborted_) poll(true);
  return result;
}

std::optional<SearchResult> Search::search_all() {
  std::vector<int> arities;
  for (const auto& p : d_.predicates) arities.push_back(p.arity);
  state_.init(arities, d_.objects.size());
  member_.assign(d_.types.size(), std::vector<char>(d_.objects.size(), 0));
  for (std::size_t t = 0; t < d_.types.size(); ++t) {
    for (int o : d_.types[t].objects) member_[t][static_cast<std::size_t>(o)] = 1;
  }
  load_.assign(d_.objects.size(), 0);
  plan_bindings();
  for (const auto& f : d_.init) state_.set(f.pred, state_.key(f.args), f.value);
  std::vector<Item> items;
  expand(d_.root, -1, {}, items);
  push_front(items, -1);
  std::optional<SearchResult> best;
  double best_makespan = 0;
  int best_fallbacks = 0;
  try {
    for (int found = 1;; ++found) {
      if (!find_plan()) break;
      record_choices();
      if (options_.plans <= 1) return std::move(r_);
      // Compare complete plans: the networks decide what is done, the makespan how. A plan
      // that follows fewer of the networks' most probable outcomes never wins on speed; among
      // those that follow them equally, the first of the shortest makespans is kept.
      const int fallbacks = plan_fallbacks();
      const double makespan = build_graph(d_, r_).makespan;
      if (!best || fallbacks < best_fallbacks ||
          (fallbacks == best_fallbacks && makespan < best_makespan - 1e-9))
        best = r_, best_makespan = makespan, best_fallbacks = fallbacks;
      if (found >= options_.plans || !backtrack()) break;
    }
  } catch (const Abort&) {
    aborted_ = true;
    return std::nullopt;
  }
  if (best) return best;
  if (!cut_) report_failure();
  return std::nullopt;
}

}  // namespace

bool SearchHooks::excluded(const std::string& op, const std::string& variant) const {
  return std::any_of(exclude.begin(), exclude.end(), [&](const Exclusion& e) {
    return e.op == op && (e.variant.empty() || e.variant == variant);
  });
}

namespace {

// Iterative deepening on state cycles: a search that follows no cycle of actions back to a state
// an open ancestor started from, then one that follows one round, then two, then the search
// without the cut. Most problems are decided by the first search; a domain whose first methods
// go round a cycle (switch an instrument off and on again) is cut there instead of being
// followed to the depth bound. Each round multiplies a failing search by the cycle's choices
// (its free variables), so the rounds stop at two and the last search is the plain one, which
// decides what the cut searches could not. They all spend from one step budget and time limit.
std::optional<SearchResult> deepening(const Domain& d, const PlanOptions& options,
                                      const SearchHooks* hooks, DiagnosticSink& sink) {
  long long steps = 0;
  std::optional<double> start;
  for (int rounds : {0, 1, 2, -1}) {
    Search s(d, options, hooks, sink);
    s.resume(rounds, steps, start);
    auto r = s.run();
    if (r || !s.cut() || s.aborted()) return r;
    steps = s.steps();
    start = s.start();
  }
  return std::nullopt;
}

}  // namespace

std::optional<SearchResult> search(const Domain& d, const PlanOptions& options,
                                   DiagnosticSink& sink) {
  return deepening(d, options, nullptr, sink);
}

std::optional<SearchResult> search(const Domain& d, const PlanOptions& options,
                                   const SearchHooks& hooks, DiagnosticSink& sink) {
  return deepening(d, options, &hooks, sink);
}

}  // namespace coplan::planner

#include "runtime/planner/lower.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string_view>
#include <tuple>

#include "compiler/ast/dump.hpp"
#include "runtime/bn/loader.hpp"

namespace coplan::planner {

namespace {

// A name that sema accepted but lowering cannot place; reported as E0605 at `range`.
struct LowerError : std::runtime_error {
  LowerError(std::string message, SourceRange where)
      : std::runtime_error(std::move(message)), range(where) {}
  SourceRange range;
};

// Variable names in scope; they point into the AST, which outlives the lowering.
struct Scope {
  std::vector<std::pair<std::string_view, int>> vars;
  int next_slot = 0;

  int add(std::string_view name) {
    vars.emplace_back(name, next_slot);
    return next_slot++;
  }
  int find(std::string_view name) const {
    for (auto it = vars.rbegin(); it != vars.rend(); ++it) {
      if (it->first == name) return it->second;
    }
    return -1;
  }
};

class Lowerer {
 public:
  Lowerer(const sema::Model& m, const sema::Problem& p) : m_(m), problem_(p) {}

  int object(const ast::Name& name) const {
    if (auto it = problem_.objects.find(name.text); it != problem_.objects.end()) return it->second;
    const sema::Symbol* s = m_.find(name.text);
    if (s && s->kind == sema::SymbolKind::Object) return s->index;
    throw LowerError("unknown object '" + name.text + "'", name.range);
  }

  int symbol(const ast::Name& name, sema::SymbolKind kind) const {
    const sema::Symbol* s = m_.find(name.text);
    if (!s || s->kind != kind) throw LowerError("unknown name '" + name.text + "'", name.range);
    return s->index;
  }

  int type(const ast::Name& name) const { return symbol(name, sema::SymbolKind::Type); }

  Term term(const ast::Term& t, const Scope& scope) const {
    Term out;
    out.range = t.range;
    if (t.is_call) {
      out.kind = Term::Kind::Apply;
      out.index = symbol(t.head, sema::SymbolKind::Predicate);
      for (const auto& a : t.args) out.args.push_back(term(a, scope));
      return out;
    }
    if (int slot = scope.find(t.head.text); slot >= 0) {
      out.kind = Term::Kind::Var;
      out.index = slot;
      return out;
    }
    out.kind = Term::Kind::Const;
    out.index = object(t.head);
    return out;
  }

  std::vector<Term> terms(const ast::List<ast::Term>& ts, const Scope& scope) const {
    std::vector<Term> out;
    out.reserve(ts.size());
    for (const auto& t : ts) out.push_back(term(t, scope));
    return out;
  }

  void quantify(const ast::List<ast::Param>& vars, Scope& scope, std::vector<int>& slots,
                std::vector<int>& types) const {
    for (const auto& v : vars) {
      slots.push_back(scope.add(v.name.text));
      types.push_back(type(v.type));
    }
  }

  Formula formula(const ast::Formula& f, Scope& scope) const {
    using K = ast::Formula::Kind;
    Formula out;
    out.kind = static_cast<Formula::Kind>(f.kind);
    out.range = f.range;
    out.source = &f;
    if (f.kind == K::Atom) {
      out.pred = symbol(f.atom.head, sema::SymbolKind::Predicate);
      out.args = terms(f.atom.args, scope);
    } else if (f.kind == K::Equal || f.kind == K::NotEqual) {
      out.lhs = term(f.lhs, scope);
      out.rhs = term(f.rhs, scope);
    } else if (f.kind == K::Forall || f.kind == K::Exists) {
      std::size_t mark = scope.vars.size();
      quantify(f.vars, scope, out.slots, out.types);
      for (const auto& c : f.children) out.children.push_back(formula(c, scope));
      scope.vars.resize(mark);
    } else {
      for (const auto& c : f.children) out.children.push_back(formula(c, scope));
    }
    return out;
  }

  // Top-level conjunctions are split so that each conjunct can be checked (and reported) alone.
  void conjuncts(const ast::Formula& f, Scope& scope, std::vector<Formula>& out) const {
    if (f.kind == ast::Formula::Kind::And) {
      for (const auto& c : f.children) conjuncts(c, scope, out);
      return;
    }
    out.push_back(formula(f, scope));
  }

  Effect effect(const ast::Effect& e, Scope& scope) const {
    using K = ast::Effect::Kind;
    Effect out;
    out.kind = static_cast<Effect::Kind>(e.kind);
    if (e.kind == K::Add || e.kind == K::Delete || e.kind == K::Assign) {
      out.pred = symbol(e.atom.head, sema::SymbolKind::Predicate);
      out.args = terms(e.atom.args, scope);
      if (e.kind == K::Assign) out.value = term(e.value, scope);
      return out;
    }
    std::size_t mark = scope.vars.size();
    if (e.kind == K::When) out.condition = formula(e.condition, scope);
    if (e.kind == K::Forall) quantify(e.vars, scope, out.slots, out.types);
    for (const auto& b : e.body) out.body.push_back(effect(b, scope));
    scope.vars.resize(mark);
    return out;
  }

  Step step(const ast::Step& s, const Scope& scope) const {
    Step out;
    out.kind = static_cast<Step::Kind>(s.kind);
    out.range = s.range;
    if (s.kind == ast::Step::Kind::Call) {
      const sema::Symbol* sym = m_.find(s.task.text);
      if (!sym ||
          (sym->kind != sema::SymbolKind::Operator && sym->kind != sema::SymbolKind::Task)) {
        throw LowerError("unknown task '" + s.task.text + "'", s.task.range);
      }
      out.is_operator = sym->kind == sema::SymbolKind::Operator;
      out.callee = sym->index;
      out.args = terms(s.args, scope);
    }
    for (const auto& c : s.children) out.children.push_back(step(c, scope));
    return out;
  }

  Query query(const ast::BnQuery& q, const Scope& scope, Domain& d) const {
    Query out;
    out.range = q.range;
    out.network = symbol(q.network, sema::SymbolKind::Network);
    const sema::Network& net = m_.networks[static_cast<std::size_t>(out.network)];
    auto node_of = [&](const ast::Name& n) {
      int index = net.find_node(n.text);
      if (index == sema::kNone) throw LowerError("no node '" + n.text + "'", n.range);
      return index;
    };
    out.node = node_of(q.node);
    for (const auto& b : q.evidence) {
      int e = node_of(b.node);
      const sema::BnNode& node = net.nodes[static_cast<std::size_t>(e)];
      out.evidence_nodes.push_back(e);
      if (node.type == sema::kNone) {
        auto v = std::find(node.values.begin(), node.values.end(), b.value.head.text);
        if (v == node.values.end()) throw LowerError("not a value of " + node.name, b.value.range);
        out.fixed.push_back(static_cast<int>(v - node.values.begin()));
        out.evidence.emplace_back();
        out.maps.emplace_back();
        continue;
      }
      out.fixed.push_back(-1);
      out.evidence.push_back(term(b.value, scope));
      std::vector<int> map(d.objects.size(), -1);
      for (std::size_t o = 0; o < d.objects.size(); ++o) {
        auto v = std::find(node.values.begin(), node.values.end(), d.objects[o].name);
        if (v != node.values.end()) map[o] = static_cast<int>(v - node.values.begin());
      }
      out.maps.push_back(std::move(map));
    }
    out.compiled = compiled_query(out, d);
    return out;
  }

  // Query sites of the same shape (network, node, evidence nodes) share one precompiled table.
  int compiled_query(const Query& q, Domain& d) const {
    auto key = std::make_tuple(q.network, q.node, q.evidence_nodes);
    if (auto it = compiled_.find(key); it != compiled_.end()) return it->second;
    auto compiled = bn::CompiledQuery::compile(d.networks[static_cast<std::size_t>(q.network)],
                                               q.node, q.evidence_nodes);
    if (!compiled)
      throw LowerError("cannot compile the query: " + compiled.error().message, q.range);
    const int at = static_cast<int>(d.queries.size());
    d.queries.push_back(std::move(*compiled));
    d.query_networks.push_back(q.network);
    compiled_.emplace(std::move(key), at);
    return at;
  }

  std::vector<int> among(const Query& q, const ast::List<ast::Name>& names) const {
    const sema::BnNode& node =
        m_.networks[static_cast<std::size_t>(q.network)].nodes[static_cast<std::size_t>(q.node)];
    std::vector<int> out;
    for (const auto& n : names) {
      auto v = std::find(node.values.begin(), node.values.end(), n.text);
      if (v == node.values.end()) throw LowerError("'" + n.text + "' is not an outcome", n.range);
      out.push_back(static_cast<int>(v - node.values.begin()));
    }
    return out;
  }

  Operator op(const sema::Operator& so, Domain& d) const {
    const ast::OperatorDecl& decl = *so.decl;
    Operator out;
    out.name = decl.name.text;
    out.range = decl.name.range;
    Scope scope;
    for (std::size_t i = 0; i < decl.params.size(); ++i) {
      out.param_names.push_back(decl.params[i].name.text);
      out.param_types.push_back(type(decl.params[i].type));
      scope.add(decl.params[i].name.text);
    }
    out.performers = so.performers;
    for (const auto& f : decl.preconditions) conjuncts(f, scope, out.pre);
    for (const auto& e : decl.effects) out.effects.push_back(effect(e, scope));
    out.duration = decl.duration ? decl.duration->value : kDefaultDuration;
    out.attempts = decl.attempts ? static_cast<int>(decl.attempts->value) : kDefaultAttempts;
    if (decl.variant) {
      out.variant = query(decl.variant->query, scope, d);
      out.variant->among = among(*out.variant, decl.variant->among);
      // Without a threshold a variant is never asked.
      out.variant->threshold = decl.variant->threshold ? decl.variant->threshold->value : 0;
    }
    out.slots = std::max(scope.next_slot, 1);
    return out;
  }

  // Which method variable (index into var_slots) each conjunct needs last.
  static void mark_term(const Term& t, const std::vector<int>& rank, int& level) {
    if (t.kind == Term::Kind::Var && t.index < static_cast<int>(rank.size())) {
      level = std::max(level, rank[static_cast<std::size_t>(t.index)]);
    }
    for (const auto& a : t.args) mark_term(a, rank, level);
  }
  static void mark_formula(const Formula& f, const std::vector<int>& rank, int& level) {
    for (const auto& a : f.args) mark_term(a, rank, level);
    mark_term(f.lhs, rank, level);
    mark_term(f.rhs, rank, level);
    for (const auto& c : f.children) mark_formula(c, rank, level);
  }

  Method method(const sema::Method& sm, const Domain& d) const {
    const ast::MethodDecl& decl = *sm.decl;
    Method out;
    out.name = decl.name.text;
    out.range = decl.name.range;
    out.task = sm.task;
    Scope scope;
    for (const auto& a : decl.args) scope.add(a.text);
    for (const auto& v : decl.vars) {
      out.var_slots.push_back(scope.add(v.name.text));
      out.var_types.push_back(type(v.type));
    }
    for (const auto& f : decl.preconditions) conjuncts(f, scope, out.pre);
    std::vector<int> rank(static_cast<std::size_t>(scope.next_slot), -1);
    for (std::size_t i = 0; i < out.var_slots.size(); ++i) {
      rank[static_cast<std::size_t>(out.var_slots[i])] = static_cast<int>(i);
    }
    for (const auto& f : out.pre) {
      int level = -1;
      mark_formula(f, rank, level);
      out.level.push_back(level);
    }
    if (decl.body) out.body = step(*decl.body, scope);
    if (decl.case_value && sm.task != sema::kNone) {
      const auto& task = d.tasks[static_cast<std::size_t>(sm.task)];
      if (task.choose) {
        const sema::BnNode& node = m_.networks[static_cast<std::size_t>(task.choose->network)]
                                       .nodes[static_cast<std::size_t>(task.choose->node)];
        auto v = std::find(node.values.begin(), node.values.end(), decl.case_value->text);
        if (v != node.values.end()) out.case_value = static_cast<int>(v - node.values.begin());
      }
    }
    out.slots = std::max(scope.next_slot, 1);
    return out;
  }

  Task task(const sema::Task& st, Domain& d, double default_threshold) const {
    const ast::TaskDecl& decl = *st.decl;
    Task out;
    out.name = decl.name.text;
    out.range = decl.name.range;
    out.methods = st.methods;
    Scope scope;
    for (const auto& p : decl.params) {
      out.param_types.push_back(type(p.type));
      scope.add(p.name.text);
    }
    if (decl.choose) {
      out.choose = query(*decl.choose, scope, d);
      out.choose->threshold = decl.threshold ? decl.threshold->value : default_threshold;
    }
    return out;
  }

 private:
  const sema::Model& m_;
  const sema::Problem& problem_;
  mutable std::map<std::tuple<int, int, std::vector<int>>, int> compiled_;
};

void lower_objects(const sema::Model& m, int problem, Domain& d) {
  for (const auto& t : m.types) d.types.push_back({t.name, t.is_kind, {}});
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    const sema::Object& o = m.objects[i];
    Object out{o.name, o.type, o.agent != nullptr, true, {}};
    if (o.agent && o.agent->has_capabilities) {
      out.can_all = false;
      for (const auto& c : o.agent->capabilities) {
        const sema::Symbol* s = m.find(c.text);
        if (s && s->kind == sema::SymbolKind::Operator) out.can.push_back(s->index);
      }
    }
    d.objects.push_back(std::move(out));
    if (o.type == sema::kNone || (o.problem != sema::kNone && o.problem != problem)) continue;
    for (std::size_t t = 0; t < m.types.size(); ++t) {
      if (m.is_subtype(o.type, static_cast<int>(t)))
        d.types[t].objects.push_back(static_cast<int>(i));
    }
  }
  for (const auto& p : m.predicates) {
    d.predicates.push_back(
        {p.name, static_cast<int>(p.params.size()), p.value_type != sema::kNone});
  }
}

// The initial state: the domain's facts, then the problem's, each on an atom replacing what an
// earlier one said of it (docs/language.md, State). `not p(x);` removes p(x); `f(x) = v;` gives
// f(x) the value v in place of the domain's. Each atom is listed once.
void lower_facts(const Lowerer& l, const std::vector<const ast::Fact*>& facts, Domain& d) {
  // Atom -> its entry of d.init, as an open-addressing table of entry indices sized once for
  // every fact: a std::map of (predicate, arguments) keys cost about 130 bytes a fact, more than
  // the initial state itself, on a problem of millions of facts.
  std::size_t size = 16;
  while (size * 4 < facts.size() * 5) size *= 2;
  std::vector<std::uint32_t> at(size, 0);  // entry + 1; 0 marks an empty slot
  auto slot_of = [&](const InitFact& f) {
    std::uint64_t h = static_cast<std::uint64_t>(f.pred) * 0x9e3779b97f4a7c15ull;
    for (int a : f.args) {
      h = (h ^ static_cast<std::uint64_t>(a)) * 0xbf58476d1ce4e5b9ull;
      h ^= h >> 31;
    }
    for (std::size_t i = (h ^ (h >> 29)) & (size - 1);; i = (i + 1) & (size - 1)) {
      if (at[i] == 0) return i;
      const InitFact& e = d.init[at[i] - 1];
      if (e.pred == f.pred && e.args == f.args) return i;
    }
  };
  std::vector<bool> removed;
  d.init.reserve(facts.size());
  removed.reserve(facts.size());
  for (const ast::Fact* f : facts) {
    InitFact out;
    out.pred = l.symbol(f->atom.head, sema::SymbolKind::Predicate);
    out.args.reserve(f->atom.args.size());
    for (const auto& a : f->atom.args) out.args.push_back(l.object(a.head));
    if (f->value) out.value = l.object(f->value->head);
    const std::size_t slot = slot_of(out);
    if (at[slot] == 0) {
      at[slot] = static_cast<std::uint32_t>(d.init.size() + 1);
      d.init.push_back(std::move(out));
      removed.push_back(f->negated);
      continue;
    }
    const std::size_t entry = at[slot] - 1;
    removed[entry] = f->negated;
    if (!f->negated) d.init[entry].value = out.value;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < d.init.size(); ++i) {
    if (removed[i]) continue;
    if (kept != i) d.init[kept] = std::move(d.init[i]);
    ++kept;
  }
  d.init.resize(kept);
}

void lower_all(const FrontEndResult& front, int problem, Domain& d, double threshold) {
  const sema::Model& m = front.model;
  const sema::Problem& prob = m.problems[static_cast<std::size_t>(problem)];
  Lowerer l(m, prob);
  d.problem_name = prob.decl->name.text;
  d.domain_name = prob.decl->domain.text;
  d.problem_range = prob.decl->name.range;
  d.sources = &front.program->sources;
  lower_objects(m, problem, d);
  for (std::size_t i = 0; i < m.networks.size(); ++i) {
    auto net = lower_network(m, static_cast<int>(i));
    if (!net)
      throw LowerError("network '" + m.networks[i].name + "': " + net.error().message,
                       m.networks[i].decl->name.range);
    d.networks.push_back(std::move(*net));
    d.network_ranges.push_back(m.networks[i].decl->name.range);
  }
  for (const auto& t : m.tasks) d.tasks.push_back(l.task(t, d, threshold));
  for (const auto& o : m.operators) d.operators.push_back(l.op(o, d));
  for (const auto& mt : m.methods) d.methods.push_back(l.method(mt, d));
  std::vector<const ast::Fact*> facts;
  for (const auto& f : m.domain_init) {
    if (front.program->visible[prob.module][f.module]) facts.push_back(f.fact);
  }
  for (const auto& f : prob.decl->init) facts.push_back(&f);
  lower_facts(l, facts, d);
  if (prob.decl->tasks) d.root = l.step(*prob.decl->tasks, Scope{});
}

}  // namespace

std::string formula_text(const Domain& d, const Formula& f) {
  if (d.sources && f.range.file < d.sources->size()) {
    const std::string& text = d.sources->file(f.range.file).text;
    uint32_t end = std::max(f.range.begin, d.sources->significant_end(f.range));
    if (end <= text.size() && end > f.range.begin)
      return text.substr(f.range.begin, end - f.range.begin);
  }
  return f.source ? ast::to_string(*f.source) : std::string();
}

bn::Result<bn::Network> lower_network(const sema::Model& model, int index) {
  const sema::Network& sn = model.networks[static_cast<std::size_t>(index)];
  bn::Network net(sn.name);
  for (const auto& n : sn.nodes) {
    auto id = net.add_node(n.name, std::vector<std::string>(n.values.begin(), n.values.end()));
    if (!id) return id.error();
  }
  for (std::size_t i = 0; i < sn.nodes.size(); ++i) {
    const sema::BnNode& n = sn.nodes[i];
    if (auto s = net.set_parents(static_cast<int>(i), n.parents); !s) return s.error();
    if (!n.cpt) return bn::make_error("node has no table", n.name);
    std::size_t card = n.values.size();
    std::vector<double> table(static_cast<std::size_t>(net.row_count(static_cast<int>(i))) * card,
                              0);
    for (const auto& row : n.cpt->rows) {
      std::size_t r = 0;
      for (std::size_t k = 0; k < row.key.size() && k < n.parents.size(); ++k) {
        const auto& pv = sn.nodes[static_cast<std::size_t>(n.parents[k])].values;
        auto v = std::find(pv.begin(), pv.end(), row.key[k].text);
        r = r * pv.size() + static_cast<std::size_t>(v - pv.begin());
      }
      for (std::size_t v = 0; v < card && v < row.values.size(); ++v) {
        table[r * card + v] = row.values[v];
      }
    }
    auto s = n.cpt->counts ? net.set_counts(static_cast<int>(i), std::move(table))
                           : net.set_probabilities(static_cast<int>(i), std::move(table), 1e-6);
    if (!s) return s.error();
  }
  if (auto s = net.validate(); !s) return s.error();
  return net;
}

int find_problem(const FrontEndResult& front, const std::string& name, DiagnosticSink& sink) {
  const sema::Model& m = front.model;
  std::vector<int> found;
  for (std::size_t i = 0; i < m.problems.size(); ++i) {
    const auto& roots = front.program->roots;
    bool in_root = std::find(roots.begin(), roots.end(), m.problems[i].module) != roots.end();
    if (name.empty() ? in_root : m.problems[i].decl->name.text == name) {
      found.push_back(static_cast<int>(i));
    }
  }
  if (found.size() == 1) return found[0];
  if (found.empty()) {
    sink.report(
        "E0606", {},
        name.empty() ? "no problem to plan in the given files" : "no problem named '" + name + "'");
  } else {
    auto& d = sink.report("E0606", m.problems[static_cast<std::size_t>(found[1])].decl->name.range,
                          "several problems; choose one with --problem NAME");
    for (int p : found)
      d.note("problem '" + m.problems[static_cast<std::size_t>(p)].decl->name.text + "'",
             m.problems[static_cast<std::size_t>(p)].decl->name.range);
  }
  return -1;
}

std::unique_ptr<Domain> lower_problem(const FrontEndResult& front, int problem,
                                      DiagnosticSink& sink, double default_threshold) {
  auto d = std::make_unique<Domain>();
  try {
    lower_all(front, problem, *d, default_threshold);
  } catch (const LowerError& e) {
    sink.report("E0605", e.range, e.what());
    return nullptr;
  }
  return d;
}

namespace {

bn::Result<bn::Network> load_task_network(const std::string& path, const std::string& name,
                                          std::vector<std::string>& warnings) {
  FrontEndOptions options;
  options.lints = false;
  FrontEndResult front = run_front_end({path}, options);
  for (const auto& d : front.diagnostics.diagnostics()) {
    if (d.severity == Severity::Warning) warnings.push_back(d.message);
  }
  if (front.diagnostics.has_errors() || front.io_error) {
    bn::Error e = bn::make_error("the task file has errors (run coplan check " + path + ")");
    e.file = path;
    return e;
  }
  const auto& nets = front.model.networks;
  for (std::size_t i = 0; i < nets.size(); ++i) {
    if (name.empty() || nets[i].name == name)
      return lower_network(front.model, static_cast<int>(i));
  }
  bn::Error e = bn::make_error(name.empty() ? "the file defines no network"
                                            : "no network '" + name + "' here or in its imports");
  e.file = path;
  return e;
}

}  // namespace

void register_task_network_loader() {
  bn::register_network_loader(".task", load_task_network);
}

}  // namespace coplan::planner

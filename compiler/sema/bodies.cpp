// Body pass: formulas, effects, operator clauses, method networks, initial facts and problems.
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "compiler/ast/dump.hpp"
#include "compiler/ir/limits.hpp"
#include "compiler/sema/analyzer.hpp"
#include "compiler/sema/numbers.hpp"

namespace coplan::sema {

namespace {

std::string type_name(const Model& m, int t) {
  return t == kNone ? "?" : m.types[t].name.str();
}
std::string a_type(const Model& m, int t) {
  return with_article(type_name(m, t));
}

}  // namespace

void Analyzer::check_shadowing(const ast::Name& name, const Scope* outer, uint32_t module) {
  if (outer) {
    if (const auto* v = outer->find(name.text)) {
      sink_.report("W0102", name.range, "'" + name.text + "' shadows a variable of the same name")
          .note("the outer variable is declared here", v->range);
      return;
    }
  }
  auto it = m_.symbols.find(name.text);
  if (it != m_.symbols.end() && it->second.kind == SymbolKind::Object &&
      program_.visible[module][it->second.module]) {
    sink_
        .report("W0102", name.range,
                "variable '" + name.text + "' shadows the object '" + name.text +
                    "'; inside this scope the name means the variable")
        .note("the object is declared here", it->second.range);
  }
}

Scope Analyzer::params_scope(const ast::List<ast::Param>& params, uint32_t module,
                             std::vector<int>* types, const Scope* parent,
                             std::vector<char>* used) {
  Scope scope;
  scope.parent = parent;
  scope.module = module;
  if (parent) scope.problem = parent->problem;
  if (used) used->assign(params.size(), 0);
  scope.vars.reserve(params.size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto& p = params[i];
    int t = types ? (*types)[i] : resolve_type(p.type, module);
    for (const auto& v : scope.vars) {
      if (v.name == p.name.text) {
        sink_.report("E0103", p.name.range, "parameter '" + p.name.text + "' is declared twice")
            .note("first declared here", v.range);
      }
    }
    check_shadowing(p.name, parent, module);
    scope.vars.push_back({p.name.text, t, p.name.range, nullptr});
  }
  return scope;
}

int Analyzer::object_in_scope(const ast::Name& name, const Scope& scope) {
  if (scope.problem != kNone) {
    const auto& local = m_.problems[scope.problem].objects;
    if (auto it = local.find(name.text); it != local.end()) return m_.objects[it->second].type;
  }
  auto it = m_.symbols.find(name.text);
  if (it != m_.symbols.end() && program_.visible[scope.module][it->second.module]) {
    if (it->second.kind == SymbolKind::Object) return m_.objects[it->second.index].type;
    sink_
        .report("E0105", name.range,
                "'" + name.text + "' is " + with_article(to_string(it->second.kind)) +
                    ", not an object or a variable")
        .note("declared here", it->second.range);
    return kNone;
  }
  if (poisoned(name.text)) return kNone;
  // Suggest a close variable first, then a close object.
  for (const Scope* s = &scope; s && !scope.constants_only; s = s->parent) {
    for (const auto& v : s->vars) {
      if (edit_distance(v.name, name.text) <= std::max<std::size_t>(1, name.text.size() / 3)) {
        sink_.report("E0102", name.range, "unknown variable or object '" + name.text + "'")
            .note("did you mean '" + std::string(v.name) + "'?")
            .fix(name.range, std::string(v.name));
        return kNone;
      }
    }
  }
  report_unknown(name, scope.module, scope.constants_only ? "object" : "variable or object",
                 [](const Symbol& s) { return s.kind == SymbolKind::Object; });
  return kNone;
}

int Analyzer::term_type(const ast::Term& term, const Scope& scope) {
  if (!term.is_call) {
    if (!scope.constants_only) {
      if (const auto* v = scope.find(term.head.text)) {
        if (v->used) *v->used = 1;
        return v->type;
      }
    }
    return object_in_scope(term.head, scope);
  }
  const Symbol* s = lookup(term.head, scope.module, SymbolKind::Predicate);
  if (!s) {
    for (const auto& a : term.args) term_type(a, scope);
    return kNone;
  }
  Predicate& p = m_.predicates[s->index];
  set_flag(p.used);
  if (p.value_type == kNone) {
    sink_
        .report("E0203", term.range, "predicate '" + p.name + "' has no value; it is true or false")
        .note("use it as a condition, or declare a state variable: state " + p.name +
              "(...) : Type;");
  }
  check_args(term.args, p.params, term.head, term.range, scope);
  return p.value_type;
}

void Analyzer::check_args(const ast::List<ast::Term>& args, const std::vector<int>& types,
                          const ast::Name& callee, SourceRange range, const Scope& scope) {
  if (args.size() != types.size()) {
    sink_.report("E0201", range,
                 "'" + callee.text + "' takes " + std::to_string(types.size()) + " argument" +
                     (types.size() == 1 ? "" : "s") + ", but " + std::to_string(args.size()) +
                     (args.size() == 1 ? " is" : " are") + " given");
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    int t = term_type(args[i], scope);
    if (i < types.size() && !m_.compatible(t, types[i])) {
      sink_.report("E0202", args[i].range,
                   "argument " + std::to_string(i + 1) + " of '" + callee.text + "' must be " +
                       a_type(m_, types[i]) + ", but '" + args[i].head.text + "' is " +
                       a_type(m_, t));
    }
  }
}

void Analyzer::check_atom(const ast::Atom& atom, const Scope& scope, bool as_condition) {
  const Symbol* s = lookup(atom.head, scope.module, SymbolKind::Predicate);
  if (!s) {
    for (const auto& a : atom.args) term_type(a, scope);
    return;
  }
  Predicate& p = m_.predicates[s->index];
  set_flag(p.used);
  if (p.value_type != kNone) {
    std::string shown = atom.head.text + "(...)";
    sink_
        .report("E0203", atom.range,
                "state variable '" + p.name + "' has a value of type " +
                    type_name(m_, p.value_type) + "; it is not true or false")
        .note(as_condition ? "compare it, as in " + shown + " == value"
                           : "assign it, as in " + shown + " = value");
  }
  check_args(atom.args, p.params, atom.head, atom.range, scope);
}

void Analyzer::check_formula(const ast::Formula& f, const Scope& scope) {
  using K = ast::Formula::Kind;
  switch (f.kind) {
    case K::True:
    case K::False:
      return;
    case K::Atom:
      check_atom(f.atom, scope, true);
      return;
    case K::Equal:
    case K::NotEqual: {
      int a = term_type(f.lhs, scope);
      int b = term_type(f.rhs, scope);
      if (!m_.compatible(a, b)) {
        sink_.report("E0202", f.range,
                     "cannot compare " + a_type(m_, a) + " with " + a_type(m_, b));
      }
      return;
    }
    case K::Not:
    case K::And:
    case K::Or:
      for (const auto& c : f.children) check_formula(c, scope);
      return;
    case K::Forall:
    case K::Exists: {
      Scope inner = params_scope(f.vars, scope.module, nullptr, &scope, nullptr);
      for (const auto& c : f.children) check_formula(c, inner);
      return;
    }
  }
}

void Analyzer::check_effect(const ast::Effect& e, const Scope& scope) {
  using K = ast::Effect::Kind;
  switch (e.kind) {
    case K::Add:
    case K::Delete: {
      check_atom(e.atom, scope, false);
      if (const Symbol* s = m_.find(e.atom.head.text); s && s->kind == SymbolKind::Predicate) {
        if (e.kind == K::Add) set_flag(m_.predicates[s->index].added);
      }
      return;
    }
    case K::Assign: {
      const Symbol* s = lookup(e.atom.head, scope.module, SymbolKind::Predicate);
      term_type(e.value, scope);
      if (!s) return;
      Predicate& p = m_.predicates[s->index];
      set_flag(p.used);
      set_flag(p.added);
      if (p.value_type == kNone) {
        sink_.report("E0203", e.range, "predicate '" + p.name + "' has no value to assign")
            .note("add it with `" + p.name + "(...);` or remove it with `not " + p.name +
                  "(...);`");
        return;
      }
      check_args(e.atom.args, p.params, e.atom.head, e.atom.range, scope);
      int v = term_type(e.value, scope);
      if (!m_.compatible(v, p.value_type)) {
        sink_.report("E0202", e.value->range,
                     "'" + p.name + "' holds " + a_type(m_, p.value_type) + ", but '" +
                         e.value->head.text + "' is " + a_type(m_, v));
      }
      return;
    }
    case K::When:
      check_formula(e.condition, scope);
      for (const auto& b : e.body) check_effect(b, scope);
      return;
    case K::Forall: {
      Scope inner = params_scope(e.vars, scope.module, nullptr, &scope, nullptr);
      for (const auto& b : e.body) check_effect(b, inner);
      return;
    }
  }
}

void Analyzer::check_threshold(const ast::NumberClause& threshold) {
  const double t = threshold.value;
  if (!check_upper_bound(sink_, t, threshold.literal, 1, "threshold", threshold.text,
                         "1, the largest probability") &&
      !(t >= 0)) {
    sink_.report("E0407", threshold.range, "threshold must be a probability from 0 to 1");
  }
}

void Analyzer::check_operator(Operator& op) {
  const ast::OperatorDecl& d = *op.decl;
  auto& used = root_->operator_param_used_[&op - m_.operators.data()];
  Scope scope = params_scope(d.params, op.module, &op.param_types, nullptr, &used);
  for (std::size_t i = 0; i < scope.vars.size(); ++i) scope.vars[i].used = &used[i];
  for (int p : op.performers) used[p] = 1;
  for (const auto& f : d.preconditions) check_formula(f, scope);
  for (const auto& e : d.effects) check_effect(e, scope);
  for (char clause : std::string("dav")) {
    if (std::count(d.clause_order.begin(), d.clause_order.end(), clause) > 1) {
      std::string what = clause == 'd' ? "duration" : clause == 'a' ? "attempts" : "variant";
      sink_.report("E0502", d.name.range,
                   "operator '" + d.name.text + "' has more than one '" + what + "' clause");
    }
  }
  if (d.duration &&
      !check_upper_bound(sink_, d.duration->value, d.duration->literal, ir::kMaxDurationSeconds,
                         "duration", d.duration->text,
                         "the largest duration, 10000000 s (about 116 days)") &&
      !(d.duration->value >= 0)) {
    sink_.report("E0502", d.duration->range, "duration must be a number of seconds, 0 or more");
  }
  if (d.attempts &&
      !check_upper_bound(sink_, d.attempts->value, d.attempts->literal, ir::kMaxAttempts,
                         "attempts", d.attempts->text, "the largest number of attempts, 1000")) {
    double a = d.attempts->value;
    if (!(a >= 1) || std::floor(a) != a) {
      sink_.report("E0502", d.attempts->range, "attempts must be a whole number from 1 to 1000");
    }
  }
  if (d.variant) {
    int net = kNone, node = kNone;
    check_query(d.variant->query, scope, &net, &node);
    if (d.variant->threshold) check_threshold(*d.variant->threshold);
    if (net != kNone && node != kNone) {
      const BnNode& target = m_.networks[net].nodes[node];
      for (const auto& v : d.variant->among) {
        if (!value_index(target, v.text)) {
          sink_.report("E0407", v.range,
                       "'" + v.text + "' is not a value of node " + target.name + " (" +
                           join(target.values) + ")");
        }
      }
    }
  }
}

void Analyzer::check_call(const ast::Step& step, const Scope& scope, int method) {
  (void)method;
  auto it = m_.symbols.find(step.task.text);
  bool visible = it != m_.symbols.end() && program_.visible[scope.module][it->second.module];
  if (!visible ||
      (it->second.kind != SymbolKind::Operator && it->second.kind != SymbolKind::Task)) {
    if (visible) {
      sink_
          .report("E0105", step.task.range,
                  "'" + step.task.text + "' is " + with_article(to_string(it->second.kind)) +
                      ", not a task or an operator")
          .note("declared here", it->second.range);
    } else {
      report_unknown(step.task, scope.module, "task or operator", [](const Symbol& s) {
        return s.kind == SymbolKind::Operator || s.kind == SymbolKind::Task;
      });
    }
    for (const auto& a : step.args) term_type(a, scope);
    return;
  }
  if (it->second.kind == SymbolKind::Task) {
    check_args(step.args, m_.tasks[it->second.index].param_types, step.task, step.range, scope);
    return;
  }
  Operator& op = m_.operators[it->second.index];
  set_flag(op.reached);
  check_args(step.args, op.param_types, step.task, step.range, scope);
  // A constant agent in a performer position must have the capability.
  for (int p : op.performers) {
    if (p >= static_cast<int>(step.args.size()) || step.args[p].is_call) continue;
    const ast::Name& who = step.args[p].head;
    if (scope.find(who.text) && !scope.constants_only) continue;
    const Symbol* s = m_.find(who.text);
    if (!s || s->kind != SymbolKind::Object) continue;
    const ast::AgentDecl* agent = m_.objects[s->index].agent;
    if (!agent || !agent->has_capabilities) continue;
    bool can = std::any_of(agent->capabilities.begin(), agent->capabilities.end(),
                           [&](const ast::Name& c) { return c.text == step.task.text; });
    if (!can) {
      sink_
          .report("E0302", step.args[p].range,
                  "agent '" + who.text + "' cannot perform '" + step.task.text + "'")
          .note("its capabilities are listed here", agent->name.range);
    }
  }
}

void Analyzer::check_step(const ast::Step& step, const Scope& scope, int method) {
  if (step.kind == ast::Step::Kind::Call) {
    check_call(step, scope, method);
    return;
  }
  for (const auto& c : step.children) check_step(c, scope, method);
}

void Analyzer::check_method(Method& method) {
  const ast::MethodDecl& d = *method.decl;
  int index = static_cast<int>(&method - m_.methods.data());
  auto& used = root_->method_var_used_[index];
  Scope scope;
  scope.module = method.module;
  if (method.task == kNone) {
    // The task is unknown (reported once, at its name): its parameters are still the method's
    // variables, of unknown type, so that their uses are not reported as unknown names too.
    for (const auto& a : d.args) scope.vars.push_back({a.text, kNone, a.range, nullptr});
  } else {
    const Task& task = m_.tasks[method.task];
    if (d.args.size() != task.param_types.size()) {
      sink_
          .report("E0201", d.task.range,
                  "task '" + d.task.text + "' takes " + std::to_string(task.param_types.size()) +
                      (task.param_types.size() == 1 ? " argument" : " arguments") +
                      ", but the method names " + std::to_string(d.args.size()))
          .note("the task is declared here", task.decl->name.range);
    }
    for (std::size_t i = 0; i < d.args.size(); ++i) {
      int t = i < task.param_types.size() ? task.param_types[i] : kNone;
      check_shadowing(d.args[i], nullptr, method.module);
      scope.vars.push_back({d.args[i].text, t, d.args[i].range, nullptr});
    }
    if (d.case_value) {
      if (task.choose_network == kNone) {
        if (!task.decl->choose) {
          sink_
              .report("E0501", d.case_value->range,
                      "method '" + d.name.text + "' handles case '" + d.case_value->text +
                          "', but task '" + d.task.text + "' has no choose clause")
              .note("add `choose Network.Node given ...` to the task", task.decl->name.range);
        }
      } else if (task.choose_node != kNone) {
        const BnNode& node = m_.networks[task.choose_network].nodes[task.choose_node];
        if (!value_index(node, d.case_value->text)) {
          auto& diag = sink_.report("E0501", d.case_value->range,
                                    "'" + d.case_value->text + "' is not an outcome of " +
                                        m_.networks[task.choose_network].name + "." + node.name +
                                        " (" + join(node.values) + ")");
          for (const auto& v : node.values) {
            if (edit_distance(v, d.case_value->text) <= 2) {
              diag.note("did you mean '" + v + "'?").fix(d.case_value->range, v);
              break;
            }
          }
        }
      }
    }
  }
  Scope vars = params_scope(d.vars, method.module, nullptr, &scope, &used);
  for (std::size_t i = 0; i < vars.vars.size(); ++i) vars.vars[i].used = &used[i];
  for (const auto& f : d.preconditions) check_formula(f, vars);
  if (d.body) check_step(*d.body, vars, index);
}

void Analyzer::check_init(const ast::Fact& fact, const Scope& scope) {
  const Symbol* s = lookup(fact.atom.head, scope.module, SymbolKind::Predicate);
  if (!s) {
    for (const auto& a : fact.atom.args) term_type(a, scope);
    return;
  }
  Predicate& p = m_.predicates[s->index];
  p.used = true;
  if (!fact.negated) p.added = true;
  check_args(fact.atom.args, p.params, fact.atom.head, fact.atom.range, scope);
  if (fact.negated) {
    // `not p(x);` undoes a fact of the domain's init; only a problem has one to undo.
    if (scope.problem == kNone) {
      sink_
          .report("E0504", fact.range,
                  "a domain's init cannot negate a fact: its initial state holds only the facts "
                  "it lists")
          .note("delete it, or move it into the init of a problem that undoes the domain's fact");
    } else if (fact.value) {
      sink_
          .report("E0504", fact.range,
                  "a negated fact takes no value: 'not' undoes a fact, '= v' gives a state "
                  "variable a value")
          .note("to give '" + p.name + "' another value, write " + p.name + "(...) = value;");
    } else if (p.value_type != kNone) {
      sink_
          .report("E0203", fact.range,
                  "state variable '" + p.name + "' cannot be negated: it always has a value")
          .note("give it another value, as in " + p.name + "(...) = value;");
    }
    return;
  }
  if (fact.value) {
    int v = term_type(*fact.value, scope);
    if (p.value_type == kNone) {
      sink_.report("E0203", fact.range, "predicate '" + p.name + "' has no value to assign")
          .note("state it as a fact: " + p.name + "(...);");
    } else if (!m_.compatible(v, p.value_type)) {
      sink_.report("E0202", fact.value->range,
                   "'" + p.name + "' holds " + a_type(m_, p.value_type) + ", but '" +
                       fact.value->head.text + "' is " + a_type(m_, v));
    }
  } else if (p.value_type != kNone) {
    sink_.report("E0203", fact.range, "state variable '" + p.name + "' needs a value")
        .note("assign it, as in " + p.name + "(...) = value;");
  }
}

namespace {

std::string ground_key(const ast::Atom& a) {
  std::string key = a.head.text + "(";
  for (const auto& t : a.args) key += t.head.text + ",";
  return key;
}

// The facts of a problem's init by what they say: asserted, negated or assigned, of the atom
// named by its predicate and the names of its arguments as written (ground_key's atom). Each
// entry is the first fact that says it. An open-addressing table of fact indices with a tag of
// their hash, 8 bytes a slot, so that a probe reads a fact only when it very likely matches: a map
// from key strings cost about 80 bytes a fact and was the largest table of a check of a large
// problem.
class InitIndex {
 public:
  enum Kind : std::uint8_t { Asserted, Negated, Assigned };

  // Sized once for every fact, at most 80 % full: probes run over adjacent slots, and the tags
  // keep them from reading facts.
  explicit InitIndex(const ast::List<ast::Fact>& facts) : facts_(facts) {
    std::size_t n = 16;
    while (n * 4 < facts.size() * 5) n *= 2;
    slots_.assign(n, Slot{});
  }

  // The first fact of kind `kind` on the atom of `f`, or null.
  const ast::Fact* find(const ast::Fact& f, Kind kind) const {
    return facts_at(locate(f, kind, hash(f.atom, kind)));
  }
  // Adds fact `index` unless one of its kind on its atom is there: that one, or null.
  const ast::Fact* insert(std::uint32_t index) {
    const ast::Fact& f = facts_[index];
    const Kind kind = kind_of(f);
    const std::uint64_t h = hash(f.atom, kind);
    const std::size_t at = locate(f, kind, h);
    if (slots_[at].entry != 0) return facts_at(at);
    slots_[at] = {static_cast<std::uint32_t>(h >> 32), index + 1};
    return nullptr;
  }

 private:
  struct Slot {
    std::uint32_t tag = 0;
    std::uint32_t entry = 0;  // fact index + 1; 0 marks an empty slot
  };

  static Kind kind_of(const ast::Fact& f) {
    return f.negated ? Negated : f.value ? Assigned : Asserted;
  }
  static bool same_atom(const ast::Atom& a, const ast::Atom& b) {
    if (a.head.text != b.head.text || a.args.size() != b.args.size()) return false;
    for (std::size_t i = 0; i < a.args.size(); ++i) {
      if (a.args[i].head.text != b.args[i].head.text) return false;
    }
    return true;
  }
  static std::uint64_t hash(const ast::Atom& a, Kind kind) {
    std::uint64_t h = name_hash(a.head.text) + kind;
    for (const auto& t : a.args) {
      h = (h ^ name_hash(t.head.text)) * 0x9e3779b97f4a7c15ull;
      h ^= h >> 29;
    }
    return h;
  }
  // The slot of the fact of `kind` on `f`'s atom, or the empty slot where it would go.
  std::size_t locate(const ast::Fact& f, Kind kind, std::uint64_t h) const {
    const std::size_t mask = slots_.size() - 1;
    const auto tag = static_cast<std::uint32_t>(h >> 32);
    for (std::size_t i = h & mask;; i = (i + 1) & mask) {
      const Slot& s = slots_[i];
      if (s.entry == 0) return i;
      if (s.tag != tag) continue;
      const ast::Fact& g = facts_[s.entry - 1];
      if (kind_of(g) == kind && same_atom(g.atom, f.atom)) return i;
    }
  }
  const ast::Fact* facts_at(std::size_t slot) const {
    return slots_[slot].entry == 0 ? nullptr : &facts_[slots_[slot].entry - 1];
  }

  const ast::List<ast::Fact>& facts_;
  std::vector<Slot> slots_;  // a power of two, at least 1.25 times the facts
};

// What deleting an initial fact removes: its text up to its ';', and the whole line when the
// fact is alone on it (its indentation and line break, but never a comment).
SourceRange fact_deletion(const SourceManager& sm, const ast::Fact& f) {
  const std::string& text = sm.file(f.range.file).text;
  std::size_t begin = f.range.begin;
  std::size_t end = std::min<std::size_t>(text.find(';', begin), text.size());
  if (end < text.size()) ++end;
  std::size_t line_begin = begin;
  while (line_begin > 0 && (text[line_begin - 1] == ' ' || text[line_begin - 1] == '\t'))
    --line_begin;
  std::size_t line_end = end;
  while (line_end < text.size() && (text[line_end] == ' ' || text[line_end] == '\t')) ++line_end;
  if ((line_begin == 0 || text[line_begin - 1] == '\n') &&
      (line_end == text.size() || text[line_end] == '\n' || text[line_end] == '\r')) {
    if (line_end < text.size() && text[line_end] == '\r') ++line_end;
    if (line_end < text.size() && text[line_end] == '\n') ++line_end;
    return {f.range.file, static_cast<uint32_t>(line_begin), static_cast<uint32_t>(line_end)};
  }
  return {f.range.file, static_cast<uint32_t>(begin), static_cast<uint32_t>(end)};
}

std::string fact_text(const ast::Fact& f) {
  return ast::to_string(ast::Term{f.atom.head, f.atom.args, true, {}});
}

}  // namespace

// A problem's init overrides its domain's (docs/language.md, State): a fact of the problem
// replaces the domain's fact on the same atom. `not p(x);` removes p(x), `f(x) = v;` replaces
// the domain's value of f(x). Within one problem nothing may contradict: an atom asserted and
// negated, or assigned twice, is E0504, so the order facts are written in never matters.
void Analyzer::check_problem(int index) {
  Problem& prob = m_.problems[index];
  const ast::ProblemDecl& d = *prob.decl;
  Scope scope;
  scope.module = prob.module;
  scope.problem = index;
  scope.constants_only = true;
  InitIndex facts(d.init);
  bool any_negated = false;
  for (std::size_t i = 0; i < d.init.size(); ++i) {
    const ast::Fact& f = d.init[i];
    check_init(f, scope);
    if (f.negated) {
      any_negated = true;
      if (const ast::Fact* asserted = facts.find(f, InitIndex::Asserted)) {
        sink_
            .report("E0504", f.range,
                    "'" + fact_text(f) + "' is both asserted and negated in the initial state")
            .note("asserted here", asserted->range)
            .note("a problem's init says once whether a fact holds: keep one of the two");
      }
    } else if (!f.value) {
      if (const ast::Fact* negated = facts.find(f, InitIndex::Negated)) {
        sink_
            .report("E0504", f.range,
                    "'" + fact_text(f) + "' is both negated and asserted in the initial state")
            .note("negated here", negated->range)
            .note("a problem's init says once whether a fact holds: keep one of the two");
      }
    }
    const ast::Fact* first = facts.insert(static_cast<uint32_t>(i));
    if (first != nullptr && f.value && !f.negated) {
      sink_
          .report("E0504", f.range, "'" + fact_text(f) + "' is assigned twice in the initial state")
          .note("first assigned here", first->range);
    }
  }
  // A negation undoes a fact of the domain's init; one of a fact the domain never states
  // changes nothing (every fact not stated is false already).
  if (options_.lints && any_negated) {
    std::unordered_set<std::string> domain_facts;
    for (const auto& init : m_.domain_init) {
      if (program_.visible[prob.module][init.module] && !init.fact->negated && !init.fact->value)
        domain_facts.insert(ground_key(init.fact->atom));
    }
    for (const auto& f : d.init) {
      // One the problem also asserts is a contradiction, reported above.
      if (!f.negated || f.value || facts.find(f, InitIndex::Asserted)) continue;
      if (domain_facts.count(ground_key(f.atom))) continue;
      // An init dropped at a syntax error may have stated it.
      if (dropped_words_.count(f.atom.head.text)) continue;
      const Symbol* s = m_.find(f.atom.head.text);
      if (!s || s->kind != SymbolKind::Predicate || m_.predicates[s->index].value_type != kNone)
        continue;
      sink_
          .report("W0205", f.range,
                  "'not " + fact_text(f) +
                      "' has no effect: the domain's init does not state this fact, so it is "
                      "false already")
          .note("a problem's 'not' undoes a fact of its domain's init; delete this one")
          .fix(fact_deletion(program_.sources, f), "");
    }
  }
  long tasks_blocks = std::count(d.item_order.begin(), d.item_order.end(), 't');
  if (tasks_blocks == 0) {
    sink_.report("E0503", d.name.range, "problem '" + d.name.text + "' has no tasks block")
        .note("say what to achieve, as in tasks { assemble_stool(CF, LL, RL, TO); }");
  }  // more than one is reported by the parser, which sees the blocks the AST does not keep
  if (d.tasks) check_step(*d.tasks, scope, kNone);
}

void Analyzer::check_bodies() {
  operator_param_used_.resize(m_.operators.size());
  method_var_used_.resize(m_.methods.size());
  for (auto& task : m_.tasks) {
    if (!task.decl->choose) continue;
    Scope scope = params_scope(task.decl->params, task.module, &task.param_types, nullptr, nullptr);
    check_query(*task.decl->choose, scope, &task.choose_network, &task.choose_node);
    if (task.decl->threshold) check_threshold(*task.decl->threshold);
  }
  for_each(m_.operators.size(),
           [&](Analyzer& a, std::size_t i) { a.check_operator(m_.operators[i]); });
  for_each(m_.methods.size(), [&](Analyzer& a, std::size_t i) { a.check_method(m_.methods[i]); });
  for (const auto& init : m_.domain_init) {
    Scope scope;
    scope.module = init.module;
    scope.constants_only = true;
    check_init(*init.fact, scope);
  }
  for (std::size_t p = 0; p < m_.problems.size(); ++p) check_problem(static_cast<int>(p));
  for (const auto& obj : m_.objects) {
    if (!obj.agent) continue;
    for (const auto& cap : obj.agent->capabilities) {
      const Symbol* s = lookup(cap, obj.module, SymbolKind::Operator);
      if (!s) continue;
      const Operator& op = m_.operators[s->index];
      bool fits = std::any_of(op.performers.begin(), op.performers.end(),
                              [&](int p) { return m_.compatible(obj.type, op.param_types[p]); });
      if (!fits && !op.performers.empty()) {
        sink_
            .report("E0302", cap.range,
                    "agent '" + obj.name + "' is " + a_type(m_, obj.type) + ", but '" + cap.text +
                        "' is performed by " + a_type(m_, op.param_types[op.performers[0]]))
            .note("the operator is declared here", op.decl->name.range);
      }
    }
  }
}

}  // namespace coplan::sema

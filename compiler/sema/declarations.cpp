// Declaration pass: collects every declaration into the model's tables, reports duplicates,
// and resolves types and signatures.
#include <algorithm>
#include <unordered_set>

#include "compiler/sema/analyzer.hpp"
#include "compiler/support/parallel.hpp"

namespace coplan::sema {

std::string_view to_string(SymbolKind k) {
  switch (k) {
    case SymbolKind::Type:
      return "type";
    case SymbolKind::Object:
      return "object";
    case SymbolKind::Predicate:
      return "predicate";
    case SymbolKind::Operator:
      return "operator";
    case SymbolKind::Task:
      return "task";
    case SymbolKind::Network:
      return "network";
    case SymbolKind::Domain:
      return "domain";
    case SymbolKind::Problem:
      return "problem";
  }
  return "name";
}

// Optimal string alignment distance (a swap of neighbours counts as one edit), ignoring case.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  if (a.size() > 64 || b.size() > 64) return 99;
  auto low = [](char c) { return std::tolower(static_cast<unsigned char>(c)); };
  std::size_t w = b.size() + 1;
  std::vector<std::size_t> d((a.size() + 1) * w);
  for (std::size_t i = 0; i <= a.size(); ++i) d[i * w] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t cost = low(a[i - 1]) == low(b[j - 1]) ? 0 : 1;
      std::size_t v =
          std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1, d[(i - 1) * w + j - 1] + cost});
      if (i > 1 && j > 1 && low(a[i - 1]) == low(b[j - 2]) && low(a[i - 2]) == low(b[j - 1])) {
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      }
      d[i * w + j] = v;
    }
  }
  return d[a.size() * w + b.size()];
}

std::string with_article(std::string_view noun) {
  bool vowel =
      !noun.empty() && std::string_view("AEIOUaeiou").find(noun[0]) != std::string_view::npos;
  return std::string(vowel ? "an " : "a ") + std::string(noun);
}

template <typename Text>
std::string join_texts(const std::vector<Text>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}
std::string join(const std::vector<std::string>& items, std::string_view sep) {
  return join_texts(items, sep);
}
std::string join(const std::vector<ast::NameText>& items, std::string_view sep) {
  return join_texts(items, sep);
}

const Scope::Var* Scope::find(std::string_view name) const {
  for (const Scope* s = this; s; s = s->parent) {
    for (auto it = s->vars.rbegin(); it != s->vars.rend(); ++it) {
      if (it->name == name) return &*it;
    }
  }
  return nullptr;
}

bool Model::is_subtype(int sub, int super) const {
  for (int t = sub, guard = 0; t != kNone && guard < 1000; t = types[t].parent, ++guard) {
    if (t == super) return true;
  }
  return false;
}

bool Model::compatible(int a, int b) const {
  return a == kNone || b == kNone || is_subtype(a, b) || is_subtype(b, a);
}

std::vector<int> Model::objects_of(int type) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].problem == kNone && is_subtype(objects[i].type, type)) {
      out.push_back(static_cast<int>(i));
    }
  }
  return out;
}

int Network::find_node(std::string_view node) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].name == node) return static_cast<int>(i);
  }
  return kNone;
}

const Symbol* Model::find(std::string_view name) const {
  auto it = symbols.find(name);
  return it == symbols.end() ? nullptr : &it->second;
}

bool Analyzer::poisoned(std::string_view name) const {
  return std::find(poisoned_.begin(), poisoned_.end(), name) != poisoned_.end();
}

void Analyzer::declare(std::string_view name, SymbolKind kind, int index, uint32_t module,
                       SourceRange range) {
  auto [it, inserted] = m_.symbols.try_emplace(name, Symbol{kind, index, module, range});
  if (inserted) return;
  // Kinds are collected in passes (types, then objects, ...), so the symbol already in the table
  // may be written later in the same file; the one written second is the duplicate.
  const Symbol& first = it->second;
  const bool later_in_file = first.range.file == range.file && first.range.begin > range.begin;
  SymbolKind again_kind = later_in_file ? first.kind : kind;
  SymbolKind earlier_kind = later_in_file ? kind : first.kind;
  auto& d = sink_.report("E0103", later_in_file ? first.range : range,
                         std::string(to_string(again_kind)) + " '" + std::string(name) +
                             "' is already declared as " + with_article(to_string(earlier_kind)));
  d.note("previous declaration is here", later_in_file ? range : first.range);
}

namespace {

template <typename T>
const T* as(const ast::Decl& d) {
  return std::get_if<T>(&d.node);
}

}  // namespace

// Sizes the model's tables once, instead of moving their entries each time one grows.
void Analyzer::reserve_tables() {
  std::size_t decls = 0, types = 0, predicates = 0, operators = 0, tasks = 0, methods = 0,
              networks = 0, objects = 0;
  for (const auto& module : program_.modules) {
    decls += module.decls.size();
    for (const auto& decl : module.decls) {
      if (const auto* t = as<ast::TypeDecl>(decl)) {
        ++types;
        objects += t->values.size();
      } else if (const auto* o = as<ast::ObjectDecl>(decl)) {
        objects += o->names.size();
      }
      predicates += as<ast::PredicateDecl>(decl) != nullptr;
      operators += as<ast::OperatorDecl>(decl) != nullptr;
      tasks += as<ast::TaskDecl>(decl) != nullptr;
      methods += as<ast::MethodDecl>(decl) != nullptr;
      networks += as<ast::BnDecl>(decl) != nullptr;
      objects += as<ast::AgentDecl>(decl) != nullptr;
      // A problem's objects and agents are objects too: a large problem declares millions.
      if (const auto* p = as<ast::ProblemDecl>(decl)) {
        for (const auto& o : p->objects) objects += o.names.size();
        objects += p->agents.size();
      }
    }
  }
  m_.symbols.reserve(decls + objects);
  m_.types.reserve(types);
  m_.predicates.reserve(predicates);
  m_.operators.reserve(operators);
  m_.tasks.reserve(tasks);
  m_.methods.reserve(methods);
  m_.method_names.reserve(methods);
  m_.networks.reserve(networks);
  m_.objects.reserve(objects);
}

void Analyzer::collect() {
  reserve_tables();
  for (uint32_t mod = 0; mod < program_.modules.size(); ++mod) {
    const ast::Module& module = program_.modules[mod];
    for (const auto& p : module.poisoned_names) poisoned_.push_back(p);
    dropped_words_.insert(module.rejected_words.begin(), module.rejected_words.end());
    dropped_method_tasks_.insert(module.rejected_method_tasks.begin(),
                                 module.rejected_method_tasks.end());
    for (const auto& decl : module.decls) {
      if (const auto* t = as<ast::TypeDecl>(decl)) {
        int index = static_cast<int>(m_.types.size());
        m_.types.push_back(
            {t->name.text, kNone, t->is_kind, t->is_enum, mod, t->name.range, {}, false});
        declare(t->name.text, SymbolKind::Type, index, mod, t->name.range);
      } else if (const auto* p = as<ast::PredicateDecl>(decl)) {
        int index = static_cast<int>(m_.predicates.size());
        Predicate pred;
        pred.name = p->name.text;
        pred.module = mod;
        pred.range = p->name.range;
        pred.decl = p;
        m_.predicates.push_back(std::move(pred));
        declare(p->name.text, SymbolKind::Predicate, index, mod, p->name.range);
      } else if (const auto* op = as<ast::OperatorDecl>(decl)) {
        int index = static_cast<int>(m_.operators.size());
        m_.operators.push_back({op, {}, {}, mod, false});
        declare(op->name.text, SymbolKind::Operator, index, mod, op->name.range);
      } else if (const auto* task = as<ast::TaskDecl>(decl)) {
        int index = static_cast<int>(m_.tasks.size());
        m_.tasks.push_back({task, {}, {}, mod, kNone, kNone});
        declare(task->name.text, SymbolKind::Task, index, mod, task->name.range);
      } else if (const auto* method = as<ast::MethodDecl>(decl)) {
        int index = static_cast<int>(m_.methods.size());
        m_.methods.push_back({method, kNone, mod, decl.range});
        auto [it, inserted] = m_.method_names.try_emplace(method->name.text, index);
        if (!inserted) {
          sink_
              .report("E0103", method->name.range,
                      "method '" + method->name.text + "' is already declared")
              .note("previous declaration is here", m_.methods[it->second].decl->name.range);
        }
      } else if (const auto* bn = as<ast::BnDecl>(decl)) {
        int index = static_cast<int>(m_.networks.size());
        Network net;
        net.name = bn->name.text;
        net.decl = bn;
        net.module = mod;
        m_.networks.push_back(std::move(net));
        declare(bn->name.text, SymbolKind::Network, index, mod, bn->name.range);
      } else if (const auto* cpt = as<ast::CptDecl>(decl)) {
        top_level_cpts_.emplace_back(cpt, mod);
      } else if (const auto* dom = as<ast::DomainDecl>(decl)) {
        int index = static_cast<int>(m_.domains.size());
        m_.domains.push_back({dom->name.text, mod, dom->name.range});
        declare(dom->name.text, SymbolKind::Domain, index, mod, dom->name.range);
      } else if (const auto* prob = as<ast::ProblemDecl>(decl)) {
        int index = static_cast<int>(m_.problems.size());
        m_.problems.push_back({prob, mod, kNone, {}});
        declare(prob->name.text, SymbolKind::Problem, index, mod, prob->name.range);
      } else if (const auto* init = as<ast::InitBlock>(decl)) {
        for (const auto& f : init->facts) m_.domain_init.push_back({&f, mod});
      }
    }
  }
  // Objects and agents need their types' indices, so they come second.
  auto add_object = [&](const ast::Name& n, const ast::Name& type, uint32_t mod,
                        const ast::AgentDecl* agent, int problem) {
    int t = resolve_type(type, mod);
    int index = static_cast<int>(m_.objects.size());
    m_.objects.push_back({n.text, t, mod, n.range, agent, problem});
    if (t != kNone && problem == kNone) m_.types[t].objects.push_back(index);
    if (problem == kNone) {
      declare(n.text, SymbolKind::Object, index, mod, n.range);
      return;
    }
    auto& local = m_.problems[problem].objects;
    if (m_.symbols.count(n.text) || !local.try_emplace(n.text, index).second) {
      sink_.report("E0103", n.range, "object '" + n.text + "' is already declared");
    }
  };
  for (uint32_t mod = 0; mod < program_.modules.size(); ++mod) {
    for (const auto& decl : program_.modules[mod].decls) {
      if (const auto* t = as<ast::TypeDecl>(decl); t && t->is_enum) {
        std::vector<std::string> seen;
        for (const auto& v : t->values) add_object(v, t->name, mod, nullptr, kNone);
      } else if (const auto* o = as<ast::ObjectDecl>(decl)) {
        for (const auto& n : o->names) add_object(n, o->type, mod, nullptr, kNone);
      } else if (const auto* a = as<ast::AgentDecl>(decl)) {
        add_object(a->name, a->kind, mod, a, kNone);
      }
    }
  }
  for (std::size_t p = 0; p < m_.problems.size(); ++p) {
    const ast::ProblemDecl* prob = m_.problems[p].decl;
    uint32_t mod = m_.problems[p].module;
    std::size_t local = prob->agents.size();
    for (const auto& o : prob->objects) local += o.names.size();
    m_.problems[p].objects.reserve(local);
    for (const auto& o : prob->objects) {
      for (const auto& n : o.names) add_object(n, o.type, mod, nullptr, static_cast<int>(p));
    }
    for (const auto& a : prob->agents) add_object(a.name, a.kind, mod, &a, static_cast<int>(p));
  }
}

Diagnostic* Analyzer::report_unknown(const ast::Name& name, uint32_t module, std::string_view what,
                                     const std::function<bool(const Symbol&)>& fits) {
  if (poisoned(name.text)) return nullptr;
  auto it = m_.symbols.find(name.text);
  if (it != m_.symbols.end() && !program_.visible[module][it->second.module]) {
    const std::string& where = program_.sources.file(program_.modules[it->second.module].file).path;
    sink_
        .report(
            "E0102", name.range,
            "'" + name.text + "' is declared in " + where + ", which this module does not import")
        .note("declared here", it->second.range);
    return nullptr;
  }
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, name.text.size() / 3) + 1;
  if (sink_.diagnostics().size() < 2000) {
    for (const auto& [candidate, sym] : m_.symbols) {
      if (!fits(sym) || !program_.visible[module][sym.module]) continue;
      std::size_t d = edit_distance(name.text, candidate);
      if (d < best_distance || (d == best_distance && !best.empty() && candidate < best)) {
        if (d < best_distance || candidate < best) best = candidate;
        best_distance = d;
      }
    }
  }
  auto& d =
      sink_.report("E0102", name.range, "unknown " + std::string(what) + " '" + name.text + "'");
  if (!best.empty()) {
    d.note("did you mean '" + best + "'?");
    d.fix(name.range, best);
  }
  return &d;
}

namespace {

// The type a method's body and preconditions need `var` to have: the parameter type of the
// first predicate, state variable, operator or task it is passed to, or kNone.
int needed_type(const Model& m, const ast::MethodDecl& method, std::string_view var) {
  int found = kNone;
  auto args = [&](const ast::List<ast::Term>& ts, const std::vector<int>& types, auto& self) {
    for (std::size_t i = 0; i < ts.size() && found == kNone; ++i) {
      if (!ts[i].is_call && ts[i].head.text == var && i < types.size()) found = types[i];
      self(ts[i], self);
    }
  };
  auto term = [&](const ast::Term& t, auto& self) -> void {
    if (!t.is_call || found != kNone) return;
    const Symbol* s = m.find(t.head.text);
    if (s && s->kind == SymbolKind::Predicate) args(t.args, m.predicates[s->index].params, self);
  };
  auto formula = [&](const ast::Formula& f, auto& self) -> void {
    if (found != kNone) return;
    for (const auto& v : f.vars) {
      if (v.name.text == var) return;  // another variable of that name
    }
    if (f.kind == ast::Formula::Kind::Atom) {
      const Symbol* s = m.find(f.atom.head.text);
      if (s && s->kind == SymbolKind::Predicate)
        args(f.atom.args, m.predicates[s->index].params, term);
    }
    if (f.kind == ast::Formula::Kind::Equal || f.kind == ast::Formula::Kind::NotEqual) {
      term(f.lhs.get(), term);
      term(f.rhs.get(), term);
    }
    for (const auto& c : f.children) self(c, self);
  };
  auto step = [&](const ast::Step& st, auto& self) -> void {
    if (found != kNone) return;
    if (st.kind == ast::Step::Kind::Call) {
      const Symbol* s = m.find(st.task.text);
      if (s && s->kind == SymbolKind::Operator)
        args(st.args, m.operators[s->index].param_types, term);
      if (s && s->kind == SymbolKind::Task) args(st.args, m.tasks[s->index].param_types, term);
    }
    for (const auto& c : st.children) self(c, self);
  };
  for (const auto& f : method.preconditions) formula(f, formula);
  if (method.body) step(*method.body, step);
  return found;
}

}  // namespace

// A method for a task that is not declared: a close task name is suggested by report_unknown;
// otherwise the fix is to declare the task, with the parameter types the method's body needs.
void Analyzer::report_unknown_task(const Method& method) {
  const ast::MethodDecl& d = *method.decl;
  Diagnostic* diag = report_unknown(d.task, method.module, "task",
                                    [](const Symbol& s) { return s.kind == SymbolKind::Task; });
  if (diag == nullptr || !diag->fixits.empty()) return;
  std::string params;
  bool complete = true;
  for (std::size_t i = 0; i < d.args.size(); ++i) {
    int t = needed_type(m_, d, d.args[i].text);
    complete = complete && t != kNone;
    params +=
        (i ? ", " : "") + d.args[i].text + ": " + (t == kNone ? "Type" : m_.types[t].name.str());
  }
  const std::string declaration = "task " + d.task.text + "(" + params + ");";
  if (!complete) {
    diag->note("no task of this name is declared: declare it, as in " + declaration);
    return;
  }
  diag->note("no task of this name is declared: declare it before the method: " + declaration);
  diag->fix({method.range.file, method.range.begin, method.range.begin}, declaration + "\n\n");
}

const Symbol* Analyzer::lookup(const ast::Name& name, uint32_t module, SymbolKind kind,
                               bool report) {
  auto it = m_.symbols.find(name.text);
  if (it != m_.symbols.end() && program_.visible[module][it->second.module]) {
    if (it->second.kind == kind) return &it->second;
    if (report) {
      sink_
          .report("E0105", name.range,
                  "'" + name.text + "' is " + with_article(to_string(it->second.kind)) + ", not " +
                      with_article(to_string(kind)))
          .note("declared here", it->second.range);
    }
    return nullptr;
  }
  if (report) {
    report_unknown(name, module, to_string(kind),
                   [kind](const Symbol& s) { return s.kind == kind; });
  }
  return nullptr;
}

int Analyzer::resolve_type(const ast::Name& name, uint32_t module) {
  const Symbol* s = lookup(name, module, SymbolKind::Type);
  if (!s) return kNone;
  set_flag(m_.types[s->index].used);
  return s->index;
}

void Analyzer::resolve_types() {
  for (uint32_t mod = 0; mod < program_.modules.size(); ++mod) {
    for (const auto& decl : program_.modules[mod].decls) {
      const auto* t = as<ast::TypeDecl>(decl);
      if (!t || !t->parent) continue;
      const Symbol* self = m_.find(t->name.text);
      if (!self || self->kind != SymbolKind::Type || self->range.begin != t->name.range.begin)
        continue;
      int parent = resolve_type(*t->parent, mod);
      Type& type = m_.types[self->index];
      if (parent == kNone) continue;
      if (type.is_enum) {
        sink_.report("E0204", t->parent->range, "an enumerated type cannot have a parent type");
        continue;
      }
      if (m_.is_subtype(parent, self->index)) {
        sink_.report("E0204", t->parent->range,
                     "type '" + type.name + "' would be its own ancestor");
        continue;
      }
      if (type.is_kind != m_.types[parent].is_kind) {
        sink_.report("E0204", t->parent->range,
                     type.is_kind ? "an agent kind must extend another kind, not the type '" +
                                        m_.types[parent].name + "'"
                                  : "a type cannot extend the agent kind '" +
                                        m_.types[parent].name + "'; declare it with 'kind'");
        continue;
      }
      type.parent = parent;
    }
  }
}

void Analyzer::resolve_operator(Operator& op) {
  for (const auto& param : op.decl->params)
    op.param_types.push_back(resolve_type(param.type, op.module));
  for (const auto& who : op.decl->performers) {
    auto it = std::find_if(op.decl->params.begin(), op.decl->params.end(),
                           [&](const ast::Param& p) { return p.name.text == who.text; });
    if (it == op.decl->params.end()) {
      sink_
          .report("E0301", who.range,
                  "'" + who.text + "' is not a parameter of operator '" + op.decl->name.text + "'")
          .note("name the parameter that is the performing agent, as in `by a` for (a: Arm, ...)");
      continue;
    }
    int index = static_cast<int>(it - op.decl->params.begin());
    int type = op.param_types[index];
    if (type != kNone && !m_.types[type].is_kind) {
      sink_
          .report("E0301", who.range,
                  "performer '" + who.text + "' has type '" + m_.types[type].name +
                      "', which is not an agent kind")
          .note("declare agent kinds with `kind`, as in `kind Arm : Agent;`");
      continue;
    }
    op.performers.push_back(index);
  }
}

void Analyzer::resolve_signatures() {
  for_each(m_.predicates.size(), [&](Analyzer& a, std::size_t i) {
    Predicate& p = m_.predicates[i];
    for (const auto& param : p.decl->params)
      p.params.push_back(a.resolve_type(param.type, p.module));
    if (p.decl->value_type) p.value_type = a.resolve_type(*p.decl->value_type, p.module);
  });
  for_each(m_.tasks.size(), [&](Analyzer& a, std::size_t i) {
    Task& t = m_.tasks[i];
    for (const auto& param : t.decl->params)
      t.param_types.push_back(a.resolve_type(param.type, t.module));
  });
  for_each(m_.operators.size(),
           [&](Analyzer& a, std::size_t i) { a.resolve_operator(m_.operators[i]); });
  for (auto& method : m_.methods) {
    auto it = m_.symbols.find(method.decl->task.text);
    if (it == m_.symbols.end()) {
      report_unknown_task(method);
      continue;
    }
    const Symbol* s = lookup(method.decl->task, method.module, SymbolKind::Task);
    if (!s) continue;
    method.task = s->index;
    m_.tasks[s->index].methods.push_back(static_cast<int>(&method - m_.methods.data()));
  }
  for (auto& prob : m_.problems) {
    if (const Symbol* s = lookup(prob.decl->domain, prob.module, SymbolKind::Domain)) {
      prob.domain = s->index;
    }
  }
  // Agents: their kind must be an agent kind; capabilities must be operators they can perform.
  for (const auto& obj : m_.objects) {
    if (!obj.agent) continue;
    if (obj.type != kNone && !m_.types[obj.type].is_kind) {
      sink_
          .report("E0301", obj.agent->kind.range,
                  "agent '" + obj.name + "' has type '" + m_.types[obj.type].name +
                      "', which is not an agent kind")
          .note("declare agent kinds with `kind`, as in `kind Arm : Agent;`");
    }
  }
}

void Analyzer::mark_dropped_uses() {
  const auto& words = dropped_words_;
  const auto& method_tasks = dropped_method_tasks_;
  if (words.empty()) return;
  for (auto& t : m_.types) t.used = t.used || words.count(t.name);
  for (auto& p : m_.predicates) {
    if (!words.count(p.name)) continue;
    p.used = p.added = true;
  }
  for (auto& op : m_.operators) op.reached = op.reached || words.count(op.decl->name.text);
  for (auto& net : m_.networks) {
    for (auto& node : net.nodes) node.queried = node.queried || words.count(node.name);
  }
  for (auto& t : m_.tasks) t.dropped_method = method_tasks.count(t.decl->name.text) > 0;
}

void Analyzer::for_each(std::size_t n, const std::function<void(Analyzer&, std::size_t)>& check) {
  const std::size_t threads = thread_count(options_.threads, n, options_.min_items_per_thread);
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) check(*this, i);
    return;
  }
  std::vector<DiagnosticSink> sinks(threads);
  run_parallel(threads, [&](std::size_t t) {
    Analyzer helper(*root_, sinks[t]);
    for (std::size_t i = n * t / threads; i < n * (t + 1) / threads; ++i) check(helper, i);
  });
  for (auto& s : sinks) sink_.absorb(s);
}

void Analyzer::run(const AnalyzeOptions& options) {
  options_ = options;
  collect();
  resolve_types();
  resolve_signatures();
  check_networks();
  check_bodies();
  mark_dropped_uses();
  if (options.lints) lint();
}

Model analyze(const Program& program, DiagnosticSink& sink, AnalyzeOptions options) {
  Model model;
  Analyzer(program, sink, model).run(options);
  return model;
}

}  // namespace coplan::sema

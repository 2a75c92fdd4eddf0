// Lint pass: warnings about programs that are valid but probably not what was meant. Reported
// only for declarations in the files being checked (the roots), not for imported libraries.
#include <algorithm>
#include <functional>

#include "compiler/sema/analyzer.hpp"

namespace coplan::sema {

namespace {

bool has_operator_call(const Model& m, const ast::Step& s) {
  if (s.kind == ast::Step::Kind::Call) {
    const Symbol* sym = m.find(s.task.text);
    return sym && sym->kind == SymbolKind::Operator;
  }
  return std::any_of(s.children.begin(), s.children.end(),
                     [&](const ast::Step& c) { return has_operator_call(m, c); });
}

void called_tasks(const Model& m, const ast::Step& s, std::vector<int>& out) {
  if (s.kind == ast::Step::Kind::Call) {
    const Symbol* sym = m.find(s.task.text);
    if (sym && sym->kind == SymbolKind::Task) out.push_back(sym->index);
    return;
  }
  for (const auto& c : s.children) called_tasks(m, c, out);
}

// Positive atoms of the top-level conjunction of a formula.
void required_atoms(const ast::Formula& f, std::vector<const ast::Atom*>& out) {
  if (f.kind == ast::Formula::Kind::Atom) out.push_back(&f.atom);
  if (f.kind == ast::Formula::Kind::And) {
    for (const auto& c : f.children) required_atoms(c, out);
  }
}

// Whether `name` occurs as a term of the formula (outside a quantifier that declares it again).
bool mentions(const ast::Term& t, ast::NameText name) {
  if (t.head.text == name) return true;
  return std::any_of(t.args.begin(), t.args.end(),
                     [&](const ast::Term& a) { return mentions(a, name); });
}

bool mentions(const ast::Formula& f, ast::NameText name) {
  for (const auto& v : f.vars) {
    if (v.name.text == name) return false;
  }
  for (const auto& a : f.atom.args) {
    if (mentions(a, name)) return true;
  }
  if (mentions(f.lhs.get(), name) || mentions(f.rhs.get(), name)) return true;
  return std::any_of(f.children.begin(), f.children.end(),
                     [&](const ast::Formula& c) { return mentions(c, name); });
}

// Whether the body passes `name` as a performer of an operator: the agent is then the planner's
// choice among the agents that can (least loaded first), not an enumeration of every object.
bool performs(const Model& m, const ast::Step& s, ast::NameText name) {
  if (s.kind == ast::Step::Kind::Call) {
    const Symbol* sym = m.find(s.task.text);
    if (!sym || sym->kind != SymbolKind::Operator) return false;
    for (int p : m.operators[sym->index].performers) {
      const auto u = static_cast<std::size_t>(p);
      if (u < s.args.size() && s.args[u].args.empty() && s.args[u].head.text == name) return true;
    }
    return false;
  }
  return std::any_of(s.children.begin(), s.children.end(),
                     [&](const ast::Step& c) { return performs(m, c, name); });
}

}  // namespace

void Analyzer::lint() {
  std::vector<bool> root(program_.modules.size(), false);
  for (uint32_t r : program_.roots) root[r] = true;

  for (const auto& p : m_.predicates) {
    if (root[p.module] && !p.used) {
      sink_.report("W0101", p.range,
                   std::string(p.value_type == kNone ? "predicate" : "state variable") + " '" +
                       p.name + "' is never used");
    }
  }
  for (const auto& t : m_.types) {
    if (root[t.module] && !t.used && !t.is_kind && t.objects.empty()) {
      sink_.report("W0101", t.range, "type '" + t.name + "' is never used");
    }
  }
  for (std::size_t i = 0; i < m_.methods.size(); ++i) {
    const Method& method = m_.methods[i];
    if (!root[method.module]) continue;
    for (std::size_t v = 0; v < method.decl->vars.size(); ++v) {
      if (v < method_var_used_[i].size() && !method_var_used_[i][v]) {
        const auto& var = method.decl->vars[v];
        sink_.report("W0101", var.name.range, "variable '" + var.name.text + "' is never used");
      }
    }
  }
  // Method variables that no precondition binds: each object of the type is tried in turn, and
  // the subtasks planned again for it (docs/planner.md, "Search").
  for (std::size_t i = 0; i < m_.methods.size(); ++i) {
    const Method& method = m_.methods[i];
    if (!root[method.module]) continue;
    const auto& decl = *method.decl;
    for (std::size_t v = 0; v < decl.vars.size(); ++v) {
      const auto& var = decl.vars[v];
      if (v >= method_var_used_[i].size() || !method_var_used_[i][v]) continue;  // W0101
      const auto name = var.name.text;
      if (std::any_of(decl.preconditions.begin(), decl.preconditions.end(),
                      [&](const ast::Formula& f) { return mentions(f, name); }))
        continue;
      if (decl.body && performs(m_, *decl.body, name)) continue;
      sink_
          .report("W0206", var.name.range,
                  "variable '" + name + "' of method '" + decl.name.text +
                      "' is bound by no precondition: every object of type '" + var.type.text +
                      "' is tried in turn")
          .note("the subtasks are planned again for each value, and k such variables over n "
                "objects make n^k bindings; bind it with a precondition (a fact that holds for "
                "the objects it may be), or make it a parameter of the task");
    }
  }
  for (std::size_t i = 0; i < m_.operators.size(); ++i) {
    const Operator& op = m_.operators[i];
    if (!root[op.module]) continue;
    for (std::size_t v = 0; v < op.decl->params.size(); ++v) {
      if (v < operator_param_used_[i].size() && !operator_param_used_[i][v]) {
        const auto& p = op.decl->params[v];
        sink_.report("W0101", p.name.range,
                     "parameter '" + p.name.text + "' of operator '" + op.decl->name.text +
                         "' is never used");
      }
    }
    if (!op.reached) {
      sink_.report("W0203", op.decl->name.range,
                   "operator '" + op.decl->name.text + "' is not used by any method or problem");
    }
  }
  for (const auto& t : m_.tasks) {
    if (root[t.module] && t.methods.empty() && !t.dropped_method) {
      sink_.report("W0201", t.decl->name.range, "task '" + t.decl->name.text + "' has no method")
          .note("add one: method NAME for " + t.decl->name.text + "(...) { do { ... } }");
    }
  }
  // Methods whose preconditions need a fact nothing ever makes true.
  for_each(m_.methods.size(), [&](Analyzer& a, std::size_t i) {
    const Method& method = m_.methods[i];
    if (!root[method.module]) return;
    std::vector<const ast::Atom*> atoms;
    for (const auto& f : method.decl->preconditions) required_atoms(f, atoms);
    for (const ast::Atom* atom : atoms) {
      const Symbol* s = m_.find(atom->head.text);
      if (!s || s->kind != SymbolKind::Predicate) continue;
      const Predicate& p = m_.predicates[s->index];
      if (p.value_type == kNone && !p.added) {
        a.sink_.report("W0202", atom->range,
                       "method '" + method.decl->name.text +
                           "' can never apply: no effect and no initial fact makes '" + p.name +
                           "' true");
        break;
      }
    }
  });
  // Decomposition cycles through methods that call no operator: they recurse without progress.
  std::vector<std::vector<int>> calls(m_.methods.size());  // tasks called by such methods
  for_each(m_.methods.size(), [&](Analyzer&, std::size_t i) {
    const Method& method = m_.methods[i];
    if (method.task == kNone || !method.decl->body || !method.decl->preconditions.empty()) return;
    if (has_operator_call(m_, *method.decl->body)) return;
    called_tasks(m_, *method.decl->body, calls[i]);
  });
  std::vector<std::vector<std::pair<int, int>>> edges(m_.tasks.size());  // task -> (task, method)
  for (std::size_t i = 0; i < m_.methods.size(); ++i) {
    for (int t : calls[i]) edges[m_.methods[i].task].emplace_back(t, static_cast<int>(i));
  }
  std::vector<int> state(m_.tasks.size(), 0);
  std::vector<int> via;
  std::function<void(int)> visit = [&](int t) {
    state[t] = 1;
    for (auto [next, method] : edges[t]) {
      if (state[next] == 1) {
        const Method& m = m_.methods[method];
        if (root[m.module]) {
          sink_
              .report("W0204", m.decl->name.range,
                      "method '" + m.decl->name.text + "' can decompose '" +
                          m_.tasks[next].decl->name.text +
                          "' into itself without performing any operator")
              .note("add a precondition or an operator so that the recursion makes progress");
        }
        continue;
      }
      if (state[next] == 0) visit(next);
    }
    state[t] = 2;
  };
  for (std::size_t t = 0; t < m_.tasks.size(); ++t) {
    if (state[t] == 0) visit(static_cast<int>(t));
  }
  // Networks: nodes never queried, outcomes that can never be chosen.
  for (const auto& net : m_.networks) {
    if (!root[net.module]) continue;
    for (const auto& node : net.nodes) {
      if (!node.queried) {
        sink_.report(
            "W0301", node.decl->name.range,
            "node '" + net.name + "." + node.name + "' is never queried nor used as evidence");
      }
    }
  }
  for_each(m_.networks.size(), [&](Analyzer& a, std::size_t i) {
    const Network& net = m_.networks[i];
    for (const auto& node : net.nodes) {
      if (!node.cpt || node.cpt->rows.empty()) continue;
      bool root_table = false;
      for (uint32_t r : program_.roots) {
        if (node.cpt->range.file == program_.modules[r].file) root_table = true;
      }
      if (!root_table) continue;
      for (std::size_t v = 0; v < node.values.size(); ++v) {
        bool possible = std::any_of(
            node.cpt->rows.begin(), node.cpt->rows.end(),
            [&](const ast::CptRow& r) { return v < r.values.size() && r.values[v] > 0; });
        if (!possible) {
          a.sink_
              .report("W0302", node.cpt->node.range,
                      "outcome '" + node.values[v] + "' of " + net.name + "." + node.name +
                          " has probability 0 in every row")
              .note("methods or variants for '" + node.values[v] + "' can never be chosen");
        }
      }
    }
  });
}

}  // namespace coplan::sema

#include "compiler/ast/dump.hpp"

#include <string>

namespace coplan::ast {

const Name* declared_name(const Decl& decl) {
  return std::visit(
      [](const auto& d) -> const Name* {
        using T = std::decay_t<decltype(d)>;
        if constexpr (std::is_same_v<T, ObjectDecl>) {
          return d.names.empty() ? nullptr : &d.names.front();
        } else if constexpr (std::is_same_v<T, ImportDecl> || std::is_same_v<T, InitBlock>) {
          return nullptr;
        } else if constexpr (std::is_same_v<T, CptDecl>) {
          return &d.node;
        } else {
          return &d.name;
        }
      },
      decl.node);
}

std::string to_string(const Term& t) {
  std::string s = t.head.text;
  if (!t.is_call) return s;
  s += "(";
  for (std::size_t i = 0; i < t.args.size(); ++i) s += (i ? ", " : "") + to_string(t.args[i]);
  return s + ")";
}

namespace {

std::string atom_string(const Atom& a) {
  return to_string(Term{a.head, a.args, a.is_call, a.range});
}

std::string params_string(const List<Param>& ps) {
  std::string s;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    s += (i ? ", " : "") + ps[i].name.text + ": " + ps[i].type.text;
  }
  return s;
}

}  // namespace

namespace {

int precedence(const Formula& f) {
  if (f.kind == Formula::Kind::Or) return 1;
  if (f.kind == Formula::Kind::And) return 2;
  return 3;
}

// The one printer of formulas, in either syntax.
class FormulaPrinter {
 public:
  explicit FormulaPrinter(FormulaSyntax syntax) : source_(syntax == FormulaSyntax::Source) {}

  std::string print(const Formula& f) const {
    using K = Formula::Kind;
    switch (f.kind) {
      case K::True:
        return "true";
      case K::False:
        return "false";
      case K::Atom:
        return atom_string(f.atom);
      case K::Equal:
      case K::NotEqual: {
        const char* op = f.kind == K::Equal ? "==" : "!=";
        if (source_) return to_string(f.lhs) + " " + op + " " + to_string(f.rhs);
        return std::string("(") + op + " " + to_string(f.lhs) + " " + to_string(f.rhs) + ")";
      }
      case K::Not:
        return source_ ? "not " + operand(f.children[0], 3) : list("not", f);
      case K::And:
      case K::Or: {
        const char* op = f.kind == K::And ? "and" : "or";
        if (!source_) return list(op, f);
        // A nested conjunction or disjunction was written in parentheses (the parser makes one
        // node of `a and b and c`): it keeps them, so that the text parses to the same tree.
        std::string s;
        for (std::size_t i = 0; i < f.children.size(); ++i)
          s += (i ? std::string(" ") + op + " " : "") + operand(f.children[i], precedence(f) + 1);
        return s;
      }
      case K::Forall:
      case K::Exists: {
        std::string head = std::string(f.kind == K::Forall ? "forall" : "exists") + " (" +
                           params_string(f.vars) + ") ";
        if (source_) return head + operand(f.children[0], 3);
        return "(" + head + print(f.children[0]) + ")";
      }
    }
    return "?";
  }

 private:
  // `f` as an operand that binds at least as tightly as `min_precedence`.
  std::string operand(const Formula& f, int min_precedence) const {
    std::string s = print(f);
    return precedence(f) < min_precedence ? "(" + s + ")" : s;
  }

  std::string list(const char* op, const Formula& f) const {
    std::string s = std::string("(") + op;
    for (const auto& c : f.children) s += " " + print(c);
    return s + ")";
  }

  bool source_;
};

}  // namespace

std::string to_string(const Formula& f, FormulaSyntax syntax) {
  return FormulaPrinter(syntax).print(f);
}

namespace {

class Dumper {
 public:
  Dumper(const SourceManager& sm, std::ostream& out) : sm_(sm), out_(out) {}

  void module(const Module& m) {
    out_ << "module " << sm_.file(m.file).path << "\n";
    for (const auto& d : m.decls) decl(d);
  }

 private:
  std::string at(const SourceRange& r) const {
    SourceLocation b = sm_.location(r.file, r.begin);
    SourceLocation e = sm_.location(r.file, sm_.significant_end(r));
    return " @" + std::to_string(b.line) + ":" + std::to_string(b.column) + "-" +
           std::to_string(e.line) + ":" + std::to_string(e.column);
  }

  void line(int depth, const std::string& text, const SourceRange& r) {
    out_ << std::string(2 * depth, ' ') << text << at(r) << "\n";
  }

  void effect(int depth, const Effect& e) {
    using K = Effect::Kind;
    switch (e.kind) {
      case K::Add:
        line(depth, "add " + atom_string(e.atom), e.range);
        break;
      case K::Delete:
        line(depth, "delete " + atom_string(e.atom), e.range);
        break;
      case K::Assign:
        line(depth, "assign " + atom_string(e.atom) + " = " + to_string(e.value), e.range);
        break;
      case K::When:
        line(depth, "when " + to_string(e.condition), e.range);
        for (const auto& b : e.body) effect(depth + 1, b);
        break;
      case K::Forall:
        line(depth, "forall (" + params_string(e.vars) + ")", e.range);
        for (const auto& b : e.body) effect(depth + 1, b);
        break;
    }
  }

  static std::string query_string(const BnQuery& q) {
    std::string s = q.network.text + "." + q.node.text + " given";
    for (std::size_t i = 0; i < q.evidence.size(); ++i) {
      s += (i ? ", " : " ") + q.evidence[i].node.text + " = " + to_string(q.evidence[i].value);
    }
    return s;
  }

  void step(int depth, const Step& s) {
    if (s.kind == Step::Kind::Call) {
      std::string args;
      for (std::size_t i = 0; i < s.args.size(); ++i)
        args += (i ? ", " : "") + to_string(s.args[i]);
      line(depth, "call " + s.task.text + "(" + args + ")", s.range);
      return;
    }
    line(depth, s.kind == Step::Kind::Parallel ? "parallel" : "sequence", s.range);
    for (const auto& c : s.children) step(depth + 1, c);
  }

  static std::string names_string(const List<Name>& ns) {
    std::string s;
    for (std::size_t i = 0; i < ns.size(); ++i) s += (i ? ", " : "") + ns[i].text;
    return s;
  }

  void cpt(int depth, const CptDecl& c) {
    line(depth,
         "cpt " + (c.network ? c.network->text + "." : "") + c.node.text +
             (c.counts ? " counts" : " probabilities"),
         c.range);
    for (const auto& r : c.rows) {
      std::string vals;
      for (std::size_t i = 0; i < r.value_ranges.size(); ++i) {
        SourceRange v = r.value_ranges[i];
        vals += (i ? ", " : "") + sm_.file(v.file).text.substr(v.begin, v.end - v.begin);
      }
      line(depth + 1, "row " + names_string(r.key) + (r.key.empty() ? "" : " : ") + vals, r.range);
    }
  }

  void fact(int depth, const Fact& f) {
    line(depth,
         std::string(f.negated ? "fact not " : "fact ") + atom_string(f.atom) +
             (f.value ? " = " + to_string(*f.value) : ""),
         f.range);
  }

  void decl(const Decl& d) {
    if (!d.doc.empty()) {
      std::string doc = d.doc;
      for (auto& c : doc) c = c == '\n' ? '|' : c;
      out_ << "  doc \"" << doc << "\"\n";
    }
    std::visit([&](const auto& n) { node(n, d.range); }, d.node);
  }

  void node(const ImportDecl& n, const SourceRange& r) { line(1, "import \"" + n.path + "\"", r); }
  void node(const DomainDecl& n, const SourceRange& r) { line(1, "domain " + n.name.text, r); }
  void node(const TypeDecl& n, const SourceRange& r) {
    std::string s = (n.is_kind ? "kind " : "type ") + n.name.text;
    if (n.parent) s += " : " + n.parent->text;
    if (n.is_enum) s += " = {" + names_string(n.values) + "}";
    line(1, s, r);
  }
  void node(const ObjectDecl& n, const SourceRange& r) {
    line(1, "object " + names_string(n.names) + " : " + n.type.text, r);
  }
  void node(const AgentDecl& n, const SourceRange& r) {
    line(1,
         "agent " + n.name.text + " : " + n.kind.text +
             (n.has_capabilities ? " can " + names_string(n.capabilities) : ""),
         r);
  }
  void node(const PredicateDecl& n, const SourceRange& r) {
    line(1,
         (n.value_type ? "state " : "predicate ") + n.name.text + "(" + params_string(n.params) +
             ")" + (n.value_type ? " : " + n.value_type->text : ""),
         r);
  }
  void node(const OperatorDecl& n, const SourceRange& r) {
    line(1,
         "operator " + n.name.text + "(" + params_string(n.params) + ") by " +
             names_string(n.performers),
         r);
    for (const auto& p : n.preconditions) line(2, "pre " + to_string(p), p.range);
    for (const auto& e : n.effects) effect(2, e);
    if (n.duration) line(2, "duration " + n.duration->text, n.duration->range);
    if (n.attempts) line(2, "attempts " + n.attempts->text, n.attempts->range);
    if (n.variant) {
      line(2,
           "variant " + query_string(n.variant->query) +
               (n.variant->among.empty() ? "" : " among {" + names_string(n.variant->among) + "}"),
           n.variant->range);
      if (n.variant->threshold) {
        line(3, "threshold " + n.variant->threshold->text, n.variant->threshold->range);
      }
    }
  }
  void node(const TaskDecl& n, const SourceRange& r) {
    line(1, "task " + n.name.text + "(" + params_string(n.params) + ")", r);
    if (n.choose) line(2, "choose " + query_string(*n.choose), n.choose->range);
    if (n.threshold) line(2, "threshold " + n.threshold->text, n.threshold->range);
  }
  void node(const MethodDecl& n, const SourceRange& r) {
    line(1,
         "method " + n.name.text + " for " + n.task.text + "(" + names_string(n.args) + ")" +
             (n.case_value ? " case " + n.case_value->text : ""),
         r);
    if (!n.vars.empty()) out_ << "    vars " << params_string(n.vars) << "\n";
    for (const auto& p : n.preconditions) line(2, "pre " + to_string(p), p.range);
    if (n.body) step(2, *n.body);
  }
  void node(const BnDecl& n, const SourceRange& r) {
    line(1, "bn " + n.name.text, r);
    for (const auto& node : n.nodes) {
      std::string s =
          "node " + node.name.text +
          (node.type ? " : " + node.type->text : " {" + names_string(node.values) + "}");
      if (!node.parents.empty()) s += " given " + names_string(node.parents);
      line(2, s, node.range);
    }
    for (const auto& c : n.cpts) cpt(2, c);
  }
  void node(const CptDecl& n, const SourceRange&) { cpt(1, n); }
  void node(const InitBlock& n, const SourceRange& r) {
    line(1, "init", r);
    for (const auto& f : n.facts) fact(2, f);
  }
  void node(const ProblemDecl& n, const SourceRange& r) {
    line(1, "problem " + n.name.text + " for " + n.domain.text, r);
    for (const auto& o : n.objects) {
      out_ << "    object " << names_string(o.names) << " : " << o.type.text << "\n";
    }
    for (const auto& a : n.agents)
      out_ << "    agent " << a.name.text << " : " << a.kind.text << "\n";
    for (const auto& f : n.init) fact(2, f);
    if (n.tasks) step(2, *n.tasks);
  }

  const SourceManager& sm_;
  std::ostream& out_;
};

}  // namespace

void dump(const SourceManager& sm, const Module& module, std::ostream& out) {
  Dumper(sm, out).module(module);
}

}  // namespace coplan::ast

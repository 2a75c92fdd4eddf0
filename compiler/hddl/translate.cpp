#include "compiler/hddl/translate.hpp"

#include <algorithm>
#include <functional>
#include <set>
#include <unordered_map>

#include "compiler/hddl/parser.hpp"
#include "compiler/support/file_io.hpp"

namespace coplan::hddl {

namespace {

// Words a Coplan name cannot be: reserved words, and keywords, which would read as the start of
// a declaration or clause.
const std::set<std::string> kCoplanWords = {
    "not",       "and",      "or",        "forall",  "exists",        "true",
    "false",     "when",     "import",    "domain",  "type",          "kind",
    "object",    "agent",    "predicate", "state",   "operator",      "task",
    "method",    "bn",       "cpt",       "init",    "problem",       "pre",
    "effect",    "duration", "attempts",  "variant", "vars",          "do",
    "parallel",  "sequence", "by",        "for",     "case",          "choose",
    "threshold", "given",    "among",     "can",     "probabilities", "counts",
    "tasks",     "node"};

constexpr int kObject = 0;  // the type index of HDDL's root type `object`

struct TypeInfo {
  std::string name;  // HDDL
  int parent = -1;   // -1 only for `object`
  SourceRange range;
};

struct ParamTypes {
  std::vector<std::vector<int>> declared;  // per parameter: its declared types (either: several)
  std::vector<int> types;                  // per parameter: the Coplan type (widened)
  SourceRange range;
};

struct Var {
  std::string hddl, coplan;
  int type = kObject;         // Coplan type
  std::vector<int> declared;  // HDDL types; the variable is of one of them
};

class Translator {
 public:
  Translator(const Domain& d, const Problem& p, DiagnosticSink& sink) : d_(d), p_(p), sink_(sink) {}

  std::optional<Translation> run() {
    if (!p_.domain.text.empty() && p_.domain.text != d_.name.text) {
      error("E0907", p_.domain.range,
            "the problem is for domain '" + p_.domain.text + "', not '" + d_.name.text + "'")
          .note("the domain file defines '" + d_.name.text + "'", d_.name.range);
      return std::nullopt;
    }
    declare_types();
    declare_objects();
    declare_signatures();
    if (failed_) return std::nullopt;
    assign_names();
    // Widen parameter types until every use fits (the first pass also checks names and arities).
    for (checking_ = true;; checking_ = false) {
      changed_ = false;
      walk_domain();
      if (failed_) return std::nullopt;
      if (!changed_) break;
    }
    emit();
    return std::move(out_);
  }

 private:
  Diagnostic& error(std::string_view code, SourceRange r, std::string message) {
    failed_ = true;
    return sink_.report(code, r, std::move(message));
  }

  // ---- Names -----------------------------------------------------------------------------------

  static std::string base_name(const std::string& hddl) {
    std::string s = hddl;
    if (!s.empty() && s[0] == '?') s.erase(0, 1);
    for (char& c : s) {
      if (c == '-') c = '_';
    }
    return s;
  }
  std::string global_name(NameMap& map, const std::string& hddl) {
    if (auto it = map.to_coplan.find(hddl); it != map.to_coplan.end()) return it->second;
    std::string s = base_name(hddl);
    if (kCoplanWords.count(s)) s += "_";
    std::string candidate = s;
    for (int n = 2; used_.count(candidate); ++n) candidate = s + "_" + std::to_string(n);
    used_.insert(candidate);
    map.to_coplan[hddl] = candidate;
    map.to_hddl[candidate] = hddl;
    return candidate;
  }
  // A name the translation adds (it starts with a letter no HDDL name can give it otherwise:
  // HDDL names never contain two underscores in a row after the translation's prefix).
  std::string added_name(const std::string& want) {
    std::string candidate = want;
    for (int n = 2; used_.count(candidate); ++n) candidate = want + "_" + std::to_string(n);
    used_.insert(candidate);
    return candidate;
  }
  // A variable's name: unique among the names in scope and never a global name.
  std::string local_name(const std::string& hddl, const std::vector<Var>& scope) {
    std::string s = base_name(hddl);
    if (kCoplanWords.count(s)) s += "_";
    auto taken = [&](const std::string& c) {
      if (used_.count(c)) return true;
      return std::any_of(scope.begin(), scope.end(), [&](const Var& v) { return v.coplan == c; });
    };
    std::string candidate = s;
    for (int n = 2; taken(candidate); ++n) candidate = s + "_" + std::to_string(n);
    return candidate;
  }
  std::string fresh(const char* prefix) {
    return "_" + std::string(prefix) + std::to_string(++fresh_);
  }

  // ---- Types -----------------------------------------------------------------------------------

  int type_index(const std::string& name) const {
    auto it = type_ids_.find(name);
    return it == type_ids_.end() ? -1 : it->second;
  }
  bool is_sub(int a, int b) const {  // a is b or below it
    for (int t = a; t >= 0; t = types_[t].parent) {
      if (t == b) return true;
    }
    return false;
  }
  int join(int a, int b) const {
    for (int t = a; t >= 0; t = types_[t].parent) {
      if (is_sub(b, t)) return t;
    }
    return kObject;
  }
  int join_all(const std::vector<int>& ts) const {
    if (ts.empty()) return kObject;
    int j = ts[0];
    for (int t : ts) j = join(j, t);
    return j;
  }
  bool within(int type, const std::vector<int>& declared) const {
    if (declared.empty()) return true;
    return std::any_of(declared.begin(), declared.end(), [&](int d) { return is_sub(type, d); });
  }

  void declare_types() {
    types_.push_back({"object", -1, {}});
    type_ids_["object"] = kObject;
    auto add = [&](const Name& n) {
      if (type_index(n.text) < 0) {
        type_ids_[n.text] = static_cast<int>(types_.size());
        types_.push_back({n.text, kObject, n.range});
      }
      return type_index(n.text);
    };
    std::vector<bool> has_parent(1, true);
    for (const auto& t : d_.types) {
      if (t.supertypes.size() > 1) {
        error("E0902", t.supertypes[1].range,
              "type '" + t.name.text + "' has several supertypes (either): not supported")
            .note("every type has one supertype in Coplan; give the type one supertype");
        add(t.name);  // declared all the same, so its uses are not reported as unknown
        continue;
      }
      int id = add(t.name);
      if (id == kObject) {
        if (!t.supertypes.empty() && t.supertypes[0].text != "object") {
          error("E0906", t.name.range, "the root type 'object' cannot have a supertype");
        }
        continue;
      }
      int parent = t.supertypes.empty() ? kObject : add(t.supertypes[0]);
      has_parent.resize(types_.size(), false);
      if (has_parent[id] && types_[id].parent != parent) {
        error("E0902", t.name.range,
              "type '" + t.name.text + "' is declared with two supertypes, '" +
                  types_[types_[id].parent].name + "' and '" + types_[parent].name +
                  "': not supported")
            .note("every type has one supertype in Coplan");
        continue;
      }
      types_[id].parent = parent;
      has_parent[id] = true;
      types_[id].range = t.name.range;
    }
    // Cycles: a type that reaches itself through its supertypes.
    for (std::size_t i = 1; i < types_.size(); ++i) {
      int t = types_[i].parent;
      for (std::size_t steps = 0; t >= 0 && steps <= types_.size(); ++steps) {
        if (t == static_cast<int>(i)) {
          error("E0906", types_[i].range, "type '" + types_[i].name + "' is its own supertype")
              .note("the supertypes of a type must end at 'object'");
          types_[i].parent = kObject;
          break;
        }
        t = types_[t].parent;
      }
    }
  }

  std::vector<int> type_list(const std::vector<Name>& names) {
    std::vector<int> out;
    for (const auto& n : names) {
      int t = type_index(n.text);
      if (t < 0) {
        if (reported_types_.insert((uint64_t{n.range.file} << 32) | n.range.begin).second) {
          error("E0903", n.range, "unknown type '" + n.text + "'")
              .note("declare it in the domain's (:types ...)");
        }
        t = kObject;
      }
      out.push_back(t);
    }
    return out;
  }

  void declare_object(const TypedName& o, bool constant) {
    if (o.types.size() > 1) {
      error("E0902", o.types[1].range,
            "object '" + o.name.text + "' of several types (either): not supported");
      return;
    }
    int t = type_list(o.types).empty() ? kObject : type_list(o.types)[0];
    auto it = object_ids_.find(o.name.text);
    if (it != object_ids_.end()) {
      Obj& prev = objects_[it->second];
      if (is_sub(t, prev.type)) {
        prev.type = t;
      } else if (!is_sub(prev.type, t)) {
        error("E0906", o.name.range,
              "object '" + o.name.text + "' is declared again with type '" + types_[t].name +
                  "', which is neither above nor below its type '" + types_[prev.type].name + "'")
            .note("first declared here", prev.range);
      }
      return;
    }
    object_ids_[o.name.text] = static_cast<int>(objects_.size());
    objects_.push_back({o.name.text, t, o.name.range, constant});
  }

  void declare_objects() {
    for (const auto& c : d_.constants) declare_object(c, true);
    for (const auto& o : p_.objects) declare_object(o, false);
  }

  void declare_signature(std::unordered_map<std::string, ParamTypes>& table,
                         const std::string& kind, const hddl::Signature& s) {
    if (auto it = table.find(s.name.text); it != table.end()) {
      error("E0905", s.name.range, kind + " '" + s.name.text + "' is declared twice")
          .note("first declared here", it->second.range);
      return;
    }
    ParamTypes sig;
    sig.range = s.name.range;
    for (const auto& p : s.params) {
      sig.declared.push_back(type_list(p.types));
      sig.types.push_back(join_all(sig.declared.back()));
    }
    table[s.name.text] = std::move(sig);
  }

  void declare_signatures() {
    for (const auto& p : d_.predicates) declare_signature(preds_, "predicate", p);
    for (const auto& t : d_.tasks) {
      if (actions_.count(t.name.text)) continue;
      declare_signature(tasks_, "task", t);
    }
    for (const auto& a : d_.actions) {
      hddl::Signature s{a.name, a.params, a.range};
      if (auto it = tasks_.find(a.name.text); it != tasks_.end()) {
        error("E0905", a.name.range, "'" + a.name.text + "' is declared as a task and as an action")
            .note("the task is declared here", it->second.range);
        continue;
      }
      declare_signature(actions_, "action", s);
    }
    std::set<std::string> methods;
    for (const auto& m : d_.methods) {
      if (!methods.insert(m.name.text).second) {
        error("E0905", m.name.range, "method '" + m.name.text + "' is declared twice");
      }
    }
  }

  // ---- Uses: checks and widening -------------------------------------------------------------

  const Var* find_var(const std::vector<Var>& scope, const std::string& name) const {
    for (auto it = scope.rbegin(); it != scope.rend(); ++it) {
      if (it->hddl == name) return &*it;
    }
    return nullptr;
  }

  // The Coplan type of a term; -1 (reported) when it names nothing.
  int term_type(const Term& t, const std::vector<Var>& scope) {
    if (t.variable) {
      if (const Var* v = find_var(scope, t.name.text)) return v->type;
      if (checking_) {
        error("E0903", t.name.range, "unknown variable '" + t.name.text + "'")
            .note("declare it in the :parameters, or in a forall or exists");
      }
      return -1;
    }
    auto it = object_ids_.find(t.name.text);
    if (it == object_ids_.end()) {
      if (checking_) {
        error("E0903", t.name.range, "unknown object '" + t.name.text + "'")
            .note("declare it in the domain's (:constants ...) or the problem's (:objects ...)");
      }
      return -1;
    }
    return objects_[it->second].type;
  }

  void widen(ParamTypes& sig, const std::vector<Term>& args, const std::vector<Var>& scope) {
    for (std::size_t i = 0; i < args.size() && i < sig.types.size(); ++i) {
      int t = term_type(args[i], scope);
      if (t < 0) continue;
      int j = join(sig.types[i], t);
      if (j != sig.types[i]) {
        sig.types[i] = j;
        changed_ = true;
      }
    }
  }

  bool arity(const ParamTypes& sig, const std::string& kind, const Name& name, std::size_t given,
             SourceRange where) {
    if (given == sig.types.size()) return true;
    if (checking_) {
      error("E0904", where,
            kind + " '" + name.text + "' takes " + std::to_string(sig.types.size()) + " argument" +
                (sig.types.size() == 1 ? "" : "s") + ", given " + std::to_string(given))
          .note("declared here", sig.range);
    }
    return false;
  }

  void use_atom(const Atom& a, const std::vector<Var>& scope) {
    auto it = preds_.find(a.predicate.text);
    if (it == preds_.end()) {
      if (checking_) {
        error("E0903", a.predicate.range, "unknown predicate '" + a.predicate.text + "'")
            .note("declare it in the domain's (:predicates ...)");
      }
      return;
    }
    if (!arity(it->second, "predicate", a.predicate, a.args.size(), a.range)) return;
    widen(it->second, a.args, scope);
  }

  std::vector<Var> bind(const std::vector<TypedName>& params, std::vector<Var> scope) {
    for (const auto& p : params) {
      Var v;
      v.hddl = p.name.text;
      v.declared = type_list(p.types);
      v.type = join_all(v.declared);
      v.coplan = local_name(p.name.text, scope);
      scope.push_back(std::move(v));
    }
    return scope;
  }

  void use_formula(const Formula& f, const std::vector<Var>& scope) {
    switch (f.kind) {
      case FormulaKind::True:
        return;
      case FormulaKind::Atom:
        return use_atom(f.atom, scope);
      case FormulaKind::Equal:
        for (const auto& t : f.atom.args) term_type(t, scope);
        return;
      case FormulaKind::Forall:
      case FormulaKind::Exists: {
        auto inner = bind(f.vars, scope);
        for (const auto& c : f.children) use_formula(c, inner);
        return;
      }
      default:
        for (const auto& c : f.children) use_formula(c, scope);
    }
  }

  void use_effect(const Effect& e, const std::vector<Var>& scope) {
    switch (e.kind) {
      case EffectKind::Add:
      case EffectKind::Delete:
        return use_atom(e.atom, scope);
      case EffectKind::Forall: {
        auto inner = bind(e.vars, scope);
        for (const auto& c : e.children) use_effect(c, inner);
        return;
      }
      case EffectKind::When:
        for (const auto& c : e.condition) use_formula(c, scope);
        for (const auto& c : e.children) use_effect(c, scope);
        return;
      case EffectKind::And:
        for (const auto& c : e.children) use_effect(c, scope);
    }
  }

  void use_call(const Subtask& s, const std::vector<Var>& scope) {
    if (auto it = tasks_.find(s.task.text); it != tasks_.end()) {
      if (arity(it->second, "task", s.task, s.args.size(), s.range))
        widen(it->second, s.args, scope);
    } else if (auto a = actions_.find(s.task.text); a != actions_.end()) {
      if (arity(a->second, "action", s.task, s.args.size(), s.range))
        widen(a->second, s.args, scope);
    } else if (checking_) {
      error("E0903", s.task.range, "unknown task or action '" + s.task.text + "'")
          .note("declare it with (:task ...) or (:action ...)");
    } else {
      for (const auto& t : s.args) term_type(t, scope);
    }
  }

  std::vector<Var> action_scope(const Action& a) {
    std::vector<Var> scope = bind(a.params, {});
    const ParamTypes& sig = actions_.at(a.name.text);
    for (std::size_t i = 0; i < scope.size(); ++i) scope[i].type = sig.types[i];
    return scope;
  }

  // A method's variables: the task's arguments take the task's parameter types.
  struct MethodScope {
    std::vector<Var> vars;
    std::vector<std::string> head;        // Coplan names of the head's parameters
    std::vector<std::string> equalities;  // pre: head parameters that repeat or are constants
    std::vector<bool> in_head;            // per method parameter
  };
  std::optional<MethodScope> method_scope(const Method& m) {
    MethodScope ms;
    ms.vars = bind(m.params, {});
    ms.in_head.assign(ms.vars.size(), false);
    auto task = tasks_.find(m.task.text);
    if (task == tasks_.end()) {
      if (checking_) {
        if (actions_.count(m.task.text)) {
          error("E0901", m.task.range,
                "method '" + m.name.text + "' decomposes '" + m.task.text +
                    "', which is an action: methods decompose tasks");
        } else {
          error("E0903", m.task.range, "unknown task '" + m.task.text + "'")
              .note("declare it with (:task " + m.task.text + " :parameters (...))");
        }
      }
      return std::nullopt;
    }
    if (!arity(task->second, "task", m.task, m.task_args.size(), m.task_range)) return std::nullopt;
    for (std::size_t i = 0; i < m.task_args.size(); ++i) {
      const Term& t = m.task_args[i];
      int ttype = task->second.types[i];
      if (t.variable) {
        auto it = std::find_if(ms.vars.begin(), ms.vars.end(),
                               [&](const Var& v) { return v.hddl == t.name.text; });
        if (it == ms.vars.end()) {
          if (checking_) {
            error("E0903", t.name.range, "unknown variable '" + t.name.text + "'")
                .note("declare it in the method's :parameters");
          }
          return std::nullopt;
        }
        std::size_t k = static_cast<std::size_t>(it - ms.vars.begin());
        if (!ms.in_head[k]) {
          ms.in_head[k] = true;
          it->type = ttype;
          ms.head.push_back(it->coplan);
          continue;
        }
      }
      // A repeated variable or a constant: a parameter of its own, equal to it.
      std::string h = fresh("h");
      ms.head.push_back(h);
      int other = term_type(t, ms.vars);
      if (other < 0) return std::nullopt;
      std::string value =
          t.variable ? find_var(ms.vars, t.name.text)->coplan : object_name(t.name.text);
      ms.equalities.push_back(related(ttype, other) ? h + " == " + value : "false");
    }
    return ms;
  }
  bool related(int a, int b) const { return is_sub(a, b) || is_sub(b, a); }

  void walk_domain() {
    for (const auto& a : d_.actions) {
      if (!actions_.count(a.name.text)) continue;
      auto scope = action_scope(a);
      if (a.pre) use_formula(*a.pre, scope);
      if (a.effect) use_effect(*a.effect, scope);
    }
    for (const auto& m : d_.methods) {
      auto ms = method_scope(m);
      if (!ms) continue;
      if (m.pre) use_formula(*m.pre, ms->vars);
      for (const auto& s : m.subtasks) use_call(s, ms->vars);
    }
    std::vector<Var> none;
    if (!p_.htn_params.empty() && checking_) {
      error("E0902", p_.htn_params[0].name.range,
            "parameters of the initial task network are not supported")
          .note("name the objects in the initial tasks instead");
    }
    for (const auto& s : p_.htn) use_call(s, none);
    for (const auto& a : p_.init) use_atom(a, none);
    if (p_.goal) use_formula(*p_.goal, none);
  }

  // ---- Output ----------------------------------------------------------------------------------

  std::string object_name(const std::string& hddl) { return out_.objects.to_coplan.at(hddl); }
  std::string type_name(int t) { return out_.types.to_coplan.at(types_[t].name); }

  std::string term_text(const Term& t, const std::vector<Var>& scope) {
    if (t.variable) return find_var(scope, t.name.text)->coplan;
    return object_name(t.name.text);
  }
  std::string args_text(const std::vector<Term>& args, const std::vector<Var>& scope) {
    std::string s;
    for (std::size_t i = 0; i < args.size(); ++i) s += (i ? ", " : "") + term_text(args[i], scope);
    return s;
  }
  std::string atom_text(const Atom& a, const std::vector<Var>& scope) {
    return out_.predicates.to_coplan.at(a.predicate.text) + "(" + args_text(a.args, scope) + ")";
  }

  // The condition that a variable of Coplan type `type` is of one of its declared HDDL types;
  // empty when its type says so already.
  std::string narrowing(const Var& v) {
    if (within(v.type, v.declared)) return {};
    std::string s;
    for (int d : v.declared) {
      if (!is_sub(d, v.type)) continue;  // an unrelated type holds none of the variable's objects
      std::string y = fresh("y");
      s += (s.empty() ? "" : " or ") + std::string("exists (") + y + ": " + type_name(d) + ") " +
           y + " == " + v.coplan;
    }
    return s.empty() ? "false" : "(" + s + ")";
  }

  std::string params_text(const std::vector<Var>& vars, std::size_t from) {
    std::string s;
    for (std::size_t i = from; i < vars.size(); ++i) {
      s += (i > from ? ", " : "") + vars[i].coplan + ": " + type_name(vars[i].type);
    }
    return s;
  }

  std::string formula_text(const Formula& f, const std::vector<Var>& scope) {
    switch (f.kind) {
      case FormulaKind::True:
        return "true";
      case FormulaKind::Atom:
        return atom_text(f.atom, scope);
      case FormulaKind::Equal: {
        int a = term_type(f.atom.args[0], scope), b = term_type(f.atom.args[1], scope);
        if (!related(a, b)) return "false";
        return "(" + term_text(f.atom.args[0], scope) + " == " + term_text(f.atom.args[1], scope) +
               ")";
      }
      case FormulaKind::Not:
        return "not (" + formula_text(f.children[0], scope) + ")";
      case FormulaKind::And:
      case FormulaKind::Or: {
        if (f.children.empty()) return f.kind == FormulaKind::And ? "true" : "false";
        std::string op = f.kind == FormulaKind::And ? " and " : " or ";
        std::string s;
        for (std::size_t i = 0; i < f.children.size(); ++i)
          s += (i ? op : "") + formula_text(f.children[i], scope);
        return "(" + s + ")";
      }
      case FormulaKind::Imply:
        return "(not (" + formula_text(f.children[0], scope) + ") or " +
               formula_text(f.children[1], scope) + ")";
      case FormulaKind::Forall:
      case FormulaKind::Exists: {
        auto inner = bind(f.vars, scope);
        std::string narrow;
        for (std::size_t i = scope.size(); i < inner.size(); ++i) {
          std::string n = narrowing(inner[i]);
          if (!n.empty()) narrow += (narrow.empty() ? "" : " and ") + n;
        }
        std::string body = formula_text(f.children[0], inner);
        if (!narrow.empty()) {
          body = f.kind == FormulaKind::Forall ? "(not (" + narrow + ") or " + body + ")"
                                               : "(" + narrow + " and " + body + ")";
        }
        return std::string("(") + (f.kind == FormulaKind::Forall ? "forall" : "exists") + " (" +
               params_text(inner, scope.size()) + ") " + body + ")";
      }
    }
    return "true";
  }

  void effect_text(const Effect& e, const std::vector<Var>& scope, const std::string& indent,
                   std::string& out) {
    switch (e.kind) {
      case EffectKind::Add:
        out += indent + atom_text(e.atom, scope) + ";\n";
        return;
      case EffectKind::Delete:
        out += indent + "not " + atom_text(e.atom, scope) + ";\n";
        return;
      case EffectKind::And:
        for (const auto& c : e.children) effect_text(c, scope, indent, out);
        return;
      case EffectKind::When:
        out += indent + "when " + formula_text(e.condition[0], scope) + " {\n";
        effect_text(e.children[0], scope, indent + "  ", out);
        out += indent + "}\n";
        return;
      case EffectKind::Forall: {
        auto inner = bind(e.vars, scope);
        out += indent + "forall (" + params_text(inner, scope.size()) + ") {\n";
        std::string narrow;
        for (std::size_t i = scope.size(); i < inner.size(); ++i) {
          std::string n = narrowing(inner[i]);
          if (!n.empty()) narrow += (narrow.empty() ? "" : " and ") + n;
        }
        if (narrow.empty()) {
          effect_text(e.children[0], inner, indent + "  ", out);
        } else {
          out += indent + "  when " + narrow + " {\n";
          effect_text(e.children[0], inner, indent + "    ", out);
          out += indent + "  }\n";
        }
        out += indent + "}\n";
        return;
      }
    }
  }

  std::string call_text(const Subtask& s, const std::vector<Var>& scope) {
    if (tasks_.count(s.task.text)) {
      return out_.tasks.to_coplan.at(s.task.text) + "(" + args_text(s.args, scope) + ");";
    }
    std::string args = args_text(s.args, scope);
    return out_.actions.to_coplan.at(s.task.text) + "(" + out_.performer +
           (args.empty() ? "" : ", " + args) + ");";
  }

  void assign_names() {
    // Names: every kind in one name space, in the order of the files.
    for (const auto& t : types_) global_name(out_.types, t.name);
    for (const auto& o : objects_) global_name(out_.objects, o.name);
    for (const auto& p : d_.predicates) global_name(out_.predicates, p.name.text);
    for (const auto& t : d_.tasks) {
      if (tasks_.count(t.name.text)) global_name(out_.tasks, t.name.text);
    }
    for (const auto& a : d_.actions) global_name(out_.actions, a.name.text);
    for (const auto& m : d_.methods) global_name(out_.methods, m.name.text);
    domain_ = added_name(base_name(d_.name.text) +
                         (kCoplanWords.count(base_name(d_.name.text)) ? "_" : ""));
    out_.problem = added_name(base_name(p_.name.text) +
                              (kCoplanWords.count(base_name(p_.name.text)) ? "_" : ""));
    kind_ = added_name("performer");
    out_.performer = added_name("hddl");
  }

  void emit() {
    const std::string& domain = domain_;
    const std::string& kind = kind_;
    std::string& o = out_.text;
    o += "// Translated from the HDDL domain '" + d_.name.text + "' and problem '" + p_.name.text +
         "' by coplan import-hddl.\n";
    o += "domain " + domain + ";\n\n";
    o += "/// Performs every action of the HDDL domain, one at a time.\n";
    o += "kind " + kind + ";\n";
    o += "agent " + out_.performer + " : " + kind + ";\n\n";
    // Types, parents first.
    std::vector<bool> done(types_.size(), false);
    std::function<void(int)> emit_type = [&](int t) {
      if (done[t]) return;
      done[t] = true;
      if (types_[t].parent >= 0) emit_type(types_[t].parent);
      o += "type " + type_name(t) +
           (types_[t].parent >= 0 ? " : " + type_name(types_[t].parent) : std::string()) + ";\n";
    };
    for (std::size_t t = 0; t < types_.size(); ++t) emit_type(static_cast<int>(t));
    // Every object at the top level, the problem's too: the goal operator names them, and an
    // object declared in a problem is visible in that problem only.
    o += objects_text(true, "");
    o += objects_text(false, "");
    o += "\n";
    for (const auto& p : d_.predicates) {
      const ParamTypes& sig = preds_.at(p.name.text);
      std::vector<Var> scope = bind(p.params, {});
      for (std::size_t i = 0; i < scope.size(); ++i) scope[i].type = sig.types[i];
      o += "predicate " + out_.predicates.to_coplan.at(p.name.text) + "(" + params_text(scope, 0) +
           ");\n";
    }
    o += "\n";
    for (const auto& t : d_.tasks) {
      if (!tasks_.count(t.name.text)) continue;
      const ParamTypes& sig = tasks_.at(t.name.text);
      std::vector<Var> scope = bind(t.params, {});
      for (std::size_t i = 0; i < scope.size(); ++i) scope[i].type = sig.types[i];
      o += "task " + out_.tasks.to_coplan.at(t.name.text) + "(" + params_text(scope, 0) + ");\n";
    }
    o += "\n";
    for (const auto& a : d_.actions) emit_action(a, kind);
    out_.empty_operator = added_name("nothing");
    o += "/// What a method without subtasks does: nothing, so that its task is in the plan.\n";
    o += "operator " + out_.empty_operator + "(_performer: " + kind + ") by _performer {\n}\n\n";
    if (p_.goal) {
      out_.goal_operator = added_name("goal");
      o += "/// The problem's goal, checked after the initial tasks.\n";
      o += "operator " + out_.goal_operator + "(_performer: " + kind + ") by _performer {\n";
      o += "  pre " + formula_text(*p_.goal, {}) + ";\n}\n\n";
    }
    for (const auto& m : d_.methods) emit_method(m);
    o += "problem " + out_.problem + " for " + domain + " {\n";
    o += "  init {\n";
    std::set<std::string> facts;
    for (const auto& a : p_.init) {
      std::string f = atom_text(a, {});
      if (facts.insert(f).second) o += "    " + f + ";\n";
    }
    o += "  }\n  tasks {\n";
    for (const auto& s : p_.htn) o += "    " + call_text(s, {}) + "\n";
    if (p_.goal) o += "    " + out_.goal_operator + "(" + out_.performer + ");\n";
    o += "  }\n}\n";
  }

  std::string objects_text(bool constants, const std::string& indent) {
    std::string s;
    for (std::size_t t = 0; t < types_.size(); ++t) {
      std::string names;
      for (const auto& ob : objects_) {
        if (ob.constant == constants && ob.type == static_cast<int>(t))
          names += (names.empty() ? "" : ", ") + object_name(ob.name);
      }
      if (!names.empty())
        s += indent + "object " + names + " : " + type_name(static_cast<int>(t)) + ";\n";
    }
    return s;
  }

  // A precondition as `pre` clauses, one per conjunct of its top-level `and`s, so the planner
  // checks each as soon as its variables are bound.
  std::string pre_clauses(const Formula& f, const std::vector<Var>& scope) {
    if (f.kind == FormulaKind::True) return {};
    if (f.kind == FormulaKind::And) {
      std::string s;
      for (const auto& c : f.children) s += pre_clauses(c, scope);
      return s;
    }
    return "  pre " + formula_text(f, scope) + ";\n";
  }

  void emit_action(const Action& a, const std::string& kind) {
    std::string& o = out_.text;
    auto scope = action_scope(a);
    std::string performer = "_performer";
    std::string params = params_text(scope, 0);
    o += "operator " + out_.actions.to_coplan.at(a.name.text) + "(" + performer + ": " + kind +
         (params.empty() ? "" : ", " + params) + ") by " + performer + " {\n";
    for (const auto& v : scope) {
      std::string n = narrowing(v);
      if (!n.empty()) o += "  pre " + n + ";\n";
    }
    if (a.pre) o += pre_clauses(*a.pre, scope);
    std::string effects;
    if (a.effect) effect_text(*a.effect, scope, "    ", effects);
    if (!effects.empty()) o += "  effect {\n" + effects + "  }\n";
    o += "}\n\n";
  }

  void emit_method(const Method& m) {
    auto ms = method_scope(m);
    std::string& o = out_.text;
    const std::string& task = out_.tasks.to_coplan.at(m.task.text);
    std::string head;
    for (std::size_t i = 0; i < ms->head.size(); ++i) head += (i ? ", " : "") + ms->head[i];
    o += "method " + out_.methods.to_coplan.at(m.name.text) + " for " + task + "(" + head + ") {\n";
    std::string vars;
    for (std::size_t i = 0; i < ms->vars.size(); ++i) {
      if (ms->in_head[i]) continue;
      vars += (vars.empty() ? "" : ", ") + ms->vars[i].coplan + ": " + type_name(ms->vars[i].type);
    }
    // Fresh head parameters (repeated variables, constants) have the task's parameter types,
    // which the method's head gives them; Coplan declares them through the head alone.
    if (!vars.empty()) o += "  vars " + vars + ";\n";
    for (const auto& e : ms->equalities) o += "  pre " + e + ";\n";
    for (const auto& v : ms->vars) {
      std::string n = narrowing(v);
      if (!n.empty()) o += "  pre " + n + ";\n";
    }
    if (m.pre) o += pre_clauses(*m.pre, ms->vars);
    o += "  do {\n";
    for (const auto& s : m.subtasks) o += "    " + call_text(s, ms->vars) + "\n";
    if (m.subtasks.empty()) o += "    " + out_.empty_operator + "(" + out_.performer + ");\n";
    o += "  }\n}\n\n";
  }

  struct Obj {
    std::string name;
    int type;
    SourceRange range;
    bool constant;
  };

  const Domain& d_;
  const Problem& p_;
  DiagnosticSink& sink_;
  bool failed_ = false, checking_ = true, changed_ = false;
  std::vector<TypeInfo> types_;
  std::unordered_map<std::string, int> type_ids_;
  std::vector<Obj> objects_;
  std::unordered_map<std::string, int> object_ids_;
  std::unordered_map<std::string, ParamTypes> preds_, tasks_, actions_;
  std::set<std::string> used_;
  std::set<uint64_t> reported_types_;  // unknown types are reported once per place
  int fresh_ = 0;
  Translation out_;
  std::string domain_, kind_;  // Coplan names of the domain and the performer's kind
};

}  // namespace

std::optional<Translation> translate(const Domain& domain, const Problem& problem,
                                     DiagnosticSink& sink) {
  return Translator(domain, problem, sink).run();
}

bool read_hddl_file(const std::string& path, SourceManager& sources, DiagnosticSink& sink,
                    uint32_t& file) {
  std::string error;
  auto text = read_text_file(path, error);
  if (!text) {
    file = sources.add(path, "");
    sink.report("E0002", {file, 0, 0}, error);
    return false;
  }
  if (auto bad = find_invalid_utf8(*text)) {
    file = sources.add(path, "");
    sink.report("E0003", {file, 0, 0},
                "the file is not valid UTF-8 text (byte " + std::to_string(*bad) + ")");
    return false;
  }
  if (auto nul = text->find('\0'); nul != std::string::npos) {
    file = sources.add(path, std::move(*text));
    auto at = static_cast<uint32_t>(nul);
    sink.report("E0003", {file, at, at + 1}, "the file contains a NUL byte");
    return false;
  }
  file = sources.add(path, std::move(*text));
  return true;
}

static void parse_and_translate(ImportResult& r, uint32_t df, uint32_t pf) {
  r.domain = parse_domain(r.sources, df, r.diagnostics);
  r.problem = parse_problem(r.sources, pf, r.diagnostics);
  if (!r.domain || !r.problem) return;
  r.translation = translate(*r.domain, *r.problem, r.diagnostics);
}

ImportResult import_files(const std::string& domain_path, const std::string& problem_path) {
  ImportResult r;
  uint32_t df = 0, pf = 0;
  bool dok = read_hddl_file(domain_path, r.sources, r.diagnostics, df);
  bool pok = read_hddl_file(problem_path, r.sources, r.diagnostics, pf);
  if (!dok || !pok) {
    for (const auto& d : r.diagnostics.diagnostics()) r.io_error |= d.code == "E0002";
    return r;
  }
  parse_and_translate(r, df, pf);
  return r;
}

ImportResult import_texts(const std::string& domain_path, std::string domain_text,
                          const std::string& problem_path, std::string problem_text) {
  ImportResult r;
  uint32_t df = r.sources.add(domain_path, std::move(domain_text));
  uint32_t pf = r.sources.add(problem_path, std::move(problem_text));
  for (uint32_t f : {df, pf}) {
    const std::string& text = r.sources.file(f).text;
    if (find_invalid_utf8(text)) {
      r.diagnostics.report("E0003", {f, 0, 0}, "the text is not valid UTF-8");
      return r;
    }
  }
  parse_and_translate(r, df, pf);
  return r;
}

}  // namespace coplan::hddl

#include "compiler/hddl/verify.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

namespace coplan::hddl {

namespace {

struct PlanLine {
  int id = -1;
  std::string name;
  std::vector<std::string> args;
  std::string method;  // abstract tasks only
  std::vector<int> subtasks;
  bool abstract = false;
  SourceRange range;
};

struct Failure {
  std::string code, message;
  SourceRange range;
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

class Verifier {
 public:
  Verifier(const Domain& d, const Problem& p, const SourceManager& sm, uint32_t file)
      : d_(d), p_(p), text_(sm.file(file).text), file_(file) {}

  std::optional<Failure> run(VerifyResult& result) {
    if (auto f = read()) return f;
    result.actions = static_cast<int>(order_.size());
    result.tasks = 0;
    for (const auto& [id, l] : lines_) result.tasks += l.abstract;
    setup();
    if (auto f = simulate()) return f;
    if (auto f = check_tree()) return f;
    if (p_.goal && !holds(*p_.goal, {}, states_.back())) {
      return Failure{"E0909", "the goal does not hold after the last action", end_range_};
    }
    return std::nullopt;
  }

 private:
  using Binding = std::map<std::string, std::string>;
  using State = std::set<std::string>;

  // ---- Reading -------------------------------------------------------------------------------

  static bool whole(const std::string& s, int& out) {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), ::isdigit)) return false;
    out = std::stoi(s);
    return true;
  }

  Failure malformed(SourceRange r, std::string m) { return {"E0908", std::move(m), r}; }

  std::optional<Failure> read() {
    std::size_t at = 0;
    bool started = false, ended = false, root_seen = false;
    SourceRange last{file_, 0, 0};
    while (at <= text_.size() && !ended) {
      std::size_t nl = text_.find('\n', at);
      if (nl == std::string::npos) nl = text_.size();
      std::string line = text_.substr(at, nl - at);
      SourceRange r{file_, static_cast<uint32_t>(at), static_cast<uint32_t>(nl)};
      std::size_t first = line.find_first_not_of(" \t\r");
      if (first != std::string::npos) {
        r.begin = static_cast<uint32_t>(at + first);
        std::size_t lastc = line.find_last_not_of(" \t\r");
        r.end = static_cast<uint32_t>(at + lastc + 1);
      }
      std::istringstream words(line);
      std::vector<std::string> w;
      for (std::string s; words >> s;) w.push_back(lower(s));
      at = nl + 1;
      if (w.empty() || w[0][0] == ';') continue;
      last = r;
      if (!started) {
        if (w[0] == "==>") started = true;
        continue;
      }
      if (w[0] == "<==") {
        ended = true;
        end_range_ = r;
        break;
      }
      if (w[0] == "root") {
        if (root_seen) return malformed(r, "a second 'root' line");
        root_seen = true;
        root_range_ = r;
        for (std::size_t i = 1; i < w.size(); ++i) {
          int id = 0;
          if (!whole(w[i], id))
            return malformed(r, "expected the ids of the root tasks, found '" + w[i] + "'");
          root_.push_back(id);
        }
        continue;
      }
      PlanLine pl;
      pl.range = r;
      if (!whole(w[0], pl.id)) {
        return malformed(
            r, "expected a line 'ID NAME ARGS...', 'root IDS...' or '<==', found '" + w[0] + "'");
      }
      if (w.size() < 2 || w[1] == "->")
        return malformed(r, "expected a task or action name after the id");
      pl.name = w[1];
      std::size_t i = 2;
      for (; i < w.size() && w[i] != "->"; ++i) pl.args.push_back(w[i]);
      if (i < w.size()) {
        pl.abstract = true;
        if (i + 1 >= w.size()) return malformed(r, "expected the method's name after '->'");
        pl.method = w[i + 1];
        for (std::size_t k = i + 2; k < w.size(); ++k) {
          int id = 0;
          if (!whole(w[k], id))
            return malformed(r, "expected the ids of the subtasks, found '" + w[k] + "'");
          pl.subtasks.push_back(id);
        }
      } else if (root_seen) {
        return malformed(r,
                         "a primitive action after the 'root' line: actions come first, "
                         "decompositions (ID TASK ARGS -> METHOD IDS) after 'root'");
      }
      if (lines_.count(pl.id)) {
        return malformed(r, "id " + std::to_string(pl.id) + " is defined twice");
      }
      if (!pl.abstract) order_.push_back(pl.id);
      lines_[pl.id] = std::move(pl);
    }
    if (!started) return malformed({file_, 0, 0}, "the plan does not start with a '==>' line");
    if (!ended) return malformed(last, "the plan does not end with a '<==' line");
    if (!root_seen) return malformed(end_range_, "the plan has no 'root' line");
    auto check_id = [&](int id, SourceRange r) -> std::optional<Failure> {
      if (!lines_.count(id))
        return malformed(r, "id " + std::to_string(id) + " is not defined in the plan");
      return std::nullopt;
    };
    for (int id : root_) {
      if (auto f = check_id(id, root_range_)) return f;
    }
    for (const auto& [id, l] : lines_) {
      for (int s : l.subtasks) {
        if (auto f = check_id(s, l.range)) return f;
      }
    }
    return std::nullopt;
  }

  // ---- The domain and problem, as the verifier sees them -------------------------------------

  void setup() {
    for (const auto& t : d_.types) {
      if (!t.supertypes.empty()) parent_[t.name.text] = t.supertypes[0].text;
    }
    for (const auto& c : d_.constants) add_object(c);
    for (const auto& o : p_.objects) add_object(o);
    for (const auto& a : d_.actions) actions_[a.name.text] = &a;
    for (const auto& t : d_.tasks) tasks_[t.name.text] = &t;
    for (const auto& m : d_.methods) methods_[m.name.text] = &m;
  }
  void add_object(const TypedName& o) {
    std::string t = o.types.empty() ? "object" : o.types[0].text;
    auto it = object_type_.find(o.name.text);
    if (it == object_type_.end() || is_a_type(t, it->second)) object_type_[o.name.text] = t;
  }
  bool is_a_type(std::string t, const std::string& super) const {
    for (int guard = 0; guard < 10000; ++guard) {
      if (t == super || super == "object") return true;
      auto it = parent_.find(t);
      if (it == parent_.end()) return false;
      t = it->second;
    }
    return false;
  }
  bool of_types(const std::string& object, const std::vector<Name>& types) const {
    auto it = object_type_.find(object);
    if (it == object_type_.end()) return false;
    if (types.empty()) return true;
    return std::any_of(types.begin(), types.end(),
                       [&](const Name& t) { return is_a_type(it->second, t.text); });
  }
  std::vector<std::string> objects_of(const std::vector<Name>& types) const {
    std::vector<std::string> out;
    for (const auto& [o, t] : object_type_) {
      if (of_types(o, types)) out.push_back(o);
    }
    return out;
  }

  std::optional<std::string> value(const Term& t, const Binding& b) const {
    if (!t.variable) return t.name.text;
    auto it = b.find(t.name.text);
    if (it == b.end()) return std::nullopt;
    return it->second;
  }
  std::string ground(const Atom& a, const Binding& b) const {
    std::string s = a.predicate.text;
    for (const auto& t : a.args) s += " " + value(t, b).value_or("?");
    return s;
  }

  bool holds(const Formula& f, const Binding& b, const State& s) const {
    switch (f.kind) {
      case FormulaKind::True:
        return true;
      case FormulaKind::Atom:
        return s.count(ground(f.atom, b)) > 0;
      case FormulaKind::Equal:
        return value(f.atom.args[0], b) == value(f.atom.args[1], b);
      case FormulaKind::Not:
        return !holds(f.children[0], b, s);
      case FormulaKind::And:
        return std::all_of(f.children.begin(), f.children.end(),
                           [&](const Formula& c) { return holds(c, b, s); });
      case FormulaKind::Or:
        return std::any_of(f.children.begin(), f.children.end(),
                           [&](const Formula& c) { return holds(c, b, s); });
      case FormulaKind::Imply:
        return !holds(f.children[0], b, s) || holds(f.children[1], b, s);
      case FormulaKind::Forall:
      case FormulaKind::Exists: {
        bool all = f.kind == FormulaKind::Forall;
        bool found = false;
        for_each_binding(f.vars, 0, b, [&](const Binding& inner) {
          bool h = holds(f.children[0], inner, s);
          if (all ? !h : h) found = true;
          return found;  // stop at a counterexample (forall) or a witness (exists)
        });
        return all ? !found : found;
      }
    }
    return false;
  }

  // Calls `visit` with `b` extended by every combination of objects for `vars`; `visit` returns
  // true to stop. Returns true when stopped.
  template <typename Visit>
  bool for_each_binding(const std::vector<TypedName>& vars, std::size_t i, const Binding& b,
                        Visit&& visit) const {
    if (i == vars.size()) return visit(b);
    for (const auto& o : objects_of(vars[i].types)) {
      Binding next = b;
      next[vars[i].name.text] = o;
      if (for_each_binding(vars, i + 1, next, visit)) return true;
    }
    return false;
  }

  void effects(const Effect& e, const Binding& b, const State& before, std::set<std::string>& add,
               std::set<std::string>& del) const {
    switch (e.kind) {
      case EffectKind::Add:
        add.insert(ground(e.atom, b));
        return;
      case EffectKind::Delete:
        del.insert(ground(e.atom, b));
        return;
      case EffectKind::And:
        for (const auto& c : e.children) effects(c, b, before, add, del);
        return;
      case EffectKind::When:
        if (holds(e.condition[0], b, before)) effects(e.children[0], b, before, add, del);
        return;
      case EffectKind::Forall:
        for_each_binding(e.vars, 0, b, [&](const Binding& inner) {
          effects(e.children[0], inner, before, add, del);
          return false;
        });
        return;
    }
  }

  // Binds `params` to `args` (objects), checking count and types.
  std::optional<std::string> bind_params(const std::vector<TypedName>& params,
                                         const std::vector<std::string>& args, Binding& b) const {
    if (params.size() != args.size()) {
      return "takes " + std::to_string(params.size()) + " arguments, the plan gives " +
             std::to_string(args.size());
    }
    for (std::size_t i = 0; i < args.size(); ++i) {
      if (!object_type_.count(args[i])) return "'" + args[i] + "' is not an object of the problem";
      if (!of_types(args[i], params[i].types)) {
        return "'" + args[i] + "' is not of the type of parameter " + params[i].name.text;
      }
      b[params[i].name.text] = args[i];
    }
    return std::nullopt;
  }

  // ---- The actions, in order ------------------------------------------------------------------

  std::optional<Failure> simulate() {
    State s;
    for (const auto& a : p_.init) s.insert(ground(a, {}));
    states_.push_back(s);
    for (std::size_t k = 0; k < order_.size(); ++k) {
      const PlanLine& l = lines_.at(order_[k]);
      position_[l.id] = static_cast<int>(k);
      auto it = actions_.find(l.name);
      if (it == actions_.end()) {
        return Failure{
            "E0909",
            "'" + l.name + "' is not an action of the domain" +
                (tasks_.count(l.name) ? " (it is an abstract task: give it '-> METHOD')" : ""),
            l.range};
      }
      const Action& a = *it->second;
      Binding b;
      if (auto why = bind_params(a.params, l.args, b)) {
        return Failure{"E0909", "action '" + l.name + "' " + *why, l.range};
      }
      if (a.pre && !holds(*a.pre, b, s)) {
        return Failure{"E0909",
                       "action " + std::to_string(l.id) + " '" + l.name +
                           "' is not applicable: its precondition does not hold after the " +
                           std::to_string(k) + " action" + (k == 1 ? "" : "s") + " before it",
                       l.range};
      }
      std::set<std::string> add, del;
      if (a.effect) effects(*a.effect, b, s, add, del);
      for (const auto& f : del) s.erase(f);
      for (const auto& f : add) s.insert(f);
      states_.push_back(s);
    }
    return std::nullopt;
  }

  // ---- The decomposition ----------------------------------------------------------------------

  // Unifies a method's terms with the plan's objects: variables bind, constants must match.
  static bool unify(const std::vector<Term>& terms, const std::vector<std::string>& args,
                    Binding& b) {
    if (terms.size() != args.size()) return false;
    for (std::size_t i = 0; i < terms.size(); ++i) {
      if (!terms[i].variable) {
        if (terms[i].name.text != args[i]) return false;
        continue;
      }
      auto [it, inserted] = b.try_emplace(terms[i].name.text, args[i]);
      if (!inserted && it->second != args[i]) return false;
    }
    return true;
  }

  std::optional<Failure> check_tree() {
    std::set<int> used;
    int leaf = 0;
    if (root_.size() != p_.htn.size()) {
      return Failure{"E0909",
                     "the root has " + std::to_string(root_.size()) +
                         " tasks; the initial task network has " + std::to_string(p_.htn.size()),
                     root_range_};
    }
    for (std::size_t i = 0; i < root_.size(); ++i) {
      const PlanLine& l = lines_.at(root_[i]);
      Binding none;
      if (l.name != p_.htn[i].task.text || !unify(p_.htn[i].args, l.args, none)) {
        return Failure{"E0909",
                       "root task " + std::to_string(l.id) + " is '" + l.name + "', not task " +
                           std::to_string(i + 1) + " of the initial network ('" +
                           p_.htn[i].task.text + "' with its arguments)",
                       root_range_};
      }
      if (auto f = visit_tree(l.id, used, leaf, root_range_)) return f;
    }
    if (leaf != static_cast<int>(order_.size())) {
      const PlanLine& l = lines_.at(order_[leaf]);
      return Failure{"E0909",
                     "action " + std::to_string(l.id) + " is not in the decomposition of the root",
                     l.range};
    }
    for (const auto& [id, l] : lines_) {
      if (!used.count(id)) {
        return Failure{"E0909", "task " + std::to_string(id) + " is not reached from the root",
                       l.range};
      }
    }
    return std::nullopt;
  }

  // Checks plan line `id` (not its subtasks): a primitive action must be the next one of the
  // plan; an abstract task's decomposition must be a method instance whose precondition holds
  // where it starts.
  std::optional<Failure> visit(int id, std::set<int>& used, int& leaf, SourceRange from) {
    if (!used.insert(id).second) {
      return Failure{"E0909", "id " + std::to_string(id) + " is the subtask of two tasks", from};
    }
    const PlanLine& l = lines_.at(id);
    if (!l.abstract) {
      if (leaf >= static_cast<int>(order_.size()) || order_[leaf] != id) {
        return Failure{"E0909",
                       "action " + std::to_string(id) +
                           " is out of order: the decomposition reaches it as action " +
                           std::to_string(leaf + 1) + " of the plan, but it is listed as action " +
                           std::to_string(position_.at(id) + 1),
                       l.range};
      }
      ++leaf;
      return std::nullopt;
    }
    auto t = tasks_.find(l.name);
    if (t == tasks_.end()) {
      return Failure{"E0909", "'" + l.name + "' is not an abstract task of the domain", l.range};
    }
    Binding task_binding;
    if (auto why = bind_params(t->second->params, l.args, task_binding)) {
      return Failure{"E0909", "task '" + l.name + "' " + *why, l.range};
    }
    auto m = methods_.find(l.method);
    if (m == methods_.end()) {
      return Failure{"E0909", "'" + l.method + "' is not a method of the domain", l.range};
    }
    const Method& method = *m->second;
    if (method.task.text != l.name) {
      return Failure{
          "E0909",
          "method '" + l.method + "' decomposes '" + method.task.text + "', not '" + l.name + "'",
          l.range};
    }
    Binding b;
    if (!unify(method.task_args, l.args, b)) {
      return Failure{"E0909",
                     "the arguments of task " + std::to_string(id) +
                         " do not fit the head of method '" + l.method + "'",
                     l.range};
    }
    if (l.subtasks.size() != method.subtasks.size()) {
      return Failure{"E0909",
                     "method '" + l.method + "' has " + std::to_string(method.subtasks.size()) +
                         " subtasks; the plan gives " + std::to_string(l.subtasks.size()),
                     l.range};
    }
    for (std::size_t i = 0; i < l.subtasks.size(); ++i) {
      const PlanLine& c = lines_.at(l.subtasks[i]);
      const Subtask& s = method.subtasks[i];
      if (c.name != s.task.text || !unify(s.args, c.args, b)) {
        return Failure{"E0909",
                       "subtask " + std::to_string(i + 1) + " of method '" + l.method + "' is '" +
                           s.task.text + "' with the method's arguments; the plan gives " +
                           std::to_string(c.id) + " '" + c.name + "'",
                       l.range};
      }
    }
    // Parameters bound so far must be of their types; the others (used by the precondition
    // only) may be any objects of their types that make it hold.
    std::vector<TypedName> free;
    for (const auto& p : method.params) {
      auto it = b.find(p.name.text);
      if (it == b.end()) {
        free.push_back(p);
      } else if (!of_types(it->second, p.types)) {
        return Failure{"E0909",
                       "'" + it->second + "' is not of the type of parameter " + p.name.text +
                           " of method '" + l.method + "'",
                       l.range};
      }
    }
    const State& start = states_[leaf];
    bool ok = !method.pre || holds_somehow(*method.pre, free, b, start);
    if (!ok) {
      return Failure{"E0909",
                     "the precondition of method '" + l.method + "' does not hold where task " +
                         std::to_string(id) + " starts (after " + std::to_string(leaf) +
                         " actions)",
                     l.range};
    }
    return std::nullopt;
  }

  // The decomposition below `root`, depth first with an explicit stack (plans such as Towers'
  // are tens of thousands of levels deep), each line checked by visit() before its subtasks.
  std::optional<Failure> visit_tree(int root, std::set<int>& used, int& leaf, SourceRange from) {
    std::vector<std::pair<int, SourceRange>> stack{{root, from}};
    while (!stack.empty()) {
      auto [id, site] = stack.back();
      stack.pop_back();
      if (auto f = visit(id, used, leaf, site)) return f;
      const PlanLine& l = lines_.at(id);
      for (auto c = l.subtasks.rbegin(); c != l.subtasks.rend(); ++c)
        stack.push_back({*c, l.range});
    }
    return std::nullopt;
  }

  bool holds_somehow(const Formula& f, const std::vector<TypedName>& free, const Binding& b,
                     const State& s) const {
    return for_each_binding(free, 0, b, [&](const Binding& full) { return holds(f, full, s); });
  }

  const Domain& d_;
  const Problem& p_;
  const std::string& text_;
  uint32_t file_;
  std::map<int, PlanLine> lines_;
  std::vector<int> order_;  // primitive ids in the plan's order
  std::map<int, int> position_;
  std::vector<int> root_;
  SourceRange root_range_{}, end_range_{};
  std::map<std::string, std::string> parent_, object_type_;
  std::map<std::string, const Action*> actions_;
  std::map<std::string, const Signature*> tasks_;
  std::map<std::string, const Method*> methods_;
  std::vector<State> states_;  // states_[k]: after k actions
};

}  // namespace

VerifyResult verify_plan(const Domain& domain, const Problem& problem, const SourceManager& sources,
                         uint32_t plan, DiagnosticSink& sink) {
  VerifyResult r;
  Verifier v(domain, problem, sources, plan);
  if (auto f = v.run(r)) {
    sink.report(f->code, f->range, f->message);
    return r;
  }
  r.valid = true;
  return r;
}

}  // namespace coplan::hddl

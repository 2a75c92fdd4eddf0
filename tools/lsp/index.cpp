#include "tools/lsp/index.hpp"

#include <algorithm>
#include <tuple>

namespace coplan::lsp {

std::string_view to_string(EntityKind k) {
  switch (k) {
    case EntityKind::Type:
      return "type";
    case EntityKind::Kind:
      return "agent kind";
    case EntityKind::Object:
      return "object";
    case EntityKind::Agent:
      return "agent";
    case EntityKind::Predicate:
      return "predicate";
    case EntityKind::State:
      return "state variable";
    case EntityKind::Operator:
      return "operator";
    case EntityKind::Task:
      return "task";
    case EntityKind::Method:
      return "method";
    case EntityKind::Network:
      return "Bayesian network";
    case EntityKind::Node:
      return "network node";
    case EntityKind::Value:
      return "value";
    case EntityKind::Domain:
      return "domain";
    case EntityKind::Problem:
      return "problem";
    case EntityKind::Variable:
      return "variable";
  }
  return "name";
}

namespace {

using ast::Name;

std::string params_text(const ast::List<ast::Param>& params) {
  std::string out;
  for (const auto& p : params) {
    if (!out.empty()) out += ", ";
    out += p.name.text + ": " + p.type.text;
  }
  return out;
}

std::string names_text(const ast::List<Name>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n.text;
  return out;
}

// The `///` lines right before an offset (for declarations the parser does not document).
std::string doc_before(std::string_view text, uint32_t offset) {
  std::string doc;
  std::size_t end = std::min<std::size_t>(offset, text.size());
  while (true) {
    std::size_t last = text.find_last_not_of(" \t\r\n", end == 0 ? 0 : end - 1);
    if (end == 0 || last == std::string_view::npos) break;
    std::size_t start = text.rfind('\n', last);
    start = start == std::string_view::npos ? 0 : start + 1;
    std::string_view line = text.substr(start, last + 1 - start);
    line.remove_prefix(std::min(line.size(), line.find_first_not_of(" \t")));
    if (line.substr(0, 3) != "///") break;
    line.remove_prefix(line.size() > 3 && line[3] == ' ' ? 4 : 3);
    doc = std::string(line) + (doc.empty() ? "" : "\n" + doc);
    end = start;
  }
  return doc;
}

}  // namespace

// Walks the modules twice: first every declaration gets an entity, then every use of a name is
// resolved (variables through scopes, the rest through the model's symbol table).
class IndexBuilder {
 public:
  IndexBuilder(Index& index, const Program& program, const sema::Model& model)
      : ix_(index), program_(program), m_(model) {}

  void run() {
    for (const auto& module : program_.modules) {
      for (const auto& d : module.decls) declare(d);
    }
    for (uint32_t m = 0; m < program_.modules.size(); ++m) {
      for (const auto& d : program_.modules[m].decls) walk(d);
    }
    auto& occ = ix_.occurrences_;
    std::sort(occ.begin(), occ.end(), [](const Occurrence& a, const Occurrence& b) {
      return std::tie(a.range.file, a.range.begin) < std::tie(b.range.file, b.range.begin);
    });
  }

 private:
  struct Var {
    std::string name;
    int entity;
  };

  Index& ix_;
  const Program& program_;
  const sema::Model& m_;
  std::map<std::pair<uint32_t, uint32_t>, int> by_range_;
  std::vector<Var> scope_;
  int problem_ = sema::kNone;

  // ---- helpers

  std::string slice(SourceRange r) const {
    const std::string& t = program_.sources.file(r.file).text;
    uint32_t end = program_.sources.significant_end(r);
    if (r.begin >= t.size() || end <= r.begin) return {};
    return t.substr(r.begin, end - r.begin);
  }

  SourceRange name_range(const Name& n) const {
    return {n.range.file, n.range.begin,
            std::max(n.range.begin, static_cast<uint32_t>(n.range.begin + n.text.size()))};
  }

  int add(EntityKind kind, const Name& n, std::string signature, std::string doc = {}) {
    Entity e;
    e.kind = kind;
    e.name = n.text;
    e.range = name_range(n);
    e.signature = std::move(signature);
    e.doc = std::move(doc);
    int id = static_cast<int>(ix_.entities_.size());
    ix_.entities_.push_back(std::move(e));
    by_range_[{n.range.file, n.range.begin}] = id;
    ix_.occurrences_.push_back({name_range(n), id, true});
    return id;
  }

  void use(const Name& n, int entity) {
    if (entity >= 0 && !n.text.empty()) ix_.occurrences_.push_back({name_range(n), entity, false});
  }

  int entity_of(SourceRange declared) const {
    auto it = by_range_.find({declared.file, declared.begin});
    return it == by_range_.end() ? -1 : it->second;
  }

  const sema::Symbol* symbol(const Name& n) const { return m_.find(n.text); }

  int global(const Name& n) const {
    const auto* s = symbol(n);
    return s ? entity_of(s->range) : -1;
  }

  int variable(const Name& n) const {
    for (auto it = scope_.rbegin(); it != scope_.rend(); ++it) {
      if (it->name == n.text) return it->entity;
    }
    return -1;
  }

  int local_object(const Name& n) const {
    if (problem_ == sema::kNone) return -1;
    const auto& local = m_.problems[problem_].objects;
    auto it = local.find(n.text);
    return it == local.end() ? -1 : entity_of(m_.objects[it->second].range);
  }

  void use_global(const Name& n) { use(n, global(n)); }

  void use_value(const Name& n) {
    int e = variable(n);
    if (e < 0) e = local_object(n);
    if (e < 0) e = global(n);
    use(n, e);
  }

  int declare_var(const Name& n, const std::string& type, std::string what) {
    int id = add(EntityKind::Variable, n, n.text + (type.empty() ? "" : ": " + type));
    ix_.entities_[id].type = type;
    ix_.entities_[id].detail = std::move(what);
    scope_.push_back({n.text, id});
    return id;
  }

  void declare_params(const ast::List<ast::Param>& params, const std::string& what) {
    for (const auto& p : params) {
      declare_var(p.name, p.type.text, what);
      use_global(p.type);
    }
  }

  const sema::Network* network_of(const ast::BnDecl* decl) const {
    for (const auto& n : m_.networks) {
      if (n.decl == decl) return &n;
    }
    return nullptr;
  }

  const sema::Network* network_named(const Name& n) const {
    const auto* s = symbol(n);
    if (!s || s->kind != sema::SymbolKind::Network) return nullptr;
    return &m_.networks[s->index];
  }

  static const sema::BnNode* node_named(const sema::Network* net, std::string_view name) {
    if (!net) return nullptr;
    int index = net->find_node(name);
    return index == sema::kNone ? nullptr : &net->nodes[static_cast<std::size_t>(index)];
  }

  int node_entity(const sema::BnNode* node) const {
    return node && node->decl ? entity_of(node->decl->name.range) : -1;
  }

  // A value of a node: a listed value, or an object of the node's type.
  int value_entity(const sema::BnNode* node, const Name& v) const {
    if (!node || !node->decl) return -1;
    for (const auto& listed : node->decl->values) {
      if (listed.text == v.text) return entity_of(listed.range);
    }
    return node->decl->type ? global(v) : -1;
  }

  // ---- pass 1: declarations

  void declare(const ast::Decl& d) {
    std::visit([&](const auto& node) { declare_node(node, d); }, d.node);
  }

  void declare_node(const ast::ImportDecl&, const ast::Decl&) {}
  void declare_node(const ast::CptDecl&, const ast::Decl&) {}
  void declare_node(const ast::InitBlock&, const ast::Decl&) {}

  void declare_node(const ast::DomainDecl& x, const ast::Decl& d) {
    add(EntityKind::Domain, x.name, "domain " + x.name.text, d.doc);
  }

  void declare_node(const ast::TypeDecl& x, const ast::Decl& d) {
    std::string sig = std::string(x.is_kind ? "kind " : "type ") + x.name.text;
    if (x.parent) sig += " : " + x.parent->text;
    if (x.is_enum) sig += " = { " + names_text(x.values) + " }";
    add(x.is_kind ? EntityKind::Kind : EntityKind::Type, x.name, sig, d.doc);
    for (const auto& v : x.values) {
      int id = add(EntityKind::Value, v, "value " + v.text + " : " + x.name.text);
      ix_.entities_[id].type = x.name.text;
    }
  }

  void declare_object(const Name& n, const Name& type, const std::string& doc) {
    int id = add(EntityKind::Object, n, "object " + n.text + " : " + type.text, doc);
    ix_.entities_[id].type = type.text;
  }

  void declare_node(const ast::ObjectDecl& x, const ast::Decl& d) {
    for (const auto& n : x.names) declare_object(n, x.type, d.doc);
  }

  void declare_agent(const ast::AgentDecl& x, const std::string& doc) {
    std::string sig = "agent " + x.name.text + " : " + x.kind.text;
    if (x.has_capabilities) sig += " can " + names_text(x.capabilities);
    int id = add(EntityKind::Agent, x.name, sig, doc);
    ix_.entities_[id].type = x.kind.text;
  }

  void declare_node(const ast::AgentDecl& x, const ast::Decl& d) { declare_agent(x, d.doc); }

  void declare_node(const ast::PredicateDecl& x, const ast::Decl& d) {
    std::string sig = std::string(x.value_type ? "state " : "predicate ") + x.name.text + "(" +
                      params_text(x.params) + ")";
    if (x.value_type) sig += " : " + x.value_type->text;
    add(x.value_type ? EntityKind::State : EntityKind::Predicate, x.name, sig, d.doc);
  }

  void declare_node(const ast::OperatorDecl& x, const ast::Decl& d) {
    std::string sig = "operator " + x.name.text + "(" + params_text(x.params) + ") by " +
                      names_text(x.performers);
    int id = add(EntityKind::Operator, x.name, sig, d.doc);
    std::string detail;
    for (const auto& f : x.preconditions) detail += "**pre** `" + slice(f.range) + "`\n\n";
    if (!x.effects.empty()) detail += "**effect**\n";
    for (const auto& e : x.effects) detail += "- `" + slice(e.range) + "`\n";
    if (x.duration) detail += "\n**duration** " + x.duration->text + "\n";
    ix_.entities_[id].detail = detail;
  }

  void declare_node(const ast::TaskDecl& x, const ast::Decl& d) {
    std::string sig = "task " + x.name.text + "(" + params_text(x.params) + ")";
    int id = add(EntityKind::Task, x.name, sig, d.doc);
    if (x.choose) ix_.entities_[id].detail = "**choose** `" + slice(x.choose->range) + "`";
  }

  void declare_node(const ast::MethodDecl& x, const ast::Decl& d) {
    std::string sig = "method " + x.name.text + " for " + x.task.text + "(" + names_text(x.args) +
                      ")" + (x.case_value ? " case " + x.case_value->text : "");
    add(EntityKind::Method, x.name, sig, d.doc);
  }

  void declare_node(const ast::BnDecl& x, const ast::Decl& d) {
    add(EntityKind::Network, x.name, "bn " + x.name.text, d.doc);
    std::string nodes;
    for (const auto& n : x.nodes) {
      declare_bn_node(x, n);
      nodes += (nodes.empty() ? "" : ", ") + n.name.text;
    }
    if (!nodes.empty()) ix_.entities_[entity_of(x.name.range)].detail = "**nodes** " + nodes;
  }

  void declare_bn_node(const ast::BnDecl& bn, const ast::BnNode& n) {
    std::string sig = "node " + bn.name.text + "." + n.name.text;
    sig += n.type ? " : " + n.type->text : " { " + names_text(n.values) + " }";
    if (!n.parents.empty()) sig += " given " + names_text(n.parents);
    std::string doc = n.doc;
    if (doc.empty()) doc = doc_before(program_.sources.file(n.range.file).text, n.range.begin);
    int id = add(EntityKind::Node, n.name, sig, doc);
    const sema::BnNode* node = node_named(network_of(&bn), n.name.text);
    std::string values;
    for (const auto& v : node ? node->values : std::vector<ast::NameText>{}) {
      values += (values.empty() ? "" : ", ") + v;
    }
    std::string detail = "**values** " + (values.empty() ? "(none)" : values) + "\n\n";
    detail += "**parents** " + (n.parents.empty() ? "(none)" : names_text(n.parents));
    ix_.entities_[id].detail = detail;
    for (const auto& v : n.values) {
      int vid =
          add(EntityKind::Value, v, "value " + v.text + " of " + bn.name.text + "." + n.name.text);
      ix_.entities_[vid].type = bn.name.text + "." + n.name.text;
    }
  }

  void declare_node(const ast::ProblemDecl& x, const ast::Decl& d) {
    add(EntityKind::Problem, x.name, "problem " + x.name.text + " for " + x.domain.text, d.doc);
    for (const auto& o : x.objects) {
      for (const auto& n : o.names) declare_object(n, o.type, {});
    }
    for (const auto& a : x.agents) declare_agent(a, {});
  }

  // ---- pass 2: uses

  void walk(const ast::Decl& d) {
    scope_.clear();
    problem_ = sema::kNone;
    std::visit([&](const auto& node) { walk_node(node); }, d.node);
  }

  void walk_node(const ast::ImportDecl&) {}
  void walk_node(const ast::DomainDecl&) {}

  void walk_node(const ast::TypeDecl& x) {
    if (x.parent) use_global(*x.parent);
  }

  void walk_node(const ast::ObjectDecl& x) { use_global(x.type); }

  void walk_node(const ast::AgentDecl& x) {
    use_global(x.kind);
    for (const auto& c : x.capabilities) use_global(c);
  }

  void walk_node(const ast::PredicateDecl& x) {
    declare_params(x.params, "parameter of " + x.name.text);
    if (x.value_type) use_global(*x.value_type);
  }

  void walk_node(const ast::OperatorDecl& x) {
    declare_params(x.params, "parameter of operator " + x.name.text);
    for (const auto& p : x.performers) use_value(p);
    for (const auto& f : x.preconditions) formula(f);
    for (const auto& e : x.effects) effect(e);
    if (x.variant) {
      const sema::BnNode* node = query(x.variant->query);
      for (const auto& v : x.variant->among) use(v, value_entity(node, v));
    }
  }

  void walk_node(const ast::TaskDecl& x) {
    declare_params(x.params, "parameter of task " + x.name.text);
    if (x.choose) query(*x.choose);
  }

  const sema::Task* task_named(const Name& n) const {
    const auto* s = symbol(n);
    return s && s->kind == sema::SymbolKind::Task ? &m_.tasks[s->index] : nullptr;
  }

  void walk_node(const ast::MethodDecl& x) {
    use_global(x.task);
    const sema::Task* task = task_named(x.task);
    for (std::size_t i = 0; i < x.args.size(); ++i) {
      bool typed = task && i < task->decl->params.size();
      declare_var(x.args[i], typed ? task->decl->params[i].type.text.str() : "",
                  "argument of method " + x.name.text);
    }
    if (x.case_value && task && task->choose_network != sema::kNone) {
      const auto& net = m_.networks[task->choose_network];
      const sema::BnNode* node =
          task->choose_node == sema::kNone ? nullptr : &net.nodes[task->choose_node];
      use(*x.case_value, value_entity(node, *x.case_value));
    }
    declare_params(x.vars, "variable of method " + x.name.text);
    for (const auto& f : x.preconditions) formula(f);
    if (x.body) step(*x.body);
  }

  void walk_node(const ast::BnDecl& x) {
    const sema::Network* net = network_of(&x);
    for (const auto& n : x.nodes) {
      if (n.type) use_global(*n.type);
      for (const auto& p : n.parents) use(p, node_entity(node_named(net, p.text)));
    }
    for (const auto& c : x.cpts) cpt(c, net);
  }

  void walk_node(const ast::CptDecl& x) {
    const sema::Network* net = nullptr;
    if (x.network) {
      use_global(*x.network);
      net = network_named(*x.network);
    }
    cpt(x, net);
  }

  void walk_node(const ast::InitBlock& x) {
    for (const auto& f : x.facts) fact(f);
  }

  void walk_node(const ast::ProblemDecl& x) {
    for (std::size_t i = 0; i < m_.problems.size(); ++i) {
      if (m_.problems[i].decl == &x) problem_ = static_cast<int>(i);
    }
    use_global(x.domain);
    for (const auto& o : x.objects) use_global(o.type);
    for (const auto& a : x.agents) walk_node(a);
    for (const auto& f : x.init) fact(f);
    if (x.tasks) step(*x.tasks);
  }

  void cpt(const ast::CptDecl& c, const sema::Network* net) {
    const sema::BnNode* node = node_named(net, c.node.text);
    use(c.node, node_entity(node));
    for (const auto& row : c.rows) {
      for (std::size_t i = 0; i < row.key.size(); ++i) {
        const sema::BnNode* parent = nullptr;
        if (node && i < node->parents.size() && node->parents[i] >= 0) {
          parent = &net->nodes[node->parents[i]];
        }
        use(row.key[i], value_entity(parent, row.key[i]));
      }
    }
  }

  void fact(const ast::Fact& f) {
    atom(f.atom);
    if (f.value) term(*f.value);
  }

  void term(const ast::Term& t) {
    if (t.is_call) {
      use_global(t.head);
    } else {
      use_value(t.head);
    }
    for (const auto& a : t.args) term(a);
  }

  void atom(const ast::Atom& a) {
    use_global(a.head);
    for (const auto& t : a.args) term(t);
  }

  void formula(const ast::Formula& f) {
    using K = ast::Formula::Kind;
    if (f.kind == K::Atom) atom(f.atom);
    if (f.kind == K::Equal || f.kind == K::NotEqual) {
      term(f.lhs);
      term(f.rhs);
    }
    std::size_t mark = scope_.size();
    if (f.kind == K::Forall || f.kind == K::Exists) declare_params(f.vars, "quantified variable");
    for (const auto& c : f.children) formula(c);
    scope_.resize(mark);
  }

  void effect(const ast::Effect& e) {
    using K = ast::Effect::Kind;
    std::size_t mark = scope_.size();
    if (e.kind == K::Add || e.kind == K::Delete || e.kind == K::Assign) atom(e.atom);
    if (e.kind == K::Assign) term(e.value);
    if (e.kind == K::When) formula(e.condition);
    if (e.kind == K::Forall) declare_params(e.vars, "quantified variable");
    for (const auto& b : e.body) effect(b);
    scope_.resize(mark);
  }

  void step(const ast::Step& s) {
    if (s.kind == ast::Step::Kind::Call) {
      use_global(s.task);
      for (const auto& a : s.args) term(a);
    }
    for (const auto& c : s.children) step(c);
  }

  // Returns the queried node.
  const sema::BnNode* query(const ast::BnQuery& q) {
    use_global(q.network);
    const sema::Network* net = network_named(q.network);
    const sema::BnNode* target = node_named(net, q.node.text);
    use(q.node, node_entity(target));
    for (const auto& b : q.evidence) {
      const sema::BnNode* node = node_named(net, b.node.text);
      use(b.node, node_entity(node));
      int value =
          b.value.is_call || variable(b.value.head) >= 0 ? -1 : value_entity(node, b.value.head);
      if (value >= 0) {
        use(b.value.head, value);
      } else {
        term(b.value);
      }
    }
    return target;
  }
};

Index::Index(const Program& program, const sema::Model& model) {
  IndexBuilder(*this, program, model).run();
}

const Occurrence* Index::at(uint32_t file, uint32_t offset) const {
  auto it = std::upper_bound(occurrences_.begin(), occurrences_.end(), std::pair{file, offset},
                             [](const std::pair<uint32_t, uint32_t>& key, const Occurrence& o) {
                               return std::tie(key.first, key.second) <
                                      std::tie(o.range.file, o.range.begin);
                             });
  // Names do not nest: only the last name starting at or before the offset can contain it.
  if (it == occurrences_.begin()) return nullptr;
  --it;
  return it->range.file == file && offset <= it->range.end ? &*it : nullptr;
}

std::vector<const Occurrence*> Index::references(int entity) const {
  std::vector<const Occurrence*> out;
  for (const auto& o : occurrences_) {
    if (o.entity == entity) out.push_back(&o);
  }
  return out;
}

}  // namespace coplan::lsp

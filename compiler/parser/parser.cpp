#include "compiler/parser/parser.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <tao/pegtl.hpp>
#include <type_traits>

#include "compiler/support/parallel.hpp"
#include "grammar/coplan/errors.hpp"
#include "grammar/coplan/grammar.hpp"

namespace coplan {

namespace g = coplan::grammar;
namespace pegtl = tao::pegtl;

template <typename Rule, typename... Rules>
inline constexpr bool one_of = (std::is_same_v<Rule, Rules> || ...);

// The rules that become parse-tree nodes; all others only match text.
template <typename Rule>
inline constexpr bool selected =
    one_of<Rule, g::identifier, g::number_literal, g::string_literal, g::import_decl,
           g::domain_decl, g::type_decl, g::kind_decl, g::supertype, g::enum_values, g::object_decl,
           g::agent_decl, g::capabilities, g::predicate_decl, g::state_decl, g::param, g::term,
           g::arguments, g::atom, g::true_formula, g::false_formula, g::atom_or_comparison,
           g::equal_tail, g::not_equal_tail, g::not_formula, g::forall_formula, g::exists_formula,
           g::and_formula, g::or_formula, g::delete_effect, g::when_effect, g::forall_effect,
           g::atom_effect, g::effect_clause, g::pre_clause, g::duration_clause, g::attempts_clause,
           g::variant_clause, g::bn_query, g::bn_target, g::binding, g::among, g::performers,
           g::operator_decl, g::task_decl, g::choose_clause, g::threshold_clause, g::method_decl,
           g::method_args, g::case_clause, g::vars_clause, g::do_clause, g::block, g::parallel_step,
           g::sequence_step, g::task_call, g::bn_decl, g::node_decl, g::node_type, g::node_values,
           g::node_parents, g::cpt_decl, g::cpt_target, g::probabilities_kind, g::counts_kind,
           g::cpt_row, g::row_key, g::row_values, g::fact, g::fact_negation, g::init_block,
           g::tasks_block, g::problem_decl>;
namespace {

// A unique address per rule, to tell nodes apart without RTTI.
template <typename Rule>
inline constexpr char rule_tag = 0;

struct Tree;

// A growable array of trivially copyable records for the parse tree: a push is a store and an
// increment unless the array is full. std::vector's push_back is too large to inline in the
// grammar's hooks, which run for every rule tried. Growing neither fills the new memory nor
// copies the old: realloc moves large arrays by remapping their pages.
template <typename T>
class Stack {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  Stack() = default;
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;
  ~Stack() { std::free(data_); }

  std::size_t size() const { return size_; }
  void clear() { size_ = 0; }
  void truncate(std::size_t n) { size_ = n; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T& back() { return data_[size_ - 1]; }
  void pop_back() { --size_; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }

  template <typename... Args>
  void push(Args... args) {
    if (size_ == capacity_) grow();
    new (data_ + size_++) T{args...};
  }

 private:
  [[gnu::noinline]] void grow() {
    std::size_t capacity = capacity_ ? capacity_ * 2 : 256;
    void* data = std::realloc(data_, capacity * sizeof(T));
    if (data == nullptr) throw std::bad_alloc();
    data_ = static_cast<T*>(data);
    capacity_ = capacity;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

// A node of a selected rule. Nodes are stored flat, in the order their rules succeed (children
// before their parent), so building a node costs no allocation and a failed alternative is
// dropped by truncating the arrays.
struct Node {
  const Tree* tree = nullptr;
  const char* rule = nullptr;
  uint32_t begin = 0;  // byte offsets in the file
  uint32_t end = 0;
  uint32_t first_kid = 0;  // children: Tree::kids[first_kid, first_kid + kid_count)
  uint32_t kid_count = 0;
  uint32_t subtree = 0;  // index of the first node of this node's subtree

  template <typename Rule>
  bool is_type() const {
    return rule == &rule_tag<Rule>;
  }
  std::string_view string_view() const;
  class Children children() const;
};

struct Tree {
  struct Open {
    uint32_t begin;
    uint32_t nodes;
    uint32_t kids;
  };
  const char* text = nullptr;
  Stack<Node> nodes;
  Stack<uint32_t> kids;  // child node indices, each node's children contiguous
  Stack<Open> open;      // selected rules being matched
  int depth = 0;         // nesting rules being matched
  // The facts of the declaration being parsed, in the order written. A fact becomes its AST
  // node as soon as it is matched and leaves the tree, so that an init of millions of facts
  // never has a parse tree of millions of nodes; an init block's node holds the index of its
  // first fact in `first_kid` and the count in `kid_count`.
  uint32_t file = 0;
  ast::List<ast::Fact> facts;
  uint32_t init_first_fact = 0;

  void clear() {
    nodes.clear();
    kids.clear();
    open.clear();
    depth = 0;
    facts.clear();
  }

  // Makes the fact just matched an AST node (parser.cpp, after the builder) and drops its
  // subtree, whose nodes and child lists begin at `o`.
  void commit_fact(const Open& o);
  // An init block starts at `from`: room for its facts, counted ahead.
  void start_init(const char* from, const char* end);

  template <typename Input>
  uint32_t at(const Input& in) const {
    return static_cast<uint32_t>(in.current() - text);
  }

  template <typename Input>
  void start(const Input& in) {
    open.push(at(in), static_cast<uint32_t>(nodes.size()), static_cast<uint32_t>(kids.size()));
  }

  void failure() {
    const Open& o = open.back();
    nodes.truncate(o.nodes);
    kids.truncate(o.kids);
    open.pop_back();
  }

  // The nodes made since the rule started are the roots of its children's subtrees; walking
  // back from the last one over subtree starts finds them, last first.
  template <typename Rule, typename Input>
  void success(const Input& in) {
    const Open o = open.back();
    open.pop_back();
    auto first = static_cast<uint32_t>(kids.size());
    for (auto j = static_cast<uint32_t>(nodes.size()); j > o.nodes; j = nodes[j - 1].subtree)
      kids.push(j - 1);
    std::reverse(kids.begin() + first, kids.end());
    auto count = static_cast<uint32_t>(kids.size()) - first;
    if constexpr (std::is_same_v<Rule, grammar::init_block>) {
      // The facts are out of the tree already (commit_fact): the node says where they are.
      first = init_first_fact;
      count = static_cast<uint32_t>(facts.size()) - init_first_fact;
    }
    nodes.push(this, &rule_tag<Rule>, o.begin, at(in), first, count, o.nodes);
    if constexpr (std::is_same_v<Rule, grammar::fact>) commit_fact(o);
  }
};

class Children {
 public:
  Children(const Tree& tree, uint32_t first, uint32_t count)
      : tree_(&tree), first_(first), count_(count) {}
  std::size_t size() const { return count_; }
  const Node* operator[](std::size_t i) const { return &tree_->nodes[tree_->kids[first_ + i]]; }
  const Node* at(std::size_t i) const {
    if (i >= count_) throw std::out_of_range("parse tree: no such child");
    return (*this)[i];
  }
  const Node* back() const { return at(count_ - 1); }

  class iterator {
   public:
    iterator(const Children* c, std::size_t i) : c_(c), i_(i) {}
    const Node* operator*() const { return (*c_)[i_]; }
    iterator& operator++() {
      ++i_;
      return *this;
    }
    bool operator!=(const iterator& o) const { return i_ != o.i_; }

   private:
    const Children* c_;
    std::size_t i_;
  };
  iterator begin() const { return {this, 0}; }
  iterator end() const { return {this, count_}; }

 private:
  const Tree* tree_;
  uint32_t first_;
  uint32_t count_;
};

std::string_view Node::string_view() const {
  return {tree->text + begin, end - begin};
}
Children Node::children() const {
  return {*tree, first_kid, kid_count};
}

// How deeply terms, formulas, effects and steps may nest. The parser, the AST builder and sema
// all recurse on this nesting, so deeper input would exhaust the stack long before anyone wrote
// it by hand.
constexpr int kMaxNesting = 256;

// Every recursion of the grammar passes through one of these rules.
template <typename Rule>
inline constexpr bool nests = one_of<Rule, g::term, g::unary_formula, g::effect, g::step>;

// Raised where the nesting limit is passed; reported like a syntax error, with advice.
struct NestingError : pegtl::parse_error {
  using pegtl::parse_error::parse_error;
};

// The grammar's control (its error messages) plus the hooks that build the tree and bound the
// nesting.
template <typename Rule>
struct build_control : g::control<Rule> {
  template <typename Input>
  static void start(const Input& in, Tree& tree) {
    if constexpr (nests<Rule>) {
      if (++tree.depth > kMaxNesting) {
        throw NestingError("terms, formulas, effects or blocks nest deeper than " +
                               std::to_string(kMaxNesting) + " levels here",
                           in);
      }
    }
    if constexpr (selected<Rule>) tree.start(in);
    if constexpr (std::is_same_v<Rule, g::init_block>) tree.start_init(in.current(), in.end());
  }
  template <typename Input>
  static void success(const Input& in, Tree& tree) {
    if constexpr (nests<Rule>) --tree.depth;
    if constexpr (selected<Rule>) tree.template success<Rule>(in);
  }
  template <typename Input>
  static void failure(const Input&, Tree& tree) {
    if constexpr (nests<Rule>) --tree.depth;
    if constexpr (selected<Rule>) tree.failure();
  }
};

}  // namespace

namespace {

// ---- Parse tree → AST ---------------------------------------------------------------------------

class Builder {
 public:
  explicit Builder(uint32_t file, Tree* tree = nullptr) : file_(file), tree_(tree) {}

  SourceRange range(const Node& n) const { return {file_, n.begin, n.end}; }

  ast::Name name(const Node& n) const { return ast::Name::in_source(n.string_view(), range(n)); }

  ast::List<ast::Name> names(const Node& n) const {
    ast::List<ast::Name> out;
    out.reserve(n.children().size());
    for (const auto& c : n.children()) {
      if (c->is_type<g::identifier>()) out.push_back(name(*c));
    }
    return out;
  }

  ast::Term term(const Node& n) const {
    ast::Term t;
    t.range = range(n);
    t.head = name(*n.children().at(0));
    if (n.children().size() > 1) {
      t.is_call = true;
      Children args = n.children()[1]->children();
      t.args.reserve(args.size());
      for (const auto& a : args) t.args.push_back(term(*a));
    }
    return t;
  }

  ast::Atom atom(const Node& n) const {
    ast::Term t = term(n);
    return {std::move(t.head), std::move(t.args), t.is_call, t.range};
  }

  ast::Param param(const Node& n) const {
    return {name(*n.children().at(0)), name(*n.children().at(1)), range(n)};
  }

  ast::List<ast::Param> params(const Node& n) const {
    ast::List<ast::Param> out;
    std::size_t count = 0;
    for (const auto& c : n.children()) count += c->is_type<g::param>();
    out.reserve(count);
    for (const auto& c : n.children()) {
      if (c->is_type<g::param>()) out.push_back(param(*c));
    }
    return out;
  }

  ast::Formula formula(const Node& n) const {
    using K = ast::Formula::Kind;
    ast::Formula f;
    f.range = range(n);
    if ((n.is_type<g::and_formula>() || n.is_type<g::or_formula>()) && n.children().size() == 1) {
      return formula(*n.children()[0]);
    }
    if (n.is_type<g::true_formula>()) {
      f.kind = K::True;
    } else if (n.is_type<g::false_formula>()) {
      f.kind = K::False;
    } else if (n.is_type<g::atom_or_comparison>()) {
      if (n.children().size() == 1) {
        f.kind = K::Atom;
        f.atom = atom(*n.children()[0]);
      } else {
        const Node& tail = *n.children()[1];
        f.kind = tail.is_type<g::equal_tail>() ? K::Equal : K::NotEqual;
        f.lhs = term(*n.children()[0]);
        f.rhs = term(*tail.children().at(0));
      }
    } else if (n.is_type<g::not_formula>()) {
      f.kind = K::Not;
      f.children.push_back(formula(*n.children().at(0)));
    } else if (n.is_type<g::forall_formula>() || n.is_type<g::exists_formula>()) {
      f.kind = n.is_type<g::forall_formula>() ? K::Forall : K::Exists;
      f.vars = params(n);
      f.children.push_back(formula(*n.children().back()));
    } else {
      f.kind = n.is_type<g::and_formula>() ? K::And : K::Or;
      f.children.reserve(n.children().size());
      for (const auto& c : n.children()) f.children.push_back(formula(*c));
    }
    return f;
  }

  ast::Effect effect(const Node& n) const {
    using K = ast::Effect::Kind;
    ast::Effect e;
    e.range = range(n);
    if (n.is_type<g::delete_effect>()) {
      e.kind = K::Delete;
      e.atom = atom(*n.children().at(0));
    } else if (n.is_type<g::when_effect>()) {
      e.kind = K::When;
      e.condition = formula(*n.children().at(0));
      e.body.reserve(n.children().size() - 1);
      for (std::size_t i = 1; i < n.children().size(); ++i)
        e.body.push_back(effect(*n.children()[i]));
    } else if (n.is_type<g::forall_effect>()) {
      e.kind = K::Forall;
      for (const auto& c : n.children()) {
        if (c->is_type<g::param>()) {
          e.vars.push_back(param(*c));
        } else {
          e.body.push_back(effect(*c));
        }
      }
    } else {
      e.atom = atom(*n.children().at(0));
      e.kind = n.children().size() > 1 ? K::Assign : K::Add;
      if (e.kind == K::Assign) e.value = term(*n.children()[1]);
    }
    return e;
  }

  ast::NumberClause number(const Node& n) const {
    ast::NumberClause c;
    c.text = std::string(n.string_view());
    c.value = number_value(n.string_view());
    c.range = c.literal = range(n);
    return c;
  }

  ast::BnQuery bn_query(const Node& n) const {
    ast::BnQuery q;
    q.range = range(n);
    const Node& target = *n.children().at(0);
    q.network = name(*target.children().at(0));
    q.node = name(*target.children().at(1));
    for (std::size_t i = 1; i < n.children().size(); ++i) {
      const Node& b = *n.children()[i];
      q.evidence.push_back({name(*b.children().at(0)), term(*b.children().at(1)), range(b)});
    }
    return q;
  }

  ast::Step block(const Node& n, ast::Step::Kind kind) const {
    ast::Step s;
    s.kind = kind;
    s.range = range(n);
    s.children.reserve(n.children().size());
    for (const auto& c : n.children()) s.children.push_back(step(*c));
    return s;
  }

  ast::Step step(const Node& n) const {
    if (n.is_type<g::parallel_step>()) {
      ast::Step s = block(*n.children().at(0), ast::Step::Kind::Parallel);
      s.range = range(n);
      return s;
    }
    if (n.is_type<g::sequence_step>()) {
      ast::Step s = block(*n.children().at(0), ast::Step::Kind::Sequence);
      s.range = range(n);
      return s;
    }
    ast::Step s;
    s.kind = ast::Step::Kind::Call;
    s.range = range(n);
    s.task = name(*n.children().at(0));
    Children args = n.children().at(1)->children();
    s.args.reserve(args.size());
    for (const auto& a : args) s.args.push_back(term(*a));
    return s;
  }

  ast::OperatorDecl operator_decl(const Node& n) const {
    ast::OperatorDecl op;
    op.name = name(*n.children().at(0));
    op.params = params(n);
    for (std::size_t i = 1; i < n.children().size(); ++i) {
      const Node& c = *n.children()[i];
      if (c.is_type<g::performers>()) {
        op.performers = names(c);
      } else if (c.is_type<g::pre_clause>()) {
        op.preconditions.push_back(formula(*c.children().at(0)));
        op.clause_order += 'p';
      } else if (c.is_type<g::effect_clause>()) {
        op.effects.reserve(op.effects.size() + c.children().size());
        for (const auto& e : c.children()) op.effects.push_back(effect(*e));
        op.effect_clauses.push_back(range(c));
        op.clause_order += 'e';
      } else if (c.is_type<g::duration_clause>()) {
        op.duration = number(*c.children().at(0));
        op.duration->range = range(c);
        op.clause_order += 'd';
      } else if (c.is_type<g::attempts_clause>()) {
        op.attempts = number(*c.children().at(0));
        op.attempts->range = range(c);
        op.clause_order += 'a';
      } else if (c.is_type<g::variant_clause>()) {
        ast::VariantClause v;
        v.range = range(c);
        v.query = bn_query(*c.children().at(0));
        for (std::size_t k = 1; k < c.children().size(); ++k) {
          const Node& part = *c.children()[k];
          if (part.is_type<g::among>()) {
            v.among = names(part);
          } else if (part.is_type<g::threshold_clause>()) {
            v.threshold = number(*part.children().at(0));
            v.threshold->range = range(part);
          }
        }
        op.variant = std::move(v);
        op.clause_order += 'v';
      }
    }
    return op;
  }

  ast::TaskDecl task_decl(const Node& n) const {
    ast::TaskDecl t;
    t.name = name(*n.children().at(0));
    t.params = params(n);
    const Node& last = *n.children().back();
    if (last.is_type<g::choose_clause>()) {
      t.choose = bn_query(*last.children().at(0));
      if (last.children().size() > 1) {
        t.threshold = number(*last.children()[1]->children().at(0));
        t.threshold->range = range(*last.children()[1]);
      }
    }
    return t;
  }

  ast::MethodDecl method_decl(const Node& n) const {
    ast::MethodDecl m;
    m.name = name(*n.children().at(0));
    m.task = name(*n.children().at(1));
    for (std::size_t i = 2; i < n.children().size(); ++i) {
      const Node& c = *n.children()[i];
      if (c.is_type<g::method_args>()) {
        m.args = names(c);
      } else if (c.is_type<g::case_clause>()) {
        m.case_value = name(*c.children().at(0));
      } else if (c.is_type<g::vars_clause>()) {
        auto vars = params(c);
        if (m.vars.empty()) {
          m.vars = std::move(vars);
        } else {
          m.vars.insert(m.vars.end(), std::make_move_iterator(vars.begin()),
                        std::make_move_iterator(vars.end()));
        }
        m.clause_order += 'v';
      } else if (c.is_type<g::pre_clause>()) {
        m.preconditions.push_back(formula(*c.children().at(0)));
        m.clause_order += 'p';
      } else if (c.is_type<g::do_clause>()) {
        m.body = block(*c.children().at(0), ast::Step::Kind::Sequence);
        m.body->range = range(c);
        m.clause_order += 'd';
      }
    }
    return m;
  }

  ast::CptDecl cpt_decl(const Node& n) const {
    ast::CptDecl cpt;
    cpt.range = range(n);
    const Node& target = *n.children().at(0);
    if (target.children().size() == 2) {
      cpt.network = name(*target.children()[0]);
      cpt.node = name(*target.children()[1]);
    } else {
      cpt.node = name(*target.children().at(0));
    }
    cpt.counts = n.children().at(1)->is_type<g::counts_kind>();
    cpt.rows.reserve(n.children().size() - 2);
    for (std::size_t i = 2; i < n.children().size(); ++i)
      cpt.rows.push_back(cpt_row(*n.children()[i]));
    return cpt;
  }

  ast::CptRow cpt_row(const Node& n) const {
    ast::CptRow row;
    row.range = range(n);
    for (const auto& c : n.children()) {
      if (c->is_type<g::row_key>()) {
        row.key = names(*c);
        continue;
      }
      Children values = c->children();
      row.values.reserve(values.size());
      row.value_ranges.reserve(values.size());
      for (const auto& v : values) {
        row.values.push_back(number_value(v->string_view()));
        row.value_ranges.push_back(range(*v));
      }
    }
    return row;
  }

  ast::BnNode bn_node(const Node& n) const {
    ast::BnNode node;
    node.range = range(n);
    node.name = name(*n.children().at(0));
    const Node& domain = *n.children().at(1);
    if (domain.is_type<g::node_type>()) {
      node.type = name(*domain.children().at(0));
    } else {
      node.values = names(domain);
    }
    if (n.children().size() > 2) node.parents = names(*n.children()[2]);
    return node;
  }

  ast::BnDecl bn_decl(const Node& n) const {
    ast::BnDecl bn;
    bn.name = name(*n.children().at(0));
    std::size_t nodes = 0;
    for (const auto& c : n.children()) nodes += c->is_type<g::node_decl>();
    bn.nodes.reserve(nodes);
    bn.cpts.reserve(n.children().size() - 1 - nodes);
    for (std::size_t i = 1; i < n.children().size(); ++i) {
      const Node& c = *n.children()[i];
      if (c.is_type<g::node_decl>()) {
        bn.nodes.push_back(bn_node(c));
        bn.item_order += 'n';
      } else {
        bn.cpts.push_back(cpt_decl(c));
        bn.item_order += 'c';
      }
    }
    return bn;
  }

  ast::Fact fact(const Node& n) const {
    ast::Fact f;
    f.range = range(n);
    std::size_t i = 0;
    if (n.children().at(0)->is_type<g::fact_negation>()) {
      f.negated = true;
      ++i;
    }
    f.atom = atom(*n.children().at(i));
    if (n.children().size() > i + 1) f.value = term(*n.children()[i + 1]);
    return f;
  }

  // The facts of an init block, moved out of the tree (Tree::commit_fact made them). An init
  // block that holds every fact parsed takes the list whole, without moving one.
  ast::List<ast::Fact> init_facts(const Node& n) const {
    ast::List<ast::Fact>& facts = tree_->facts;
    if (n.first_kid == 0 && n.kid_count == facts.size()) return std::move(facts);
    ast::List<ast::Fact> out;
    out.reserve(n.kid_count);
    auto from = facts.begin() + n.first_kid;
    out.insert(out.end(), std::make_move_iterator(from),
               std::make_move_iterator(from + n.kid_count));
    return out;
  }

  ast::InitBlock init_block(const Node& n) const { return {init_facts(n)}; }

  ast::ObjectDecl object_decl(const Node& n) const {
    ast::ObjectDecl o;
    o.names = names(n);
    o.type = o.names.back();
    o.names.pop_back();
    return o;
  }

  ast::AgentDecl agent_decl(const Node& n) const {
    ast::AgentDecl a;
    a.name = name(*n.children().at(0));
    a.kind = name(*n.children().at(1));
    if (n.children().size() > 2) {
      a.has_capabilities = true;
      a.capabilities = names(*n.children()[2]);
    }
    return a;
  }

  ast::ProblemDecl problem_decl(const Node& n) const {
    ast::ProblemDecl p;
    p.name = name(*n.children().at(0));
    p.domain = name(*n.children().at(1));
    for (std::size_t i = 2; i < n.children().size(); ++i) {
      const Node& c = *n.children()[i];
      p.item_ranges.push_back(range(c));
      if (c.is_type<g::object_decl>()) {
        p.objects.push_back(object_decl(c));
        p.item_order += 'o';
      } else if (c.is_type<g::agent_decl>()) {
        p.agents.push_back(agent_decl(c));
        p.item_order += 'a';
      } else if (c.is_type<g::init_block>()) {
        if (p.init.empty()) {
          p.init = init_facts(c);
        } else {
          auto facts = init_facts(c);
          p.init.insert(p.init.end(), std::make_move_iterator(facts.begin()),
                        std::make_move_iterator(facts.end()));
        }
        p.item_order += 'i';
      } else {
        p.tasks = block(*c.children().at(0), ast::Step::Kind::Sequence);
        p.tasks->range = range(c);
        p.item_order += 't';
      }
    }
    return p;
  }

  ast::TypeDecl type_decl(const Node& n) const {
    ast::TypeDecl t;
    t.is_kind = n.is_type<g::kind_decl>();
    t.name = name(*n.children().at(0));
    for (std::size_t i = 1; i < n.children().size(); ++i) {
      const Node& c = *n.children()[i];
      if (c.is_type<g::supertype>()) t.parent = name(*c.children().at(0));
      if (c.is_type<g::enum_values>()) {
        t.is_enum = true;
        t.values = names(c);
      }
    }
    return t;
  }

  ast::PredicateDecl predicate_decl(const Node& n) const {
    ast::PredicateDecl p;
    p.name = name(*n.children().at(0));
    p.params = params(n);
    if (n.is_type<g::state_decl>()) p.value_type = name(*n.children().back());
    return p;
  }

  ast::DeclNode decl_node(const Node& n) const {
    if (n.is_type<g::import_decl>()) {
      const Node& s = *n.children().at(0);
      std::string_view text = s.string_view();
      return ast::ImportDecl{unescape(text.substr(1, text.size() - 2)), range(s)};
    }
    if (n.is_type<g::domain_decl>()) return ast::DomainDecl{name(*n.children().at(0))};
    if (n.is_type<g::type_decl>() || n.is_type<g::kind_decl>()) return type_decl(n);
    if (n.is_type<g::object_decl>()) return object_decl(n);
    if (n.is_type<g::agent_decl>()) return agent_decl(n);
    if (n.is_type<g::predicate_decl>() || n.is_type<g::state_decl>()) return predicate_decl(n);
    if (n.is_type<g::operator_decl>()) return operator_decl(n);
    if (n.is_type<g::task_decl>()) return task_decl(n);
    if (n.is_type<g::method_decl>()) return method_decl(n);
    if (n.is_type<g::bn_decl>()) return bn_decl(n);
    if (n.is_type<g::cpt_decl>()) return cpt_decl(n);
    if (n.is_type<g::init_block>()) return init_block(n);
    return problem_decl(n);
  }

  // The grammar's number literals are what from_chars reads: an optional minus sign, digits, an
  // optional fraction and exponent. Out of range, strtod gives what C does (infinity or zero):
  // every number has an upper bound that infinity is above (E0005, compiler/sema/numbers.hpp).
  static double number_value(std::string_view text) {
    double value = 0;
    auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error == std::errc::result_out_of_range)
      value = std::strtod(std::string(text).c_str(), nullptr);
    return value;
  }

  static std::string unescape(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '\\' && i + 1 < s.size()) {
        char c = s[++i];
        out += c == 'n' ? '\n' : c == 't' ? '\t' : c;
      } else {
        out += s[i];
      }
    }
    return out;
  }

 private:
  uint32_t file_;
  Tree* tree_;
};

void Tree::commit_fact(const Open& o) {
  ast::Fact f = Builder(file, this).fact(nodes.back());
  nodes.truncate(o.nodes);
  kids.truncate(o.kids);
  facts.push_back(std::move(f));
}

// The facts of an init block end at its `}`: the ';' before it, outside comments, are at least
// as many as its facts (each fact ends with one), so that the list is reserved once and never
// moved while millions of facts are added. The count stops at the block's `}`, or at anything
// else no fact list holds (a `{` past the block's own, a string), so that it never reads past
// the block: after an unclosed `init {` it stops at the next block's brace, and a file of many
// of them costs one pass, not one pass each.
void Tree::start_init(const char* from, const char* end) {
  init_first_fact = static_cast<uint32_t>(facts.size());
  std::size_t semis = 0;
  bool opened = false;
  for (const char* p = from; p < end; ++p) {
    const char c = *p;
    if (c == ';') {
      ++semis;
    } else if (c == '}' || c == '"' || (c == '{' && opened)) {
      break;
    } else if (c == '{') {
      opened = true;
    } else if (c == '/' && p + 1 < end && p[1] == '/') {
      p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (p == nullptr) break;
    } else if (c == '/' && p + 1 < end && p[1] == '*') {
      std::string_view rest(p + 2, static_cast<std::size_t>(end - p - 2));
      std::size_t close = rest.find("*/");
      if (close == std::string_view::npos) break;
      p += close + 3;
    }
  }
  facts.reserve(facts.size() + semis);
}

// ---- Error recovery -----------------------------------------------------------------------------

constexpr std::string_view kDeclarationWords[] = {
    "import",   "domain", "type",   "kind", "object", "agent", "predicate", "state",
    "operator", "task",   "method", "bn",   "cpt",    "init",  "problem"};

bool starts_declaration(std::string_view text, std::size_t at) {
  if (text.compare(at, 3, "///") == 0) return true;
  for (auto w : kDeclarationWords) {
    if (text.compare(at, w.size(), w) != 0) continue;
    std::size_t after = at + w.size();
    if (after >= text.size()) return true;
    char c = text[after];
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (c & 0x80))) return true;
  }
  return false;
}

// The next line at or after `from` that starts (in column 1) with a declaration keyword, or the
// end of the text. Declarations of a canonically formatted file begin in column 1.
std::size_t resync_point(std::string_view text, std::size_t from) {
  std::size_t pos = text.find('\n', from);
  while (pos != std::string_view::npos) {
    std::size_t line = pos + 1;
    if (line < text.size() && starts_declaration(text, line)) return line;
    pos = text.find('\n', line);
  }
  return text.size();
}

// How many lines start with a declaration keyword: about the number of declarations, so that
// the module's declarations are not moved while it grows.
std::size_t declaration_lines(std::string_view text) {
  std::size_t count = 0;
  for (std::size_t line = 0; line < text.size();) {
    char c = text[line];
    if (c >= 'a' && c <= 'z' && starts_declaration(text, line)) ++count;
    std::size_t eol = text.find('\n', line);
    if (eol == std::string_view::npos) break;
    line = eol + 1;
  }
  return count;
}

// What the parser found at an error position, for the message.
std::string found_at(std::string_view text, std::size_t at) {
  if (at >= text.size()) return "end of file";
  std::size_t end = at;
  auto word_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (c & 0x80);
  };
  if (word_char(text[at])) {
    while (end < text.size() && word_char(text[end]) && end - at < 40) ++end;
    // Never cut inside a UTF-8 sequence.
    while (end < text.size() && end > at + 1 &&
           (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80)
      --end;
  } else {
    end = at + 1;
  }
  std::string token(text.substr(at, end - at));
  if (token == "\n") return "end of line";
  return "'" + token + "'";
}

bool word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (c & 0x80);
}

// The comment that holds byte `at`, if any.
const Comment* comment_at(const std::vector<Comment>& comments, std::size_t at) {
  auto c = std::partition_point(comments.begin(), comments.end(),
                                [&](const Comment& k) { return k.end <= at; });
  return c != comments.end() && c->begin <= at ? &*c : nullptr;
}

// Where the token before `at` ends: back over white space and comments, not before `floor`.
std::size_t previous_token_end(std::string_view text, const std::vector<Comment>& comments,
                               std::size_t floor, std::size_t at) {
  std::size_t p = at;
  for (;;) {
    while (p > floor && std::isspace(static_cast<unsigned char>(text[p - 1]))) --p;
    const Comment* c = p > floor ? comment_at(comments, p - 1) : nullptr;
    if (c == nullptr || c->begin < floor) return p;
    p = c->begin;
  }
}

// The first offset at or after `i` that is not white space or comment (at most `limit`).
std::size_t skip_blank(std::string_view text, const std::vector<Comment>& comments, std::size_t i,
                       std::size_t limit) {
  for (;;) {
    while (i < limit && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    const Comment* c = i < limit ? comment_at(comments, i) : nullptr;
    if (c == nullptr) return i;
    i = c->end;
  }
}

// The next word at or after `i`, over white space and comments: [begin, end), empty when the
// next token is not a word or lies at or after `limit`.
std::pair<std::size_t, std::size_t> next_word(std::string_view text,
                                              const std::vector<Comment>& comments, std::size_t i,
                                              std::size_t limit) {
  i = skip_blank(text, comments, i, limit);
  std::size_t b = i;
  while (i < limit && word_char(text[i])) ++i;
  return {b, i};
}

// The next character that is not white space or comment, at or after `i` (0 at `limit`).
char next_char(std::string_view text, const std::vector<Comment>& comments, std::size_t& i,
               std::size_t limit) {
  i = skip_blank(text, comments, i, limit);
  return i < limit ? text[i] : '\0';
}

// What a declaration dropped at a syntax error at `at` leaves behind for sema: the names it
// declared (poisoned: their uses are not unknown names), every name it mentions (not unused for
// the lints), and, for a method, the task it is for (which is not without a method).
void record_dropped(std::string_view text, const std::vector<Comment>& comments,
                    std::size_t decl_begin, std::size_t at, std::size_t end, ast::Module& module) {
  auto [kb, ke] = next_word(text, comments, decl_begin, at);
  std::string_view keyword = text.substr(kb, ke - kb);
  auto [nb, ne] = next_word(text, comments, ke, at);
  if (ne > nb) module.poisoned_names.emplace_back(text.substr(nb, ne - nb));
  if (keyword == "object") {
    // `object a, b, c : T`: every name of the list.
    std::size_t i = ne;
    while (ne > nb && next_char(text, comments, i, at) == ',') {
      std::tie(nb, ne) = next_word(text, comments, i + 1, at);
      if (ne > nb) module.poisoned_names.emplace_back(text.substr(nb, ne - nb));
      i = ne;
    }
  } else if (keyword == "method" && ne > nb) {
    auto [fb, fe] = next_word(text, comments, ne, at);
    auto [tb, te] = next_word(text, comments, fe, at);
    if (text.substr(fb, fe - fb) == "for" && te > tb && te < at)
      module.rejected_method_tasks.emplace_back(text.substr(tb, te - tb));
  }
  for (std::size_t i = decl_begin; i < end;) {
    if (const Comment* c = comment_at(comments, i)) {
      i = c->end;
    } else if (text[i] == '"') {
      for (++i; i < end && text[i] != '"' && text[i] != '\n';) i += text[i] == '\\' ? 2 : 1;
      ++i;
    } else if (word_char(text[i]) && !std::isdigit(static_cast<unsigned char>(text[i]))) {
      std::size_t b = i;
      while (i < end && word_char(text[i])) ++i;
      module.rejected_words.emplace_back(text.substr(b, i - b));
    } else {
      ++i;
    }
  }
}

std::string doc_before(std::string_view text, const std::vector<Comment>& comments,
                       std::size_t& next_comment, uint32_t decl_begin) {
  std::string doc;
  std::size_t i = next_comment;
  while (i < comments.size() && comments[i].end <= decl_begin) ++i;
  next_comment = i;
  // Walk back over the contiguous `///` lines that end right before the declaration.
  std::size_t k = i;
  uint32_t limit = decl_begin;
  std::vector<std::string_view> lines;
  while (k > 0) {
    const Comment& c = comments[k - 1];
    std::string_view between = text.substr(c.end, limit - c.end);
    if (!c.is_doc || between.find_first_not_of(" \t\r\n") != std::string_view::npos) break;
    if (std::count(between.begin(), between.end(), '\n') > 1) break;
    std::string_view body = text.substr(c.begin + 3, c.end - c.begin - 3);
    if (!body.empty() && body.front() == ' ') body.remove_prefix(1);
    while (!body.empty() && (body.back() == '\n' || body.back() == '\r')) body.remove_suffix(1);
    lines.push_back(body);
    limit = c.begin;
    --k;
  }
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    if (!doc.empty()) doc += '\n';
    doc += *it;
  }
  return doc;
}

}  // namespace

std::vector<Comment> scan_comments(std::string_view text) {
  std::vector<Comment> out;
  const std::size_t n = text.size();
  // Only '"' and '/' can open a string or a comment: find each with memchr, which is fast
  // over the long stretches between them.
  std::size_t next_quote = text.find('"'), next_slash = text.find('/');
  for (std::size_t i = 0; i < n;) {
    if (next_quote < i) next_quote = text.find('"', i);
    if (next_slash < i) next_slash = text.find('/', i);
    i = std::min(next_quote, next_slash);
    if (i >= n) break;
    if (text[i] == '"') {
      ++i;
      while (i < n && text[i] != '"' && text[i] != '\n') i += text[i] == '\\' ? 2 : 1;
      ++i;
    } else if (i + 1 < n && text[i + 1] == '/') {
      std::size_t end = text.find('\n', i);
      end = end == std::string_view::npos ? n : end;
      out.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(end),
                     text.compare(i, 3, "///") == 0, false});
      i = end;
    } else if (i + 1 < n && text[i + 1] == '*') {
      std::size_t end = text.find("*/", i + 2);
      end = end == std::string_view::npos ? n : end + 2;
      out.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(end), false, true});
      i = end;
    } else {
      ++i;
    }
  }
  return out;
}

namespace {

// A stretch of a file parsed on its own, in its own arena: the declarations from `begin` until
// the first one that starts at or after `stop`. `end` is where the next declaration starts.
struct Stretch {
  std::size_t begin = 0;
  std::size_t stop = 0;
  std::size_t end = 0;
  bool first = false;  // the module's own declarations: the others are appended to its list
  ast::Module module;
  DiagnosticSink sink;
};

// A method has one body and a problem one tasks block. The AST keeps one, so a second is
// reported here, where it is still in view: `fmt` then refuses the file instead of printing one
// body for both.
void report_repeated_body(const ast::Decl& d, DiagnosticSink& sink) {
  if (const auto* m = std::get_if<ast::MethodDecl>(&d.node);
      m != nullptr && std::count(m->clause_order.begin(), m->clause_order.end(), 'd') > 1) {
    sink.report("E0501", m->name.range,
                "method '" + m->name.text + "' has more than one 'do' clause")
        .note("a method has one body: put every step in one `do { ... }`");
  }
  if (const auto* p = std::get_if<ast::ProblemDecl>(&d.node);
      p != nullptr && std::count(p->item_order.begin(), p->item_order.end(), 't') > 1) {
    sink.report("E0503", p->name.range,
                "problem '" + p->name.text + "' has more than one tasks block")
        .note("a problem has one tasks block: list every task in one `tasks { ... }`");
  }
}

void parse_stretch(std::string_view text, uint32_t file, const std::vector<Comment>& comments,
                   Stretch& part) {
  part.module.file = file;
  part.module.arena = std::make_shared<ast::Arena>();
  ast::ArenaScope in_arena(part.module.arena.get());
  // Declarations are large: reserve so that they are not moved while the list grows. The first
  // stretch's list is reserved for the whole file, so that the others join it in place.
  const std::size_t until = part.first ? text.size() : part.stop;
  part.module.decls.reserve(declaration_lines(text.substr(part.begin, until - part.begin)) + 8);
  Tree tree;
  tree.text = text.data();
  tree.file = file;
  Builder builder(file, &tree);
  // Comments that end before the stretch cannot be the doc comment of a declaration in it.
  std::size_t next_comment = static_cast<std::size_t>(
      std::partition_point(comments.begin(), comments.end(),
                           [&](const Comment& c) { return c.end <= part.begin; }) -
      comments.begin());
  std::size_t offset = part.begin;
  while (offset < part.stop) {
    // Errors are placed by byte offset; the source manager turns that into line and column.
    pegtl::memory_input<pegtl::tracking_mode::lazy> in(text.data() + offset,
                                                       text.data() + text.size(), "", offset, 1, 1);
    std::size_t decl_begin = offset;
    try {
      pegtl::parse<g::skip, pegtl::nothing, g::control>(in);
      decl_begin = static_cast<std::size_t>(in.current() - text.data());
      if (in.empty() || decl_begin >= part.stop) {
        offset = decl_begin;
        break;
      }
      tree.clear();
      pegtl::parse<g::one_declaration, pegtl::nothing, build_control>(in, tree);
      const Node& decl = tree.nodes.back();
      ast::Decl d{builder.decl_node(decl), builder.range(decl), {}};
      d.doc = doc_before(text, comments, next_comment, static_cast<uint32_t>(decl_begin));
      report_repeated_body(d, part.sink);
      part.module.decls.push_back(std::move(d));
      offset = static_cast<std::size_t>(in.current() - text.data());
    } catch (const pegtl::parse_error& e) {
      std::size_t at = e.positions().empty() ? offset : e.positions().front().byte;
      std::string_view what = e.message();
      // Unterminated comments and strings are reported where they open.
      if (what.rfind("unterminated block comment", 0) == 0) {
        auto open = text.rfind("/*", at);
        if (open != std::string_view::npos && open >= offset) at = open;
      } else if (what.rfind("unterminated string", 0) == 0) {
        auto open = text.rfind('"', at > 0 ? at - 1 : 0);
        if (open != std::string_view::npos && open >= offset) at = open;
      }
      SourceRange r{file, static_cast<uint32_t>(at), static_cast<uint32_t>(at)};
      std::string message(e.message());
      const bool too_deep = dynamic_cast<const NestingError*>(&e) != nullptr;
      if (message.rfind("unterminated", 0) != 0 && !too_deep)
        message += ", found " + found_at(text, at);
      // A ';' missing at the end of a line is reported where it is missing, just after the
      // line's last token (as rustc and clang do), not at the first token of a later line.
      std::size_t missing_semi = std::string_view::npos;
      if (what == g::error_message<g::semi>) {
        std::size_t end = previous_token_end(text, comments, decl_begin, at);
        if (end > decl_begin && text.substr(end, at - end).find('\n') != std::string_view::npos)
          missing_semi = end;
      }
      if (missing_semi != std::string_view::npos) {
        r.begin = r.end = static_cast<uint32_t>(missing_semi);
        auto lines = std::count(text.begin() + missing_semi, text.begin() + at, '\n');
        message += lines == 1 ? " on the next line" : " " + std::to_string(lines) + " lines below";
      }
      auto& reported = part.sink.report("E0001", r, message);
      if (too_deep) reported.note("split the expression or the block into smaller pieces");
      if (missing_semi != std::string_view::npos) reported.fix(r, ";");
      bool at_declaration =
          at > offset && (at == 0 || text[at - 1] == '\n') && starts_declaration(text, at);
      std::size_t next = at_declaration ? at : resync_point(text, std::max(at, offset));
      if (what.rfind("unterminated block comment", 0) == 0) next = text.size();  // all comment
      record_dropped(text, comments, decl_begin, at, next, part.module);
      offset = next;
    }
  }
  part.end = std::max(offset, part.begin);
}

// Where the file is cut into `count` stretches: lines that start a declaration outside any
// comment, near equal shares of the text. Fewer cuts when the file has too few such lines.
std::vector<std::size_t> stretch_starts(std::string_view text, const std::vector<Comment>& comments,
                                        std::size_t count) {
  std::vector<std::size_t> starts{0};
  auto in_comment = [&](std::size_t at) {
    auto c = std::partition_point(comments.begin(), comments.end(),
                                  [&](const Comment& k) { return k.end <= at; });
    return c != comments.end() && c->begin <= at;
  };
  for (std::size_t k = 1; k < count; ++k) {
    std::size_t at = std::max(starts.back() + 1, text.size() * k / count);
    for (;;) {
      at = resync_point(text, at > 0 ? at - 1 : 0);
      if (at >= text.size() || !in_comment(at)) break;
      ++at;
    }
    if (at >= text.size()) break;
    starts.push_back(at);
  }
  return starts;
}

std::size_t stretch_count(std::size_t bytes, const ParseOptions& options) {
  return thread_count(options.threads, bytes, options.min_stretch_bytes);
}

}  // namespace

std::vector<std::size_t> parse_stretch_starts(std::string_view text, const ParseOptions& options) {
  return stretch_starts(text, scan_comments(text), stretch_count(text.size(), options));
}

// Large files are parsed in stretches on several threads. The result is the one a single pass
// gives: a stretch starts where the sequential parser would start a declaration only if the
// stretch before it ended exactly there; otherwise (a declaration, or the recovery from an
// error, ran over the cut) it is parsed again from where the one before it really ended.
ast::Module parse_module(const SourceManager& sm, uint32_t file, DiagnosticSink& sink,
                         const ParseOptions& options) {
  std::string_view text = sm.file(file).text;
  const std::vector<Comment> comments = scan_comments(text);
  const std::vector<std::size_t> starts =
      stretch_starts(text, comments, stretch_count(text.size(), options));
  std::vector<Stretch> parts(starts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    parts[i].begin = starts[i];
    parts[i].stop = i + 1 < starts.size() ? starts[i + 1] : text.size();
  }
  parts[0].first = true;
  run_parallel(parts.size(), [&](std::size_t i) { parse_stretch(text, file, comments, parts[i]); });
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].begin == parts[i - 1].end) continue;
    Stretch again;
    again.begin = parts[i - 1].end;
    again.stop = std::max(parts[i].stop, again.begin);
    parse_stretch(text, file, comments, again);
    parts[i] = std::move(again);
  }
  ast::Module module = std::move(parts[0].module);
  sink.absorb(parts[0].sink);
  if (parts.size() == 1) return module;
  std::size_t total = 0;
  for (const auto& part : parts) total += part.module.decls.size();
  ast::ArenaScope in_arena(module.arena.get());
  module.decls.reserve(total);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    ast::Module& m = parts[i].module;
    std::move(m.decls.begin(), m.decls.end(), std::back_inserter(module.decls));
    std::move(m.poisoned_names.begin(), m.poisoned_names.end(),
              std::back_inserter(module.poisoned_names));
    std::move(m.rejected_words.begin(), m.rejected_words.end(),
              std::back_inserter(module.rejected_words));
    std::move(m.rejected_method_tasks.begin(), m.rejected_method_tasks.end(),
              std::back_inserter(module.rejected_method_tasks));
    module.arena->absorb(*m.arena);
    sink.absorb(parts[i].sink);
  }
  return module;
}

}  // namespace coplan

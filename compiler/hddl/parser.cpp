#include "compiler/hddl/parser.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>

#include "grammar/hddl/errors.hpp"

namespace coplan::hddl {

namespace {

namespace pegtl = tao::pegtl;
namespace g = coplan::hddl_grammar;

// ---- Tokens and the parenthesis tree ----------------------------------------------------------

enum class TokenKind { open, close, symbol };

struct Token {
  TokenKind kind;
  uint32_t begin, end;
};

template <typename Rule>
struct token_action : pegtl::nothing<Rule> {};

struct Tokens {
  const char* base;
  std::vector<Token> list;
};

template <TokenKind K>
struct push_token {
  template <typename ActionInput>
  static void apply(const ActionInput& in, Tokens& tokens) {
    auto begin = static_cast<uint32_t>(in.begin() - tokens.base);
    tokens.list.push_back({K, begin, begin + static_cast<uint32_t>(in.size())});
  }
};
template <>
struct token_action<g::open> : push_token<TokenKind::open> {};
template <>
struct token_action<g::close> : push_token<TokenKind::close> {};
template <>
struct token_action<g::symbol> : push_token<TokenKind::symbol> {};

struct Node {
  bool list = false;
  std::string text;  // a symbol, in lower case
  SourceRange range;
  std::vector<Node> items;
};

// Thrown to abandon the construct being read once its error is reported.
struct Abandon {};

class Reader {
 public:
  Reader(const SourceManager& sources, uint32_t file, DiagnosticSink& sink)
      : sources_(sources), file_(file), sink_(sink), text_(sources.file(file).text) {}

  // Tokenizes and pairs the parentheses; false (with the error reported) when that fails.
  bool read_tree(Node& root) {
    Tokens tokens{text_.data(), {}};
    pegtl::memory_input<pegtl::tracking_mode::lazy> in(text_.data(), text_.data() + text_.size(),
                                                       sources_.file(file_).path);
    try {
      pegtl::parse<g::file, token_action, g::control>(in, tokens);
    } catch (const pegtl::parse_error& e) {
      auto at = static_cast<uint32_t>(e.positions().empty() ? 0 : e.positions().front().byte);
      std::string found = at < text_.size() ? found_char(at) : "the end of the file";
      error("E0901", {file_, at, at + 1}, std::string(e.message()) + ", found " + found);
      return false;
    }
    root.list = true;
    root.range = {file_, 0, static_cast<uint32_t>(text_.size())};
    std::vector<Node*> stack{&root};
    for (const Token& t : tokens.list) {
      SourceRange r{file_, t.begin, t.end};
      if (t.kind == TokenKind::open) {
        if (static_cast<int>(stack.size()) > kMaxNesting) {
          error("E0901", r,
                "parentheses nest deeper than " + std::to_string(kMaxNesting) + " levels")
              .note("HDDL domains and problems need only a few levels; look for a missing ')'");
          return false;
        }
        Node n;
        n.list = true;
        n.range = r;
        stack.back()->items.push_back(std::move(n));
        stack.push_back(&stack.back()->items.back());
      } else if (t.kind == TokenKind::close) {
        if (stack.size() == 1) {
          error("E0901", r, "unmatched ')': no '(' is open here")
              .note("remove it, or look for a ')' too many before it");
          return false;
        }
        stack.back()->range.end = t.end;
        stack.pop_back();
      } else {
        Node n;
        n.text = lower(std::string_view(text_).substr(t.begin, t.end - t.begin));
        n.range = r;
        stack.back()->items.push_back(std::move(n));
      }
    }
    if (stack.size() > 1) {
      const Node* open = stack.back();
      error("E0901", {file_, open->range.begin, open->range.begin + 1},
            "unclosed '(': the file ends before its ')'")
          .note("add the missing ')' where the construct ends");
      return false;
    }
    return true;
  }

  std::optional<Domain> domain(const Node& root) {
    const Node* def = definition(root, "domain");
    if (!def) return std::nullopt;
    Domain d;
    d.file = file_;
    d.name = header_name(*def, "domain");
    for (std::size_t i = 2; i < def->items.size(); ++i) {
      try {
        domain_section(def->items[i], d);
      } catch (const Abandon&) {
      }
    }
    if (failed_) return std::nullopt;
    return d;
  }

  std::optional<Problem> problem(const Node& root) {
    const Node* def = definition(root, "problem");
    if (!def) return std::nullopt;
    Problem p;
    p.file = file_;
    p.name = header_name(*def, "problem");
    bool has_domain = false;
    for (std::size_t i = 2; i < def->items.size(); ++i) {
      try {
        const Node& s = def->items[i];
        if (section_keyword(s) == ":domain") has_domain = true;
        problem_section(s, p);
      } catch (const Abandon&) {
      }
    }
    if (!has_domain && !failed_) {
      error("E0901", def->items[0].range, "the problem does not name its domain")
          .note("add (:domain NAME) after (problem NAME)");
    }
    if (!p.has_htn && !failed_) {
      error("E0902", def->items[1].range,
            "the problem has no initial task network (:htn): only hierarchical problems are "
            "supported")
          .note("add (:htn :ordered-subtasks (and (task0 (TASK ARGS)) ...))");
    }
    if (failed_) return std::nullopt;
    return p;
  }

 private:
  static std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  }

  std::string found_char(uint32_t at) const {
    unsigned char c = static_cast<unsigned char>(text_[at]);
    if (c == '\n') return "a line break";
    if (c < 0x20 || c == 0x7f) return "the control character " + std::to_string(c);
    if (c >= 0x80) {
      std::size_t n = 1;
      while (at + n < text_.size() && (static_cast<unsigned char>(text_[at + n]) & 0xC0) == 0x80)
        ++n;
      return "'" + text_.substr(at, n) + "'";
    }
    return std::string("'") + static_cast<char>(c) + "'";
  }

  Diagnostic& error(std::string_view code, SourceRange r, std::string message) {
    failed_ = true;
    return sink_.report(code, r, std::move(message));
  }
  [[noreturn]] void fail(std::string_view code, SourceRange r, std::string message,
                         std::string note = {}) {
    auto& d = error(code, r, std::move(message));
    if (!note.empty()) d.note(std::move(note));
    throw Abandon{};
  }

  static std::string describe(const Node& n) {
    if (n.list) return n.items.empty() ? "'()'" : "a list";
    return "'" + n.text + "'";
  }
  SourceRange end_of(const Node& list) const {
    uint32_t e = list.range.end > list.range.begin ? list.range.end - 1 : list.range.begin;
    return {file_, e, e + 1};
  }

  static bool is_keyword(const Node& n) { return !n.list && !n.text.empty() && n.text[0] == ':'; }
  static bool is_variable(const Node& n) { return !n.list && !n.text.empty() && n.text[0] == '?'; }
  static bool is_name(const Node& n) {
    if (n.list || n.text.empty()) return false;
    if (!std::isalpha(static_cast<unsigned char>(n.text[0]))) return false;
    return std::all_of(n.text.begin(), n.text.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    });
  }
  static bool is_variable_name(const Node& n) {
    if (!is_variable(n) || n.text.size() < 2) return false;
    Node rest;
    rest.text = n.text.substr(1);
    return is_name(rest);
  }
  static std::string section_keyword(const Node& s) {
    if (!s.list || s.items.empty() || s.items[0].list) return {};
    return s.items[0].text;
  }

  Name name_of(const Node& n, std::string_view what) {
    if (!is_name(n)) {
      fail("E0901", n.range, "expected " + std::string(what) + ", found " + describe(n),
           "HDDL names start with a letter, then letters, digits, '-' and '_'");
    }
    return {n.text, n.range};
  }

  const Node& expect_list(const Node& n, std::string_view what) {
    if (!n.list) fail("E0901", n.range, "expected " + std::string(what) + ", found " + describe(n));
    return n;
  }

  // (define (KIND NAME) ...)
  const Node* definition(const Node& root, std::string_view kind) {
    const std::string want = "(define (" + std::string(kind) + " NAME) ...)";
    if (root.items.empty()) {
      error("E0901", {file_, 0, 0}, "the file is empty: expected " + want);
      return nullptr;
    }
    const Node& def = root.items[0];
    bool ok = def.list && def.items.size() >= 2 && !def.items[0].list &&
              def.items[0].text == "define" && def.items[1].list &&
              def.items[1].items.size() == 2 && !def.items[1].items[0].list &&
              def.items[1].items[0].text == kind;
    if (!ok) {
      auto& d = error("E0901", def.range, "expected " + want);
      if (def.list && def.items.size() >= 2 && def.items[1].list && !def.items[1].items.empty() &&
          !def.items[1].items[0].list) {
        const std::string& other = def.items[1].items[0].text;
        if (other == "domain" || other == "problem")
          d.note("this file defines a " + other + "; give the domain file first, then the problem");
      }
      return nullptr;
    }
    if (!is_name(def.items[1].items[1])) {
      error("E0901", def.items[1].items[1].range,
            "expected the " + std::string(kind) + "'s name, found " +
                describe(def.items[1].items[1]));
      return nullptr;
    }
    if (root.items.size() > 1) {
      error("E0901", root.items[1].range,
            "text after the end of the " + std::string(kind) + " definition")
          .note("a file holds one (define ...); look for a ')' too many before this");
      return nullptr;
    }
    return &def;
  }
  Name header_name(const Node& def, std::string_view) {
    const Node& n = def.items[1].items[1];
    return {n.text, n.range};
  }

  // ---- Shared pieces ---------------------------------------------------------------------------

  // `?a ?b - t ?c - (either t u) ?d` (variables) or `a b - t c` (objects and constants).
  std::vector<TypedName> typed_list(const Node& list, std::size_t from, bool variables) {
    std::vector<TypedName> out;
    std::size_t pending = 0;  // names in `out` still without a type
    for (std::size_t i = from; i < list.items.size(); ++i) {
      const Node& n = list.items[i];
      if (!n.list && n.text == "-") {
        if (pending == 0) fail("E0901", n.range, "'-' without names before it to give a type");
        if (i + 1 >= list.items.size())
          fail("E0901", n.range, "expected a type after '-'", "write the type, as in ?v - vehicle");
        std::vector<Name> types = type_ref(list.items[i + 1]);
        for (std::size_t k = out.size() - pending; k < out.size(); ++k) out[k].types = types;
        pending = 0;
        ++i;
        continue;
      }
      if (variables) {
        if (!is_variable_name(n)) {
          fail("E0901", n.range, "expected a variable such as ?x, found " + describe(n));
        }
      } else if (!is_name(n)) {
        fail("E0901", n.range, "expected an object name, found " + describe(n),
             "HDDL names start with a letter, then letters, digits, '-' and '_'");
      }
      out.push_back({{n.text, n.range}, {}});
      ++pending;
    }
    return out;
  }

  std::vector<Name> type_ref(const Node& n) {
    if (!n.list) return {name_of(n, "a type name")};
    if (n.items.empty() || n.items[0].list || n.items[0].text != "either" || n.items.size() < 2) {
      fail("E0901", n.range, "expected a type name or (either TYPE ...), found " + describe(n));
    }
    std::vector<Name> out;
    for (std::size_t i = 1; i < n.items.size(); ++i)
      out.push_back(name_of(n.items[i], "a type name"));
    return out;
  }

  std::vector<TypedName> parameters(const Node& n) {
    expect_list(n, "the parameter list, as in (?v - vehicle ?l - location)");
    return typed_list(n, 0, true);
  }

  Term term(const Node& n) {
    if (n.list) {
      fail("E0902", n.range,
           "a function term is not supported: arguments are variables and objects only",
           "object and numeric fluents (:object-fluents, :numeric-fluents) are outside the "
           "supported fragment");
    }
    if (is_variable(n)) {
      if (!is_variable_name(n))
        fail("E0901", n.range, "expected a variable such as ?x, found " + describe(n));
      return {{n.text, n.range}, true};
    }
    return {name_of(n, "a variable or an object"), false};
  }

  Atom atom(const Node& n, std::string_view what) {
    if (!n.list || n.items.empty()) {
      fail("E0901", n.range, "expected " + std::string(what) + ", found " + describe(n));
    }
    Atom a;
    a.predicate = name_of(n.items[0], "a predicate name");
    a.range = n.range;
    for (std::size_t i = 1; i < n.items.size(); ++i) a.args.push_back(term(n.items[i]));
    return a;
  }

  static bool numeric_word(const std::string& w) {
    return w == "<" || w == ">" || w == "<=" || w == ">=" || w == "increase" || w == "decrease" ||
           w == "assign" || w == "scale-up" || w == "scale-down" || w == "+" || w == "*" ||
           w == "/";
  }

  [[noreturn]] void unsupported_numeric(const Node& n) {
    fail("E0902", n.range,
         "numeric expression '" + n.items[0].text +
             "' is not supported: numeric fluents (:numeric-fluents) are outside the supported "
             "fragment",
         "the supported requirements are listed in docs/hddl.md");
  }

  Formula formula(const Node& n, int depth = 0) {
    Formula f;
    f.range = n.range;
    if (!n.list) {
      fail("E0901", n.range, "expected a condition in parentheses, found " + describe(n),
           "conditions are (p ?x), (not ...), (and ...), (or ...), (= ?x ?y), (forall ...) or "
           "(exists ...)");
    }
    if (n.items.empty()) return f;  // () is true
    const Node& head = n.items[0];
    if (head.list) fail("E0901", head.range, "expected a predicate or a connective, found a list");
    const std::string& w = head.text;
    auto sub = [&](std::size_t from) {
      for (std::size_t i = from; i < n.items.size(); ++i)
        f.children.push_back(formula(n.items[i], depth + 1));
    };
    auto count = [&](std::size_t k, std::string_view shape) {
      if (n.items.size() != k + 1)
        fail("E0901", n.range, "'" + w + "' takes " + std::string(shape));
    };
    if (w == "and") {
      f.kind = FormulaKind::And;
      sub(1);
    } else if (w == "or") {
      f.kind = FormulaKind::Or;
      sub(1);
    } else if (w == "not") {
      count(1, "one condition, as in (not (p ?x))");
      f.kind = FormulaKind::Not;
      sub(1);
    } else if (w == "imply") {
      count(2, "two conditions, as in (imply (p ?x) (q ?x))");
      f.kind = FormulaKind::Imply;
      sub(1);
    } else if (w == "forall" || w == "exists") {
      count(2, "a parameter list and a condition, as in (" + w + " (?x - t) (p ?x))");
      f.kind = w == "forall" ? FormulaKind::Forall : FormulaKind::Exists;
      f.vars = parameters(n.items[1]);
      f.children.push_back(formula(n.items[2], depth + 1));
    } else if (w == "=") {
      count(2, "two terms, as in (= ?x ?y)");
      f.kind = FormulaKind::Equal;
      f.atom.predicate = {w, head.range};
      f.atom.range = n.range;
      f.atom.args = {term(n.items[1]), term(n.items[2])};
    } else if (numeric_word(w)) {
      unsupported_numeric(n);
    } else if (w == "when") {
      fail("E0901", n.range, "'when' is an effect, not a condition");
    } else {
      f.kind = FormulaKind::Atom;
      f.atom = atom(n, "a condition");
    }
    return f;
  }

  Effect effect(const Node& n) {
    Effect e;
    e.range = n.range;
    if (!n.list) {
      fail("E0901", n.range, "expected an effect in parentheses, found " + describe(n),
           "effects are (p ?x), (not (p ?x)), (and ...), (forall ...) or (when ...)");
    }
    if (n.items.empty()) return e;
    const Node& head = n.items[0];
    if (head.list)
      fail("E0901", head.range, "expected a predicate or 'and', 'not', 'forall', 'when'");
    const std::string& w = head.text;
    if (w == "and") {
      for (std::size_t i = 1; i < n.items.size(); ++i) e.children.push_back(effect(n.items[i]));
    } else if (w == "not") {
      if (n.items.size() != 2) fail("E0901", n.range, "'not' takes one atom, as in (not (p ?x))");
      const Node& a = n.items[1];
      if (a.list && !a.items.empty() && !a.items[0].list &&
          (a.items[0].text == "and" || a.items[0].text == "not" || a.items[0].text == "forall" ||
           a.items[0].text == "when" || a.items[0].text == "=")) {
        fail("E0901", a.range, "'not' in an effect takes one atom, as in (not (p ?x))");
      }
      e.kind = EffectKind::Delete;
      e.atom = atom(a, "an atom to delete");
    } else if (w == "forall") {
      if (n.items.size() != 3)
        fail("E0901", n.range, "'forall' takes a parameter list and an effect");
      e.kind = EffectKind::Forall;
      e.vars = parameters(n.items[1]);
      e.children.push_back(effect(n.items[2]));
    } else if (w == "when") {
      if (n.items.size() != 3) fail("E0901", n.range, "'when' takes a condition and an effect");
      e.kind = EffectKind::When;
      e.condition.push_back(formula(n.items[1]));
      e.children.push_back(effect(n.items[2]));
    } else if (numeric_word(w)) {
      unsupported_numeric(n);
    } else if (w == "or" || w == "exists" || w == "imply" || w == "=") {
      fail("E0901", n.range, "'" + w + "' is a condition, not an effect");
    } else {
      e.kind = EffectKind::Add;
      e.atom = atom(n, "an effect");
    }
    return e;
  }

  // Keyword arguments of a section: `:parameters (...) :task (...)`, each keyword once.
  struct Keyed {
    std::string key;
    const Node* key_node;
    const Node* value;
  };
  std::vector<Keyed> keyed(const Node& s, std::size_t from,
                           std::initializer_list<std::string_view> allowed, std::string_view what) {
    std::vector<Keyed> out;
    for (std::size_t i = from; i < s.items.size(); i += 2) {
      const Node& k = s.items[i];
      if (!is_keyword(k)) {
        fail("E0901", k.range,
             "expected a keyword of the " + std::string(what) + ", found " + describe(k));
      }
      if (std::find(allowed.begin(), allowed.end(), k.text) == allowed.end()) {
        unsupported_key(k, what, allowed);
      }
      for (const auto& seen : out) {
        if (seen.key == k.text)
          fail("E0901", k.range, "'" + k.text + "' given twice in the " + std::string(what));
      }
      if (i + 1 >= s.items.size()) fail("E0901", k.range, "'" + k.text + "' without a value");
      out.push_back({k.text, &k, &s.items[i + 1]});
    }
    return out;
  }
  [[noreturn]] void unsupported_key(const Node& k, std::string_view what,
                                    std::initializer_list<std::string_view> allowed) {
    std::string list;
    for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    if (k.text == ":constraints") {
      fail("E0902", k.range,
           "method and task-network constraints (:constraints) are not supported");
    }
    if (k.text == ":duration" || k.text == ":condition") {
      fail("E0902", k.range,
           "'" + k.text +
               "' belongs to durative actions (:durative-actions), "
               "which are not supported");
    }
    fail("E0901", k.range, "unknown keyword '" + k.text + "' in the " + std::string(what),
         "expected one of " + list);
  }
  static const Keyed* find(const std::vector<Keyed>& ks, std::string_view key) {
    for (const auto& k : ks) {
      if (k.key == key) return &k;
    }
    return nullptr;
  }

  // The subtasks of a method or of the initial network, ordered: `:ordered-subtasks` as written,
  // `:subtasks` by its `:ordering`, which must be a total order.
  std::vector<Subtask> task_network(const std::vector<Keyed>& ks, SourceRange where,
                                    std::string_view owner) {
    const Keyed* ordered = find(ks, ":ordered-subtasks");
    if (!ordered) ordered = find(ks, ":ordered-tasks");
    const Keyed* plain = find(ks, ":subtasks");
    if (!plain) plain = find(ks, ":tasks");
    const Keyed* ordering = find(ks, ":ordering");
    if (ordered && plain) {
      fail("E0901", plain->key_node->range,
           "both " + ordered->key + " and " + plain->key + " given in the " + std::string(owner));
    }
    if (ordered && ordering) {
      fail("E0901", ordering->key_node->range,
           ":ordering given with " + ordered->key + ", whose subtasks are already in order");
    }
    const Keyed* src = ordered ? ordered : plain;
    if (!src) {
      if (ordering) fail("E0901", ordering->key_node->range, ":ordering without :subtasks");
      return {};
    }
    std::vector<Subtask> subs = subtask_list(*src->value);
    if (ordered || subs.size() <= 1) {
      if (ordering && !ordering_empty(*ordering->value) && subs.size() <= 1) {
        orderings(*ordering->value, subs);  // checks the ids it names
      }
      return subs;
    }
    auto pairs = ordering ? orderings(*ordering->value, subs) : std::vector<std::pair<int, int>>{};
    return total_order(subs, pairs, ordering ? ordering->value->range : where, owner);
  }

  static bool ordering_empty(const Node& n) {
    return n.list && (n.items.empty() ||
                      (n.items.size() == 1 && !n.items[0].list && n.items[0].text == "and"));
  }

  Subtask subtask(const Node& n) {
    if (!n.list || n.items.empty()) {
      fail("E0901", n.range,
           "expected a subtask, as in (task0 (deliver ?p ?l)), found " + describe(n));
    }
    Subtask s;
    s.range = n.range;
    if (n.items.size() == 2 && n.items[1].list) {
      s.id = name_of(n.items[0], "a subtask id");
      const Node& call = n.items[1];
      if (call.items.empty())
        fail("E0901", call.range, "expected the subtask's task, as in (deliver ?p ?l)");
      s.task = name_of(call.items[0], "a task or action name");
      for (std::size_t i = 1; i < call.items.size(); ++i) s.args.push_back(term(call.items[i]));
    } else {
      s.task = name_of(n.items[0], "a task or action name");
      for (std::size_t i = 1; i < n.items.size(); ++i) s.args.push_back(term(n.items[i]));
    }
    return s;
  }

  std::vector<Subtask> subtask_list(const Node& n) {
    expect_list(n, "the subtasks, as in (and (task0 (get_to ?v ?l)) (task1 (load ?v ?l ?p)))");
    std::vector<Subtask> out;
    if (n.items.empty()) return out;
    if (!n.items[0].list && n.items[0].text == "and") {
      for (std::size_t i = 1; i < n.items.size(); ++i) out.push_back(subtask(n.items[i]));
    } else {
      out.push_back(subtask(n));
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (!out[i].id.text.empty() && out[i].id.text == out[j].id.text) {
          error("E0901", out[i].id.range, "subtask id '" + out[i].id.text + "' used twice")
              .note("first used here", out[j].id.range);
          throw Abandon{};
        }
      }
    }
    return out;
  }

  int subtask_index(const Node& id, const std::vector<Subtask>& subs) {
    Name n = name_of(id, "a subtask id");
    for (std::size_t i = 0; i < subs.size(); ++i) {
      if (subs[i].id.text == n.text) return static_cast<int>(i);
    }
    fail("E0901", id.range, "unknown subtask id '" + n.text + "' in the ordering");
  }

  std::vector<std::pair<int, int>> orderings(const Node& n, const std::vector<Subtask>& subs) {
    expect_list(n, "the ordering constraints, as in (and (< task0 task1))");
    std::vector<const Node*> items;
    if (n.items.empty()) return {};
    if (!n.items[0].list && n.items[0].text == "and") {
      for (std::size_t i = 1; i < n.items.size(); ++i) items.push_back(&n.items[i]);
    } else {
      items.push_back(&n);
    }
    std::vector<std::pair<int, int>> out;
    for (const Node* c : items) {
      if (!c->list || c->items.size() != 3 || c->items[0].list ||
          (c->items[0].text != "<" && c->items[0].text != ">")) {
        fail("E0901", c->range, "expected an ordering constraint, as in (< task0 task1)");
      }
      int a = subtask_index(c->items[1], subs), b = subtask_index(c->items[2], subs);
      if (c->items[0].text == ">") std::swap(a, b);
      if (a == b) fail("E0901", c->range, "a subtask cannot be ordered before itself");
      out.push_back({a, b});
    }
    return out;
  }

  std::vector<Subtask> total_order(const std::vector<Subtask>& subs,
                                   const std::vector<std::pair<int, int>>& pairs, SourceRange where,
                                   std::string_view owner) {
    const std::size_t n = subs.size();
    std::vector<std::vector<bool>> before(n, std::vector<bool>(n, false));
    for (auto [a, b] : pairs) before[a][b] = true;
    for (std::size_t k = 0; k < n; ++k)  // transitive closure (subtask lists are short)
      for (std::size_t i = 0; i < n; ++i)
        if (before[i][k])
          for (std::size_t j = 0; j < n; ++j)
            if (before[k][j]) before[i][j] = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (before[i][i]) {
        fail("E0901", where,
             "the ordering of the " + std::string(owner) + " is cyclic: subtask '" +
                 subs[i].id.text + "' comes before itself");
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        if (!before[i][j] && !before[j][i]) {
          auto& d =
              error("E0902", where,
                    "the subtasks of the " + std::string(owner) + " are only partially ordered: '" +
                        subs[i].id.text + "' and '" + subs[j].id.text + "' are not ordered");
          d.note("only totally ordered task networks are supported; add (< " + subs[i].id.text +
                 " " + subs[j].id.text + ") or the reverse if either order is right");
          throw Abandon{};
        }
      }
    }
    std::vector<std::size_t> idx(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return before[a][b]; });
    std::vector<Subtask> out;
    for (auto i : idx) out.push_back(subs[i]);
    return out;
  }

  std::vector<Name> requirements(const Node& s) {
    std::vector<Name> out;
    for (std::size_t i = 1; i < s.items.size(); ++i) {
      const Node& r = s.items[i];
      if (!is_keyword(r))
        fail("E0901", r.range, "expected a requirement such as :typing, found " + describe(r));
      if (!supported_requirement(r.text)) {
        error("E0902", r.range, "requirement '" + r.text + "' is not supported")
            .note("the supported requirements are listed in docs/hddl.md");
        continue;
      }
      out.push_back({r.text, r.range});
    }
    return out;
  }

  // ---- Domain sections -------------------------------------------------------------------------

  void domain_section(const Node& s, Domain& d) {
    std::string k = section_keyword(s);
    if (k.empty())
      fail("E0901", s.range,
           "expected a section such as (:types ...) or (:action ...), found " + describe(s));
    if (k == ":requirements") {
      auto r = requirements(s);
      d.requirements.insert(d.requirements.end(), r.begin(), r.end());
    } else if (k == ":types") {
      auto list = typed_list(s, 1, false);
      for (auto& t : list) d.types.push_back({t.name, t.types});
    } else if (k == ":constants") {
      auto list = typed_list(s, 1, false);
      d.constants.insert(d.constants.end(), list.begin(), list.end());
    } else if (k == ":predicates") {
      for (std::size_t i = 1; i < s.items.size(); ++i) {
        const Node& p = s.items[i];
        if (!p.list || p.items.empty())
          fail("E0901", p.range, "expected a predicate, as in (at ?x - locatable ?l - location)");
        d.predicates.push_back(
            {name_of(p.items[0], "a predicate name"), typed_list(p, 1, true), p.range});
      }
    } else if (k == ":task") {
      if (s.items.size() < 2) fail("E0901", s.range, "expected the task's name");
      auto ks = keyed(s, 2, {":parameters"}, "task");
      const Keyed* params = find(ks, ":parameters");
      d.tasks.push_back({name_of(s.items[1], "the task's name"),
                         params ? parameters(*params->value) : std::vector<TypedName>{}, s.range});
    } else if (k == ":method") {
      if (s.items.size() < 2) fail("E0901", s.range, "expected the method's name");
      Method m;
      m.name = name_of(s.items[1], "the method's name");
      m.range = s.range;
      auto ks = keyed(s, 2,
                      {":parameters", ":task", ":precondition", ":ordered-subtasks",
                       ":ordered-tasks", ":subtasks", ":tasks", ":ordering"},
                      "method");
      if (const Keyed* p = find(ks, ":parameters")) m.params = parameters(*p->value);
      const Keyed* t = find(ks, ":task");
      if (!t)
        fail("E0901", m.name.range,
             "method '" + m.name.text + "' does not say which task it decomposes",
             "add :task (TASK ?args)");
      const Node& call = *t->value;
      if (!call.list || call.items.empty())
        fail("E0901", call.range, "expected the task, as in :task (deliver ?p ?l)");
      m.task = name_of(call.items[0], "a task name");
      m.task_range = call.range;
      for (std::size_t i = 1; i < call.items.size(); ++i)
        m.task_args.push_back(term(call.items[i]));
      if (const Keyed* p = find(ks, ":precondition")) m.pre = formula(*p->value);
      m.subtasks = task_network(ks, m.name.range, "method '" + m.name.text + "'");
      d.methods.push_back(std::move(m));
    } else if (k == ":action") {
      if (s.items.size() < 2) fail("E0901", s.range, "expected the action's name");
      Action a;
      a.name = name_of(s.items[1], "the action's name");
      a.range = s.range;
      auto ks = keyed(s, 2, {":parameters", ":precondition", ":effect"}, "action");
      if (const Keyed* p = find(ks, ":parameters")) a.params = parameters(*p->value);
      if (const Keyed* p = find(ks, ":precondition")) a.pre = formula(*p->value);
      if (const Keyed* p = find(ks, ":effect")) a.effect = effect(*p->value);
      d.actions.push_back(std::move(a));
    } else if (k == ":durative-action") {
      fail("E0902", s.items[0].range, "durative actions (:durative-actions) are not supported");
    } else if (k == ":functions") {
      fail("E0902", s.items[0].range,
           "functions are not supported: numeric fluents (:numeric-fluents) and action costs are "
           "outside the supported fragment");
    } else if (k == ":derived") {
      fail("E0902", s.items[0].range, "derived predicates (:derived-predicates) are not supported");
    } else if (k == ":constraints") {
      fail("E0902", s.items[0].range, "domain constraints (:constraints) are not supported");
    } else {
      fail("E0901", s.items[0].range, "unknown domain section '" + k + "'",
           "expected :requirements, :types, :constants, :predicates, :task, :method or :action");
    }
  }

  // ---- Problem sections ------------------------------------------------------------------------

  void problem_section(const Node& s, Problem& p) {
    std::string k = section_keyword(s);
    if (k.empty())
      fail("E0901", s.range,
           "expected a section such as (:objects ...) or (:init ...), found " + describe(s));
    if (k == ":domain") {
      if (s.items.size() != 2) fail("E0901", s.range, "expected (:domain NAME)");
      p.domain = name_of(s.items[1], "the domain's name");
    } else if (k == ":requirements") {
      auto r = requirements(s);
      p.requirements.insert(p.requirements.end(), r.begin(), r.end());
    } else if (k == ":objects") {
      auto list = typed_list(s, 1, false);
      p.objects.insert(p.objects.end(), list.begin(), list.end());
    } else if (k == ":htn") {
      if (p.has_htn) fail("E0901", s.items[0].range, "a second :htn section");
      p.has_htn = true;
      p.htn_range = s.items[0].range;
      auto ks = keyed(s, 1,
                      {":parameters", ":ordered-subtasks", ":ordered-tasks", ":subtasks", ":tasks",
                       ":ordering"},
                      "initial task network");
      if (const Keyed* q = find(ks, ":parameters")) p.htn_params = parameters(*q->value);
      p.htn = task_network(ks, s.items[0].range, "initial task network");
    } else if (k == ":init") {
      for (std::size_t i = 1; i < s.items.size(); ++i) {
        const Node& f = s.items[i];
        if (f.list && !f.items.empty() && !f.items[0].list && f.items[0].text == "=") {
          fail("E0902", f.range,
               "a function value in :init is not supported: numeric fluents are outside the "
               "supported fragment");
        }
        if (f.list && !f.items.empty() && !f.items[0].list && f.items[0].text == "not") {
          fail("E0901", f.range,
               "the initial state lists the true facts only; what is not listed is false");
        }
        if (f.list && !f.items.empty() && !f.items[0].list && f.items[0].text == "at" &&
            f.items.size() >= 2 && !f.items[1].list &&
            std::isdigit(static_cast<unsigned char>(f.items[1].text[0]))) {
          fail("E0902", f.range,
               "timed initial literals (:timed-initial-literals) are not supported");
        }
        Atom a = atom(f, "an initial fact, as in (at truck-0 city-loc-1)");
        for (const Term& t : a.args) {
          if (t.variable)
            fail("E0901", t.name.range, "an initial fact takes objects, not variables");
        }
        p.init.push_back(std::move(a));
      }
    } else if (k == ":goal") {
      if (s.items.size() != 2) fail("E0901", s.range, "expected (:goal CONDITION)");
      p.goal = formula(s.items[1]);
    } else if (k == ":metric") {
      fail("E0902", s.items[0].range, "plan metrics (:metric) are not supported");
    } else if (k == ":constraints") {
      fail("E0902", s.items[0].range, "problem constraints (:constraints) are not supported");
    } else {
      fail("E0901", s.items[0].range, "unknown problem section '" + k + "'",
           "expected :domain, :requirements, :objects, :htn, :init or :goal");
    }
  }

  const SourceManager& sources_;
  uint32_t file_;
  DiagnosticSink& sink_;
  const std::string& text_;
  bool failed_ = false;
};

constexpr std::array kSupported{
    ":strips",
    ":typing",
    ":hierarchy",
    ":negative-preconditions",
    ":method-preconditions",
    ":equality",
    ":disjunctive-preconditions",
    ":existential-preconditions",
    ":universal-preconditions",
    ":quantified-preconditions",
    ":conditional-effects",
    ":universal-effects",
};

}  // namespace

bool supported_requirement(const std::string& name) {
  return std::find(kSupported.begin(), kSupported.end(), name) != kSupported.end();
}

std::optional<Domain> parse_domain(const SourceManager& sources, uint32_t file,
                                   DiagnosticSink& sink) {
  Reader r(sources, file, sink);
  Node root;
  if (!r.read_tree(root)) return std::nullopt;
  return r.domain(root);
}

std::optional<Problem> parse_problem(const SourceManager& sources, uint32_t file,
                                     DiagnosticSink& sink) {
  Reader r(sources, file, sink);
  Node root;
  if (!r.read_tree(root)) return std::nullopt;
  return r.problem(root);
}

}  // namespace coplan::hddl

#include "compiler/format/formatter.hpp"

#include <algorithm>

#include "compiler/ast/dump.hpp"
#include "compiler/parser/parser.hpp"

namespace coplan {

namespace {

constexpr std::size_t kWidth = 100;

std::string join_names(const ast::List<ast::Name>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i].text;
  return s;
}

std::string params_text(const ast::List<ast::Param>& ps) {
  std::string s;
  for (std::size_t i = 0; i < ps.size(); ++i)
    s += (i ? ", " : "") + ps[i].name.text + ": " + ps[i].type.text;
  return s;
}

std::string terms_text(const ast::List<ast::Term>& ts) {
  std::string s;
  for (std::size_t i = 0; i < ts.size(); ++i) s += (i ? ", " : "") + ast::to_string(ts[i]);
  return s;
}

std::string atom_text(const ast::Atom& a) {
  return ast::to_string(ast::Term{a.head, a.args, a.is_call, a.range});
}

int precedence(const ast::Formula& f) {
  using K = ast::Formula::Kind;
  if (f.kind == K::Or) return 1;
  if (f.kind == K::And) return 2;
  return 3;
}

std::string formula_text(const ast::Formula& f);

std::string operand(const ast::Formula& f, int min_precedence) {
  std::string s = formula_text(f);
  return precedence(f) < min_precedence ? "(" + s + ")" : s;
}

std::string formula_text(const ast::Formula& f) {
  using K = ast::Formula::Kind;
  switch (f.kind) {
    case K::True:
      return "true";
    case K::False:
      return "false";
    case K::Atom:
      return atom_text(f.atom);
    case K::Equal:
      return ast::to_string(f.lhs) + " == " + ast::to_string(f.rhs);
    case K::NotEqual:
      return ast::to_string(f.lhs) + " != " + ast::to_string(f.rhs);
    case K::Not:
      return "not " + operand(f.children[0], 3);
    case K::Forall:
      return "forall (" + params_text(f.vars) + ") " + operand(f.children[0], 3);
    case K::Exists:
      return "exists (" + params_text(f.vars) + ") " + operand(f.children[0], 3);
    case K::And:
    case K::Or: {
      std::string s;
      int p = precedence(f);
      for (std::size_t i = 0; i < f.children.size(); ++i) {
        s += (i ? (f.kind == K::And ? " and " : " or ") : "") +
             operand(f.children[i], p + (i ? 0 : 0));
      }
      return s;
    }
  }
  return "";
}

std::string query_text(const ast::BnQuery& q) {
  std::string s = q.network.text + "." + q.node.text + " given ";
  for (std::size_t i = 0; i < q.evidence.size(); ++i) {
    s += (i ? ", " : "") + q.evidence[i].node.text + " = " + ast::to_string(q.evidence[i].value);
  }
  return s;
}

class Printer {
 public:
  Printer(std::string_view source) : src_(source), comments_(scan_comments(source)) {}

  std::string run(const ast::Module& m) {
    bool first = true;
    for (const auto& d : m.decls) {
      start(d.range.begin, 0, first);
      first = false;
      decl(d);
    }
    flush_before(static_cast<uint32_t>(src_.size()) + 1, 0);
    return out_;
  }

 private:
  // ---- comments and lines --------------------------------------------------------------------

  bool blank_line_before(uint32_t offset) const {
    int newlines = 0;
    for (std::size_t i = offset; i-- > 0;) {
      char c = src_[i];
      if (c == '\n') {
        if (++newlines >= 2) return true;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        return false;
      }
    }
    return false;
  }

  void emit_comment(const Comment& c, int depth) {
    std::string_view text = src_.substr(c.begin, c.end - c.begin);
    while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t'))
      text.remove_suffix(1);
    out_ += std::string(2 * depth, ' ');
    out_ += text;
    out_ += '\n';
  }

  // Emits the comments that start before `offset` on their own lines.
  void flush_before(uint32_t offset, int depth) {
    while (next_ < comments_.size() && comments_[next_].begin < offset) {
      const Comment& c = comments_[next_];
      if (blank_line_before(c.begin) && !out_.empty() && !just_opened_) out_ += '\n';
      emit_comment(c, depth);
      just_opened_ = false;
      ++next_;
    }
  }

  // Begins a construct at source offset `begin`: comments first, then one blank line where the
  // source had at least one.
  void start(uint32_t begin, int depth, bool first) {
    flush_before(begin, depth);
    if (!first && !just_opened_ && blank_line_before(begin)) out_ += '\n';
    just_opened_ = false;
  }

  // Ends a line; a comment that started on the same source line after `after` stays on it.
  void finish(uint32_t after) {
    if (next_ < comments_.size()) {
      const Comment& c = comments_[next_];
      std::string_view between = src_.substr(after, c.begin > after ? c.begin - after : 0);
      bool same_line = between.find_first_not_of(" \t\r") == std::string_view::npos;
      if (c.begin >= after && same_line && !c.is_doc) {
        std::string_view text = src_.substr(c.begin, c.end - c.begin);
        while (!text.empty() && (text.back() == '\r' || text.back() == ' ')) text.remove_suffix(1);
        out_ += ' ';
        out_ += text;
        ++next_;
      }
    }
    out_ += '\n';
  }

  void line(int depth, const std::string& text, uint32_t begin, uint32_t after,
            bool first = false) {
    start(begin, depth, first);
    out_ += std::string(2 * depth, ' ') + text;
    finish(after);
  }

  void open(int depth, const std::string& text, uint32_t begin, uint32_t after,
            bool first = false) {
    line(depth, text + " {", begin, after, first);
    just_opened_ = true;
  }

  // Closes a block whose source range is `r`: comments inside it come before the brace.
  void close(int depth, const SourceRange& r) {
    uint32_t end = significant_end(r);
    flush_before(end > 0 ? end - 1 : 0, depth + 1);
    just_opened_ = false;
    out_ += std::string(2 * depth, ' ') + "}";
    finish(end);
  }

  uint32_t significant_end(const SourceRange& r) const {
    uint32_t last = r.begin;
    for (uint32_t i = r.begin; i < r.end && i < src_.size();) {
      char c = src_[i];
      if (c == '/' && i + 1 < r.end && src_[i + 1] == '/') {
        while (i < r.end && src_[i] != '\n') ++i;
      } else if (c == '/' && i + 1 < r.end && src_[i + 1] == '*') {
        auto close = src_.find("*/", i + 2);
        i = close == std::string_view::npos ? r.end : static_cast<uint32_t>(close + 2);
      } else if (c == '"') {
        ++i;
        while (i < r.end && src_[i] != '"') i += src_[i] == '\\' ? 2 : 1;
        last = ++i;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else {
        last = ++i;
      }
    }
    return last;
  }

  uint32_t end_of(const SourceRange& r) const { return significant_end(r); }

  // ---- constructs ----------------------------------------------------------------------------

  void effect(int depth, const ast::Effect& e, bool first) {
    using K = ast::Effect::Kind;
    switch (e.kind) {
      case K::Add:
        line(depth, atom_text(e.atom) + ";", e.range.begin, end_of(e.range), first);
        return;
      case K::Delete:
        line(depth, "not " + atom_text(e.atom) + ";", e.range.begin, end_of(e.range), first);
        return;
      case K::Assign:
        line(depth, atom_text(e.atom) + " = " + ast::to_string(e.value) + ";", e.range.begin,
             end_of(e.range), first);
        return;
      case K::When:
      case K::Forall: {
        std::string head = e.kind == K::When ? "when " + formula_text(e.condition)
                                             : "forall (" + params_text(e.vars) + ")";
        open(depth, head, e.range.begin, body_open(e), first);
        bool f = true;
        for (const auto& b : e.body) effect(depth + 1, b, std::exchange(f, false));
        close(depth, e.range);
        return;
      }
    }
  }

  // Offset just after the `{` that opens a nested block (for trailing comments on that line).
  uint32_t body_open(const ast::Effect& e) const {
    auto brace = src_.find('{', e.range.begin);
    return brace == std::string_view::npos ? e.range.begin : static_cast<uint32_t>(brace + 1);
  }
  uint32_t brace_after(uint32_t from) const {
    auto brace = src_.find('{', from);
    return brace == std::string_view::npos ? from : static_cast<uint32_t>(brace + 1);
  }

  void step(int depth, const ast::Step& s, bool first) {
    if (s.kind == ast::Step::Kind::Call) {
      // A call's range ends before its ';': trailing comments come after it.
      uint32_t end = end_of(s.range);
      auto semi = src_.find(';', end);
      uint32_t after = semi == std::string_view::npos ? end : static_cast<uint32_t>(semi + 1);
      line(depth, s.task.text + "(" + terms_text(s.args) + ");", s.range.begin, after, first);
      return;
    }
    open(depth, s.kind == ast::Step::Kind::Parallel ? "parallel" : "sequence", s.range.begin,
         brace_after(s.range.begin), first);
    children(depth + 1, s);
    close(depth, s.range);
  }

  void children(int depth, const ast::Step& s) {
    bool f = true;
    for (const auto& c : s.children) step(depth, c, std::exchange(f, false));
  }

  void op(const ast::OperatorDecl& o, const SourceRange& r) {
    out_ += "operator " + o.name.text + "(" + params_text(o.params) + ") by " +
            join_names(o.performers) + " {";
    finish(brace_after(o.name.range.end));
    just_opened_ = true;
    std::size_t pre = 0;
    bool effects_done = false;
    bool first = true;
    for (char c : o.clause_order) {
      if (c == 'p') {
        const auto& f = o.preconditions[pre++];
        line(1, "pre " + formula_text(f) + ";",
             f.range.begin - 4 > r.begin ? clause_begin(f.range.begin) : f.range.begin,
             end_of(f.range) + 1, std::exchange(first, false));
      } else if (c == 'e' && !effects_done) {
        effects_done = true;
        uint32_t b = o.effect_clauses.front().begin;
        open(1, "effect", b, brace_after(b), std::exchange(first, false));
        bool f = true;
        for (const auto& e : o.effects) effect(2, e, std::exchange(f, false));
        close(1, o.effect_clauses.back());
      } else if (c == 'd') {
        line(1, "duration " + o.duration->text + ";", o.duration->range.begin,
             end_of(o.duration->range), std::exchange(first, false));
      } else if (c == 'a') {
        line(1, "attempts " + o.attempts->text + ";", o.attempts->range.begin,
             end_of(o.attempts->range), std::exchange(first, false));
      } else if (c == 'v') {
        const auto& v = *o.variant;
        std::string text = "variant " + query_text(v.query);
        if (!v.among.empty()) text += " among { " + join_names(v.among) + " }";
        line(1, text + ";", v.range.begin, end_of(v.range), std::exchange(first, false));
      }
    }
    close(0, r);
  }

  // The offset of the `pre` keyword before a precondition formula.
  uint32_t clause_begin(uint32_t formula_begin) const {
    auto k = src_.rfind("pre", formula_begin);
    return k == std::string_view::npos ? formula_begin : static_cast<uint32_t>(k);
  }

  void task(const ast::TaskDecl& t) {
    std::string head = "task " + t.name.text + "(" + params_text(t.params) + ")";
    if (!t.choose) {
      out_ += head + ";";
      finish(end_of(t.name.range));
      return;
    }
    out_ += head;
    out_ += '\n';
    std::string choose = "  choose " + query_text(*t.choose);
    if (!t.threshold) {
      out_ += choose + ";";
      finish(end_of(t.choose->range) + 1);
      return;
    }
    out_ += choose + "\n";
    out_ += "  threshold " + t.threshold->text + ";";
    finish(end_of(t.threshold->range) + 1);
  }

  void method(const ast::MethodDecl& m, const SourceRange& r) {
    std::string head =
        "method " + m.name.text + " for " + m.task.text + "(" + join_names(m.args) + ")";
    if (m.case_value) head += " case " + m.case_value->text;
    out_ += head + " {";
    finish(brace_after(m.task.range.end));
    just_opened_ = true;
    std::size_t pre = 0;
    bool vars_done = false;
    bool first = true;
    for (char c : m.clause_order) {
      if (c == 'v' && !vars_done) {
        vars_done = true;
        uint32_t b = static_cast<uint32_t>(src_.rfind("vars", m.vars.front().range.begin));
        line(1, "vars " + params_text(m.vars) + ";", b, end_of(m.vars.back().range) + 1,
             std::exchange(first, false));
      } else if (c == 'p') {
        const auto& f = m.preconditions[pre++];
        line(1, "pre " + formula_text(f) + ";", clause_begin(f.range.begin), end_of(f.range) + 1,
             std::exchange(first, false));
      } else if (c == 'd') {
        open(1, "do", m.body->range.begin, brace_after(m.body->range.begin),
             std::exchange(first, false));
        children(2, *m.body);
        close(1, m.body->range);
      }
    }
    close(0, r);
  }

  std::string node_text(const ast::BnNode& n) const {
    std::string s = "node " + n.name.text +
                    (n.type ? " : " + n.type->text : " { " + join_names(n.values) + " }");
    if (n.parents.empty()) return s + ";";
    std::string given = "given " + join_names(n.parents) + ";";
    if (2 + s.size() + 1 + given.size() <= kWidth) return s + " " + given;
    return s + "\n    " + given;
  }

  void cpt(int depth, const ast::CptDecl& c, bool first) {
    std::string head = "cpt " + (c.network ? c.network->text + "." : "") + c.node.text +
                       (c.counts ? " counts" : " probabilities");
    auto row_text = [&](const ast::CptRow& row) {
      std::string s = join_names(row.key) + (row.key.empty() ? "" : ": ");
      for (std::size_t i = 0; i < row.value_ranges.size(); ++i) {
        SourceRange r = row.value_ranges[i];
        s += (i ? ", " : "") + std::string(src_.substr(r.begin, r.end - r.begin));
      }
      return s + ";";
    };
    bool inline_row = c.rows.size() == 1 && c.rows[0].key.empty() && !has_comment_in(c.range);
    if (inline_row) {
      std::string text = head + " { " + row_text(c.rows[0]) + " }";
      if (2 * depth + text.size() <= kWidth) {
        line(depth, text, c.range.begin, end_of(c.range), first);
        return;
      }
    }
    open(depth, head, c.range.begin, brace_after(c.node.range.end), first);
    bool f = true;
    for (const auto& row : c.rows)
      line(depth + 1, row_text(row), row.range.begin, end_of(row.range), std::exchange(f, false));
    close(depth, c.range);
  }

  bool has_comment_in(const SourceRange& r) const {
    uint32_t end = significant_end(r);
    return std::any_of(comments_.begin(), comments_.end(),
                       [&](const Comment& c) { return c.begin > r.begin && c.begin < end; });
  }

  void bn(const ast::BnDecl& b, const SourceRange& r) {
    out_ += "bn " + b.name.text + " {";
    finish(brace_after(b.name.range.end));
    just_opened_ = true;
    std::size_t n = 0, c = 0;
    bool first = true;
    for (char item : b.item_order) {
      if (item == 'n') {
        const auto& node = b.nodes[n++];
        line(1, node_text(node), node.range.begin, end_of(node.range), std::exchange(first, false));
      } else {
        cpt(1, b.cpts[c++], std::exchange(first, false));
      }
    }
    close(0, r);
  }

  void facts(int depth, const ast::List<ast::Fact>& fs, std::size_t from, std::size_t to) {
    bool f = true;
    for (std::size_t i = from; i < to; ++i) {
      const auto& fact = fs[i];
      std::string text =
          atom_text(fact.atom) + (fact.value ? " = " + ast::to_string(*fact.value) : "") + ";";
      line(depth, text, fact.range.begin, end_of(fact.range), std::exchange(f, false));
    }
  }

  void problem(const ast::ProblemDecl& p, const SourceRange& r) {
    out_ += "problem " + p.name.text + " for " + p.domain.text + " {";
    finish(brace_after(p.domain.range.end));
    just_opened_ = true;
    std::size_t o = 0, a = 0, fact = 0;
    bool first = true;
    for (std::size_t i = 0; i < p.item_order.size(); ++i) {
      const SourceRange& item = p.item_ranges[i];
      char kind = p.item_order[i];
      if (kind == 'o') {
        const auto& obj = p.objects[o++];
        line(1, "object " + join_names(obj.names) + " : " + obj.type.text + ";", item.begin,
             end_of(item), std::exchange(first, false));
      } else if (kind == 'a') {
        line(1, agent_text(p.agents[a++]), item.begin, end_of(item), std::exchange(first, false));
      } else if (kind == 'i') {
        std::size_t count = facts_in(p, item);
        open(1, "init", item.begin, brace_after(item.begin), std::exchange(first, false));
        facts(2, p.init, fact, fact + count);
        fact += count;
        close(1, item);
      } else {
        open(1, "tasks", item.begin, brace_after(item.begin), std::exchange(first, false));
        children(2, *p.tasks);
        close(1, item);
      }
    }
    close(0, r);
  }

  static std::size_t facts_in(const ast::ProblemDecl& p, const SourceRange& item) {
    return std::count_if(p.init.begin(), p.init.end(), [&](const ast::Fact& f) {
      return f.range.begin >= item.begin && f.range.begin < item.end;
    });
  }

  static std::string agent_text(const ast::AgentDecl& a) {
    std::string s = "agent " + a.name.text + " : " + a.kind.text;
    if (a.has_capabilities) s += " can " + join_names(a.capabilities);
    return s + ";";
  }

  void decl(const ast::Decl& d) {
    uint32_t end = end_of(d.range);
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, ast::ImportDecl>) {
            out_ += "import \"" + escape(n.path) + "\";";
            finish(end);
          } else if constexpr (std::is_same_v<T, ast::DomainDecl>) {
            out_ += "domain " + n.name.text + ";";
            finish(end);
          } else if constexpr (std::is_same_v<T, ast::TypeDecl>) {
            std::string s = (n.is_kind ? "kind " : "type ") + n.name.text;
            if (n.parent) s += " : " + n.parent->text;
            if (n.is_enum) s += " = { " + join_names(n.values) + " }";
            out_ += s + ";";
            finish(end);
          } else if constexpr (std::is_same_v<T, ast::ObjectDecl>) {
            out_ += "object " + join_names(n.names) + " : " + n.type.text + ";";
            finish(end);
          } else if constexpr (std::is_same_v<T, ast::AgentDecl>) {
            out_ += agent_text(n);
            finish(end);
          } else if constexpr (std::is_same_v<T, ast::PredicateDecl>) {
            out_ += (n.value_type ? "state " : "predicate ") + n.name.text + "(" +
                    params_text(n.params) + ")" + (n.value_type ? " : " + n.value_type->text : "") +
                    ";";
            finish(end);
          } else if constexpr (std::is_same_v<T, ast::OperatorDecl>) {
            op(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::TaskDecl>) {
            task(n);
          } else if constexpr (std::is_same_v<T, ast::MethodDecl>) {
            method(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::BnDecl>) {
            bn(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::CptDecl>) {
            just_opened_ = true;
            cpt_top(n);
          } else if constexpr (std::is_same_v<T, ast::InitBlock>) {
            out_ += "init {";
            finish(brace_after(d.range.begin));
            just_opened_ = true;
            facts(1, n.facts, 0, n.facts.size());
            close(0, d.range);
          } else {
            problem(n, d.range);
          }
        },
        d.node);
  }

  void cpt_top(const ast::CptDecl& c) {
    // The declaration's own line has been started; print it without a second start().
    std::size_t before = out_.size();
    cpt(0, c, true);
    (void)before;
  }

  static std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      if (c == '\n') {
        out += "\\n";
        continue;
      }
      if (c == '\t') {
        out += "\\t";
        continue;
      }
      out += c;
    }
    return out;
  }

  std::string_view src_;
  std::vector<Comment> comments_;
  std::size_t next_ = 0;
  std::string out_;
  bool just_opened_ = false;
};

}  // namespace

std::string format_module(const ast::Module& module, std::string_view source) {
  return Printer(source).run(module);
}

}  // namespace coplan

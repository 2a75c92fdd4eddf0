#include "compiler/format/formatter.hpp"

#include <algorithm>
#include <cctype>
#include <utility>
#include <vector>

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

std::string formula_text(const ast::Formula& f) {
  return ast::to_string(f, ast::FormulaSyntax::Source);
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
    for (const auto& d : m.decls) decl(d);
    flush_before(static_cast<uint32_t>(src_.size()) + 1, 0);
    return out_;
  }

 private:
  // ---- the source's tokens -------------------------------------------------------------------
  //
  // Every output line stands for a stretch of source tokens, [begin, end): from the first
  // character of its first token to just after its last one (a `;`, a `{`, a `}`). A comment is
  // placed by where it lies relative to those stretches:
  //   - before a line's first token: on its own line before that line (leading);
  //   - inside a line's stretch: right after the token it follows, in the line (interior);
  //   - after a line's last token and on the same source line: after it (trailing);
  //   - before a closing brace: on its own line inside the block.
  // Comments are emitted strictly in source order, each once, and a formatted file puts each
  // comment at the place that leads to the same rule again: formatting is idempotent.

  static bool word_char(char c) {
    auto u = static_cast<unsigned char>(c);
    return std::isalnum(u) || c == '_' || u >= 0x80;
  }

  // The comment that starts at `at`, if any.
  const Comment* comment_at(uint32_t at) const {
    auto it = std::lower_bound(comments_.begin(), comments_.end(), at,
                               [](const Comment& c, uint32_t x) { return c.begin < x; });
    return it != comments_.end() && it->begin == at ? &*it : nullptr;
  }

  // The offset of the next token at or after `at`, past white space and comments.
  uint32_t skip_trivia(uint32_t at) const {
    while (at < src_.size()) {
      if (std::isspace(static_cast<unsigned char>(src_[at]))) {
        ++at;
      } else if (const Comment* c = comment_at(at)) {
        at = c->end;
      } else {
        break;
      }
    }
    return at;
  }

  // The end of the token that starts at `at`.
  uint32_t token_end(std::string_view text, uint32_t at) const {
    if (at >= text.size()) return at;
    char c = text[at];
    if (c == '"') {
      ++at;
      while (at < text.size() && text[at] != '"' && text[at] != '\n')
        at += text[at] == '\\' ? 2 : 1;
      return std::min<uint32_t>(at + 1, static_cast<uint32_t>(text.size()));
    }
    if (word_char(c)) {
      while (at < text.size() && word_char(text[at])) ++at;
      return at;
    }
    return at + 1;
  }

  // Just after the first token `ch` at or after `from` (outside comments and strings); `from`
  // when there is none.
  uint32_t after_token(uint32_t from, char ch) const {
    for (uint32_t at = skip_trivia(from); at < src_.size(); at = skip_trivia(token_end(src_, at))) {
      if (src_[at] == ch) return at + 1;
    }
    return from;
  }

  // Just after the last token of `r`.
  uint32_t significant_end(const SourceRange& r) const {
    uint32_t last = r.begin;
    for (uint32_t at = skip_trivia(r.begin); at < r.end && at < src_.size();
         at = skip_trivia(token_end(src_, at))) {
      last = token_end(src_, at);
    }
    return last;
  }

  // Just after the `}` that closes the first `{` at or after `from`.
  uint32_t block_end(uint32_t from) const {
    int depth = 0;
    for (uint32_t at = skip_trivia(from); at < src_.size(); at = skip_trivia(token_end(src_, at))) {
      if (src_[at] == '{') ++depth;
      if (src_[at] == '}' && --depth <= 0) return at + 1;
    }
    return static_cast<uint32_t>(src_.size());
  }

  struct Token {
    uint32_t begin, end;
  };

  // The tokens of `text` (the source when `source`, else formatted text without comments).
  std::vector<Token> tokens(std::string_view text, uint32_t begin, uint32_t end,
                            bool source) const {
    std::vector<Token> out;
    uint32_t at = begin;
    while (true) {
      if (source) {
        at = skip_trivia(at);
      } else {
        while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
      }
      if (at >= end || at >= text.size()) break;
      uint32_t e = token_end(text, at);
      out.push_back({at, e});
      at = e;
    }
    return out;
  }

  bool same_token(std::string_view a, std::string_view b) const {
    if (!a.empty() && !b.empty() && a.front() == '"' && b.front() == '"') return true;
    return a == b;
  }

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

  std::string_view comment_text(const Comment& c) const {
    std::string_view text = src_.substr(c.begin, c.end - c.begin);
    if (!c.is_block) {
      while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t'))
        text.remove_suffix(1);
    }
    return text;
  }

  // Emits the comments that start before `offset` on their own lines.
  void flush_before(uint32_t offset, int depth) {
    while (next_ < comments_.size() && comments_[next_].begin < offset) {
      const Comment& c = comments_[next_];
      if (blank_line_before(c.begin) && !out_.empty() && !just_opened_) out_ += '\n';
      out_ += std::string(2 * depth, ' ');
      out_ += comment_text(c);
      out_ += '\n';
      just_opened_ = false;
      ++next_;
    }
  }

  // Begins a line whose first token is at `begin`: the comments before it, then one blank line
  // where the source had at least one right before it.
  void start(uint32_t begin, int depth) {
    flush_before(begin, depth);
    if (!just_opened_ && !out_.empty() && blank_line_before(begin)) out_ += '\n';
    just_opened_ = false;
  }

  // Ends a line whose last token ends at `after`: the comments that follow on the same source
  // line stay on it.
  void finish(uint32_t after) {
    while (next_ < comments_.size()) {
      const Comment& c = comments_[next_];
      if (c.begin < after) break;
      std::string_view between = src_.substr(after, c.begin - after);
      if (between.find_first_not_of(" \t\r") != std::string_view::npos) break;
      // After a `//` comment the line is over: the rest lead the next line.
      if (line_comment_open_) break;
      out_ += ' ';
      out_ += comment_text(c);
      after = c.end;
      ++next_;
      if (!c.is_block) break;
    }
    line_comment_open_ = false;
    out_ += '\n';
  }

  static bool is_paren(std::string_view t) { return t == "(" || t == ")"; }

  // Matches the tokens of a source stretch to those of its formatted text. The text holds the
  // same tokens less redundant parentheses: the other tokens match in order, and between two of
  // them the parentheses match as a longest common subsequence. When the other tokens differ
  // (merged clauses), each source token matches the next equal token of the text.
  std::vector<int> align(std::string_view text, const std::vector<Token>& from,
                         const std::vector<Token>& to) const {
    auto src_tok = [&](std::size_t i) {
      return src_.substr(from[i].begin, from[i].end - from[i].begin);
    };
    auto text_tok = [&](std::size_t k) {
      return text.substr(to[k].begin, to[k].end - to[k].begin);
    };
    std::vector<int> match(from.size(), -1);
    std::vector<std::size_t> s_words, t_words;
    for (std::size_t i = 0; i < from.size(); ++i)
      if (!is_paren(src_tok(i))) s_words.push_back(i);
    for (std::size_t k = 0; k < to.size(); ++k)
      if (!is_paren(text_tok(k))) t_words.push_back(k);
    bool same = s_words.size() == t_words.size();
    for (std::size_t w = 0; same && w < s_words.size(); ++w)
      same = same_token(src_tok(s_words[w]), text_tok(t_words[w]));
    if (!same) {
      std::size_t j = 0;
      for (std::size_t i = 0; i < from.size() && j < to.size(); ++i) {
        for (std::size_t k = j; k < to.size(); ++k) {
          if (same_token(src_tok(i), text_tok(k))) {
            match[i] = static_cast<int>(k);
            j = k + 1;
            break;
          }
        }
      }
      return match;
    }
    // Slot w holds the parentheses before word w (the last one those after the last word).
    std::size_t si = 0, tk = 0;
    for (std::size_t w = 0; w <= s_words.size(); ++w) {
      std::size_t se = w < s_words.size() ? s_words[w] : from.size();
      std::size_t te = w < t_words.size() ? t_words[w] : to.size();
      std::size_t n = se - si, m = te - tk;
      // Longest common subsequence of the two runs of parentheses (short runs).
      std::vector<std::vector<int>> l(n + 1, std::vector<int>(m + 1, 0));
      for (std::size_t x = n; x-- > 0;) {
        for (std::size_t y = m; y-- > 0;) {
          l[x][y] = src_tok(si + x) == text_tok(tk + y) ? l[x + 1][y + 1] + 1
                                                        : std::max(l[x + 1][y], l[x][y + 1]);
        }
      }
      for (std::size_t x = 0, y = 0; x < n && y < m;) {
        if (src_tok(si + x) == text_tok(tk + y)) {
          match[si + x] = static_cast<int>(tk + y);
          ++x;
          ++y;
        } else if (l[x + 1][y] >= l[x][y + 1]) {
          ++x;
        } else {
          ++y;
        }
      }
      if (w < s_words.size()) match[se] = static_cast<int>(te);
      si = se + 1;
      tk = te + 1;
    }
    return match;
  }

  // `text` with the comments that lie inside its source stretch [begin, end) put after the
  // token each follows. The formatted text holds the stretch's tokens in order, less redundant
  // parentheses (and, for merged clauses, plus tokens of later ones): each source token is
  // matched to the next equal one of the text, and a comment goes after the text's token
  // matched to the last matched source token before it. One with none goes before the line.
  std::string weave(int depth, const std::string& text, uint32_t begin, uint32_t end) {
    if (next_ >= comments_.size() || comments_[next_].begin >= end) return text;
    std::vector<Token> from = tokens(src_, begin, end, true);
    std::vector<Token> to = tokens(text, 0, static_cast<uint32_t>(text.size()), false);
    std::vector<int> match = align(text, from, to);  // source token -> text token, or -1
    // (text token after which it goes, comment) in source order.
    std::vector<std::pair<int, const Comment*>> placed;
    const int last = static_cast<int>(to.size()) - 1;
    const bool opens_block = last > 0 && text[to[static_cast<std::size_t>(last)].begin] == '{';
    std::size_t i = 0;
    int anchor = -1;
    while (next_ < comments_.size() && comments_[next_].begin < end) {
      const Comment& c = comments_[next_];
      for (; i < from.size() && from[i].begin < c.begin; ++i)
        if (match[i] >= 0) anchor = match[i];
      if (anchor < 0) {
        flush_one(depth);
        continue;
      }
      // A `//` comment right before a block's opening brace goes after the brace: the brace
      // stays on the line it opens.
      int k = opens_block && !c.is_block && anchor == last - 1 ? last : anchor;
      placed.push_back({k, &c});
      ++next_;
      // A `//` comment that ends the line leaves the comments after it to lead the next line.
      if (!c.is_block && k == last) break;
    }
    std::string out;
    std::size_t at = 0;
    const std::string indent(2 * depth + 4, ' ');
    for (std::size_t p = 0; p < placed.size(); ++p) {
      auto [k, c] = placed[p];
      std::size_t cut = to[static_cast<std::size_t>(k)].end;
      if (cut > at) {
        out.append(text, at, cut - at);
        at = cut;
      }
      if (!out.empty() && out.back() != '(' && out.back() != ' ' && out.back() != '\n') out += ' ';
      out += comment_text(*c);
      if (!c->is_block) {
        // A line comment ends the line: the rest of the text continues on the next one.
        std::size_t rest = at;
        while (rest < text.size() && std::isspace(static_cast<unsigned char>(text[rest]))) ++rest;
        if (rest < text.size()) {
          out += '\n';
          out += indent;
          at = rest;
        } else {
          line_comment_open_ = true;
        }
      } else if ((p + 1 == placed.size() || placed[p + 1].first != k) && at < text.size()) {
        char next = text[at];
        if (!std::isspace(static_cast<unsigned char>(next)) && next != ')' && next != ',' &&
            next != ';')
          out += ' ';
      }
    }
    out.append(text, at, std::string::npos);
    return out;
  }

  void flush_one(int depth) {
    const Comment& c = comments_[next_];
    out_ += std::string(2 * depth, ' ');
    out_ += comment_text(c);
    out_ += '\n';
    ++next_;
  }

  // A line standing for the source tokens [begin, end).
  void line(int depth, const std::string& text, uint32_t begin, uint32_t end) {
    start(begin, depth);
    std::string woven = weave(depth, text, begin, end);
    out_ += std::string(2 * depth, ' ') + woven;
    finish(end);
  }

  // A line that opens a block with `{`: [begin, end) ends with the brace.
  void open(int depth, const std::string& text, uint32_t begin, uint32_t end) {
    line(depth, text + " {", begin, end);
    just_opened_ = true;
  }

  // Closes a block whose source range is `r`: comments inside it come before the brace.
  void close(int depth, const SourceRange& r) {
    uint32_t end = significant_end(r);
    uint32_t brace = end > 0 ? end - 1 : 0;
    flush_before(brace, depth + 1);
    just_opened_ = false;
    out_ += std::string(2 * depth, ' ') + "}";
    // Comments between the brace and the end of the range (none in valid input) stay inside.
    flush_inside(end);
    finish(end);
  }

  void flush_inside(uint32_t end) {
    while (next_ < comments_.size() && comments_[next_].begin < end) {
      out_ += ' ';
      out_ += comment_text(comments_[next_]);
      ++next_;
    }
  }

  // The stretch of a clause that starts at `begin` and ends with the first `ch` after it.
  uint32_t through(uint32_t begin, char ch) const { return after_token(begin, ch); }

  // ---- constructs ----------------------------------------------------------------------------

  void effect(int depth, const ast::Effect& e) {
    using K = ast::Effect::Kind;
    uint32_t b = e.range.begin;
    switch (e.kind) {
      case K::Add:
        line(depth, atom_text(e.atom) + ";", b, through(b, ';'));
        return;
      case K::Delete:
        line(depth, "not " + atom_text(e.atom) + ";", b, through(b, ';'));
        return;
      case K::Assign:
        line(depth, atom_text(e.atom) + " = " + ast::to_string(e.value) + ";", b, through(b, ';'));
        return;
      case K::When:
      case K::Forall: {
        std::string head = e.kind == K::When ? "when " + formula_text(e.condition)
                                             : "forall (" + params_text(e.vars) + ")";
        open(depth, head, b, through(b, '{'));
        for (const auto& x : e.body) effect(depth + 1, x);
        close(depth, e.range);
        return;
      }
    }
  }

  void step(int depth, const ast::Step& s) {
    uint32_t b = s.range.begin;
    if (s.kind == ast::Step::Kind::Call) {
      line(depth, s.task.text + "(" + terms_text(s.args) + ");", b, through(b, ';'));
      return;
    }
    open(depth, s.kind == ast::Step::Kind::Parallel ? "parallel" : "sequence", b, through(b, '{'));
    children(depth + 1, s);
    close(depth, s.range);
  }

  void children(int depth, const ast::Step& s) {
    for (const auto& c : s.children) step(depth, c);
  }

  void op(const ast::OperatorDecl& o, const SourceRange& r) {
    uint32_t head_end = through(r.begin, '{');
    open(0,
         "operator " + o.name.text + "(" + params_text(o.params) + ") by " +
             join_names(o.performers),
         r.begin, head_end);
    // Each clause starts at the token after the previous one.
    uint32_t at = head_end;
    std::size_t pre = 0, effect_clause = 0;
    for (char c : o.clause_order) {
      uint32_t b = skip_trivia(at);
      if (c == 'p') {
        at = through(b, ';');
        line(1, "pre " + formula_text(o.preconditions[pre++]) + ";", b, at);
      } else if (c == 'e') {
        ++effect_clause;
        at = block_end(b);
        if (effect_clause > 1) continue;  // all effects print in the first block
        open(1, "effect", b, through(b, '{'));
        for (const auto& e : o.effects) effect(2, e);
        close(1, o.effect_clauses.back());
      } else if (c == 'd') {
        at = through(b, ';');
        line(1, "duration " + o.duration->text + ";", b, at);
      } else if (c == 'a') {
        at = through(b, ';');
        line(1, "attempts " + o.attempts->text + ";", b, at);
      } else if (c == 'v') {
        const auto& v = *o.variant;
        std::string text = "variant " + query_text(v.query);
        if (!v.among.empty()) text += " among { " + join_names(v.among) + " }";
        if (v.threshold) text += " threshold " + v.threshold->text;
        at = through(b, ';');
        line(1, text + ";", b, at);
      }
    }
    close(0, r);
  }

  void task(const ast::TaskDecl& t, const SourceRange& r) {
    std::string head = "task " + t.name.text + "(" + params_text(t.params) + ")";
    if (!t.choose) {
      line(0, head + ";", r.begin, through(r.begin, ';'));
      return;
    }
    uint32_t head_end = through(r.begin, ')');
    line(0, head, r.begin, head_end);
    // The clauses of one declaration: no blank lines between them.
    uint32_t choose = skip_trivia(head_end);
    just_opened_ = true;
    std::string text = "choose " + query_text(*t.choose);
    if (!t.threshold) {
      line(1, text + ";", choose, through(choose, ';'));
      return;
    }
    uint32_t query_end = significant_end(t.choose->range);
    line(1, text, choose, query_end);
    uint32_t threshold = skip_trivia(query_end);
    just_opened_ = true;
    line(1, "threshold " + t.threshold->text + ";", threshold, through(threshold, ';'));
  }

  void method(const ast::MethodDecl& m, const SourceRange& r) {
    std::string head =
        "method " + m.name.text + " for " + m.task.text + "(" + join_names(m.args) + ")";
    if (m.case_value) head += " case " + m.case_value->text;
    uint32_t head_end = through(r.begin, '{');
    open(0, head, r.begin, head_end);
    uint32_t at = head_end;
    std::size_t pre = 0;
    bool vars_done = false;
    for (char c : m.clause_order) {
      uint32_t b = skip_trivia(at);
      if (c == 'v') {
        at = through(b, ';');
        if (std::exchange(vars_done, true)) continue;  // all variables print in the first
        line(1, "vars " + params_text(m.vars) + ";", b, at);
      } else if (c == 'p') {
        at = through(b, ';');
        line(1, "pre " + formula_text(m.preconditions[pre++]) + ";", b, at);
      } else if (c == 'd') {
        open(1, "do", b, through(b, '{'));
        children(2, *m.body);
        close(1, m.body->range);
        at = block_end(b);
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

  void cpt(int depth, const ast::CptDecl& c) {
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
    uint32_t end = significant_end(c.range);
    bool inline_row = c.rows.size() == 1 && c.rows[0].key.empty() && !has_comment_in(c.range);
    if (inline_row) {
      std::string text = head + " { " + row_text(c.rows[0]) + " }";
      if (2 * depth + text.size() <= kWidth) {
        line(depth, text, c.range.begin, end);
        return;
      }
    }
    open(depth, head, c.range.begin, through(c.range.begin, '{'));
    for (const auto& row : c.rows)
      line(depth + 1, row_text(row), row.range.begin, through(row.range.begin, ';'));
    close(depth, c.range);
  }

  bool has_comment_in(const SourceRange& r) const {
    uint32_t end = significant_end(r);
    auto c = std::upper_bound(comments_.begin(), comments_.end(), r.begin,
                              [](uint32_t x, const Comment& k) { return x < k.begin; });
    return c != comments_.end() && c->begin < end;
  }

  void bn(const ast::BnDecl& b, const SourceRange& r) {
    open(0, "bn " + b.name.text, r.begin, through(r.begin, '{'));
    std::size_t n = 0, c = 0;
    for (char item : b.item_order) {
      if (item == 'n') {
        const auto& node = b.nodes[n++];
        line(1, node_text(node), node.range.begin, through(node.range.begin, ';'));
      } else {
        cpt(1, b.cpts[c++]);
      }
    }
    close(0, r);
  }

  void facts(int depth, const ast::List<ast::Fact>& fs, std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      const auto& fact = fs[i];
      std::string text = (fact.negated ? "not " : "") + atom_text(fact.atom) +
                         (fact.value ? " = " + ast::to_string(*fact.value) : "") + ";";
      line(depth, text, fact.range.begin, through(fact.range.begin, ';'));
    }
  }

  void problem(const ast::ProblemDecl& p, const SourceRange& r) {
    open(0, "problem " + p.name.text + " for " + p.domain.text, r.begin, through(r.begin, '{'));
    std::size_t o = 0, a = 0, fact = 0;
    for (std::size_t i = 0; i < p.item_order.size(); ++i) {
      const SourceRange& item = p.item_ranges[i];
      uint32_t b = item.begin;
      char kind = p.item_order[i];
      if (kind == 'o') {
        const auto& obj = p.objects[o++];
        line(1, "object " + join_names(obj.names) + " : " + obj.type.text + ";", b,
             through(b, ';'));
      } else if (kind == 'a') {
        line(1, agent_text(p.agents[a++]), b, through(b, ';'));
      } else if (kind == 'i') {
        std::size_t count = facts_in(p, item);
        open(1, "init", b, through(b, '{'));
        facts(2, p.init, fact, fact + count);
        fact += count;
        close(1, item);
      } else {
        open(1, "tasks", b, through(b, '{'));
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
    const uint32_t b = d.range.begin;
    auto simple = [&](const std::string& text) { line(0, text, b, through(b, ';')); };
    std::visit(
        [&](const auto& n) {
          using T = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<T, ast::ImportDecl>) {
            simple("import \"" + escape(n.path) + "\";");
          } else if constexpr (std::is_same_v<T, ast::DomainDecl>) {
            simple("domain " + n.name.text + ";");
          } else if constexpr (std::is_same_v<T, ast::TypeDecl>) {
            std::string s = (n.is_kind ? "kind " : "type ") + n.name.text;
            if (n.parent) s += " : " + n.parent->text;
            if (n.is_enum) s += " = { " + join_names(n.values) + " }";
            simple(s + ";");
          } else if constexpr (std::is_same_v<T, ast::ObjectDecl>) {
            simple("object " + join_names(n.names) + " : " + n.type.text + ";");
          } else if constexpr (std::is_same_v<T, ast::AgentDecl>) {
            simple(agent_text(n));
          } else if constexpr (std::is_same_v<T, ast::PredicateDecl>) {
            simple((n.value_type ? "state " : "predicate ") + n.name.text + "(" +
                   params_text(n.params) + ")" + (n.value_type ? " : " + n.value_type->text : "") +
                   ";");
          } else if constexpr (std::is_same_v<T, ast::OperatorDecl>) {
            op(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::TaskDecl>) {
            task(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::MethodDecl>) {
            method(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::BnDecl>) {
            bn(n, d.range);
          } else if constexpr (std::is_same_v<T, ast::CptDecl>) {
            cpt(0, n);
          } else if constexpr (std::is_same_v<T, ast::InitBlock>) {
            open(0, "init", b, through(b, '{'));
            facts(1, n.facts, 0, n.facts.size());
            close(0, d.range);
          } else {
            problem(n, d.range);
          }
        },
        d.node);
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
  bool just_opened_ = false;        // the last line opened a block
  bool line_comment_open_ = false;  // the line being printed ends in a `//` comment
};

}  // namespace

std::string format_module(const ast::Module& module, std::string_view source) {
  return Printer(source).run(module);
}

}  // namespace coplan

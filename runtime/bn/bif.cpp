#include "runtime/bn/bif.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <span>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "runtime/bn/text_input.hpp"

namespace coplan::bn {

std::string format_double(double x) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

namespace {

// "(v1, v2)"-style label of a CPT row: the parent values, first parent first.
std::string row_key(const Network& net, NodeId id, int row) {
  std::string key;
  const Node& n = net.node(id);
  for (std::size_t i = n.parents.size(); i-- > 0;) {
    NodeId p = n.parents[i];
    key = net.node(p).values[static_cast<std::size_t>(row % net.cardinality(p))] +
          (key.empty() ? "" : ", ") + key;
    row /= net.cardinality(p);
  }
  return key;
}

struct Token {
  enum Kind { word, punct, end } kind = end;
  std::string_view text;  // a view into the source text, which outlives the parse
  int line = 0;
  int column = 0;
};

// Character classes, by table: a word runs up to a space, a punctuation mark or a quote.
enum CharClass : unsigned char { kWordChar, kSpace, kNewline, kPunct, kQuote };

constexpr std::array<unsigned char, 256> kCharClass = [] {
  std::array<unsigned char, 256> t{};
  for (unsigned char c : std::string_view(" \t\r\v\f")) t[c] = kSpace;
  t[static_cast<unsigned char>('\n')] = kNewline;
  for (unsigned char c : std::string_view("{}[]()|,;")) t[c] = kPunct;
  t[static_cast<unsigned char>('"')] = kQuote;
  return t;
}();

inline unsigned char char_class(char c) {
  return kCharClass[static_cast<unsigned char>(c)];
}
bool is_punct(char c) {
  return char_class(c) == kPunct;
}

// Produces one token at a time, so that reading needs no token list. An unterminated comment or
// string is an error that outranks any error of the parser: the parser drains the lexer before it
// reports one of its own, so diagnostics do not depend on how far the parser has read.
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  // The next token; at an unterminated comment or string, an end token (and failed() is true).
  Token next() {
    Token t;
    if (failed_) return t;
    if (auto s = skip_space(); !s) return fail(s.error());
    t.line = line_;
    t.column = column_;
    if (at_ >= text_.size()) return t;
    const char c = text_[at_];
    if (is_punct(c)) {
      t.kind = Token::punct;
      t.text = text_.substr(at_, 1);
      ++at_;
      ++column_;
    } else if (c == '"') {
      if (auto s = read_string(t); !s) return fail(s.error());
    } else {
      t.kind = Token::word;
      const std::size_t begin = at_;
      while (at_ < text_.size() && char_class(text_[at_]) == kWordChar) ++at_;
      column_ += static_cast<int>(at_ - begin);
      t.text = text_.substr(begin, at_ - begin);
    }
    return t;
  }

  // Reads the rest of the text, for an error an unterminated comment or string would outrank.
  void drain() {
    while (!failed_ && next().kind != Token::end) {
    }
  }

  bool failed() const { return failed_; }
  const Error& error() const { return error_; }

 private:
  Token fail(Error e) {
    failed_ = true;
    error_ = std::move(e);
    at_ = text_.size();
    return Token{};
  }

  // Advances over text_[at_, to), which may hold newlines.
  void advance_to(std::size_t to) {
    for (; at_ < to; ++at_) {
      if (text_[at_] == '\n') {
        ++line_;
        column_ = 1;
      } else {
        ++column_;
      }
    }
  }

  Error error_here(std::string message) const {
    Error e = make_error(std::move(message));
    e.line = line_;
    e.column = column_;
    return e;
  }

  Status skip_space() {
    while (at_ < text_.size()) {
      const char c = text_[at_];
      const unsigned char k = char_class(c);
      if (k == kNewline) {
        ++line_;
        column_ = 1;
        ++at_;
      } else if (k == kSpace) {
        ++column_;
        ++at_;
      } else if (k != kWordChar) {
        break;
      } else if (c == '/' && at_ + 1 < text_.size() && text_[at_ + 1] == '/') {
        const std::size_t eol = text_.find('\n', at_);
        advance_to(eol == std::string_view::npos ? text_.size() : eol);
      } else if (c == '/' && at_ + 1 < text_.size() && text_[at_ + 1] == '*') {
        Error e = error_here("unterminated /* comment");
        const std::size_t close = text_.find("*/", at_ + 1);
        if (close == std::string_view::npos) {
          advance_to(text_.size());
          return e;
        }
        advance_to(close + 2);
      } else {
        break;
      }
    }
    return ok_status();
  }

  Status read_string(Token& t) {
    Error e = error_here("unterminated string");
    t.kind = Token::word;
    const std::size_t close = text_.find('"', at_ + 1);
    if (close == std::string_view::npos) {
      advance_to(text_.size());
      return e;
    }
    t.text = text_.substr(at_ + 1, close - at_ - 1);
    advance_to(close + 1);
    return ok_status();
  }

  std::string_view text_;
  std::size_t at_ = 0;
  int line_ = 1;
  int column_ = 1;
  bool failed_ = false;
  Error error_;
};

// Numbers of a row or table: a range of the parser's number buffer.
struct Row {
  std::size_t begin = 0;
  std::size_t count = 0;
  int line = 0;
  int column = 0;
};

// Parent values of a row: a range of the block's key buffer (views into the text).
struct Key {
  std::size_t begin = 0;
  std::size_t count = 0;
};

struct Block {
  std::string child;
  std::vector<std::string> parents;
  std::vector<Token> parent_tokens;
  Token where;
  std::vector<std::pair<Key, Row>> rows;  // (parent values, probabilities)
  std::vector<std::string_view> key_values;
  std::vector<Row> tables;
  std::vector<Row> defaults;
  std::vector<Token> row_keys;  // position of each row's "(" for messages
};

class Parser {
 public:
  Parser(std::string_view text, std::string_view file, std::vector<std::string>* warnings)
      : lexer_(text), file_(file), warnings_(warnings) {
    numbers_.reserve(text.size() / 8);
    current_ = first_ = lexer_.next();
  }

  Result<Network> run() {
    while (peek().kind != Token::end) {
      if (auto s = top_level(); !s) {
        lexer_.drain();
        return lexer_.failed() ? lexer_error() : located(s.error());
      }
    }
    if (lexer_.failed()) return lexer_error();
    return build();
  }

 private:
  const Token& peek() const { return current_; }
  Token next() {
    Token t = current_;
    if (current_.kind != Token::end) current_ = lexer_.next();
    return t;
  }
  Error lexer_error() const {
    Error e = lexer_.error();
    e.file = std::string(file_);
    return e;
  }
  bool is(std::string_view text) const {
    const Token& t = peek();
    if (t.kind == Token::end || t.text.size() != text.size()) return false;
    return text.size() == 1 ? t.text[0] == text[0] : t.text == text;
  }

  Error error_at(const Token& t, std::string message) const {
    Error e = make_error(std::move(message));
    e.file = std::string(file_);
    e.line = t.line;
    e.column = t.column;
    return e;
  }
  Error located(Error e) const {
    if (e.file.empty()) e.file = std::string(file_);
    return e;
  }
  static std::string shown(const Token& t) {
    return t.kind == Token::end ? "end of file" : "'" + std::string(t.text) + "'";
  }

  Status expect(std::string_view text) {
    if (!is(text))
      return error_at(peek(), "expected '" + std::string(text) + "', found " + shown(peek()));
    next();
    return ok_status();
  }

  Result<std::string> name(std::string_view what) {
    if (peek().kind != Token::word)
      return error_at(peek(), "expected " + std::string(what) + ", found " + shown(peek()));
    return std::string(next().text);
  }

  Status top_level() {
    if (is("network")) return network();
    if (is("variable")) return variable();
    if (is("probability")) return probability();
    return error_at(peek(),
                    "expected 'network', 'variable' or 'probability', found " + shown(peek()));
  }

  // `property` up to its ';'.
  Status property() {
    const Token start = next();
    while (!is(";")) {
      if (peek().kind == Token::end) return error_at(start, "property is not terminated by ';'");
      next();
    }
    next();
    return ok_status();
  }

  Status network() {
    const Token where = next();
    if (network_token_.line > 0) {
      return error_at(where, "second 'network' block (the first is at line " +
                                 std::to_string(network_token_.line) +
                                 "); a BIF file holds one network");
    }
    network_token_ = where;
    if (peek().kind == Token::word) network_name_ = next().text;
    if (auto s = expect("{"); !s) return s;
    while (!is("}")) {
      if (!is("property"))
        return error_at(peek(), "expected 'property' or '}', found " + shown(peek()));
      if (auto s = property(); !s) return s;
    }
    next();
    return ok_status();
  }

  Status variable() {
    next();
    const Token where = peek();
    auto var = name("a variable name");
    if (!var) return var.error();
    if (auto first = variable_lines_.find(*var); first != variable_lines_.end()) {
      return error_at(where, "variable '" + *var + "' is declared twice (first at line " +
                                 std::to_string(first->second) + ")");
    }
    if (auto s = expect("{"); !s) return s;
    std::vector<std::string> values;
    bool typed = false;
    while (!is("}")) {
      if (is("property")) {
        if (auto s = property(); !s) return s;
        continue;
      }
      if (!is("type"))
        return error_at(peek(), "expected 'type', 'property' or '}', found " + shown(peek()));
      if (typed) return error_at(peek(), "variable '" + *var + "' has a second 'type' declaration");
      auto s = type(*var, values);
      if (!s) return s;
      typed = true;
    }
    next();
    if (!typed)
      return error_at(where, "variable '" + *var + "' has no 'type discrete' declaration");
    variable_lines_.emplace(*var, where.line);
    variables_.emplace_back(*var, std::move(values));
    variable_tokens_.push_back(where);
    return ok_status();
  }

  Status type(const std::string& var, std::vector<std::string>& values) {
    next();
    if (!is("discrete"))
      return error_at(peek(), "only 'discrete' variables are supported, found " + shown(peek()));
    next();
    if (auto s = expect("["); !s) return s;
    const Token count_token = peek();
    auto count = name("the number of values");
    if (!count) return count.error();
    int n = 0;
    auto [p, ec] = std::from_chars(count->data(), count->data() + count->size(), n);
    if (ec != std::errc() || p != count->data() + count->size() || n <= 0) {
      return error_at(count_token, "expected a positive number of values, found '" + *count + "'");
    }
    if (static_cast<std::uint64_t>(n) > kMaxTableEntries) {
      return error_at(count_token, "variable '" + var + "' declares " + std::to_string(n) +
                                       " values, over the limit of " +
                                       describe_size(kMaxTableEntries));
    }
    if (auto s = expect("]"); !s) return s;
    if (auto s = expect("{"); !s) return s;
    std::unordered_set<std::string> seen;
    while (!is("}")) {
      const Token at = peek();
      auto v = name("a value name");
      if (!v) return v.error();
      if (!seen.insert(*v).second)
        return error_at(at, "variable '" + var + "' lists the value '" + *v + "' twice");
      if (values.size() >= static_cast<std::size_t>(n)) {
        return error_at(
            at, "variable '" + var + "' declares " + std::to_string(n) + " values but lists more");
      }
      values.push_back(*v);
      if (is(",")) next();
    }
    next();
    if (static_cast<int>(values.size()) != n) {
      return error_at(count_token, "declares " + std::to_string(n) + " values but lists " +
                                       std::to_string(values.size()));
    }
    return expect(";");
  }

  Status probability() {
    Block b;
    b.where = next();
    if (auto s = expect("("); !s) return s;
    auto child = name("a variable name");
    if (!child) return child.error();
    b.child = *child;
    if (is("|")) {
      next();
      if (is(")")) return error_at(peek(), "expected a parent name after '|', found ')'");
      while (!is(")")) {
        b.parent_tokens.push_back(peek());
        auto parent = name("a parent name");
        if (!parent) return parent.error();
        b.parents.push_back(*parent);
        if (is(",")) next();
      }
    }
    if (auto s = expect(")"); !s) return s;
    if (auto s = expect("{"); !s) return s;
    while (!is("}")) {
      if (auto s = entry(b); !s) return s;
    }
    next();
    blocks_.push_back(std::move(b));
    return ok_status();
  }

  Status entry(Block& b) {
    if (is("property")) return property();
    if (is("table") || is("default")) {
      const bool table = is("table");
      const Token at = next();
      if (table && !b.tables.empty())
        return error_at(at, "second 'table' in the probability block of '" + b.child + "'");
      if (!table && !b.defaults.empty())
        return error_at(at, "second 'default' in the probability block of '" + b.child + "'");
      if (table && !b.rows.empty()) {
        return error_at(at, "the probability block of '" + b.child +
                                "' has both rows and a 'table'; give one or the other");
      }
      if (!b.tables.empty() || !b.defaults.empty()) {
        return error_at(at, "the probability block of '" + b.child +
                                "' has both a 'table' and a 'default'; the table covers every "
                                "row, remove the default");
      }
      auto row = numbers();
      if (!row) return row.error();
      (table ? b.tables : b.defaults).push_back(std::move(*row));
      return ok_status();
    }
    if (!is("("))
      return error_at(peek(), "expected '(', 'table', 'default' or '}', found " + shown(peek()));
    if (!b.tables.empty()) {
      return error_at(peek(), "the probability block of '" + b.child +
                                  "' has both a 'table' and rows; give one or the other");
    }
    b.row_keys.push_back(next());
    Key key{b.key_values.size(), 0};
    while (!is(")")) {
      if (peek().kind != Token::word)
        return error_at(peek(), "expected a parent value, found " + shown(peek()));
      b.key_values.push_back(next().text);
      ++key.count;
      if (is(",")) next();
    }
    next();
    auto row = numbers();
    if (!row) return row.error();
    b.rows.emplace_back(key, *row);
    return ok_status();
  }

  // Numbers separated by commas (or spaces) up to ';'.
  Result<Row> numbers() {
    Row row;
    row.begin = numbers_.size();
    row.line = peek().line;
    row.column = peek().column;
    while (!is(";")) {
      const Token t = peek();
      if (t.kind != Token::word)
        return error_at(t, "expected a probability or ';', found " + shown(t));
      auto x = parse_probability(t.text);
      if (!x) return error_at(t, x.error().message);
      numbers_.push_back(*x);
      next();
      if (is(",")) next();
    }
    next();
    row.count = numbers_.size() - row.begin;
    return row;
  }

  Result<Network> build();
  Status fill_block(Network& net, const Block& b, NodeId id);
  std::span<const double> values(const Row& row) const {
    return {numbers_.data() + row.begin, row.count};
  }
  // `label()` names the row in messages; it is only called for one.
  template <typename Label>
  Status check_row(const Network& net, NodeId id, std::span<const double> row, int line, int column,
                   Label label);

  Lexer lexer_;
  Token current_;
  Token first_;
  std::string_view file_;
  std::vector<std::string>* warnings_;
  std::string network_name_ = "unnamed";
  Token network_token_;
  std::vector<std::pair<std::string, std::vector<std::string>>> variables_;
  std::vector<Token> variable_tokens_;
  std::unordered_map<std::string, int> variable_lines_;
  std::vector<Block> blocks_;
  std::vector<double> numbers_;  // every number of every block, in file order
};

template <typename Label>
Status Parser::check_row(const Network& net, NodeId id, std::span<const double> row, int line,
                         int column, Label label) {
  Token at;
  at.line = line;
  at.column = column;
  const int card = net.cardinality(id);
  if (static_cast<int>(row.size()) != card) {
    return error_at(at, label() + " has " + std::to_string(row.size()) +
                            " probabilities, expected " + std::to_string(card));
  }
  double sum = 0;
  for (double x : row) sum += x;
  switch (judge_row_sum(sum)) {
    case RowSum::error:
      return error_at(at, row_sum_error(label(), sum));
    case RowSum::warning:
      if (warnings_) {
        warnings_->push_back(std::string(file_) + ":" + std::to_string(line) + ":" +
                             std::to_string(column) + ": " + row_sum_warning(label(), sum));
      }
      break;
    case RowSum::ok:
      break;
  }
  return ok_status();
}

Status Parser::fill_block(Network& net, const Block& b, NodeId id) {
  const std::string& child = b.child;
  // set_parents has bounded rows × card by kMaxTableEntries.
  const int card = net.cardinality(id), rows = net.row_count(id);
  std::vector<double> table(static_cast<std::size_t>(rows) * static_cast<std::size_t>(card), 0.0);
  std::vector<char> filled(static_cast<std::size_t>(rows), 0);
  auto put = [&](int r, std::span<const double> values) {
    std::copy(values.begin(), values.end(), table.begin() + r * card);
    filled[static_cast<std::size_t>(r)] = 1;
  };
  for (const Row& d : b.defaults) {
    if (auto s = check_row(net, id, values(d), d.line, d.column,
                           [&] { return "default row of '" + child + "'"; });
        !s)
      return s;
    for (int r = 0; r < rows; ++r) put(r, values(d));
  }
  std::vector<double> row;
  for (const Row& t : b.tables) {
    Token at;
    at.line = t.line;
    at.column = t.column;
    if (static_cast<int>(t.count) != rows * card) {
      return error_at(at, "table of '" + child + "' has " + std::to_string(t.count) +
                              " entries, expected " + std::to_string(rows * card));
    }
    const std::span<const double> all = values(t);
    for (int r = 0; r < rows; ++r) {
      row.clear();
      for (int v = 0; v < card; ++v) row.push_back(all[static_cast<std::size_t>(v * rows + r)]);
      if (auto s = check_row(net, id, row, t.line, t.column,
                             [&] { return "table of '" + child + "', row " + std::to_string(r); });
          !s)
        return s;
      put(r, row);
    }
  }
  std::vector<char> explicit_row(static_cast<std::size_t>(rows), 0);
  for (std::size_t k = 0; k < b.rows.size(); ++k) {
    const auto& [key, given] = b.rows[k];
    const Token& at = b.row_keys[k];
    if (key.count != b.parents.size()) {
      return error_at(at, "row of '" + child + "' names " + std::to_string(key.count) +
                              " parent values, expected " + std::to_string(b.parents.size()));
    }
    int r = 0;
    for (std::size_t i = 0; i < key.count; ++i) {
      NodeId p = net.node(id).parents[i];
      const std::string_view value = b.key_values[key.begin + i];
      const auto& names = net.node(p).values;
      const auto found = std::find(names.begin(), names.end(), value);
      if (found == names.end()) {
        return error_at(at, "row of '" + child + "': parent '" + b.parents[i] + "' has no value '" +
                                std::string(value) + "'");
      }
      r = r * net.cardinality(p) + static_cast<int>(found - names.begin());
    }
    if (explicit_row[static_cast<std::size_t>(r)])
      return error_at(at, "row of '" + child + "' is given twice");
    explicit_row[static_cast<std::size_t>(r)] = 1;
    if (auto s = check_row(net, id, values(given), given.line, given.column,
                           [&] { return "row of '" + child + "'"; });
        !s)
      return s;
    put(r, values(given));
  }
  for (int r = 0; r < rows; ++r) {
    if (filled[static_cast<std::size_t>(r)]) continue;
    return error_at(b.where, "probability of '" + child + "' lacks the row (" +
                                 row_key(net, id, r) +
                                 "); add the row, or a 'default' row for every row not listed");
  }
  auto s = net.set_probabilities(id, std::move(table), kRowSumError);
  return s ? s : Status(error_at(b.where, s.error().message));
}

Result<Network> Parser::build() {
  Network net(network_name_);
  for (auto& [name, values] : variables_) {
    auto id = net.add_node(name, std::move(values));
    if (!id)
      return error_at(variable_tokens_[static_cast<std::size_t>(net.size())], id.error().message);
  }
  std::vector<const Block*> block_of(static_cast<std::size_t>(net.size()), nullptr);
  for (const Block& b : blocks_) {
    auto id = net.find(b.child);
    if (!id) {
      return error_at(b.where, "probability for undeclared variable '" + b.child +
                                   "'; declare it with 'variable " + b.child +
                                   " { type discrete [ N ] { VALUES }; }'");
    }
    if (const Block* first = block_of[static_cast<std::size_t>(*id)]) {
      return error_at(b.where, "second probability block for '" + b.child +
                                   "' (the first is at line " + std::to_string(first->where.line) +
                                   "); give each variable one block");
    }
    for (std::size_t i = 0; i < b.parents.size(); ++i) {
      const Token& at = b.parent_tokens[i];
      if (!net.find(b.parents[i])) {
        return error_at(at, "the probability block of '" + b.child + "' names parent '" +
                                b.parents[i] + "', which is not a declared variable");
      }
      if (b.parents[i] == b.child)
        return error_at(at, "'" + b.child + "' is listed as its own parent");
      for (std::size_t j = 0; j < i; ++j) {
        if (b.parents[j] == b.parents[i])
          return error_at(at, "parent '" + b.parents[i] + "' is listed twice");
      }
    }
    block_of[static_cast<std::size_t>(*id)] = &b;
    auto s = net.set_parents(*id, b.parents);
    if (!s) {
      Error e = error_at(b.where, s.error().message);
      e.node = b.child;
      return e;
    }
    if (auto f = fill_block(net, b, *id); !f) return f.error();
  }
  if (variables_.empty()) {
    const Token at = network_token_.line > 0 ? network_token_ : first_;
    return error_at(at, (network_token_.line > 0 ? "network '" + network_name_ + "'"
                                                 : std::string("the file")) +
                            " declares no variables; a network needs at least one "
                            "'variable NAME { type discrete [ N ] { VALUES }; }' and its "
                            "'probability ( NAME ) { table ...; }'");
  }
  for (NodeId id = 0; id < net.size(); ++id) {
    if (!block_of[static_cast<std::size_t>(id)]) {
      return error_at(variable_tokens_[static_cast<std::size_t>(id)],
                      "variable '" + net.node(id).name + "' has no probability block");
    }
  }
  if (auto s = net.validate(); !s) {
    auto id = net.find(s.error().node);
    Error e = id ? error_at(block_of[static_cast<std::size_t>(*id)]->where, s.error().message)
                 : error_at(first_, s.error().message);
    e.node = s.error().node;
    return e;
  }
  return net;
}

}  // namespace

Result<Network> read_bif(std::string_view text, std::string_view file_name,
                         std::vector<std::string>* warnings) {
  return Parser(text, file_name, warnings).run();
}

Result<Network> read_bif_file(const std::string& path, std::vector<std::string>* warnings) {
  auto text = read_network_text(path);
  if (!text) return text.error();
  return read_bif(*text, path, warnings);
}

std::string write_bif(const Network& net) {
  std::string out = "network " + net.name() + " {\n}\n";
  for (NodeId id = 0; id < net.size(); ++id) {
    const Node& n = net.node(id);
    out +=
        "variable " + n.name + " {\n  type discrete [ " + std::to_string(n.values.size()) + " ] { ";
    for (std::size_t v = 0; v < n.values.size(); ++v) out += (v ? ", " : "") + n.values[v];
    out += " };\n}\n";
  }
  for (NodeId id = 0; id < net.size(); ++id) {
    const Node& n = net.node(id);
    out += "probability ( " + n.name;
    for (std::size_t i = 0; i < n.parents.size(); ++i)
      out += (i ? ", " : " | ") + net.node(n.parents[i]).name;
    out += " ) {\n";
    const int card = net.cardinality(id);
    for (int r = 0; r < net.row_count(id); ++r) {
      out += n.parents.empty() ? "  table " : "  (" + row_key(net, id, r) + ") ";
      for (int v = 0; v < card; ++v)
        out += (v ? ", " : "") + format_double(net.probability(id, r, v));
      out += ";\n";
    }
    out += "}\n";
  }
  return out;
}

}  // namespace coplan::bn

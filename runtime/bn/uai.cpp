#include "runtime/bn/uai.hpp"

#include <charconv>
#include <cmath>

#include "runtime/bn/bif.hpp"
#include "runtime/bn/text_input.hpp"

namespace coplan::bn {

namespace {

struct Word {
  std::string_view text;  // empty at the end of the text
  int line = 0;
  int column = 0;
};

// Whitespace-separated words with their positions.
class Words {
 public:
  Words(std::string_view text, std::string_view file) : text_(text), file_(file) { advance(); }

  const Word& peek() const { return current_; }
  bool at_end() const { return current_.text.empty(); }
  Word next() {
    Word w = current_;
    advance();
    return w;
  }
  // Words left, counting the current one (an upper bound for any count the file declares).
  std::size_t remaining_upper_bound() const { return (text_.size() - at_) / 2 + 2; }

  Error error_at(const Word& w, std::string message) const {
    Error e = make_error(std::move(message));
    e.file = std::string(file_);
    e.line = w.line;
    e.column = w.column;
    return e;
  }
  static std::string shown(const Word& w) {
    return w.text.empty() ? "end of file" : "'" + std::string(w.text) + "'";
  }

  // A non-negative integer at most `max`; `what` names it in the error.
  Result<std::uint64_t> integer(std::string_view what, std::uint64_t max,
                                std::string_view why = "") {
    const Word w = next();
    std::uint64_t x = 0;
    auto [p, ec] = std::from_chars(w.text.data(), w.text.data() + w.text.size(), x);
    if (w.text.empty() || ec == std::errc::invalid_argument || p != w.text.data() + w.text.size())
      return error_at(w, "expected " + std::string(what) + ", found " + shown(w));
    if (ec == std::errc::result_out_of_range || x > max) {
      return error_at(w, std::string(what) + " " + std::string(w.text) + " is over the limit of " +
                             describe_size(max) + std::string(why));
    }
    return x;
  }

 private:
  static bool space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  void advance() {
    while (at_ < text_.size() && space(text_[at_])) {
      if (text_[at_] == '\n') {
        ++line_;
        column_ = 1;
      } else {
        ++column_;
      }
      ++at_;
    }
    const std::size_t begin = at_;
    while (at_ < text_.size() && !space(text_[at_])) ++at_;
    current_ = {text_.substr(begin, at_ - begin), line_, column_};
    column_ += static_cast<int>(at_ - begin);
  }

  std::string_view text_;
  std::string_view file_;
  std::size_t at_ = 0;
  int line_ = 1;
  int column_ = 1;
  Word current_;
};

}  // namespace

Result<Network> read_uai(std::string_view text, std::string_view file_name,
                         std::vector<std::string>* warnings) {
  Words in(text, file_name);
  const Word header = in.next();
  if (header.text == "MARKOV") {
    return in.error_at(header,
                       "MARKOV models (undirected factors) are not Bayesian networks; coplan reads "
                       "BAYES models");
  }
  if (header.text != "BAYES") {
    return in.error_at(header,
                       "expected 'BAYES' (the UAI model type), found " + Words::shown(header));
  }
  // Every count is bounded by the words left in the file before anything is allocated.
  auto n = in.integer("the number of variables", in.remaining_upper_bound(),
                      " (the rest of the file is too short to hold them)");
  if (!n) return n.error();
  if (*n == 0)
    return in.error_at(header, "the model declares no variables; a network needs at least one");
  Network net("uai");
  std::vector<Word> card_words;
  for (std::uint64_t i = 0; i < *n; ++i) {
    const Word at = in.peek();
    auto card = in.integer("the cardinality of variable " + std::to_string(i), kMaxTableEntries);
    if (!card) return card.error();
    if (*card == 0)
      return in.error_at(
          at, "variable " + std::to_string(i) + " has cardinality 0; give it at least one value");
    std::vector<std::string> values;
    values.reserve(static_cast<std::size_t>(*card));
    for (std::uint64_t v = 0; v < *card; ++v) values.push_back(std::to_string(v));
    auto id = net.add_node("X" + std::to_string(i), std::move(values));
    if (!id) return in.error_at(at, id.error().message);
    card_words.push_back(at);
  }
  const Word count_at = in.peek();
  auto functions = in.integer("the number of functions", in.remaining_upper_bound(),
                              " (the rest of the file is too short to hold them)");
  if (!functions) return functions.error();
  if (*functions != *n) {
    return in.error_at(count_at,
                       "a BAYES model has one function per variable: " + std::to_string(*n) +
                           " variables, " + std::to_string(*functions) + " functions");
  }
  // Scopes: parents, then the child.
  std::vector<NodeId> child_of(static_cast<std::size_t>(*n));
  std::vector<Word> scope_at(static_cast<std::size_t>(*n));
  std::vector<int> function_of(static_cast<std::size_t>(*n), -1);
  for (std::uint64_t f = 0; f < *n; ++f) {
    scope_at[f] = in.peek();
    auto size = in.integer("the scope size of function " + std::to_string(f), *n);
    if (!size) return size.error();
    if (*size == 0) {
      return in.error_at(scope_at[f], "function " + std::to_string(f) +
                                          " has an empty scope; a BAYES function names its "
                                          "parents and then its child");
    }
    std::vector<NodeId> scope;
    for (std::uint64_t k = 0; k < *size; ++k) {
      const Word at = in.peek();
      auto v = in.integer("a variable index", UINT64_MAX);
      if (!v) return v.error();
      if (*v >= *n) {
        return in.error_at(at, "function " + std::to_string(f) + " names variable " +
                                   std::to_string(*v) + "; the model has variables 0 to " +
                                   std::to_string(*n - 1));
      }
      for (NodeId seen : scope) {
        if (seen == static_cast<NodeId>(*v))
          return in.error_at(at, "function " + std::to_string(f) + " lists variable " +
                                     std::to_string(*v) + " twice");
      }
      scope.push_back(static_cast<NodeId>(*v));
    }
    const NodeId child = scope.back();
    scope.pop_back();
    if (function_of[static_cast<std::size_t>(child)] >= 0) {
      return in.error_at(
          scope_at[f], "functions " + std::to_string(function_of[static_cast<std::size_t>(child)]) +
                           " and " + std::to_string(f) + " are both the CPT of variable " +
                           std::to_string(child) + " (the last variable of a scope is the child)");
    }
    function_of[static_cast<std::size_t>(child)] = static_cast<int>(f);
    child_of[f] = child;
    if (auto s = net.set_parents(child, std::move(scope)); !s)
      return in.error_at(scope_at[f], s.error().message);
  }
  // Tables.
  for (std::uint64_t f = 0; f < *n; ++f) {
    const NodeId child = child_of[f];
    const Word count = in.peek();
    const std::uint64_t want = static_cast<std::uint64_t>(net.row_count(child)) *
                               static_cast<std::uint64_t>(net.cardinality(child));
    auto entries = in.integer("the number of entries of function " + std::to_string(f), UINT64_MAX);
    if (!entries) return entries.error();
    if (*entries != want) {
      return in.error_at(count, "function " + std::to_string(f) + " (the CPT of X" +
                                    std::to_string(child) + ") has " + std::to_string(*entries) +
                                    " entries, expected " + std::to_string(want));
    }
    std::vector<double> table;
    table.reserve(static_cast<std::size_t>(want));
    const int card = net.cardinality(child);
    Word row_start;
    double sum = 0;
    for (std::uint64_t e = 0; e < want; ++e) {
      const Word w = in.next();
      if (e % static_cast<std::uint64_t>(card) == 0) {
        row_start = w;
        sum = 0;
      }
      if (w.text.empty())
        return in.error_at(w, "function " + std::to_string(f) + " ends after " + std::to_string(e) +
                                  " of its " + std::to_string(want) + " entries");
      auto x = parse_probability(w.text);
      if (!x) return in.error_at(w, x.error().message);
      table.push_back(*x);
      sum += *x;
      if ((e + 1) % static_cast<std::uint64_t>(card) == 0) {
        const RowSum judged = judge_row_sum(sum);
        if (judged == RowSum::ok) continue;
        const std::string row = "row " + std::to_string(e / static_cast<std::uint64_t>(card)) +
                                " of function " + std::to_string(f);
        if (judged == RowSum::error) return in.error_at(row_start, row_sum_error(row, sum));
        if (warnings) {
          warnings->push_back(std::string(file_name) + ":" + std::to_string(row_start.line) + ":" +
                              std::to_string(row_start.column) + ": " + row_sum_warning(row, sum));
        }
      }
    }
    if (auto s = net.set_probabilities(child, std::move(table), kRowSumError); !s)
      return in.error_at(count, s.error().message);
  }
  if (!in.at_end()) {
    const Word extra = in.peek();
    return in.error_at(extra, "unexpected " + Words::shown(extra) + " after the last table");
  }
  if (auto s = net.validate(); !s) {
    auto id = net.find(s.error().node);
    Word at = id ? scope_at[static_cast<std::size_t>(function_of[static_cast<std::size_t>(*id)])]
                 : header;
    Error e = in.error_at(at, s.error().message);
    e.node = s.error().node;
    return e;
  }
  return net;
}

Result<Network> read_uai_file(const std::string& path, std::vector<std::string>* warnings) {
  auto text = read_network_text(path);
  if (!text) return text.error();
  return read_uai(*text, path, warnings);
}

std::string write_uai(const Network& net) {
  std::string out = "BAYES\n" + std::to_string(net.size()) + "\n";
  for (NodeId id = 0; id < net.size(); ++id)
    out += (id ? " " : "") + std::to_string(net.cardinality(id));
  out += "\n" + std::to_string(net.size()) + "\n";
  for (NodeId id = 0; id < net.size(); ++id) {
    const auto& parents = net.node(id).parents;
    out += std::to_string(parents.size() + 1);
    for (NodeId p : parents) out += " " + std::to_string(p);
    out += " " + std::to_string(id) + "\n";
  }
  for (NodeId id = 0; id < net.size(); ++id) {
    const int card = net.cardinality(id);
    out += "\n" + std::to_string(net.row_count(id) * card) + "\n";
    for (int r = 0; r < net.row_count(id); ++r) {
      for (int v = 0; v < card; ++v)
        out += (v ? " " : " ") + format_double(net.probability(id, r, v));
      out += "\n";
    }
  }
  return out;
}

Result<Evidence> read_uai_evidence(const Network& net, std::string_view text,
                                   std::string_view file_name) {
  // Count the words to tell the 2014 form (N pairs) from the older one (1 sample, N pairs).
  std::size_t words = 0;
  {
    Words count(text, file_name);
    while (!count.at_end()) {
      count.next();
      ++words;
    }
  }
  Words in(text, file_name);
  if (in.at_end()) {
    return in.error_at(in.peek(),
                       "the evidence file is empty; write 0 for no evidence, or the number of "
                       "observed variables followed by a variable and a value for each");
  }
  const Word first = in.peek();
  auto leading = in.integer("the number of observed variables", words);
  if (!leading) return leading.error();
  std::uint64_t observed = *leading;
  if (words != 1 + 2 * observed) {
    if (observed == 1 && words >= 2) {
      const Word second = in.peek();
      auto n = in.integer("the number of observed variables", words);
      if (!n) return n.error();
      observed = *n;
      if (words != 2 + 2 * observed) {
        return in.error_at(second, "the evidence names " + std::to_string(observed) +
                                       " variables but holds " + std::to_string(words - 2) +
                                       " numbers after the counts, expected " +
                                       std::to_string(2 * observed));
      }
    } else {
      return in.error_at(
          first, "the evidence names " + std::to_string(observed) + " variables but holds " +
                     std::to_string(words - 1) + " numbers after the count, expected " +
                     std::to_string(2 * observed) + " (pairs of variable and value)");
    }
  }
  Evidence ev;
  std::vector<Word> where;
  for (std::uint64_t k = 0; k < observed; ++k) {
    const Word at = in.peek();
    auto v = in.integer("a variable index", UINT64_MAX);
    if (!v) return v.error();
    if (*v >= static_cast<std::uint64_t>(net.size())) {
      return in.error_at(at, "evidence names variable " + std::to_string(*v) +
                                 "; the model has variables 0 to " +
                                 std::to_string(net.size() - 1));
    }
    const NodeId node = static_cast<NodeId>(*v);
    const Word value_at = in.peek();
    auto value = in.integer("a value index", UINT64_MAX);
    if (!value) return value.error();
    if (*value >= static_cast<std::uint64_t>(net.cardinality(node))) {
      return in.error_at(value_at, "variable " + std::to_string(node) + " has no value " +
                                       std::to_string(*value) + " (its values: 0 to " +
                                       std::to_string(net.cardinality(node) - 1) + ")");
    }
    for (std::size_t i = 0; i < ev.size(); ++i) {
      if (ev[i].node == node && ev[i].value != static_cast<int>(*value)) {
        return in.error_at(at, "variable " + std::to_string(node) + " is observed twice, as " +
                                   std::to_string(ev[i].value) + " (line " +
                                   std::to_string(where[i].line) + ") and as " +
                                   std::to_string(*value));
      }
    }
    ev.push_back({node, static_cast<int>(*value)});
    where.push_back(at);
  }
  return ev;
}

Result<Evidence> read_uai_evidence_file(const Network& net, const std::string& path) {
  auto text = read_network_text(path);
  if (!text) return text.error();
  return read_uai_evidence(net, *text, path);
}

std::string write_uai_evidence(const Evidence& evidence) {
  std::string out = std::to_string(evidence.size());
  for (const Observation& o : evidence)
    out += " " + std::to_string(o.node) + " " + std::to_string(o.value);
  return out + "\n";
}

}  // namespace coplan::bn

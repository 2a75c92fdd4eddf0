#include "runtime/bn/table_rules.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "compiler/support/file_reader.hpp"

namespace coplan::bn {

namespace {

struct RuleToken {
  std::string text;
  int column = 0;
  bool word = false;  // a name or number; otherwise one of , : =
};

Error rule_error(std::string_view file, int line, int column, std::string message) {
  Error e = make_error(std::move(message));
  e.file = std::string(file);
  e.line = line;
  e.column = column;
  return e;
}

bool rule_break(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == ',' || c == ':' || c == '=' || c == '#';
}

std::vector<RuleToken> rule_tokens(std::string_view line) {
  std::vector<RuleToken> out;
  std::size_t i = 0;
  while (i < line.size()) {
    const char c = line[i];
    if (c == '#') break;
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    RuleToken t;
    t.column = static_cast<int>(i) + 1;
    if (c == ',' || c == ':' || c == '=') {
      t.text = std::string(1, c);
      ++i;
    } else {
      const std::size_t begin = i;
      while (i < line.size() && !rule_break(line[i])) ++i;
      t.text = std::string(line.substr(begin, i - begin));
      t.word = true;
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::string name_list(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 12; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 12) out += ", ...";
  return out;
}

// One line's rule; `end` is the column after the line.
Result<TableRule> parse_rule_line(const std::vector<RuleToken>& t, int line_no, int end,
                                  std::string_view file) {
  std::size_t k = 0;
  auto here = [&]() { return k < t.size() ? t[k].column : end; };
  auto found = [&]() {
    return k < t.size() ? "found '" + t[k].text + "'" : std::string("found the end of the line");
  };
  auto fail = [&](const std::string& expected) -> Error {
    return rule_error(file, line_no, here(), "expected " + expected + ", " + found());
  };
  auto word = [&]() { return k < t.size() && t[k].word; };
  auto punct = [&](char c) { return k < t.size() && !t[k].word && t[k].text[0] == c; };

  TableRule rule;
  rule.line = line_no;
  rule.column = t[0].column;
  const std::string& head = t[0].text;
  const std::size_t dot = head.find('.');
  if (!t[0].word || dot == std::string::npos || dot == 0 || dot + 1 == head.size()) {
    return rule_error(file, line_no, t[0].column,
                      "a rule starts with NETWORK.NODE (e.g. Human.Action), found '" + head + "'");
  }
  rule.network = head.substr(0, dot);
  rule.node = head.substr(dot + 1);
  k = 1;
  if (word() && t[k].text == "given") {
    ++k;
    while (true) {
      if (!word()) return fail("a parent name after 'given'");
      rule.given_columns.push_back(t[k].column);
      std::string parent = t[k++].text;
      if (!punct('=')) return fail("'=' after parent '" + parent + "'");
      ++k;
      if (!word()) return fail("a value of parent '" + parent + "'");
      rule.given.emplace_back(std::move(parent), t[k++].text);
      if (!punct(',')) break;
      ++k;
    }
  }
  if (!punct(':')) return fail(rule.given.empty() ? "'given' or ':'" : "',' or ':'");
  ++k;
  if (word() && t[k].text == "uniform" && k + 1 == t.size()) return rule;
  while (true) {
    if (!word()) return fail("a value of " + rule.node + " and its probability, or 'uniform'");
    rule.value_columns.push_back(t[k].column);
    std::string value = t[k++].text;
    if (!word()) return fail("the probability of value '" + value + "'");
    const std::string& number = t[k].text;
    char* stop = nullptr;
    const double p = std::strtod(number.c_str(), &stop);
    if (stop != number.c_str() + number.size() || !std::isfinite(p) || p < 0 || p > 1) {
      return rule_error(file, line_no, t[k].column,
                        "the probability of value '" + value +
                            "' must be a number from 0 to 1, not '" + number + "'");
    }
    ++k;
    rule.probabilities.emplace_back(std::move(value), p);
    if (k == t.size()) break;
    if (!punct(',')) return fail("',' or the end of the line");
    ++k;
  }
  return rule;
}

struct CheckedRule {
  const TableRule* rule;
  std::vector<int> parent_index;  // per given: index in the node's parents
  std::vector<int> parent_value;  // per given: the value index
  std::vector<double> row;        // the probabilities the rule gives a row
  bool used = false;
};

Result<CheckedRule> check_rule_for(const Network& net, const TableRule& r, NodeId node,
                                   std::string_view file) {
  const Node& n = net.node(node);
  CheckedRule c{&r, {}, {}, {}};
  for (std::size_t g = 0; g < r.given.size(); ++g) {
    const auto& [parent, value] = r.given[g];
    const int col = r.given_columns[g];
    int index = -1;
    std::vector<std::string> parents;
    for (std::size_t p = 0; p < n.parents.size(); ++p) {
      parents.push_back(net.node(n.parents[p]).name);
      if (parents.back() == parent) index = static_cast<int>(p);
    }
    if (index < 0) {
      return rule_error(file, r.line, col,
                        "'" + parent + "' is not a parent of " + r.network + "." + r.node +
                            (parents.empty() ? " (it has no parents)"
                                             : " (its parents: " + name_list(parents) + ")"));
    }
    for (int seen : c.parent_index) {
      if (seen == index)
        return rule_error(file, r.line, col, "parent '" + parent + "' is given twice");
    }
    const NodeId pid = n.parents[static_cast<std::size_t>(index)];
    auto v = net.value_index(pid, value);
    if (!v) {
      return rule_error(file, r.line, col,
                        "'" + value + "' is not a value of '" + parent +
                            "' (its values: " + name_list(net.node(pid).values) + ")");
    }
    c.parent_index.push_back(index);
    c.parent_value.push_back(*v);
  }
  const std::size_t card = n.values.size();
  std::vector<bool> listed(card, false);
  double sum = 0;
  for (std::size_t i = 0; i < r.probabilities.size(); ++i) {
    const auto& [value, p] = r.probabilities[i];
    const int col = r.value_columns[i];
    auto v = net.value_index(node, value);
    if (!v) {
      return rule_error(file, r.line, col,
                        "'" + value + "' is not a value of " + r.network + "." + r.node +
                            " (its values: " + name_list(n.values) + ")");
    }
    if (listed[static_cast<std::size_t>(*v)])
      return rule_error(file, r.line, col, "value '" + value + "' is listed twice");
    listed[static_cast<std::size_t>(*v)] = true;
    sum += p;
  }
  const std::size_t rest_count = card - r.probabilities.size();
  if (sum > 1 + 1e-9) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", sum);
    return rule_error(file, r.line, r.column,
                      std::string("the probabilities sum to ") + buf + ", more than 1; lower them");
  }
  if (rest_count == 0 && std::fabs(sum - 1) > 1e-9) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", sum);
    return rule_error(file, r.line, r.column,
                      std::string("the rule lists every value of ") + r.node +
                          " but its probabilities sum to " + buf +
                          ", not 1; correct them, or leave a value out to take the rest");
  }
  const double rest = rest_count ? std::max(0.0, 1 - sum) / static_cast<double>(rest_count) : 0;
  c.row.assign(card, rest);
  for (const auto& [value, p] : r.probabilities)
    c.row[static_cast<std::size_t>(*net.value_index(node, value))] = p;
  return c;
}

}  // namespace

Result<std::vector<TableRule>> parse_table_rules(std::string_view text, std::string_view file) {
  std::vector<TableRule> rules;
  int line_no = 0;
  std::size_t at_char = 0;
  while (at_char <= text.size()) {
    const std::size_t nl = text.find('\n', at_char);
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
    std::string_view line = text.substr(at_char, end - at_char);
    ++line_no;
    at_char = end + 1;
    auto t = rule_tokens(line);
    if (!t.empty()) {
      auto rule = parse_rule_line(t, line_no, static_cast<int>(line.size()) + 1, file);
      if (!rule) return rule.error();
      rules.push_back(std::move(*rule));
    }
    if (nl == std::string_view::npos) break;
  }
  return rules;
}

Status apply_table_rules(Network& net, const std::vector<TableRule>& rules, std::string_view file) {
  std::vector<std::string> networks;
  std::map<NodeId, std::vector<CheckedRule>> by_node;
  for (const TableRule& r : rules) {
    if (r.network != net.name()) {
      if (std::find(networks.begin(), networks.end(), r.network) == networks.end())
        networks.push_back(r.network);
      continue;
    }
    auto id = net.find(r.node);
    if (!id) {
      std::vector<std::string> names;
      for (NodeId n = 0; n < net.size(); ++n) names.push_back(net.node(n).name);
      return rule_error(file, r.line, r.column + static_cast<int>(r.network.size()) + 1,
                        "network '" + net.name() + "' has no node '" + r.node +
                            "' (its nodes: " + name_list(names) + ")");
    }
    auto c = check_rule_for(net, r, *id, file);
    if (!c) return c.error();
    by_node[*id].push_back(std::move(*c));
  }
  if (by_node.empty()) {
    Error e =
        make_error("no rule is for network '" + net.name() + "'" +
                   (networks.empty() ? std::string(" (the file has no rules)")
                                     : " (the file has rules for: " + name_list(networks) + ")"));
    e.file = std::string(file);
    return e;
  }
  Network staged = net;
  for (auto& [id, checked] : by_node) {
    const Node& n = staged.node(id);
    const std::size_t card = n.values.size();
    const int rows = staged.row_count(id);
    std::vector<double> table(static_cast<std::size_t>(rows) * card);
    std::vector<int> parent_values(n.parents.size());
    for (int row = 0; row < rows; ++row) {
      int rest = row;  // decode: the last parent fastest
      for (std::size_t p = n.parents.size(); p-- > 0;) {
        const int pc = staged.cardinality(n.parents[p]);
        parent_values[p] = rest % pc;
        rest /= pc;
      }
      CheckedRule* use = nullptr;
      for (CheckedRule& c : checked) {
        bool match = true;
        for (std::size_t g = 0; g < c.parent_index.size() && match; ++g)
          match = parent_values[static_cast<std::size_t>(c.parent_index[g])] == c.parent_value[g];
        if (match) {
          use = &c;
          break;
        }
      }
      if (!use) {
        std::string desc;
        for (std::size_t p = 0; p < n.parents.size(); ++p) {
          const Node& parent = staged.node(n.parents[p]);
          desc += (p ? ", " : "") + parent.name + " = " +
                  parent.values[static_cast<std::size_t>(parent_values[p])];
        }
        const TableRule& last = *checked.back().rule;
        return rule_error(file, last.line, last.column,
                          "no rule gives the row (" + desc + ") of " + net.name() + "." + n.name +
                              "; add a rule for it, or end the node's rules with '" + net.name() +
                              "." + n.name + ": uniform'");
      }
      use->used = true;
      std::copy(use->row.begin(), use->row.end(),
                table.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(row) * card));
    }
    for (const CheckedRule& c : checked) {
      if (!c.used) {
        return rule_error(file, c.rule->line, c.rule->column,
                          "this rule is never used: earlier rules of " + net.name() + "." + n.name +
                              " give every row it matches; remove it or move it above them");
      }
    }
    if (auto s = staged.set_probabilities(id, std::move(table), 1e-9); !s) return s;
  }
  if (auto s = staged.validate(); !s) return s;
  net = std::move(staged);
  return ok_status();
}

Status load_table_rules(Network& net, const std::string& path) {
  FileReadError failure;
  auto text = read_regular_file(path, kDefaultMaxFileBytes, failure);
  if (!text) {
    Error e = make_error("cannot read the rules: " + read_error_reason(failure));
    e.file = path;
    return e;
  }
  auto rules = parse_table_rules(*text, path);
  if (!rules) return rules.error();
  return apply_table_rules(net, *rules, path);
}

}  // namespace coplan::bn

#include "runtime/bn/network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

namespace coplan::bn {

std::string Error::describe() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    if (column > 0) out += ":" + std::to_string(column);
    out += ": ";
  }
  out += message;
  return out;
}

namespace {

std::string in_quotes(std::string_view s) {
  return "'" + std::string(s) + "'";
}

std::string format_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// "a, b, c" (at most `limit` names, then "…").
template <typename Names>
std::string name_list(const Names& names, std::size_t limit = 12) {
  std::string out;
  std::size_t i = 0;
  for (const auto& n : names) {
    if (i == limit) return out + ", ...";
    out += (i++ ? ", " : "") + std::string(n);
  }
  return out;
}

}  // namespace

Status check_table_size(std::string_view node, std::uint64_t rows, std::uint64_t values) {
  std::string error = table_size_error(node, rows, values);
  if (error.empty()) return ok_status();
  return make_error(std::move(error), std::string(node));
}

Status Network::check_id(NodeId id) const {
  if (id < 0 || id >= size()) return make_error("node id " + std::to_string(id) + " out of range");
  return ok_status();
}

Result<NodeId> Network::add_node(std::string name, std::vector<std::string> values) {
  if (name.empty()) return make_error("node name is empty");
  if (find(name)) return make_error("duplicate node " + in_quotes(name), name);
  if (values.empty()) return make_error("node " + in_quotes(name) + " has no values", name);
  if (auto s = check_table_size(name, 1, values.size()); !s) return s.error();
  std::unordered_set<std::string> seen;
  for (const std::string& v : values) {
    if (v.empty()) return make_error("node " + in_quotes(name) + " has an empty value name", name);
    if (!seen.insert(v).second) {
      return make_error("node " + in_quotes(name) + " has duplicate value " + in_quotes(v), name);
    }
  }
  Node n;
  n.name = std::move(name);
  n.values = std::move(values);
  index_.emplace(n.name, size());
  nodes_.push_back(std::move(n));
  validated_ = false;
  return size() - 1;
}

Status Network::set_parents(NodeId id, std::vector<NodeId> parents) {
  if (auto s = check_id(id); !s) return s;
  Node& n = nodes_[static_cast<std::size_t>(id)];
  std::unordered_set<NodeId> seen;
  for (NodeId p : parents) {
    if (auto s = check_id(p); !s) return make_error(s.error().message, n.name);
    if (p == id) return make_error("node " + in_quotes(n.name) + " is its own parent", n.name);
    if (!seen.insert(p).second) {
      return make_error(
          "node " + in_quotes(n.name) + " lists parent " + in_quotes(node(p).name) + " twice",
          n.name);
    }
  }
  std::uint64_t rows = 1;
  for (NodeId p : parents)
    rows = saturating_multiply(rows, static_cast<std::uint64_t>(cardinality(p)));
  if (auto s = check_table_size(n.name, rows, n.values.size()); !s) return s;
  n.parents = std::move(parents);
  n.has_table = false;
  n.table.clear();
  n.probs.clear();
  validated_ = false;
  return ok_status();
}

Status Network::set_parents(NodeId id, const std::vector<std::string>& parent_names) {
  if (auto s = check_id(id); !s) return s;
  std::vector<NodeId> ids;
  for (const std::string& p : parent_names) {
    auto pid = node_id(p);
    if (!pid)
      return make_error("parent of " + in_quotes(node(id).name) + ": " + pid.error().message,
                        node(id).name);
    ids.push_back(*pid);
  }
  return set_parents(id, std::move(ids));
}

int Network::row_count(NodeId id) const {
  // set_parents keeps rows × values within kMaxTableEntries, so this fits in an int.
  std::size_t rows = 1;
  for (NodeId p : node(id).parents) rows *= static_cast<std::size_t>(cardinality(p));
  return static_cast<int>(rows);
}

std::size_t Network::expected_table_size(NodeId id) const {
  return static_cast<std::size_t>(row_count(id)) * static_cast<std::size_t>(cardinality(id));
}

int Network::row_of(NodeId id, std::span<const int> assignment) const {
  int row = 0;
  for (NodeId p : node(id).parents)
    row = row * cardinality(p) + assignment[static_cast<std::size_t>(p)];
  return row;
}

static Status check_size(const Network& net, NodeId id, std::size_t got, std::size_t want) {
  if (got == want) return ok_status();
  const Node& n = net.node(id);
  return make_error("table of " + in_quotes(n.name) + " has " + std::to_string(got) +
                        " entries, expected " + std::to_string(want) + " (" +
                        std::to_string(net.row_count(id)) + " rows of " +
                        std::to_string(n.values.size()) + " values)",
                    n.name);
}

Status Network::set_probabilities(NodeId id, std::vector<double> table, double tolerance,
                                  std::vector<std::string>* warnings) {
  if (auto s = check_id(id); !s) return s;
  if (auto s = check_size(*this, id, table.size(), expected_table_size(id)); !s) return s;
  const std::string& name = node(id).name;
  const int card = cardinality(id);
  for (int r = 0; r < row_count(id); ++r) {
    double sum = 0;
    for (int v = 0; v < card; ++v) {
      double p = table[static_cast<std::size_t>(r * card + v)];
      if (!std::isfinite(p) || p < 0) {
        return make_error("table of " + in_quotes(name) + ", row " + std::to_string(r) +
                              ": probability " + format_number(p) + " is not in [0, 1]",
                          name, r);
      }
      sum += p;
    }
    double off = std::fabs(sum - 1.0);
    if (off > tolerance) {
      return make_error("table of " + in_quotes(name) + ", row " + std::to_string(r) + " sums to " +
                            format_number(sum) + ", not 1",
                        name, r);
    }
    if (off > 1e-9 && warnings) {
      warnings->push_back("table of " + in_quotes(name) + ", row " + std::to_string(r) +
                          " sums to " + format_number(sum) + "; values kept as written");
    }
  }
  Node& n = nodes_[static_cast<std::size_t>(id)];
  n.kind = TableKind::probabilities;
  n.probs = table;
  n.table = std::move(table);
  n.has_table = true;
  ++table_version_;
  return ok_status();
}

void Network::normalise_row(Node& n, int row) {
  const std::size_t card = n.values.size();
  const std::size_t begin = static_cast<std::size_t>(row) * card;
  double sum = 0;
  for (std::size_t v = 0; v < card; ++v) sum += n.table[begin + v];
  for (std::size_t v = 0; v < card; ++v) {
    n.probs[begin + v] = sum > 0 ? n.table[begin + v] / sum : 1.0 / static_cast<double>(card);
  }
}

Status Network::set_counts(NodeId id, std::vector<double> counts) {
  if (auto s = check_id(id); !s) return s;
  if (auto s = check_size(*this, id, counts.size(), expected_table_size(id)); !s) return s;
  const std::string& name = node(id).name;
  const int card = cardinality(id);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (!std::isfinite(counts[i]) || counts[i] < 0) {
      int row = static_cast<int>(i) / card;
      return make_error("counts of " + in_quotes(name) + ", row " + std::to_string(row) +
                            ": count " + format_number(counts[i]) + " is negative or not finite",
                        name, row);
    }
  }
  Node& n = nodes_[static_cast<std::size_t>(id)];
  n.kind = TableKind::counts;
  n.table = std::move(counts);
  n.probs.assign(n.table.size(), 0.0);
  for (int r = 0; r < row_count(id); ++r) normalise_row(n, r);
  n.has_table = true;
  ++table_version_;
  return ok_status();
}

Status Network::validate() {
  validated_ = false;
  if (nodes_.empty())
    return make_error("network " + in_quotes(name_) + " has no nodes; add at least one node");
  for (NodeId id = 0; id < size(); ++id) {
    if (!node(id).has_table)
      return make_error("node " + in_quotes(node(id).name) + " has no table", node(id).name);
  }
  // Kahn's algorithm; ties broken by declaration order so the order is deterministic.
  std::vector<int> missing(static_cast<std::size_t>(size()));
  std::vector<std::vector<NodeId>> children(static_cast<std::size_t>(size()));
  for (NodeId id = 0; id < size(); ++id) {
    missing[static_cast<std::size_t>(id)] = static_cast<int>(node(id).parents.size());
    for (NodeId p : node(id).parents) children[static_cast<std::size_t>(p)].push_back(id);
  }
  std::vector<NodeId> order;
  for (NodeId id = 0; id < size(); ++id) {
    if (missing[static_cast<std::size_t>(id)] == 0) order.push_back(id);
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (NodeId c : children[static_cast<std::size_t>(order[i])]) {
      if (--missing[static_cast<std::size_t>(c)] == 0) order.push_back(c);
    }
  }
  if (order.size() != nodes_.size()) {
    for (NodeId id = 0; id < size(); ++id) {
      if (missing[static_cast<std::size_t>(id)] > 0) {
        return make_error("the graph has a cycle through node " + in_quotes(node(id).name),
                          node(id).name);
      }
    }
  }
  order_ = std::move(order);
  validated_ = true;
  return ok_status();
}

std::optional<NodeId> Network::find(std::string_view name) const {
  if (auto it = index_.find(std::string(name)); it != index_.end()) return it->second;
  return std::nullopt;
}

Result<NodeId> Network::node_id(std::string_view name) const {
  if (auto id = find(name)) return *id;
  return make_error("unknown node " + in_quotes(name), std::string(name));
}

Result<int> Network::value_index(NodeId id, std::string_view value) const {
  if (auto s = check_id(id); !s) return s.error();
  const auto& values = node(id).values;
  for (std::size_t v = 0; v < values.size(); ++v) {
    if (values[v] == value) return static_cast<int>(v);
  }
  return make_error("node " + in_quotes(node(id).name) + " has no value " + in_quotes(value),
                    node(id).name);
}

Status Network::add_count(NodeId id, int row, int value, double weight, double forgetting) {
  if (auto s = check_id(id); !s) return s;
  Node& n = nodes_[static_cast<std::size_t>(id)];
  if (n.kind != TableKind::counts || !n.has_table) {
    return make_error("node " + in_quotes(n.name) + " holds probabilities, not counts", n.name);
  }
  if (row < 0 || row >= row_count(id)) return make_error("row out of range", n.name, row);
  if (value < 0 || value >= cardinality(id)) return make_error("value out of range", n.name, row);
  if (!(weight >= 0) || !(forgetting >= 0 && forgetting <= 1)) {
    return make_error("weight must be >= 0 and forgetting factor in [0, 1]", n.name, row);
  }
  const std::size_t card = n.values.size();
  const std::size_t begin = static_cast<std::size_t>(row) * card;
  for (std::size_t v = 0; v < card; ++v) n.table[begin + v] *= forgetting;
  n.table[begin + static_cast<std::size_t>(value)] += weight;
  normalise_row(n, row);
  ++table_version_;
  return ok_status();
}

Status Network::to_counts(NodeId id, double equivalent_sample_size) {
  if (auto s = check_id(id); !s) return s;
  if (!(equivalent_sample_size > 0))
    return make_error("equivalent sample size must be > 0", node(id).name);
  Node& n = nodes_[static_cast<std::size_t>(id)];
  if (!n.has_table) return make_error("node " + in_quotes(n.name) + " has no table", n.name);
  if (n.kind == TableKind::counts) return ok_status();
  std::vector<double> counts = n.probs;
  for (double& c : counts) c *= equivalent_sample_size;
  return set_counts(id, std::move(counts));
}

Status check_evidence(const Network& net, const Evidence& evidence) {
  for (std::size_t i = 0; i < evidence.size(); ++i) {
    const Observation& o = evidence[i];
    if (o.node < 0 || o.node >= net.size()) {
      return make_error("evidence names node id " + std::to_string(o.node) +
                        ", which does not exist");
    }
    const std::string& name = net.node(o.node).name;
    if (o.value < 0 || o.value >= net.cardinality(o.node)) {
      return make_error("evidence gives node " + in_quotes(name) + " value index " +
                            std::to_string(o.value) + ", which does not exist",
                        name);
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (evidence[j].node == o.node && evidence[j].value != o.value) {
        return make_error("evidence gives node " + in_quotes(name) + " two different values", name);
      }
    }
  }
  return ok_status();
}

Result<Evidence> make_evidence(const Network& net,
                               const std::vector<std::pair<std::string, std::string>>& pairs) {
  Evidence ev;
  for (const auto& [name, value] : pairs) {
    auto id = net.node_id(name);
    if (!id) {
      std::vector<std::string_view> names;
      for (NodeId n = 0; n < net.size(); ++n) names.push_back(net.node(n).name);
      return make_error(
          "evidence: " + id.error().message + " (the network's nodes: " + name_list(names) + ")",
          name);
    }
    auto v = net.value_index(*id, value);
    if (!v) {
      return make_error("evidence: " + v.error().message +
                            " (its values: " + name_list(net.node(*id).values) + ")",
                        name);
    }
    ev.push_back({*id, *v});
  }
  if (auto s = check_evidence(net, ev); !s) return s.error();
  return ev;
}

static std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

Result<Evidence> parse_evidence(const Network& net, std::string_view text) {
  std::vector<std::pair<std::string, std::string>> pairs;
  while (!trim(text).empty()) {
    std::size_t comma = text.find(',');
    std::string_view item = trim(text.substr(0, comma));
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
    std::size_t eq = item.find('=');
    if (eq == std::string_view::npos || trim(item.substr(0, eq)).empty() ||
        trim(item.substr(eq + 1)).empty()) {
      return make_error("evidence item " + in_quotes(item) + " is not of the form NODE=VALUE");
    }
    pairs.emplace_back(trim(item.substr(0, eq)), trim(item.substr(eq + 1)));
  }
  return make_evidence(net, pairs);
}

}  // namespace coplan::bn

// Discrete Bayesian network: nodes with finite named domains, parents and conditional probability
// tables (CPTs).
//
// CPT layout: a flat array of row_count(node) * cardinality(node) numbers. Row r holds the
// distribution of the node for one configuration of its parents; rows are ordered like a
// mixed-radix number over the parents in the order they were declared, the FIRST parent varying
// slowest and the LAST parent fastest (row = ((p0 * |P1| + p1) * |P2| + p2) ...). Within a row the
// entries follow the node's value order.
//
// A table is given either as probabilities (each row sums to 1 within a tolerance; the values are
// used exactly as written) or as counts (non-negative Dirichlet pseudo-counts; inference uses each
// row divided by its sum, and a row of zeros means the uniform distribution).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "compiler/support/sizes.hpp"
#include "runtime/bn/result.hpp"

namespace coplan::bn {

using NodeId = int;

// --- size limits ------------------------------------------------------------------------------
// Every size is computed in saturating 64-bit arithmetic and checked against these limits before
// anything is allocated, so a table or factor that is too large is an error, never an overflow
// or an allocation failure.
//
// Entries (rows × values) of one conditional probability table, and values of one node: the
// limit task files share (compiler/support/sizes.hpp), with saturating_multiply and describe_size.
using coplan::kMaxTableEntries;
// Entries of any factor that inference builds, including the product formed while one variable
// is summed out (variable elimination and compiled queries).
inline constexpr std::uint64_t kMaxFactorEntries = std::uint64_t{1} << 24;
// Entries of one inference plan: the factor values its steps write (CPTs are read in place).
inline constexpr std::uint64_t kMaxPlanEntries = std::uint64_t{1} << 26;

using coplan::saturating_multiply;
// Error (naming `node`, the rows, the values and the limit) when a table of `rows` rows of
// `values` values exceeds kMaxTableEntries. Compute `rows` with saturating_multiply. Shared by
// every reader that builds tables (BIF, task files, model files).
Status check_table_size(std::string_view node, std::uint64_t rows, std::uint64_t values);
using coplan::describe_size;

enum class TableKind { probabilities, counts };

struct Node {
  std::string name;
  std::vector<std::string> values;
  std::vector<NodeId> parents;
  TableKind kind = TableKind::probabilities;
  bool has_table = false;
  std::vector<double> table;  // as given: probabilities or counts
  std::vector<double> probs;  // what inference uses: probabilities as written or normalised counts
};

class Network {
 public:
  explicit Network(std::string name = "unnamed") : name_(std::move(name)) {}

  const std::string& name() const { return name_; }
  void set_name(std::string name) { name_ = std::move(name); }

  // --- building ---------------------------------------------------------------------------
  // Adds a node with at least one value (at most kMaxTableEntries); names of nodes, and of values
  // within a node, are unique.
  Result<NodeId> add_node(std::string name, std::vector<std::string> values);
  // Sets the parents (clears the node's table, whose shape depends on them). Refuses parents whose
  // table would exceed kMaxTableEntries, so row_count() and every table index fit in an int.
  Status set_parents(NodeId node, std::vector<NodeId> parents);
  Status set_parents(NodeId node, const std::vector<std::string>& parent_names);
  // Rows must sum to 1 within `tolerance`; rows off by more than 1e-9 (but within tolerance) are
  // kept as written and reported through `warnings` when given.
  Status set_probabilities(NodeId node, std::vector<double> table, double tolerance = 1e-9,
                           std::vector<std::string>* warnings = nullptr);
  Status set_counts(NodeId node, std::vector<double> counts);
  // Checks that there is at least one node, that every node has a table and that the graph is
  // acyclic; computes the topological
  // order. Inference and learning need a validated network; any structural edit clears the flag.
  Status validate();
  bool validated() const { return validated_; }

  // --- reading ------------------------------------------------------------------------------
  int size() const { return static_cast<int>(nodes_.size()); }
  const Node& node(NodeId id) const { return nodes_[static_cast<std::size_t>(id)]; }
  std::optional<NodeId> find(std::string_view name) const;
  Result<NodeId> node_id(std::string_view name) const;  // error names the unknown node
  Result<int> value_index(NodeId node, std::string_view value) const;
  int cardinality(NodeId id) const { return static_cast<int>(node(id).values.size()); }
  int row_count(NodeId id) const;
  // Row of `node`'s CPT selected by an assignment of all nodes (indexed by NodeId).
  int row_of(NodeId node, std::span<const int> assignment) const;
  // Normalised CPT (row-major, see the layout above).
  const double* cpt(NodeId id) const { return node(id).probs.data(); }
  double probability(NodeId id, int row, int value) const {
    return node(id).probs[static_cast<std::size_t>(row * cardinality(id) + value)];
  }
  const std::vector<NodeId>& topological_order() const { return order_; }
  // Incremented by every table change; lets precompiled queries notice stale tables.
  std::uint64_t table_version() const { return table_version_; }

  // --- on-line updates of count tables --------------------------------------------------------
  // counts[row] *= forgetting, then counts[row][value] += weight. The node must hold counts.
  Status add_count(NodeId node, int row, int value, double weight = 1.0, double forgetting = 1.0);
  // Turns a probability table into counts: each row times `equivalent_sample_size`.
  Status to_counts(NodeId node, double equivalent_sample_size);

 private:
  Status check_id(NodeId id) const;
  void normalise_row(Node& n, int row);
  std::size_t expected_table_size(NodeId id) const;

  std::string name_;
  std::vector<Node> nodes_;
  std::unordered_map<std::string, NodeId> index_;  // node name -> id
  std::vector<NodeId> order_;
  bool validated_ = false;
  std::uint64_t table_version_ = 0;
};

// An observed value of one node.
struct Observation {
  NodeId node = 0;
  int value = 0;
};
using Evidence = std::vector<Observation>;

// Checks node ids and values; rejects a node observed twice with different values.
Status check_evidence(const Network& net, const Evidence& evidence);
// Evidence from name/value pairs, e.g. {{"ObjectPosition", "Table"}}.
Result<Evidence> make_evidence(const Network& net,
                               const std::vector<std::pair<std::string, std::string>>& pairs);
// Evidence from text "a=x,b=y" (spaces around names and values are ignored).
Result<Evidence> parse_evidence(const Network& net, std::string_view text);

}  // namespace coplan::bn

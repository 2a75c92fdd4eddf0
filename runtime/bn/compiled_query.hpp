// CompiledQuery: one query shape (query node, evidence nodes) precomputed for every combination of
// evidence values, so that each call is an index computation and a table lookup.
//
// The table is built by a single variable elimination that keeps the query and evidence nodes,
// then normalised per evidence combination. After tables change (learning), call refresh().
#pragma once

#include <span>
#include <string>
#include <vector>

#include "runtime/bn/inference.hpp"

namespace coplan::bn {

class CompiledQuery {
 public:
  // Evidence nodes must be distinct and differ from the query. At most `max_entries` numbers.
  static Result<CompiledQuery> compile(const Network& net, NodeId query,
                                       std::vector<NodeId> evidence_nodes,
                                       std::size_t max_entries = std::size_t{1} << 24);
  static Result<CompiledQuery> compile(const Network& net, std::string_view query,
                                       const std::vector<std::string>& evidence_nodes);

  NodeId query() const { return query_; }
  const std::vector<NodeId>& evidence_nodes() const { return evidence_; }

  // `values[i]` is the value index of evidence_nodes()[i]; indices must be in range.
  std::size_t index(std::span<const int> values) const {
    std::size_t at = 0;
    for (std::size_t i = 0; i < strides_.size(); ++i)
      at += static_cast<std::size_t>(values[i]) * strides_[i];
    return at;
  }
  // P(query | evidence values), cardinality(query) numbers (all zero if the evidence is
  // impossible).
  std::span<const double> posterior(std::span<const int> values) const {
    return {table_.data() + index(values) * card_, card_};
  }
  double evidence_probability(std::span<const int> values) const {
    return p_evidence_[index(values)];
  }
  // Most probable query value; value -1 when the evidence is impossible.
  Argmax argmax(std::span<const int> values, double threshold = 0.0) const {
    const std::size_t at = index(values);
    return {best_[at], best_p_[at], best_p_[at] < threshold};
  }

  // True when the network's tables changed since the last compile/refresh.
  bool stale(const Network& net) const { return net.table_version() != version_; }
  Status refresh(const Network& net);

 private:
  NodeId query_ = 0;
  std::vector<NodeId> evidence_;
  std::vector<std::size_t> strides_;
  std::size_t card_ = 0;
  std::vector<double> table_;
  std::vector<double> p_evidence_;
  std::vector<int> best_;
  std::vector<double> best_p_;
  std::uint64_t version_ = 0;
};

}  // namespace coplan::bn

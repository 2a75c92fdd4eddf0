#include "runtime/bn/compiled_query.hpp"

#include <algorithm>

namespace coplan::bn {

Result<CompiledQuery> CompiledQuery::compile(const Network& net, NodeId query,
                                             std::vector<NodeId> evidence_nodes,
                                             std::size_t max_entries) {
  if (!net.validated()) return make_error("the network has not been validated");
  if (query < 0 || query >= net.size()) return make_error("query node id out of range");
  CompiledQuery cq;
  cq.query_ = query;
  cq.card_ = static_cast<std::size_t>(net.cardinality(query));
  std::uint64_t rows = 1;
  for (NodeId e : evidence_nodes) {
    if (e < 0 || e >= net.size()) return make_error("evidence node id out of range");
    const std::string& name = net.node(e).name;
    if (e == query) return make_error("node '" + name + "' is both query and evidence", name);
    if (std::count(evidence_nodes.begin(), evidence_nodes.end(), e) > 1) {
      return make_error("evidence node '" + name + "' is listed twice", name);
    }
    rows = saturating_multiply(rows, static_cast<std::uint64_t>(net.cardinality(e)));
  }
  // The table holds one posterior per evidence configuration; the elimination that fills it keeps
  // the query and every evidence node, so it is bounded by kMaxFactorEntries as well.
  const std::uint64_t entries = saturating_multiply(rows, cq.card_);
  const std::uint64_t limit = std::min<std::uint64_t>(max_entries, kMaxFactorEntries);
  if (entries > limit) {
    return make_error("the compiled query of '" + net.node(query).name + "' would have " +
                          describe_size(entries) + " entries, over the limit of " +
                          describe_size(limit) + "; compile it for fewer evidence nodes",
                      net.node(query).name);
  }
  cq.evidence_ = std::move(evidence_nodes);
  cq.strides_.assign(cq.evidence_.size(), 1);
  for (std::size_t i = cq.evidence_.size(); i-- > 1;) {
    cq.strides_[i - 1] =
        cq.strides_[i] * static_cast<std::size_t>(net.cardinality(cq.evidence_[i]));
  }
  if (auto s = cq.refresh(net); !s) return s.error();
  return cq;
}

Result<CompiledQuery> CompiledQuery::compile(const Network& net, std::string_view query,
                                             const std::vector<std::string>& evidence_nodes) {
  auto q = net.node_id(query);
  if (!q) return q.error();
  std::vector<NodeId> ids;
  for (const std::string& name : evidence_nodes) {
    auto id = net.node_id(name);
    if (!id) return id.error();
    ids.push_back(*id);
  }
  return compile(net, *q, std::move(ids));
}

namespace {

// True when every parent of a kept node is kept: nothing outside the set is an ancestor of it.
bool closed_under_parents(const Network& net, const std::vector<NodeId>& kept) {
  for (NodeId v : kept) {
    for (NodeId p : net.node(v).parents) {
      if (!std::binary_search(kept.begin(), kept.end(), p)) return false;
    }
  }
  return true;
}

// The joint of an ancestrally closed set is the product of its members' CPTs: every other node is
// a descendant, and summing descendants out leaves factors that sum to 1. Same layout as
// Engine::joint (sorted by NodeId, last fastest).
std::vector<double> closed_joint(const Network& net, const std::vector<NodeId>& kept) {
  std::size_t size = 1;
  for (NodeId v : kept) size *= static_cast<std::size_t>(net.cardinality(v));
  std::vector<double> joint(size, 0.0);
  std::vector<int> assignment(static_cast<std::size_t>(net.size()), 0);
  for (std::size_t j = 0; j < size; ++j) {
    double p = 1.0;
    for (NodeId v : kept) {
      const int row = net.row_of(v, assignment);
      p *= net.probability(v, row, assignment[static_cast<std::size_t>(v)]);
    }
    joint[j] = p;
    for (std::size_t k = kept.size(); k-- > 0;) {
      int& digit = assignment[static_cast<std::size_t>(kept[k])];
      if (++digit < net.cardinality(kept[k])) break;
      digit = 0;
    }
  }
  return joint;
}

Result<std::vector<double>> joint_of(const Network& net, const std::vector<NodeId>& kept) {
  if (closed_under_parents(net, kept)) return closed_joint(net, kept);
  Engine engine(net);
  return engine.joint(kept, {});
}

}  // namespace

Status CompiledQuery::refresh(const Network& net) {
  std::vector<NodeId> kept = evidence_;
  kept.push_back(query_);
  std::sort(kept.begin(), kept.end());
  auto joint = joint_of(net, kept);
  if (!joint) return joint.error();
  std::size_t rows = 1;
  for (NodeId e : evidence_) rows *= static_cast<std::size_t>(net.cardinality(e));
  table_.assign(rows * card_, 0.0);
  // Walk the joint (sorted by NodeId, last fastest) and scatter into [evidence row][query value].
  std::vector<int> digits(kept.size(), 0), values(evidence_.size(), 0);
  for (std::size_t j = 0; j < joint->size(); ++j) {
    int q = 0;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (kept[k] == query_) q = digits[k];
      auto at = std::find(evidence_.begin(), evidence_.end(), kept[k]);
      if (at != evidence_.end())
        values[static_cast<std::size_t>(at - evidence_.begin())] = digits[k];
    }
    table_[index(values) * card_ + static_cast<std::size_t>(q)] = (*joint)[j];
    for (std::size_t k = kept.size(); k-- > 0;) {
      if (++digits[k] < net.cardinality(kept[k])) break;
      digits[k] = 0;
    }
  }
  p_evidence_.assign(rows, 0.0);
  best_.assign(rows, -1);
  best_p_.assign(rows, 0.0);
  for (std::size_t r = 0; r < rows; ++r) {
    std::span<double> row(table_.data() + r * card_, card_);
    double sum = 0;
    for (double x : row) sum += x;
    p_evidence_[r] = sum;
    if (!(sum > 0)) continue;
    for (double& x : row) x /= sum;
    Argmax best = argmax_of(row, 0.0);
    best_[r] = best.value;
    best_p_[r] = best.probability;
  }
  version_ = net.table_version();
  return ok_status();
}

}  // namespace coplan::bn

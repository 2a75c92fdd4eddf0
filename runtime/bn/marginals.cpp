#include "runtime/bn/marginals.hpp"

#include <optional>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/junction_tree.hpp"

namespace coplan::bn {

namespace {

// Per node, the number of its ancestors and itself.
std::vector<std::uint64_t> ancestor_counts(const Network& net) {
  const std::size_t n = static_cast<std::size_t>(net.size());
  const std::size_t words = (n + 63) / 64;
  std::vector<std::uint64_t> bits(n * words, 0);
  std::vector<std::uint64_t> out(n, 0);
  for (NodeId v : net.topological_order()) {
    std::uint64_t* row = bits.data() + static_cast<std::size_t>(v) * words;
    row[static_cast<std::size_t>(v) / 64] |= std::uint64_t{1} << (v % 64);
    for (NodeId p : net.node(v).parents) {
      const std::uint64_t* from = bits.data() + static_cast<std::size_t>(p) * words;
      for (std::size_t w = 0; w < words; ++w) row[w] |= from[w];
    }
    for (std::size_t w = 0; w < words; ++w)
      out[static_cast<std::size_t>(v)] += static_cast<std::uint64_t>(__builtin_popcountll(row[w]));
  }
  return out;
}

}  // namespace

Result<Marginals> posteriors(const Network& net, const std::vector<NodeId>& nodes,
                             const Evidence& evidence) {
  if (!net.validated()) return make_error("the network has not been validated");
  for (NodeId n : nodes) {
    if (n < 0 || n >= net.size())
      return make_error("query names node id " + std::to_string(n) + ", which does not exist");
  }
  if (auto s = check_evidence(net, evidence); !s) return s.error();
  Marginals out;
  Engine engine(net);
  // Compiling the tree is graph work only (its tables are allocated when it is calibrated).
  std::optional<JunctionTree> jt;
  if (nodes.size() > 1) {
    if (auto compiled = JunctionTree::compile(net)) jt.emplace(std::move(*compiled));
  }
  bool tree = false;
  if (jt) {
    const std::uint64_t entries = jt->entries();
    // Planning per node costs about the cube of its ancestors (the min-fill scores of dense
    // graphs): when that alone is over the tree's entries, the tree answers without planning.
    // (Above 4096 nodes the tree answers without this count, whose bit sets grow as n².)
    std::uint64_t planning = UINT64_MAX;
    if (net.size() <= 4096) {
      planning = 0;
      for (std::uint64_t a : ancestor_counts(net))
        planning = std::min<std::uint64_t>(UINT64_MAX / 2, planning) + a * a * a;
    }
    tree = planning > entries;
    if (!tree) {
      const std::uint64_t budget = saturating_multiply(entries, kTreeCostFactor);
      std::uint64_t cost = 0;
      std::size_t planned = 0;
      for (; planned < nodes.size(); ++planned) {
        auto c = engine.plan_cost(nodes[planned], evidence);
        if (!c) break;  // too large for elimination: the tree answers
        cost = std::min<std::uint64_t>(UINT64_MAX - *c, cost) + *c;
        if (cost > budget) break;
      }
      tree = planned < nodes.size();
    }
  }
  if (tree) {
    auto pe = jt->calibrate(evidence);
    if (!pe) return pe.error();
    out.method = MarginalMethod::junction_tree;
    for (NodeId n : nodes) out.posteriors.push_back(jt->posterior(n));
    return out;
  }
  out.method = MarginalMethod::elimination;
  for (NodeId n : nodes) {
    auto post = engine.posterior(n, evidence);
    if (!post) return post.error();
    out.posteriors.push_back(std::move(*post));
  }
  return out;
}

}  // namespace coplan::bn

#include "runtime/bn/marginals.hpp"

#include <algorithm>
#include <bit>
#include <optional>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/junction_tree.hpp"

namespace coplan::bn {

namespace {

// Per node, the number of variables a plan for it takes part in at least: itself, its ancestors
// and those of the evidence.
std::vector<std::uint64_t> ancestor_counts(const Network& net, const Evidence& evidence) {
  const std::size_t n = static_cast<std::size_t>(net.size());
  // Above 4096 nodes the bit sets (n² bits) are not worth it: 1 is a lower bound too.
  if (n > 4096) return std::vector<std::uint64_t>(n, 1);
  const std::size_t words = (n + 63) / 64;
  // One buffer: the counts, the evidence's ancestors, then one row of bits per node.
  std::vector<std::uint64_t> out(n + words + n * words, 0);
  std::uint64_t* given = out.data() + n;
  std::uint64_t* bits = given + words;
  for (NodeId v : net.topological_order()) {
    std::uint64_t* row = bits + static_cast<std::size_t>(v) * words;
    row[static_cast<std::size_t>(v) / 64] |= std::uint64_t{1} << (v % 64);
    for (NodeId p : net.node(v).parents) {
      const std::uint64_t* from = bits + static_cast<std::size_t>(p) * words;
      for (std::size_t w = 0; w < words; ++w) row[w] |= from[w];
    }
  }
  for (const Observation& o : evidence) {
    const std::uint64_t* from = bits + static_cast<std::size_t>(o.node) * words;
    for (std::size_t w = 0; w < words; ++w) given[w] |= from[w];
  }
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint64_t* row = bits + v * words;
    for (std::size_t w = 0; w < words; ++w)
      out[v] += static_cast<std::uint64_t>(std::popcount(row[w] | given[w]));
  }
  out.resize(n);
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
  // Made when the first plan is (a tree may answer without any).
  std::optional<Engine> engine;
  std::optional<JunctionTree> jt;
  bool tree = false;
  if (nodes.size() > 1) {
    const MarginalCosts costs;
    const auto add = &MarginalCosts::add;
    const std::uint64_t n = static_cast<std::uint64_t>(net.size());
    std::uint64_t cpt_entries = 0;
    for (NodeId v = 0; v < net.size(); ++v)
      cpt_entries += static_cast<std::uint64_t>(net.row_count(v)) *
                     static_cast<std::uint64_t>(net.cardinality(v));
    const std::uint64_t compile = costs.compile(n);
    // The least a tree can cost: its compilation and every CPT multiplied into a clique.
    const std::uint64_t floor =
        add(compile, saturating_multiply(costs.tree_cpt_entry, cpt_entries));
    // The least each node's plan can cost: planning over its ancestors and the evidence's.
    std::vector<std::uint64_t> ancestors = ancestor_counts(net, evidence);
    std::vector<std::size_t> order(nodes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    // The largest plans first, so that when the tree answers few plans were built for nothing.
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const std::uint64_t x = ancestors[static_cast<std::size_t>(nodes[a])],
                          y = ancestors[static_cast<std::size_t>(nodes[b])];
      return x != y ? x > y : a < b;
    });
    std::uint64_t unplanned = 0;
    for (NodeId v : nodes)
      unplanned = add(unplanned, costs.plan(ancestors[static_cast<std::size_t>(v)]));
    bool compiled = false, no_tree = false;
    std::uint64_t tree_cost = 0;  // calibration and posteriors, once compiled
    auto compile_tree = [&] {
      compiled = true;
      if (auto c = JunctionTree::shape(net)) {
        jt.emplace(std::move(*c));
        // Shaping is about half of compiling; the rest comes with the first calibration.
        tree_cost = add(compile / 2, costs.calibrate(jt->entries(), cpt_entries));
      } else {
        no_tree = true;  // over its budget: elimination answers
      }
    };
    // What answering by elimination still costs: running the plans built, building and running
    // the others. The tree answers as soon as that is more than the tree still costs; planning
    // already done is not counted against elimination.
    std::uint64_t runs = 0;
    for (std::size_t planned = 0;; ++planned) {
      const std::uint64_t rest = add(runs, unplanned);
      if (!compiled && rest > floor) compile_tree();
      if (!no_tree && compiled && rest > tree_cost) {
        tree = true;
        break;
      }
      if (planned == order.size()) break;
      const NodeId v = nodes[order[planned]];
      if (!engine) engine.emplace(net);
      auto work = engine->plan_work(v, evidence);
      if (!work) {
        // Too large for elimination: the tree answers if it can.
        if (!compiled) compile_tree();
        if (no_tree) return work.error();
        tree = true;
        break;
      }
      unplanned -= costs.plan(ancestors[static_cast<std::size_t>(v)]);
      runs = add(runs, costs.run(*work));
    }
  }
  out.posteriors.reserve(nodes.size());
  if (tree) {
    auto pe = jt->calibrate(evidence);
    if (!pe) return pe.error();
    out.method = MarginalMethod::junction_tree;
    for (NodeId n : nodes) out.posteriors.push_back(jt->posterior(n));
    return out;
  }
  out.method = MarginalMethod::elimination;
  if (!engine) engine.emplace(net);
  for (NodeId n : nodes) {
    auto post = engine->posterior(n, evidence);
    if (!post) return post.error();
    out.posteriors.push_back(std::move(*post));
  }
  return out;
}

}  // namespace coplan::bn

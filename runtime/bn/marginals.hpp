// Several posteriors at once, by the method that costs least for the network and the evidence:
// a junction tree calibrated once, or variable elimination per node (each plan pruned to the
// ancestors of its node and the evidence, and skipping the zeros of its tables).
#pragma once

#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

enum class MarginalMethod { elimination, junction_tree };

struct Marginals {
  MarginalMethod method = MarginalMethod::elimination;
  std::vector<std::vector<double>> posteriors;  // one per requested node, in request order
};

// P(node | evidence) for each of `nodes` (valid ids of a validated network). One node, or a
// network whose junction tree is over its budget, is answered by variable elimination. For
// several nodes the tree answers when planning them one by one would cost more than the tree
// holds (Σ over the nodes of (ancestors + 1)³ over the tree's entries), or when the per-node
// plans, built one after another, cost more than kTreeCostFactor times the tree's entries (the
// tree is filled, collected and distributed over all of them); otherwise elimination, whose
// plans skip the zeros of their tables. Errors: invalid evidence, evidence of probability zero,
// a factor or tree over its limit.
Result<Marginals> posteriors(const Network& net, const std::vector<NodeId>& nodes,
                             const Evidence& evidence);

inline constexpr std::uint64_t kTreeCostFactor = 4;

}  // namespace coplan::bn

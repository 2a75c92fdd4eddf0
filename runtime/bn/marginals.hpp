// Several posteriors at once, by the method that costs least for the network and the evidence:
// a junction tree calibrated once, or variable elimination per node (each plan pruned to the
// ancestors of its node and the evidence, and skipping the zeros of its tables).
#pragma once

#include <algorithm>
#include <vector>

#include "runtime/bn/inference.hpp"
#include "runtime/bn/network.hpp"

namespace coplan::bn {

enum class MarginalMethod { elimination, junction_tree };

struct Marginals {
  MarginalMethod method = MarginalMethod::elimination;
  std::vector<std::vector<double>> posteriors;  // one per requested node, in request order
};

// The chooser's cost model: nanoseconds of the development machine for what each method does,
// fitted to bench_bn's BM_MarginalsMethod on the bnlearn networks (see docs/bn.md, "Which
// method"). Sums saturate.
struct MarginalCosts {
  std::uint64_t plan_variable = 500;      // planning, per variable of a plan (a choice, a step)
  std::uint64_t plan_variable_pair = 11;  // and per pair of its variables (scores, scans)
  std::uint64_t run_product = 1;          // a run, per product entry × (inputs + 1)
  std::uint64_t run_step = 100;           // and per step
  std::uint64_t compile_node = 1000;      // compiling the tree, per node of the network
  std::uint64_t compile_pair = 20;        // and per node × min(nodes, 256)
  std::uint64_t tree_entry = 6;           // calibrating, per clique and separator entry
  std::uint64_t tree_cpt_entry = 11;      // and per CPT entry multiplied into a clique

  std::uint64_t plan(std::uint64_t variables) const {
    return add(saturating_multiply(plan_variable, variables),
               saturating_multiply(plan_variable_pair, saturating_multiply(variables, variables)));
  }
  std::uint64_t run(const PlanWork& work) const {
    return add(saturating_multiply(run_product, work.products),
               saturating_multiply(run_step, work.steps));
  }
  std::uint64_t compile(std::uint64_t nodes) const {
    return add(saturating_multiply(compile_node, nodes),
               saturating_multiply(
                   compile_pair, saturating_multiply(nodes, std::min<std::uint64_t>(nodes, 256))));
  }
  std::uint64_t calibrate(std::uint64_t entries, std::uint64_t cpt_entries) const {
    return add(saturating_multiply(tree_entry, entries),
               saturating_multiply(tree_cpt_entry, cpt_entries));
  }
  static std::uint64_t add(std::uint64_t a, std::uint64_t b) {
    return a > UINT64_MAX - b ? UINT64_MAX : a + b;
  }
};

// P(node | evidence) for each of `nodes` (valid ids of a validated network). One node, or a
// network whose junction tree is over its budget, is answered by variable elimination. For
// several nodes the method whose remaining cost (MarginalCosts) is less answers: the nodes are
// planned largest first (most ancestors), and the tree takes over as soon as running the plans
// built, with planning and running the others (at least their ancestors), would cost more than
// the tree still costs; the tree is compiled only once that remainder exceeds what any tree of
// the network costs (its compilation and its CPTs). Planning already done is not held against
// elimination. Errors: invalid evidence, evidence of probability zero, a factor or tree over its
// limit.
Result<Marginals> posteriors(const Network& net, const std::vector<NodeId>& nodes,
                             const Evidence& evidence);

}  // namespace coplan::bn

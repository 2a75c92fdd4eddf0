// Exact inference for every marginal at once: a junction tree compiled once per network and
// calibrated per evidence (Hugin propagation).
//
// Compilation moralises the whole network, triangulates it by greedy min-fill elimination (ties:
// smallest clique weight, then lowest node id), keeps the maximal elimination cliques and links
// each clique to the clique of its first-eliminated neighbour, which gives a tree with the
// running-intersection property (a forest when the network is disconnected). Every CPT is
// assigned to one clique that holds its family. Every table's map onto another (CPT → clique,
// clique → separator) is a few merged dimensions with strides; calibration is tight loops over
// flat arrays: fill the clique tables from the CPTs, enter the evidence, collect towards the
// roots, distribute back.
// Afterwards the table of every clique is P(clique, evidence), so each node's posterior is a sum
// over its smallest clique.
//
// Compilation refuses a tree larger than its entry budget (cliques and separators)
// with an error naming the sizes; callers then answer per query with variable elimination, which
// prunes barren nodes and can still answer networks whose whole-network tree is too large.
// Calibration reads the CPT values at call time, so a tree stays valid when tables change
// (learning), not after structural edits. Not thread-safe: one per thread.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

class JunctionTree {
 public:
  // The network must be validated and must outlive the tree. `max_entries` bounds the numbers
  // the tree holds (clique and separator tables).
  static Result<JunctionTree> compile(const Network& net,
                                      std::uint64_t max_entries = kMaxFactorEntries);
  // The graph work that sizes the tree (triangulation, cliques, entries()) and no more: the maps
  // between its tables are made by the first calibrate(). For callers that decide from entries()
  // whether to use the tree at all.
  static Result<JunctionTree> shape(const Network& net,
                                    std::uint64_t max_entries = kMaxFactorEntries);

  // Numbers a tree of `net` would hold, saturating; computed from the triangulation alone,
  // without building anything. Error when one clique alone is over
  // kMaxFactorEntries.
  static Result<std::uint64_t> estimate_entries(const Network& net);

  // Propagates the evidence; returns P(evidence). Error when the evidence is invalid or has
  // probability zero (the tree is then not calibrated).
  Result<double> calibrate(const Evidence& evidence);
  bool calibrated() const { return calibrated_; }

  // P(node | evidence) after calibrate(); `out` has cardinality(node) entries. An observed node
  // gets 1 at its value.
  void posterior(NodeId node, std::span<double> out) const;
  std::vector<double> posterior(NodeId node) const;

  std::size_t clique_count() const { return cliques_.size(); }
  // Variables of the largest clique and the sum of all clique sizes.
  std::size_t max_clique_variables() const { return max_clique_vars_; }
  std::uint64_t total_clique_entries() const { return total_clique_entries_; }
  // Numbers the tree holds once calibrated (cliques and separators); allocated by the first
  // calibrate(), so that a compiled tree that is never calibrated costs graph work only.
  std::uint64_t entries() const { return belief_entries_ + sep_entries_; }
  // The variables of clique `c` (sorted), its parent (-1 for a root).
  const std::vector<NodeId>& clique(std::size_t c) const { return cliques_[c].vars; }
  int clique_parent(std::size_t c) const { return cliques_[c].parent; }

  // How one table's entries map into another's: merged dimensions, outer to inner; the inner
  // dimension is a run of consecutive entries.
  struct Projection {
    std::vector<int> size;
    std::vector<int> stride;  // in the other table
  };
  static Projection project(const std::vector<int>& cards, const std::vector<int>& strides);

 private:
  struct Clique {
    std::vector<NodeId> vars;  // sorted; the last varies fastest in the table
    int offset = 0;            // in belief_
    int size = 1;
    int parent = -1;
    int sep_offset = 0;  // separator with the parent, in sep_ (and old_sep_)
    int sep_size = 1;
    Projection to_sep;         // this clique -> its separator
    Projection parent_to_sep;  // the parent -> this clique's separator
  };
  struct Assigned {
    NodeId node = 0;
    int clique = 0;
    Projection to_cpt;  // the clique -> the node's CPT
  };
  struct Home {
    int clique = 0;
    int stride = 1;  // of the node within its clique's table
  };

  explicit JunctionTree(const Network& net) : net_(&net) {}
  void finish();  // the rest of compile() after shape()

  const Network* net_;
  std::vector<Clique> cliques_;
  std::vector<int> collect_order_;  // children before parents
  std::vector<Assigned> assigned_;  // in clique order
  std::vector<Home> home_;          // per node
  std::vector<double> belief_, sep_, scratch_;
  std::vector<int> observed_;  // per node: observed value or -1
  // Per node, the clique nearest the root that holds it (the node is summed out above it).
  std::vector<int> top_;
  // Per clique: without evidence below, its collect message is 1 (the CPTs of its subtree are a
  // conditional distribution of the variables summed out there), so collection skips it.
  std::vector<char> unit_message_;
  std::vector<char> evidence_below_;
  std::size_t belief_entries_ = 0, sep_entries_ = 0;
  bool calibrated_ = false;
  bool finished_ = false;
  std::vector<NodeId> order_;  // until finish(): the elimination order
  std::vector<int> holder_;    // and per elimination clique, the kept clique holding it
  std::size_t max_clique_vars_ = 0;
  std::uint64_t total_clique_entries_ = 0;
};

}  // namespace coplan::bn

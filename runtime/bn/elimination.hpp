// Greedy min-fill elimination of an interaction graph, shared by variable elimination (over the
// variables of one query) and the junction tree (over the moral graph of the whole network).
//
// Ties go to the smallest clique weight (the product of the cardinalities of the variable and
// its neighbours), then to the lowest index. A variable whose clique would exceed
// kMaxFactorEntries is chosen last, so that the caller can stop with an error naming it when it
// has to be chosen. After each elimination only the scores of the eliminated variable's
// neighbours and their neighbours are recomputed; the best score is found by a scan when there
// are at most 128 variables (no allocation), else kept in an ordered set.
#pragma once

#include <cstdint>
#include <set>
#include <tuple>
#include <vector>

namespace coplan::bn {

class MinFill {
 public:
  // `adjacency[i]`: the neighbours of variable i, sorted and without repeats or i itself;
  // `cards[i]`: its cardinality; only variables with `candidate[i]` are eliminated.
  MinFill(std::vector<std::vector<int>> adjacency, std::vector<std::uint64_t> cards,
          std::vector<char> candidate);

  bool done() const { return left_ == 0; }

  struct Choice {
    int variable = -1;
    std::uint64_t weight = 0;     // entries of its clique, saturating
    std::vector<int> neighbours;  // sorted; the clique is these and the variable
  };
  // Eliminates the best candidate: its neighbours become pairwise adjacent. When the weight is
  // over kMaxFactorEntries every candidate left is over it, and the graph is left unchanged.
  Choice next();

 private:
  using Score = std::tuple<std::uint64_t, std::uint64_t, int>;  // (fill, weight, variable)
  Score score(int i) const;
  bool adjacent(int a, int b) const;

  std::vector<std::vector<int>> adj_;
  std::vector<std::uint64_t> cards_;
  std::vector<char> todo_;
  std::vector<Score> current_;
  std::set<Score> queue_;
  std::vector<int> affected_;
  std::size_t left_ = 0;
  bool scan_ = true;
};

}  // namespace coplan::bn

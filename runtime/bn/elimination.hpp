// Greedy min-fill elimination of an interaction graph, shared by variable elimination (over the
// variables of one query) and the junction tree (over the moral graph of the whole network).
//
// Ties go to the smallest clique weight (the product of the cardinalities of the variable and
// its neighbours), then to the lowest index. A variable whose clique would exceed
// kMaxFactorEntries is chosen last, so that the caller can stop with an error naming it when it
// has to be chosen. After each elimination only the scores of the eliminated variable's
// neighbours and their neighbours are recomputed.
//
// Up to kBitsetVariables variables the graph is kept as rows of bits (a fill count is a few
// popcounts per neighbour, an elimination a few word operations per neighbour); above, as
// sorted adjacency lists. The best score is found by a scan up to 128 variables, else kept in
// an ordered set. Every representation gives the same order. A MinFill can be reset and reused, so
// that planning many queries allocates nothing once its buffers have grown.
#pragma once

#include <cstdint>
#include <set>
#include <span>
#include <tuple>
#include <vector>

namespace coplan::bn {

class MinFill {
 public:
  static constexpr std::size_t kBitsetVariables = 256;

  MinFill() = default;
  // `adjacency[i]`: the neighbours of variable i, sorted and without repeats or i itself;
  // `cards[i]`: its cardinality; only variables with `candidate[i]` are eliminated.
  MinFill(std::vector<std::vector<int>> adjacency, std::vector<std::uint64_t> cards,
          std::vector<char> candidate);

  // Starts a new graph of `n` variables without edges; then set_variable() for each, connect()
  // for each clique of the graph, and start().
  void reset(std::size_t n);
  void set_variable(int i, std::uint64_t card, bool candidate);
  // Makes `members` (distinct) pairwise adjacent.
  void connect(std::span<const int> members);
  void start();

  bool done() const { return left_ == 0; }

  struct Choice {
    int variable = -1;
    std::uint64_t weight = 0;     // entries of its clique, saturating
    std::vector<int> neighbours;  // sorted; the clique is these and the variable
  };
  // Eliminates the best candidate: its neighbours become pairwise adjacent. When the weight is
  // over kMaxFactorEntries every candidate left is over it, and the graph is left unchanged.
  // The reference is valid until the next call.
  const Choice& next();

 private:
  using Score = std::tuple<std::uint64_t, std::uint64_t, int>;  // (fill, weight, variable)
  Score score(int i) const;
  bool adjacent(int a, int b) const;
  std::uint64_t* row(int i) { return bits_.data() + static_cast<std::size_t>(i) * words_; }
  const std::uint64_t* row(int i) const {
    return bits_.data() + static_cast<std::size_t>(i) * words_;
  }
  void rescore(int a);

  std::size_t n_ = 0;
  bool bitset_ = true;
  bool scan_ = true;
  std::size_t words_ = 0;
  std::vector<std::uint64_t> bits_;    // bitset mode: n rows of words_ words
  std::vector<std::uint64_t> mask_;    // scratch row
  std::vector<std::uint64_t> seen_;    // scratch row
  std::vector<std::vector<int>> adj_;  // list mode
  std::vector<std::uint64_t> cards_;
  std::vector<char> todo_;
  std::vector<Score> current_;
  std::set<Score> queue_;
  std::vector<int> affected_;
  Choice choice_;
  std::size_t left_ = 0;
};

}  // namespace coplan::bn

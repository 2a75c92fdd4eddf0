#include "runtime/bn/elimination.hpp"

#include <algorithm>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

MinFill::MinFill(std::vector<std::vector<int>> adjacency, std::vector<std::uint64_t> cards,
                 std::vector<char> candidate)
    : adj_(std::move(adjacency)), cards_(std::move(cards)), todo_(std::move(candidate)) {
  const std::size_t n = adj_.size();
  scan_ = n <= 128;
  current_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!todo_[i]) continue;
    current_[i] = score(static_cast<int>(i));
    if (!scan_) queue_.insert(current_[i]);
    ++left_;
  }
}

bool MinFill::adjacent(int a, int b) const {
  const auto& list = adj_[static_cast<std::size_t>(a)];
  return std::binary_search(list.begin(), list.end(), b);
}

MinFill::Score MinFill::score(int i) const {
  const auto& nb = adj_[static_cast<std::size_t>(i)];
  std::uint64_t weight = cards_[static_cast<std::size_t>(i)];
  for (int u : nb) weight = saturating_multiply(weight, cards_[static_cast<std::size_t>(u)]);
  if (weight > kMaxFactorEntries) return Score{UINT64_MAX, weight, i};
  std::uint64_t fill = 0;
  for (std::size_t a = 0; a < nb.size(); ++a) {
    for (std::size_t b = a + 1; b < nb.size(); ++b) fill += !adjacent(nb[a], nb[b]);
  }
  return Score{fill, weight, i};
}

MinFill::Choice MinFill::next() {
  Score best;
  if (scan_) {
    std::size_t at = todo_.size();
    for (std::size_t c = 0; c < todo_.size(); ++c) {
      if (todo_[c] && (at == todo_.size() || current_[c] < current_[at])) at = c;
    }
    best = current_[at];
  } else {
    best = *queue_.begin();
  }
  const auto [fill, weight, i] = best;
  Choice choice;
  choice.variable = i;
  choice.weight = weight;
  if (weight > kMaxFactorEntries) {
    choice.neighbours = adj_[static_cast<std::size_t>(i)];
    return choice;
  }
  if (!scan_) queue_.erase(queue_.begin());
  choice.neighbours = std::move(adj_[static_cast<std::size_t>(i)]);
  const std::vector<int>& nb = choice.neighbours;
  todo_[static_cast<std::size_t>(i)] = 0;
  --left_;
  adj_[static_cast<std::size_t>(i)].clear();
  for (int a : nb) {
    auto& list = adj_[static_cast<std::size_t>(a)];
    list.erase(std::lower_bound(list.begin(), list.end(), i));
    for (int b : nb) {
      if (a == b) continue;
      auto at = std::lower_bound(list.begin(), list.end(), b);
      if (at == list.end() || *at != b) list.insert(at, b);
    }
  }
  affected_.clear();
  for (int a : nb) {
    affected_.push_back(a);
    for (int b : adj_[static_cast<std::size_t>(a)]) affected_.push_back(b);
  }
  std::sort(affected_.begin(), affected_.end());
  affected_.erase(std::unique(affected_.begin(), affected_.end()), affected_.end());
  for (int a : affected_) {
    if (!todo_[static_cast<std::size_t>(a)]) continue;
    if (!scan_) queue_.erase(current_[static_cast<std::size_t>(a)]);
    current_[static_cast<std::size_t>(a)] = score(a);
    if (!scan_) queue_.insert(current_[static_cast<std::size_t>(a)]);
  }
  return choice;
}

}  // namespace coplan::bn

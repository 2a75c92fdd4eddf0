#include "runtime/bn/elimination.hpp"

#include <algorithm>
#include <bit>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

namespace {

// Bits set in x, inline (without a popcount instruction in the target, std::popcount is a call
// into the runtime library, which cost more than the rest of a fill count).
inline std::uint64_t bits_in(std::uint64_t x) {
  x -= (x >> 1) & 0x5555555555555555ULL;
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
  return (x * 0x0101010101010101ULL) >> 56;
}

}  // namespace

MinFill::MinFill(std::vector<std::vector<int>> adjacency, std::vector<std::uint64_t> cards,
                 std::vector<char> candidate) {
  reset(adjacency.size());
  for (std::size_t i = 0; i < n_; ++i)
    set_variable(static_cast<int>(i), cards[i], candidate[i] != 0);
  if (bitset_) {
    for (std::size_t i = 0; i < n_; ++i) {
      std::uint64_t* r = row(static_cast<int>(i));
      for (int u : adjacency[i])
        r[static_cast<std::size_t>(u) / 64] |= std::uint64_t{1} << (u % 64);
    }
  } else {
    adj_ = std::move(adjacency);
  }
  start();
}

void MinFill::reset(std::size_t n) {
  n_ = n;
  bitset_ = n <= kBitsetVariables;
  scan_ = n <= 128;
  cards_.assign(n, 1);
  todo_.assign(n, 0);
  current_.resize(n);
  queue_.clear();
  left_ = 0;
  if (bitset_) {
    words_ = (n + 63) / 64;
    bits_.assign(n * words_, 0);
    mask_.assign(words_, 0);
    seen_.assign(words_, 0);
  } else {
    words_ = 0;
    adj_.resize(n);
    for (auto& list : adj_) list.clear();
  }
}

void MinFill::set_variable(int i, std::uint64_t card, bool candidate) {
  cards_[static_cast<std::size_t>(i)] = card;
  todo_[static_cast<std::size_t>(i)] = candidate;
}

void MinFill::connect(std::span<const int> members) {
  if (bitset_) {
    std::fill(mask_.begin(), mask_.end(), 0);
    for (int u : members) mask_[static_cast<std::size_t>(u) / 64] |= std::uint64_t{1} << (u % 64);
    for (int a : members) {
      std::uint64_t* r = row(a);
      for (std::size_t w = 0; w < words_; ++w) r[w] |= mask_[w];
      r[static_cast<std::size_t>(a) / 64] &= ~(std::uint64_t{1} << (a % 64));
    }
    return;
  }
  for (int a : members) {
    auto& list = adj_[static_cast<std::size_t>(a)];
    for (int b : members) {
      if (a != b) list.push_back(b);
    }
  }
}

void MinFill::start() {
  if (!bitset_) {
    for (auto& list : adj_) {
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
    }
  }
  left_ = 0;
  for (std::size_t i = 0; i < n_; ++i) {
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
  std::uint64_t weight = cards_[static_cast<std::size_t>(i)];
  if (bitset_) {
    const std::uint64_t* r = row(i);
    for (std::size_t w = 0; w < words_; ++w) {
      for (std::uint64_t bits = r[w]; bits; bits &= bits - 1) {
        const std::size_t u = w * 64 + static_cast<std::size_t>(std::countr_zero(bits));
        weight = saturating_multiply(weight, cards_[u]);
      }
    }
    if (weight > kMaxFactorEntries) return Score{UINT64_MAX, weight, i};
    // Each missing edge {a, b} among the neighbours is counted from a and from b.
    std::uint64_t twice = 0;
    for (std::size_t w = 0; w < words_; ++w) {
      for (std::uint64_t bits = r[w]; bits; bits &= bits - 1) {
        const int a = static_cast<int>(w * 64) + std::countr_zero(bits);
        const std::uint64_t* ra = row(a);
        for (std::size_t x = 0; x < words_; ++x) twice += bits_in(r[x] & ~ra[x]);
        --twice;  // a itself is in r and not in ra
      }
    }
    return Score{twice / 2, weight, i};
  }
  const auto& nb = adj_[static_cast<std::size_t>(i)];
  for (int u : nb) weight = saturating_multiply(weight, cards_[static_cast<std::size_t>(u)]);
  if (weight > kMaxFactorEntries) return Score{UINT64_MAX, weight, i};
  std::uint64_t fill = 0;
  for (std::size_t a = 0; a < nb.size(); ++a) {
    for (std::size_t b = a + 1; b < nb.size(); ++b) fill += !adjacent(nb[a], nb[b]);
  }
  return Score{fill, weight, i};
}

void MinFill::rescore(int a) {
  if (!todo_[static_cast<std::size_t>(a)]) return;
  if (!scan_) queue_.erase(current_[static_cast<std::size_t>(a)]);
  current_[static_cast<std::size_t>(a)] = score(a);
  if (!scan_) queue_.insert(current_[static_cast<std::size_t>(a)]);
}

const MinFill::Choice& MinFill::next() {
  Score best;
  if (scan_) {
    std::size_t at = n_;
    for (std::size_t c = 0; c < n_; ++c) {
      if (todo_[c] && (at == n_ || current_[c] < current_[at])) at = c;
    }
    best = current_[at];
  } else {
    best = *queue_.begin();
  }
  const auto [fill, weight, i] = best;
  choice_.variable = i;
  choice_.weight = weight;
  choice_.neighbours.clear();
  if (bitset_) {
    std::uint64_t* r = row(i);
    for (std::size_t w = 0; w < words_; ++w) {
      for (std::uint64_t bits = r[w]; bits; bits &= bits - 1)
        choice_.neighbours.push_back(static_cast<int>(w * 64) + std::countr_zero(bits));
    }
    if (weight > kMaxFactorEntries) return choice_;
    if (!scan_) queue_.erase(queue_.begin());
    todo_[static_cast<std::size_t>(i)] = 0;
    --left_;
    // The neighbours become a clique without i; the affected variables are they and their
    // neighbours.
    std::copy(r, r + words_, mask_.begin());
    std::fill(r, r + words_, 0);
    const std::uint64_t not_i = ~(std::uint64_t{1} << (i % 64));
    for (int a : choice_.neighbours) {
      std::uint64_t* ra = row(a);
      for (std::size_t w = 0; w < words_; ++w) ra[w] |= mask_[w];
      ra[static_cast<std::size_t>(a) / 64] &= ~(std::uint64_t{1} << (a % 64));
      ra[static_cast<std::size_t>(i) / 64] &= not_i;
    }
    // The neighbours' scores change (their neighbourhoods did). Another variable's weight did
    // not, and its fill only if the new edges join two of its neighbours: it is rescored when
    // it has at least two neighbours among them.
    for (int a : choice_.neighbours) rescore(a);
    std::copy(mask_.begin(), mask_.end(), seen_.begin());
    for (int a : choice_.neighbours) {
      const std::uint64_t* ra = row(a);
      for (std::size_t w = 0; w < words_; ++w) {
        for (std::uint64_t bits = ra[w] & ~seen_[w]; bits; bits &= bits - 1) {
          const int u = static_cast<int>(w * 64) + std::countr_zero(bits);
          seen_[w] |= std::uint64_t{1} << (u % 64);
          const std::uint64_t* ru = row(u);
          std::uint64_t shared = 0;
          for (std::size_t x = 0; x < words_ && shared < 2; ++x)
            shared += bits_in(ru[x] & mask_[x]);
          if (shared >= 2) rescore(u);
        }
      }
    }
    return choice_;
  }
  if (weight > kMaxFactorEntries) {
    choice_.neighbours = adj_[static_cast<std::size_t>(i)];
    return choice_;
  }
  if (!scan_) queue_.erase(queue_.begin());
  std::swap(choice_.neighbours, adj_[static_cast<std::size_t>(i)]);
  const std::vector<int>& nb = choice_.neighbours;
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
  for (int a : affected_) rescore(a);
  return choice_;
}

}  // namespace coplan::bn

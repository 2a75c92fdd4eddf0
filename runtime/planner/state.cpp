#include "runtime/planner/state.hpp"

#include <algorithm>

namespace coplan::planner {

namespace {
constexpr std::uint64_t kDenseLimit = std::uint64_t{1} << 18;
}

void State::init(const std::vector<int>& arities, std::size_t object_count) {
  radix_ = std::max<std::uint64_t>(1, object_count);
  tables_.assign(arities.size(), Table{});
  trail_.clear();
  hash_ = 0;
  for (std::size_t p = 0; p < arities.size(); ++p) {
    Table& t = tables_[p];
    t.arity = arities[p];
    std::uint64_t size = 1;
    bool small = true;
    for (int i = 0; i < t.arity && small; ++i) {
      size *= radix_;
      small = size <= kDenseLimit;
    }
    t.dense = small;
    if (small) t.values.assign(size, kAbsent);
  }
}

std::vector<int> State::args_of(int pred, std::uint64_t key) const {
  std::vector<int> args(static_cast<std::size_t>(tables_[static_cast<std::size_t>(pred)].arity));
  for (std::size_t i = args.size(); i-- > 0;) {
    args[i] = static_cast<int>(key % radix_);
    key /= radix_;
  }
  return args;
}

namespace {

// One fact's share of the state hash (splitmix64 of the fact and its value).
std::uint64_t fact_hash(int pred, std::uint64_t key, int value) {
  std::uint64_t z = key * 0x9e3779b97f4a7c15ULL ^
                    (static_cast<std::uint64_t>(static_cast<std::uint32_t>(pred)) << 32 |
                     static_cast<std::uint32_t>(value));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

void State::put(int pred, std::uint64_t key, int value) {
  Table& t = tables_[static_cast<std::size_t>(pred)];
  const int old = get(pred, key);
  if (old != kAbsent) hash_ ^= fact_hash(pred, key, old);
  if (value != kAbsent) hash_ ^= fact_hash(pred, key, value);
  if (t.arity == 1 && (old == kAbsent) != (value == kAbsent)) {
    const int object = static_cast<int>(key);
    auto at = std::lower_bound(t.holders.begin(), t.holders.end(), object);
    if (value == kAbsent) {
      t.holders.erase(at);
    } else {
      t.holders.insert(at, object);
    }
  }
  if (t.dense) {
    t.values[key] = value;
  } else if (value == kAbsent) {
    t.map.erase(key);
  } else {
    t.map[key] = value;
  }
}

void State::set(int pred, std::uint64_t key, int value) {
  int old = get(pred, key);
  if (old == value) return;
  trail_.push_back({pred, key, old});
  put(pred, key, value);
}

void State::undo(std::size_t mark) {
  while (trail_.size() > mark) {
    const Change& c = trail_.back();
    put(c.pred, c.key, c.old);
    trail_.pop_back();
  }
}

}  // namespace coplan::planner

// The planning state: ground facts of predicates and values of state variables, indexed per
// predicate (a dense array when the ground space is small, a hash table otherwise), with an undo
// trail so that backtracking restores earlier states without copying.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace coplan::planner {

inline constexpr int kAbsent = -1;  // fact false, or state variable without a value

class State {
 public:
  // `arities` per predicate; objects are numbered 0..object_count-1.
  void init(const std::vector<int>& arities, std::size_t object_count);

  std::uint64_t key(std::span<const int> args) const {
    std::uint64_t k = 0;
    for (int a : args) k = k * radix_ + static_cast<std::uint64_t>(a);
    return k;
  }
  // Arguments of a key, for printing.
  std::vector<int> args_of(int pred, std::uint64_t key) const;

  int get(int pred, std::uint64_t key) const {
    const Table& t = tables_[static_cast<std::size_t>(pred)];
    if (t.dense) return t.values[key];
    auto it = t.map.find(key);
    return it == t.map.end() ? kAbsent : it->second;
  }
  void set(int pred, std::uint64_t key, int value);

  // For one-argument predicates and state variables: the objects for which it holds (has a
  // value), in ascending order; nullptr for other arities. Lets a method variable be bound from
  // the facts instead of from every object of its type.
  const std::vector<int>* holders(int pred) const {
    const Table& t = tables_[static_cast<std::size_t>(pred)];
    return t.arity == 1 ? &t.holders : nullptr;
  }

  // A hash of the whole state (facts and values), kept up to date by every change: equal states
  // have equal hashes whatever the order of the changes that led to them.
  std::uint64_t hash() const { return hash_; }

  std::size_t mark() const { return trail_.size(); }
  void undo(std::size_t mark);

 private:
  struct Table {
    bool dense = false;
    int arity = 0;
    std::vector<int> values;
    std::unordered_map<std::uint64_t, int> map;
    std::vector<int> holders;  // arity 1: sorted objects with a value
  };
  struct Change {
    int pred;
    std::uint64_t key;
    int old;
  };
  void put(int pred, std::uint64_t key, int value);

  std::vector<Table> tables_;
  std::vector<Change> trail_;
  std::uint64_t radix_ = 1;
  std::uint64_t hash_ = 0;
};

}  // namespace coplan::planner

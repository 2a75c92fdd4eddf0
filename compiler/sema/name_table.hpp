// A table from names to values for the model's symbol tables: entries in insertion order in one
// array, found through an open-addressing index of (hash, entry) slots. Each lookup touches one
// slot and one entry, where a node-based hash map chases two or three pointers through memory;
// with a hundred thousand declarations that is most of the time of name resolution.
//
// It reads like the part of std::unordered_map that sema uses: find() gives end() when a name is
// absent, entries are pairs (name, value), and iteration is in insertion order. Pointers to
// entries stay valid until the next insertion.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace coplan::sema {

// The hash of a name. Names are short: eight bytes at a time, mixed with multiplications, inline
// (std::hash of a string_view is an out-of-line call that was a tenth of name resolution).
inline std::uint64_t name_hash(std::string_view name) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull ^ name.size();
  const char* p = name.data();
  std::size_t n = name.size();
  auto mix = [&h](std::uint64_t w) {
    h = (h ^ w) * 0xbf58476d1ce4e5b9ull;
    h ^= h >> 31;
  };
  for (; n >= 8; p += 8, n -= 8) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    mix(w);
  }
  if (n > 0) {
    std::uint64_t w = 0;
    for (std::size_t i = 0; i < n; ++i)
      w |= std::uint64_t{static_cast<unsigned char>(p[i])} << (8 * i);
    mix(w);
  }
  h *= 0x94d049bb133111ebull;
  return h ^ (h >> 29);
}

// Keys are copied as std::string; with Key = std::string_view the table keeps views, for names
// that live as long as it (the program's source texts, as problem-local objects' names do).
template <typename V, typename Key = std::string>
class NameTable {
 public:
  using Entry = std::pair<Key, V>;
  using iterator = Entry*;
  using const_iterator = const Entry*;

  void reserve(std::size_t n) {
    entries_.reserve(n);
    if (n * 2 > slots_.size()) rehash(n * 2);
  }
  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }

  iterator begin() { return entries_.data(); }
  iterator end() { return entries_.data() + entries_.size(); }
  const_iterator begin() const { return entries_.data(); }
  const_iterator end() const { return entries_.data() + entries_.size(); }

  const_iterator find(std::string_view name) const {
    int e = locate(name, hash(name));
    return e < 0 ? end() : entries_.data() + e;
  }
  iterator find(std::string_view name) {
    int e = locate(name, hash(name));
    return e < 0 ? end() : entries_.data() + e;
  }
  std::size_t count(std::string_view name) const { return find(name) == end() ? 0 : 1; }

  // Adds (name, value) unless the name is present; the entry and whether it was added.
  std::pair<iterator, bool> try_emplace(std::string_view name, V value) {
    const std::uint64_t h = hash(name);
    if (int e = locate(name, h); e >= 0) return {entries_.data() + e, false};
    if ((entries_.size() + 1) * 2 > slots_.size())
      rehash(std::max<std::size_t>(16, slots_.size() * 2));
    entries_.emplace_back(Key(name), std::move(value));
    place(h, static_cast<std::uint32_t>(entries_.size() - 1));
    return {&entries_.back(), true};
  }

 private:
  struct Slot {
    std::uint32_t tag = 0;    // upper hash bits, to skip most entries without comparing names
    std::uint32_t entry = 0;  // entry index + 1; 0 marks an empty slot
  };

  static std::uint64_t hash(std::string_view name) { return name_hash(name); }
  static std::uint32_t tag_of(std::uint64_t h) { return static_cast<std::uint32_t>(h >> 32); }

  int locate(std::string_view name, std::uint64_t h) const {
    if (slots_.empty()) return -1;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = h & mask;; i = (i + 1) & mask) {
      const Slot& s = slots_[i];
      if (s.entry == 0) return -1;
      if (s.tag == tag_of(h) && entries_[s.entry - 1].first == name) {
        return static_cast<int>(s.entry - 1);
      }
    }
  }

  void place(std::uint64_t h, std::uint32_t entry) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = h & mask;
    while (slots_[i].entry != 0) i = (i + 1) & mask;
    slots_[i] = {tag_of(h), entry + 1};
  }

  // A power of two at least `wanted`, with every entry placed again.
  void rehash(std::size_t wanted) {
    std::size_t n = 16;
    while (n < wanted) n *= 2;
    slots_.assign(n, Slot{});
    for (std::size_t e = 0; e < entries_.size(); ++e) {
      place(hash(entries_[e].first), static_cast<std::uint32_t>(e));
    }
  }

  std::vector<Entry> entries_;
  std::vector<Slot> slots_;  // size a power of two, at most half full
};

}  // namespace coplan::sema

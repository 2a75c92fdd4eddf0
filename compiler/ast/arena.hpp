// Memory for the nodes of one module's AST. A parsed module makes hundreds of thousands of small
// lists and boxes that all live exactly as long as the module: they are carved from large blocks
// and released together, instead of one heap allocation and one free each.
//
// While a module is parsed, an ArenaScope makes its arena the current one on that thread; AST
// lists and boxes created then take their memory from it. Created at any other time (in tests,
// by the formatter, as copies) they use the ordinary heap. Every allocation records which of the
// two it came from, so lists of both kinds mix freely; the module keeps its arena alive.
#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <vector>

namespace coplan::ast {

class Arena {
 public:
  Arena() = default;
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;
  ~Arena();

  // `bytes` bytes aligned to 8.
  void* allocate(std::size_t bytes);
  std::size_t bytes_reserved() const { return reserved_; }
  // Takes over `other`'s memory, which then lives as long as this arena: for a module whose
  // parts were parsed in arenas of their own. `other` is left empty.
  void absorb(Arena& other);
  // Bytes of large blocks released arenas keep for reuse in this process.
  static std::size_t bytes_pooled();
  // Unmaps the kept blocks: the next parse pays for fresh memory, as a new process does.
  static void release_pooled();

 private:
  struct Block {
    void* start;
    std::size_t size;
    static void* take(std::size_t& size);  // may give a larger block: `size` is updated
    static void give_back(void* p, std::size_t size);
  };
  void* next_block(std::size_t bytes);

  std::vector<Block> blocks_;
  char* at_ = nullptr;
  char* end_ = nullptr;
  std::size_t reserved_ = 0;
};

// The arena AST nodes are allocated from on this thread, or null for the heap.
Arena* current_arena();

// Makes `arena` the current one until the scope ends (scopes nest).
class ArenaScope {
 public:
  explicit ArenaScope(Arena* arena);
  ArenaScope(const ArenaScope&) = delete;
  ArenaScope& operator=(const ArenaScope&) = delete;
  ~ArenaScope();

 private:
  Arena* previous_;
};

namespace detail {
// Raw memory for AST nodes: from the current arena or the heap, with an 8-byte header that says
// which, so that release() frees heap memory and leaves arena memory to its arena.
void* acquire(std::size_t bytes);
void release(void* p) noexcept;
}  // namespace detail

// A stateless allocator over detail::acquire/release, for the AST's containers.
template <typename T>
struct Alloc {
  using value_type = T;
  using is_always_equal = std::true_type;

  Alloc() = default;
  template <typename U>
  Alloc(const Alloc<U>&) noexcept {}

  T* allocate(std::size_t n) {
    static_assert(alignof(T) <= 8, "AST nodes are allocated with 8-byte alignment");
    if (n > static_cast<std::size_t>(-1) / 2 / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(detail::acquire(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t) noexcept { detail::release(p); }

  template <typename U>
  bool operator==(const Alloc<U>&) const noexcept {
    return true;
  }
};

// The list type of every AST node's children.
template <typename T>
using List = std::vector<T, Alloc<T>>;

// One AST node allocated as the lists are; null when empty.
template <typename T>
class Owned {
 public:
  Owned() = default;
  template <typename... Args>
  static Owned make(Args&&... args) {
    static_assert(alignof(T) <= 8, "AST nodes are allocated with 8-byte alignment");
    Owned o;
    void* p = detail::acquire(sizeof(T));
    try {
      o.p_ = new (p) T(std::forward<Args>(args)...);
    } catch (...) {
      detail::release(p);
      throw;
    }
    return o;
  }
  Owned(const Owned& o) : Owned(o.p_ ? make(*o.p_) : Owned()) {}
  Owned(Owned&& o) noexcept : p_(o.p_) { o.p_ = nullptr; }
  Owned& operator=(Owned o) noexcept {
    std::swap(p_, o.p_);
    return *this;
  }
  ~Owned() { reset(); }

  void reset() noexcept {
    if (!p_) return;
    p_->~T();
    detail::release(p_);
    p_ = nullptr;
  }
  T* get() const { return p_; }

 private:
  T* p_ = nullptr;
};

}  // namespace coplan::ast

#include "compiler/ast/arena.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace coplan::ast {

namespace {

constexpr std::size_t kHeader = 8;  // keeps the 8-byte alignment of what follows it
constexpr std::size_t kFirstBlock = 64 * 1024;
constexpr std::size_t kLargestBlock = 4 * 1024 * 1024;
// Blocks this large are mapped with their pages made present at once: one system call instead of
// a page fault per 4 KB page, which costs about half as much when a large file is parsed.
constexpr std::size_t kMappedBlock = 1024 * 1024;
constexpr std::uint64_t kFromHeap = 0x68656170;   // "heap"
constexpr std::uint64_t kFromArena = 0x6172656e;  // "aren"

// Mapped blocks that arenas gave back, kept for the next module parsed in this process (a
// language server parses the same large files again and again) up to a limit: their pages are
// already present, so reusing them costs nothing.
constexpr std::size_t kPoolLimit = 256 * 1024 * 1024;

class BlockPool {
 public:
  // A kept block of at least `size` bytes and at most twice that; its size in `size`.
  void* take(std::size_t& size) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto best = free_.end();
    for (auto it = free_.begin(); it != free_.end(); ++it) {
      if (it->second >= size && it->second <= 2 * size &&
          (best == free_.end() || it->second < best->second))
        best = it;
    }
    if (best == free_.end()) return nullptr;
    void* p = best->first;
    size = best->second;
    kept_ -= size;
    free_.erase(best);
    return p;
  }
  std::size_t kept() {
    std::lock_guard<std::mutex> lock(mutex_);
    return kept_;
  }
  // Every kept block, handed over for unmapping.
  std::vector<std::pair<void*, std::size_t>> take_all() {
    std::lock_guard<std::mutex> lock(mutex_);
    kept_ = 0;
    return std::exchange(free_, {});
  }
  bool keep(void* p, std::size_t size) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (kept_ + size > kPoolLimit) return false;
    free_.emplace_back(p, size);
    kept_ += size;
    return true;
  }

 private:
  std::mutex mutex_;
  std::vector<std::pair<void*, std::size_t>> free_;
  std::size_t kept_ = 0;
};

BlockPool& pool() {
  static BlockPool* p = new BlockPool;  // never destroyed: modules may be released at exit
  return *p;
}

thread_local Arena* tls_arena = nullptr;

std::size_t round_up(std::size_t bytes) {
  return (bytes + 7) & ~std::size_t{7};
}

}  // namespace

void* Arena::Block::take(std::size_t& size) {
#if defined(__linux__) && defined(MAP_POPULATE)
  if (size >= kMappedBlock) {
    if (void* p = pool().take(size)) return p;
    void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    return p;
  }
#endif
  void* p = std::malloc(size);
  if (!p) throw std::bad_alloc();
  return p;
}

void Arena::Block::give_back(void* p, std::size_t size) {
#if defined(__linux__) && defined(MAP_POPULATE)
  if (size >= kMappedBlock) {
    if (pool().keep(p, size)) return;
    munmap(p, size);
    return;
  }
#endif
  std::free(p);
}

std::size_t Arena::bytes_pooled() {
  return pool().kept();
}

void Arena::release_pooled() {
#if defined(__linux__) && defined(MAP_POPULATE)
  for (auto [p, size] : pool().take_all()) munmap(p, size);
#endif
}

Arena::~Arena() {
  for (const Block& b : blocks_) Block::give_back(b.start, b.size);
}

void Arena::absorb(Arena& other) {
  blocks_.insert(blocks_.end(), other.blocks_.begin(), other.blocks_.end());
  reserved_ += other.reserved_;
  other.blocks_.clear();
  other.at_ = other.end_ = nullptr;
  other.reserved_ = 0;
}

void* Arena::allocate(std::size_t bytes) {
  bytes = round_up(bytes);
  if (static_cast<std::size_t>(end_ - at_) < bytes) return next_block(bytes);
  void* p = at_;
  at_ += bytes;
  return p;
}

void* Arena::next_block(std::size_t bytes) {
  // Blocks double up to a limit; a request larger than a quarter of a block gets its own, so
  // that the rest of the current block is not wasted.
  std::size_t size = blocks_.empty() ? kFirstBlock : std::min(reserved_, kLargestBlock);
  const bool own = bytes > size / 4;
  if (own) size = bytes;
  void* block = Block::take(size);
  blocks_.push_back({block, size});
  reserved_ += size;
  if (!own) {
    at_ = static_cast<char*>(block) + bytes;
    end_ = static_cast<char*>(block) + size;
  }
  return block;
}

Arena* current_arena() {
  return tls_arena;
}

ArenaScope::ArenaScope(Arena* arena) : previous_(tls_arena) {
  tls_arena = arena;
}

ArenaScope::~ArenaScope() {
  tls_arena = previous_;
}

namespace detail {

void* acquire(std::size_t bytes) {
  char* p;
  std::uint64_t from;
  if (Arena* a = tls_arena) {
    p = static_cast<char*>(a->allocate(bytes + kHeader));
    from = kFromArena;
  } else {
    p = static_cast<char*>(::operator new(bytes + kHeader));
    from = kFromHeap;
  }
  *reinterpret_cast<std::uint64_t*>(p) = from;
  return p + kHeader;
}

void release(void* p) noexcept {
  if (!p) return;
  char* start = static_cast<char*>(p) - kHeader;
  if (*reinterpret_cast<std::uint64_t*>(start) == kFromHeap) ::operator delete(start);
}

}  // namespace detail

}  // namespace coplan::ast

#include "compiler/ast/arena.hpp"

#include <cstdint>
#include <cstdlib>

namespace coplan::ast {

namespace {

constexpr std::size_t kHeader = 8;  // keeps the 8-byte alignment of what follows it
constexpr std::size_t kFirstBlock = 64 * 1024;
constexpr std::size_t kLargestBlock = 1024 * 1024;
constexpr std::uint64_t kFromHeap = 0x68656170;   // "heap"
constexpr std::uint64_t kFromArena = 0x6172656e;  // "aren"

thread_local Arena* tls_arena = nullptr;

std::size_t round_up(std::size_t bytes) {
  return (bytes + 7) & ~std::size_t{7};
}

}  // namespace

Arena::~Arena() {
  for (void* b : blocks_) std::free(b);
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
  if (bytes > size / 4) {
    void* own = std::malloc(bytes);
    if (!own) throw std::bad_alloc();
    blocks_.push_back(own);
    reserved_ += bytes;
    return own;
  }
  void* block = std::malloc(size);
  if (!block) throw std::bad_alloc();
  blocks_.push_back(block);
  reserved_ += size;
  at_ = static_cast<char*>(block) + bytes;
  end_ = static_cast<char*>(block) + size;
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

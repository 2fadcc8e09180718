// Counting replacements of the global allocation functions, linked into the test executables
// that prove the per-tick path allocates nothing.
#include "counting_allocator.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// Counting replacements of the global allocation functions; the tests read the counter around
// the code under test.
namespace {
std::atomic<long> allocation_counter{0};
}  // namespace

long steadyfeed::test::allocation_count() noexcept {
  return allocation_counter.load();
}

// Out of line so that optimised builds do not inline free() next to operator new, which GCC's
// -Wmismatched-new-delete would flag although the pair matches.
[[gnu::noinline]] void* operator new(std::size_t size) {
  ++allocation_counter;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t size) {
  ++allocation_counter;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++allocation_counter;
  return std::malloc(size == 0 ? 1 : size);
}
[[gnu::noinline]] void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  ++allocation_counter;
  return std::malloc(size == 0 ? 1 : size);
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

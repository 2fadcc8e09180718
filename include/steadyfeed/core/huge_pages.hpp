#pragma once
// Large planning-time arrays on 2 MiB pages. A path of 100 000 vertices writes about 67 MB of
// fresh memory, and with 4 KiB pages a third of its building time went to page faults (16 000
// per build); on whole huge pages, aligned so that no array starts or ends on small ones, a few
// hundred. A hint to Linux: where transparent huge pages are disabled, or off Linux, the memory
// is ordinary.

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace steadyfeed::detail {

// Smallest array put on huge pages [bytes]; smaller ones take a few hundred faults at most.
inline constexpr std::size_t huge_page_threshold = std::size_t{4} << 20;
// The huge page size, and the alignment of those arrays [bytes] (x86-64, arm64 with 4 KiB pages).
inline constexpr std::size_t huge_page_size = std::size_t{2} << 20;

}  // namespace steadyfeed::detail

namespace steadyfeed {

// A std::allocator that, on Linux, puts arrays of huge_page_threshold bytes or more on whole,
// advised 2 MiB pages (at most one partly used page more per array) and smaller ones where
// std::allocator does; elsewhere it is std::allocator. Stateless; planning time only.
template <typename T>
struct HugePageAllocator {
  using value_type = T;

  HugePageAllocator() noexcept = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: rebinding converts

  // Room for n objects; throws std::bad_alloc when there is none (see out_of_memory()).
  T* allocate(std::size_t n) {
#if defined(__linux__)
    if (!large(n)) return std::allocator<T>().allocate(n);
    static_assert(alignof(T) <= detail::huge_page_size, "huge pages align any object");
    const std::size_t bytes =
        (n * sizeof(T) + detail::huge_page_size - 1) & ~(detail::huge_page_size - 1);
    void* p = bytes <= static_cast<std::size_t>(std::numeric_limits<std::ptrdiff_t>::max())
                  ? std::aligned_alloc(detail::huge_page_size, bytes)
                  : nullptr;
    if (p == nullptr) out_of_memory();
#if defined(MADV_HUGEPAGE)
    // Before the array is written, so that its faults take whole 2 MiB pages. A hint: a refusal
    // changes nothing.
    (void)::madvise(p, bytes, MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
#else
    return std::allocator<T>().allocate(n);  // no aligned_alloc on every system, no advice
#endif
  }
  // Returns what allocate(n) gave.
  void deallocate(T* p, std::size_t n) noexcept {
    if (large(n))
      std::free(p);
    else
      std::allocator<T>().deallocate(p, n);
  }

 private:
  // What std::allocator does: throws std::bad_alloc, or aborts where exceptions are disabled
  // (a firmware build that includes the tick path's headers).
  [[noreturn]] static void out_of_memory() {
#if defined(__cpp_exceptions)
    throw std::bad_alloc();
#else
    std::abort();
#endif
  }
  static bool large(std::size_t n) noexcept {
#if defined(__linux__)
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T) / 2) return false;  // bad_alloc
    return n * sizeof(T) >= detail::huge_page_threshold;
#else
    (void)n;
    return false;  // every array is ordinary off Linux
#endif
  }
};

template <typename T, typename U>
bool operator==(const HugePageAllocator<T>&, const HugePageAllocator<U>&) noexcept {
  return true;
}
template <typename T, typename U>
bool operator!=(const HugePageAllocator<T>&, const HugePageAllocator<U>&) noexcept {
  return false;
}

// The arrays a path keeps its segments and their data in.
template <typename T>
using PathArray = std::vector<T, HugePageAllocator<T>>;

}  // namespace steadyfeed

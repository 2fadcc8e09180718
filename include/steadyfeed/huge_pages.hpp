#pragma once
// Large planning-time arrays on 2 MiB pages. A path of 100 000 vertices writes about 67 MB of
// fresh memory, and with 4 KiB pages a third of its building time went to page faults (16 000
// per build); on whole huge pages, aligned so that no array starts or ends on small ones, a few
// hundred. A hint to Linux: where transparent huge pages are disabled, or off Linux, the memory
// is ordinary.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace steadyfeed::detail {

// Smallest array that gets the advice [bytes]; smaller ones take a few hundred faults at most.
inline constexpr std::size_t huge_page_threshold = std::size_t{4} << 20;
// The page size the advice asks for [bytes] (x86-64 and arm64 with 4 KiB base pages).
inline constexpr std::size_t huge_page_size = std::size_t{2} << 20;

// Advises huge pages for the whole 2 MiB pages inside [data, data + bytes), to be called before
// the array is written. Planning time; a failed madvise changes nothing and is ignored.
inline void advise_huge_pages(const void* data, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes < huge_page_threshold) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + huge_page_size - 1) & ~(huge_page_size - 1);
  const std::uintptr_t last = (begin + bytes) & ~(huge_page_size - 1);
  if (last > first) (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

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
    detail::advise_huge_pages(p, bytes);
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

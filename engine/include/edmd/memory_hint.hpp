#pragma once
// Ask the kernel for transparent huge pages on a large array (Linux, THP in "madvise" mode).
// A collision touches a few dozen cache lines at a random place of arrays of hundreds of MB for
// N ~ 1e6; with 4 kB pages nearly every one of them is also a TLB miss. A hint only: results
// do not depend on it, and it is a no-op elsewhere or for small arrays.
#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace edmd {

inline void advise_huge_pages(const void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  if (bytes < 2 * kHuge) return;
  // Rounding an address to page boundaries needs it as an integer and back (the casts are the point).
  const auto a = reinterpret_cast<std::uintptr_t>(p);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
  const std::uintptr_t lo = (a + kHuge - 1) & ~(kHuge - 1), hi = (a + bytes) & ~(kHuge - 1);
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast,performance-no-int-to-ptr)
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

template <class V>
void advise_huge_pages(const V& v) noexcept {
  advise_huge_pages(v.data(), v.capacity() * sizeof(*v.data()));
}

// v.assign(n, value) into fresh storage advised before its first touch (huge pages are given at
// page-fault time; advising memory already touched has no prompt effect).
template <class V, class T>
void assign_huge(V& v, std::size_t n, const T& value) {
  V w;
  w.reserve(n);
  advise_huge_pages(w);
  w.assign(n, value);
  v.swap(w);
}

}  // namespace edmd

#pragma once
// Counting allocator for the "allocates nothing" tests (GUIDE sections 3 and 7). A test program that links
// manip_counting_allocator (counting_allocator.cpp) has the global operator new/delete and, because Eigen
// allocates with malloc, malloc, calloc, realloc and free replaced (forwarding to glibc's __libc_*
// functions) for the whole program. Sanitizer builds intercept malloc themselves; there nothing is
// replaced and kCountsAllocations is false (tests skip).

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MANIP_TESTING_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define MANIP_TESTING_COUNT_ALLOCATIONS 0
#endif
#endif
#if !defined(MANIP_TESTING_COUNT_ALLOCATIONS) && defined(__GLIBC__)
#define MANIP_TESTING_COUNT_ALLOCATIONS 1
#endif
#ifndef MANIP_TESTING_COUNT_ALLOCATIONS
#define MANIP_TESTING_COUNT_ALLOCATIONS 0
#endif

namespace manip::testing {

inline constexpr bool kCountsAllocations = MANIP_TESTING_COUNT_ALLOCATIONS;

namespace detail {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
inline void note_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace detail

/// Number of heap allocations (operator new and malloc family) made while f runs.
template <class F>
long count_allocations(F&& f) {
  detail::allocations = 0;
  detail::counting = true;
  f();
  detail::counting = false;
  return detail::allocations.load();
}

}  // namespace manip::testing

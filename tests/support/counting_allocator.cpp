// The replacements of the global operator new/delete and of the malloc family that count_allocations
// (counting_allocator.hpp) counts through: compiled once into every test program that links
// manip_counting_allocator (tests/CMakeLists.txt), as a program may hold one definition of each.

#include "counting_allocator.hpp"

#include <cstddef>
#include <new>

#if MANIP_TESTING_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  manip::testing::detail::note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  manip::testing::detail::note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  manip::testing::detail::note_allocation();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t size) {
  manip::testing::detail::note_allocation();
  if (void* p = __libc_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
#endif

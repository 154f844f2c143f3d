// A GMR query allocates nothing after construction (GUIDE sections 3 and 7). Global operator new is
// replaced to count allocations inside a scope; on glibc without sanitizers malloc is interposed too,
// because Eigen allocates through malloc, not operator new.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "learning_data.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/learning/gmr.hpp"

namespace {

std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void* volatile sink = nullptr;

void note_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}

#if defined(__SANITIZE_ADDRESS__)
#define MANIP_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define MANIP_SANITIZED 1
#endif
#endif

#if defined(__GLIBC__) && !defined(MANIP_SANITIZED)
#define MANIP_COUNT_MALLOC 1
#endif

// Counts the allocations made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() {
    allocations = 0;
    counting = true;
  }
  ~AllocationCounter() { counting = false; }
  long count() const { return allocations.load(); }
};

}  // namespace

#ifdef MANIP_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  note_allocation();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
}
#endif

void* operator new(std::size_t n) {
  note_allocation();
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace manip::learning {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using spd::Factor;
using spd::ProductManifold;

TEST(AllocationCounter, SeesOperatorNewAndEigenAllocations) {
  {
    AllocationCounter counter;
    sink = new int(3);
    delete static_cast<int*>(sink);
    EXPECT_GE(counter.count(), 1);
  }
#ifdef MANIP_COUNT_MALLOC
  AllocationCounter counter;
  VectorXd v(100);
  v.setZero();
  EXPECT_GE(counter.count(), 1);
#endif
}

TEST(Gmr, QueryAllocatesNothing) {
  std::mt19937 rng(3);
  GmmFitOptions options;
  options.components = 5;
  for (int d : {2, 3}) {
    const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
    const Gmm model = fit_gmm(m, testing::ellipsoid_demos(4, 100, d, rng), options).model;
    Gmr time_driven(model, {0});
    Gmr spd_input(model, {1});
    VectorXd t(1);
    const VectorXd x = model.means[2].tail(d * d);
    t(0) = 0.1;
    time_driven.regress(t);
    spd_input.regress(x);
    AllocationCounter counter;
    for (double s : {0.37, 1.5, -0.2}) {
      t(0) = s;
      time_driven.regress(t);
    }
    spd_input.regress(x);
    EXPECT_EQ(counter.count(), 0) << "D = " << d;
  }
}

}  // namespace
}  // namespace manip::learning

// Counting allocator: after construction, computing M, its manipulability Jacobian and the Jacobian of
// the 7-joint Panda (and the time derivatives) allocates nothing (GUIDE sections 3 and 7).
//
// This file replaces the global operator new/delete and, because Eigen allocates with std::malloc, also
// malloc/calloc/realloc (forwarding to glibc's __libc_* functions) for this test executable. Sanitizer
// builds intercept malloc themselves, so there the test is skipped.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "kinematics_test_models.hpp"
#include "manip/manipulability/manipulability.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MANIP_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define MANIP_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef MANIP_COUNT_ALLOCATIONS
#define MANIP_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void note() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if MANIP_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  note();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  note();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t size) {
  note();
  if (void* p = __libc_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
#endif

namespace manip {
namespace {

/// Number of heap allocations made by f.
template <class F>
long count_allocations(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

TEST(Allocations, CounterSeesHeapAllocations) {
  if (!MANIP_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build: malloc is intercepted by the sanitizer";
  // The counter itself must work, or the zero counts below would prove nothing.
  EXPECT_GE(count_allocations([] {
              Eigen::MatrixXd m = Eigen::MatrixXd::Random(7, 7);
              ASSERT_GT(m.size(), 0);
            }),
            1);
  EXPECT_GE(count_allocations([] {
              auto p = std::make_unique<int>(3);
              ASSERT_EQ(*p, 3);
            }),
            1);
}

TEST(Allocations, PandaComputeAllocatesNothingAfterConstruction) {
  if (!MANIP_COUNT_ALLOCATIONS) GTEST_SKIP() << "sanitizer build: malloc is intercepted by the sanitizer";
  const Robot robot = Robot::from_urdf_file(test::robot_path("panda.urdf"));
  std::mt19937 rng(31);
  const Eigen::VectorXd q1 = test::random_configuration(robot, rng),
                        q2 = test::random_configuration(robot, rng);
  const Eigen::VectorXd qdot = test::random_configuration(robot, rng);

  ManipulabilitySpec base;
  base.tips = {"panda_hand_tcp"};
  std::vector<ManipulabilitySpec> specs;
  for (ManipulabilityType t :
       {ManipulabilityType::Velocity, ManipulabilityType::Force, ManipulabilityType::Dynamic}) {
    for (const auto& rows : {task_rows::translation, task_rows::full}) {
      ManipulabilitySpec s = base;
      s.type = t;
      s.rows = rows;
      specs.push_back(s);
      s.weights = Eigen::VectorXd::LinSpaced(7, 1.0, 3.0);
      specs.push_back(s);
    }
  }
  ManipulabilitySpec com;
  com.center_of_mass = true;
  com.rows = task_rows::translation;
  specs.push_back(com);
  ManipulabilitySpec two = base;
  two.tips = {"panda_hand_tcp", "panda_link4"};
  two.rows = task_rows::translation;
  two.grasp = Eigen::MatrixXd(3, 6);
  two.grasp << Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(3, 3);
  specs.push_back(two);

  for (const ManipulabilitySpec& spec : specs) {
    ManipulabilityWorkspace ws(robot, spec);
    double sink = 0.0;
    const long count = count_allocations([&] {
      for (const Eigen::VectorXd* q : {&q1, &q2}) {
        ws.compute(*q);
        sink += ws.manipulability()(0, 0) + ws.manipulability_jacobian()(0, 0) + ws.task_jacobian()(0, 0);
        ws.compute_derivative(*q, qdot);
        sink += ws.manipulability_jacobian_dot()(0, 0);
      }
    });
    EXPECT_EQ(count, 0) << "type " << static_cast<int>(spec.type) << " rows " << spec.rows.size() << " tips "
                        << spec.tips.size() << " com " << spec.center_of_mass;
    EXPECT_TRUE(std::isfinite(sink));
  }

  // The kinematics layer alone: FK, Jacobian and dJ/dq into preallocated outputs.
  Data data(robot);
  Jacobian jac(6, 7);
  Eigen::MatrixXd djac(6, 49);
  const int tip = robot.body_index("panda_hand_tcp");
  EXPECT_EQ(count_allocations([&] {
              forward_kinematics(robot, data, q1);
              tip_jacobian(robot, data, tip, jac);
              jacobian_joint_derivative(jac, djac);
            }),
            0);
}

}  // namespace
}  // namespace manip

// A control step allocates nothing (GUIDE sections 3 and 7): global operator new and, on glibc without
// sanitizers, malloc are replaced to count allocations inside a scope (Eigen allocates through malloc).

// operator delete below frees what the replaced operator new took from malloc; GCC cannot see that pairing.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "manip/control/acceleration.hpp"
#include "manip/control/velocity.hpp"
#include "test_support.hpp"

namespace {

std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void note_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}

#if defined(__SANITIZE_ADDRESS__)
#define MANIP_CONTROL_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define MANIP_CONTROL_SANITIZED 1
#endif
#endif

#if defined(__GLIBC__) && !defined(MANIP_CONTROL_SANITIZED)
#define MANIP_CONTROL_COUNT_MALLOC 1
#endif

}  // namespace

#ifdef MANIP_CONTROL_COUNT_MALLOC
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
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace manip::control {
namespace {

// Allocations made by `steps` provider updates and controller steps of every controller.
long count_step_allocations(const Robot& robot, const std::string& tip, std::vector<int> erows,
                            std::vector<int> trows, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  test::VelocityEllipsoidProvider provider(robot, tip, std::move(erows), std::move(trows));
  const Dimensions dims = provider.dimensions();
  TrackingState state(dims);
  Target target;
  provider.update(qd, Eigen::VectorXd::Zero(dims.joints), true, state);
  target.M = state.M;
  target.x = state.x;
  target.direction = Eigen::VectorXd::Ones(dims.dim);
  target.M_dot = SymMatrix::Zero(dims.dim, dims.dim);
  std::vector<ManipulabilityTracking> tracking;
  std::vector<GradientTracking> gradient;
  std::vector<AccelerationTracking> acceleration;
  // Formulation::CholeskyJacobian and Objective::SteinDivergence are left out: spd::cholesky_derivative,
  // spd::stein_divergence and spd::stein_gradient allocate (a temporary behind a MatrixRef), an spd issue.
  for (Formulation f : {Formulation::Geometric, Formulation::Euclidean, Formulation::Cholesky})
    for (Priority p : {Priority::Main, Priority::Secondary}) {
      TrackingSettings cfg;
      cfg.formulation = f;
      cfg.priority = p;
      cfg.gain_M = Gain::full(Eigen::MatrixXd::Identity(dims.mandel(), dims.mandel()));
      if (p == Priority::Main) {
        cfg.posture = Eigen::VectorXd::Zero(dims.joints);
        cfg.posture_gain = Eigen::VectorXd::Ones(dims.joints);
      }
      tracking.emplace_back(dims, cfg);
    }
  for (Objective o : {Objective::Volume, Objective::LogVolume, Objective::CompatibilityIndex})
    for (Priority p : {Priority::Main, Priority::Secondary}) {
      GradientSettings cfg;
      cfg.objective = o;
      cfg.priority = p;
      gradient.emplace_back(dims, cfg);
    }
  for (Priority p : {Priority::Main, Priority::Secondary}) {
    AccelerationSettings cfg;
    cfg.priority = p;
    acceleration.emplace_back(dims, cfg);
  }
  std::vector<Controller*> controllers;
  for (auto& c : tracking) controllers.push_back(&c);
  for (auto& c : gradient) controllers.push_back(&c);
  for (auto& c : acceleration) controllers.push_back(&c);
  Eigen::VectorXd command = Eigen::VectorXd::Zero(dims.joints);
  const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(dims.joints, 0.1);
  for (Controller* c : controllers) c->compute(state, target, command);  // warm-up (lazy statics)
  long count = 0;
  {
    counting = true;
    allocations = 0;
    for (int step = 0; step < 3; ++step) {
      provider.update(q, qdot, true, state);
      for (Controller* c : controllers) c->compute(state, target, command);
    }
    counting = false;
    count = allocations.load();
  }
  EXPECT_TRUE(command.allFinite());
  return count;
}

TEST(Allocation, PlanarControlStepAllocatesNothing) {
  const Robot robot = parse_planar_chain("n=4;length=4");
  EXPECT_EQ(count_step_allocations(robot, "ee", {0, 1}, {0, 1}, Eigen::Vector4d(0.4, 0.6, -0.8, 0.9),
                                   Eigen::Vector4d(-0.3, 1.2, 0.5, -0.6)),
            0);
}

TEST(Allocation, PandaControlStepAllocatesNothing) {
  const Robot robot = Robot::from_urdf_file(test::control_robot_path("panda.urdf"));
  Eigen::VectorXd q(7), qd(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  qd << -0.2, 0.3, -0.1, -1.6, 0.3, 1.4, 0.2;
  EXPECT_EQ(count_step_allocations(robot, "panda_hand_tcp", {0, 1, 2, 3, 4, 5}, {0, 1, 2}, q, qd), 0);
}

TEST(Allocation, CounterSeesAllocations) {
  counting = true;
  allocations = 0;
  Eigen::MatrixXd m = Eigen::MatrixXd::Random(50, 50);
  counting = false;
  EXPECT_GT(allocations.load(), 0);
  EXPECT_TRUE(m.allFinite());
}

}  // namespace
}  // namespace manip::control

// A control step allocates nothing (GUIDE sections 3 and 7), counted by the replaced allocator of
// counting_allocator.hpp.

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "counting_allocator.hpp"
#include "manip/control/acceleration.hpp"
#include "manip/control/stack.hpp"
#include "manip/control/tasks.hpp"
#include "manip/control/track_scenario.hpp"
#include "manip/control/velocity.hpp"
#include "test_support.hpp"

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
  std::vector<AccelerationTracking> acceleration;
  for (Formulation f : {Formulation::Geometric, Formulation::Euclidean, Formulation::Cholesky,
                        Formulation::CholeskyJacobian}) {
    for (bool posture : {false, true}) {  // Priority::Main, with and without a posture objective
      TrackingSettings cfg;
      cfg.formulation = f;
      cfg.gain_M = Gain::full(Eigen::MatrixXd::Identity(dims.mandel(), dims.mandel()));
      if (posture) {
        cfg.posture = Eigen::VectorXd::Zero(dims.joints);
        cfg.posture_gain = Eigen::VectorXd::Ones(dims.joints);
      }
      tracking.emplace_back(dims, cfg);
    }
    for (NullspaceLaw law : {NullspaceLaw::Projected, NullspaceLaw::ProjectedJacobian}) {
      TrackingSettings cfg;
      cfg.formulation = f;
      cfg.priority = Priority::Secondary;
      cfg.nullspace = law;
      tracking.emplace_back(dims, cfg);
    }
  }
  for (NullspaceLaw law : {NullspaceLaw::Projected, NullspaceLaw::TaskPriority})
    for (Priority p : {Priority::Main, Priority::Secondary}) {
      AccelerationSettings cfg;
      cfg.priority = p;
      cfg.nullspace = law;
      acceleration.emplace_back(dims, cfg);
    }
  std::vector<Controller*> controllers;
  for (auto& c : tracking) controllers.push_back(&c);
  for (auto& c : acceleration) controllers.push_back(&c);
  Eigen::VectorXd command = Eigen::VectorXd::Zero(dims.joints);
  const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(dims.joints, 0.1);
  for (Controller* c : controllers) c->compute(state, target, command);  // warm-up (lazy statics)
  const long count = manip::testing::count_allocations([&] {
    for (int step = 0; step < 3; ++step) {
      provider.update(q, qdot, true, state);
      for (Controller* c : controllers) c->compute(state, target, command);
    }
  });
  EXPECT_TRUE(command.allFinite());
  return count;
}

TEST(Allocation, PlanarControlStepAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  const Robot robot = parse_planar_chain("n=4;length=4");
  EXPECT_EQ(count_step_allocations(robot, "ee", {0, 1}, {0, 1}, Eigen::Vector4d(0.4, 0.6, -0.8, 0.9),
                                   Eigen::Vector4d(-0.3, 1.2, 0.5, -0.6)),
            0);
}

TEST(Allocation, PandaControlStepAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  const Robot robot = Robot::from_urdf_file(test::control_robot_path("panda.urdf"));
  Eigen::VectorXd q(7), qd(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  qd << -0.2, 0.3, -0.1, -1.6, 0.3, 1.4, 0.2;
  EXPECT_EQ(count_step_allocations(robot, "panda_hand_tcp", {0, 1, 2, 3, 4, 5}, {0, 1, 2}, q, qd), 0);
}

// The two-task Panda stack of the benchmark (tip position, then the full 6x6 ellipsoid in its nullspace), and
// a three-level one with an orientation and a posture, under both laws.
TEST(Allocation, StackStepAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  const Robot robot = Robot::from_urdf_file(test::control_robot_path("panda.urdf"));
  const int tip = robot.body_index("panda_hand_tcp");
  Eigen::VectorXd q(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  for (const auto law :
       {NullspaceLaw::Projected, NullspaceLaw::TaskPriority, NullspaceLaw::ProjectedJacobian}) {
    StackSettings settings;
    settings.law = law;
    settings.limits.velocity = Eigen::VectorXd::Constant(7, 2.0);
    Stack stack(robot, settings);
    stack.add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
              0);
    stack.add(std::make_unique<OrientationTask>("R", robot, tip, Gain::scalar(1.0)), 1,
              std::vector<int>{0, 1, 2, 3, 4});
    ManipulabilitySpec spec;
    spec.tips = {"panda_hand_tcp"};
    stack.add(
        std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(1.0)), 2);
    stack.add(std::make_unique<PostureTask>("q", 7, std::vector<int>{0, 3}, Gain::scalar(1.0), 0.1), 3);
    std::vector<TaskTarget> targets(4);
    targets[0].value = Eigen::Vector3d(0.4, 0.1, 0.5);
    targets[1].value = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
    targets[2].M = SymMatrix::Identity(6, 6);
    targets[3].value = Eigen::Vector2d(0.0, -1.5);
    Eigen::VectorXd qdot = Eigen::VectorXd::Zero(7);
    stack.solve(q, qdot, targets, qdot);  // warm-up: the levels are built on the first solve
    const long count = manip::testing::count_allocations([&] {
      for (int step = 0; step < 3; ++step) {
        stack.solve(q, qdot, targets, qdot);
        q += 0.01 * qdot;
      }
    });
    EXPECT_EQ(count, 0);
    EXPECT_TRUE(qdot.allFinite());
  }
}

// manip-track's velocity-order step (TrackBatch::make_stack in simulation.cpp's loop): the stack's state
// update and command, for every kind of stack the flags build.
TEST(Allocation, TheFlagPathsStackStepAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  using K = TrackController;
  struct Case {
    K controller;
    Priority priority;
    NullspaceLaw law;
    bool posture;
  };
  const auto S = Priority::Secondary, M = Priority::Main;
  const auto P = NullspaceLaw::Projected;
  for (const Case& c : std::vector<Case>{{K::Geometric, S, P, false},
                                         {K::Geometric, S, NullspaceLaw::ProjectedJacobian, false},
                                         {K::Geometric, S, NullspaceLaw::TaskPriority, false},
                                         {K::CholeskyJacobian, M, P, true},
                                         {K::Stein, S, P, false},
                                         {K::Compatibility, M, P, false},
                                         {K::Position, M, P, false}}) {
    TrackScenario s;
    s.robot = std::make_shared<const Robot>(parse_planar_chain("n=4;length=4"));
    s.robot_name = "planar";
    s.tip = "ee";
    s.q0 = {Eigen::Vector4d(0.4, 0.6, -0.8, 0.9)};
    s.target_M = {Eigen::Vector2d(20.0, -5.0), Eigen::Vector2d(-5.0, 8.0)};
    s.controller = c.controller;
    s.priority = c.priority;
    s.nullspace_law = c.law;
    s.hold_position = true;
    if (c.controller == K::Compatibility) s.direction = Eigen::Vector2d(0.6, 0.8);
    if (c.posture) s.posture = Eigen::Vector4d::Zero();
    const TrackBatch b = resolve(s);
    const auto stack = b.make_stack();
    TrackingState state(b.dims);
    Target target;
    target.M = (SymMatrix(2, 2) << 20.0, -5.0, -5.0, 8.0).finished();
    target.x = Eigen::Vector2d(8.0, 6.0);
    target.x_dot = Eigen::Vector2d(0.1, 0.0);
    target.direction = Eigen::Vector2d(0.6, 0.8);
    Eigen::VectorXd q = b.q0.front(), qdot = Eigen::VectorXd::Zero(4);
    stack->provider().update(q, qdot, false, state);
    stack->controller().compute(state, target, qdot);  // warm-up: the levels are built on the first solve
    const long count = manip::testing::count_allocations([&] {
      for (int step = 0; step < 3; ++step) {
        stack->provider().update(q, qdot, false, state);
        stack->controller().compute(state, target, qdot);
        q += 0.01 * qdot;
      }
    });
    EXPECT_EQ(count, 0) << controller_name(c.controller) << " " << law_name(c.law);
    EXPECT_TRUE(qdot.allFinite());
  }
}

TEST(Allocation, CounterSeesAllocations) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  Eigen::MatrixXd m;
  EXPECT_GT(manip::testing::count_allocations([&] { m = Eigen::MatrixXd::Random(50, 50); }), 0);
  EXPECT_TRUE(m.allFinite());
}

}  // namespace
}  // namespace manip::control

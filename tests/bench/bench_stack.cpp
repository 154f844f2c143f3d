// One control step of a two-task stack on the Panda (tip position, then the full 6x6 velocity ellipsoid in
// its nullspace, Eq:ManipTrackSecTask): Stack::solve, which includes the kinematics and both tasks. Its peer
// in the same run is the same step through the single-task path (RobotStateProvider + ManipulabilityTracking,
// whose command it reproduces, tests/control/test_stack.cpp). Issue 15's goal: <= 5 us per step.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "manip/control/acceleration.hpp"
#include "manip/control/acceleration_stack.hpp"
#include "manip/control/robot_state.hpp"
#include "manip/control/stack.hpp"
#include "manip/control/tasks.hpp"
#include "manip/control/velocity.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace {

using namespace manip;
using namespace manip::control;

Robot panda() { return Robot::from_urdf_file(std::string(MANIP_SOURCE_DIR) + "/data/robots/panda.urdf"); }

Eigen::VectorXd q0() {
  Eigen::VectorXd q(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  return q;
}

ManipulabilitySpec full_ellipsoid() {
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  spec.rows = task_rows::full;
  return spec;
}

void BM_StackStep_Panda_Position_6x6(benchmark::State& b) {
  const Robot robot = panda();
  Stack stack(robot, StackSettings{});
  stack.add(std::make_unique<PositionTask>("x", robot, robot.body_index("panda_hand_tcp"),
                                           std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
            0);
  stack.add(std::make_unique<ManipulabilityTask>("M", robot, full_ellipsoid(), Formulation::Geometric,
                                                 Gain::scalar(1.0)),
            1);
  std::vector<TaskTarget> targets(2);
  targets[0].value = Eigen::Vector3d(0.45, 0.05, 0.5);
  targets[1].M = manipulability(robot, full_ellipsoid(), Eigen::VectorXd::Constant(7, 0.3) + q0());
  Eigen::VectorXd q = q0(), qdot = Eigen::VectorXd::Zero(7);
  for (auto _ : b) {
    stack.solve(q, qdot, targets, qdot);
    benchmark::DoNotOptimize(qdot.data());
  }
}

void BM_ControllerStep_Panda_Position_6x6(benchmark::State& b) {
  const Robot robot = panda();
  RobotStateProvider provider(robot, full_ellipsoid());
  TrackingState state(provider.dimensions());
  TrackingSettings settings;
  settings.priority = Priority::Secondary;
  ManipulabilityTracking controller(provider.dimensions(), settings);
  Target target;
  target.x = Eigen::Vector3d(0.45, 0.05, 0.5);
  target.M = manipulability(robot, full_ellipsoid(), Eigen::VectorXd::Constant(7, 0.3) + q0());
  Eigen::VectorXd q = q0(), qdot = Eigen::VectorXd::Zero(7);
  for (auto _ : b) {
    provider.update(q, qdot, false, state);
    controller.compute(state, target, qdot);
    benchmark::DoNotOptimize(qdot.data());
  }
}

// The acceleration level of the same two tasks (AccelerationStack::solve: the kinematics, both tasks' rates
// and the Projected law with K_d,null), and its peer, the same step through RobotStateProvider (with the
// derivatives) and AccelerationTracking's Priority::Secondary, whose command it reproduces
// (tests/control/test_acceleration_stack.cpp). The joint velocity is held at a non-zero value.
void BM_AccelerationStackStep_Panda_Position_6x6(benchmark::State& b) {
  const Robot robot = panda();
  AccelerationStack stack(robot, AccelerationStackSettings{});
  stack.add(std::make_unique<PositionTask>("x", robot, robot.body_index("panda_hand_tcp"),
                                           std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
            0);
  stack.add(std::make_unique<ManipulabilityTask>("M", robot, full_ellipsoid(), Formulation::Geometric,
                                                 Gain::scalar(1.0)),
            1);
  std::vector<AccelerationTarget> targets(2);
  targets[0].task.value = Eigen::Vector3d(0.45, 0.05, 0.5);
  targets[1].task.M = manipulability(robot, full_ellipsoid(), Eigen::VectorXd::Constant(7, 0.3) + q0());
  const Eigen::VectorXd q = q0(), qdot = Eigen::VectorXd::Constant(7, 0.1);
  Eigen::VectorXd qddot = Eigen::VectorXd::Zero(7);
  for (auto _ : b) {
    stack.solve(q, qdot, targets, qddot);
    benchmark::DoNotOptimize(qddot.data());
  }
}

void BM_AccelerationControllerStep_Panda_Position_6x6(benchmark::State& b) {
  const Robot robot = panda();
  RobotStateProvider provider(robot, full_ellipsoid());
  TrackingState state(provider.dimensions());
  AccelerationSettings settings;
  settings.priority = Priority::Secondary;
  AccelerationTracking controller(provider.dimensions(), settings);
  Target target;
  target.x = Eigen::Vector3d(0.45, 0.05, 0.5);
  target.M = manipulability(robot, full_ellipsoid(), Eigen::VectorXd::Constant(7, 0.3) + q0());
  const Eigen::VectorXd q = q0(), qdot = Eigen::VectorXd::Constant(7, 0.1);
  Eigen::VectorXd qddot = Eigen::VectorXd::Zero(7);
  for (auto _ : b) {
    provider.update(q, qdot, true, state);
    controller.compute(state, target, qddot);
    benchmark::DoNotOptimize(qddot.data());
  }
}

BENCHMARK(BM_StackStep_Panda_Position_6x6);
BENCHMARK(BM_ControllerStep_Panda_Position_6x6);
BENCHMARK(BM_AccelerationStackStep_Panda_Position_6x6);
BENCHMARK(BM_AccelerationControllerStep_Panda_Position_6x6);

}  // namespace

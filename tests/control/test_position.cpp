// Position-only tracking (first term of Eq:ManipTrackSecTask), manip-track's --controller position: the
// stack of one position task. Its step against the equation, the exponential decay of the position error in
// closed loop, a singular ellipsoid that does not stop it, and its input checks.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "manip/control/stack.hpp"
#include "manip/control/stack_simulation.hpp"
#include "manip/control/tasks.hpp"
#include "manip/error.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

// The stack of --controller position: the tip position rows `rows` with gain k, damping `rule`.
std::unique_ptr<Stack> position_stack(const Robot& robot, std::vector<int> rows, double k,
                                      Damping::Rule rule = Damping::Rule::None) {
  StackSettings settings;
  settings.damping = rule == Damping::Rule::Adaptive ? Damping{} : Damping{rule};
  auto stack = std::make_unique<Stack>(robot, settings);
  stack->add(
      std::make_unique<PositionTask>("x", robot, robot.body_index("ee"), std::move(rows), Gain::scalar(k)),
      0);
  return stack;
}

TEST(PositionTracking, StepByHand) {
  // Two links of 1 at q = (0, pi/2): the tip at (1, 1), Jx = [[-1, -1], [1, 0]]; qdot = Jx^-1 v with
  // v = K (x_hat - x) + xdot_hat = 2 (0.5, -1) + (0.1, 0.2) = (1.1, -1.8): qdot = (-1.8, 0.7).
  const Robot robot = parse_planar_chain("n=2;length=1");
  auto stack = position_stack(robot, {0, 1}, 2.0);
  std::vector<TaskTarget> targets(1);
  targets[0].value = Eigen::Vector2d(1.5, 0.0);
  targets[0].velocity = Eigen::Vector2d(0.1, 0.2);
  Eigen::VectorXd qdot(2);
  stack->solve(Eigen::Vector2d(0.0, M_PI / 2), Eigen::Vector2d::Zero(), targets, qdot);
  EXPECT_LT((stack->task(0).value() - Eigen::Vector2d(1.0, 1.0)).norm(), 1e-14);
  EXPECT_LT((qdot - Eigen::Vector2d(-1.8, 0.7)).norm(), 1e-14) << qdot.transpose();
}

TEST(PositionTracking, MatchesTheEquationOnRedundantJacobians) {
  const Robot robot = parse_planar_chain("n=5;length=5");
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    auto stack = position_stack(robot, {0, 1}, 1.5);
    const Eigen::VectorXd q = test::random_q(5, rng);
    std::vector<TaskTarget> targets(1);
    targets[0].value = Eigen::Vector2d::Random();
    targets[0].velocity = Eigen::Vector2d::Random();
    Eigen::VectorXd qdot(5);
    stack->solve(q, Eigen::VectorXd::Zero(5), targets, qdot);
    const Eigen::MatrixXd& jx = stack->task(0).jacobian();
    const Eigen::VectorXd v = 1.5 * (targets[0].value - stack->task(0).value()) + targets[0].velocity;
    EXPECT_LT((qdot - test::reference_pinv(jx) * v).norm(), 1e-10 * (1.0 + v.norm())) << trial;
    EXPECT_LT((jx * qdot - v).norm(), 1e-10 * (1.0 + v.norm())) << "full row rank: the task is met";
    // Minimum norm: no component in the nullspace of Jx (orthogonal to its row space).
    const Eigen::MatrixXd p = Eigen::MatrixXd::Identity(5, 5) - test::reference_pinv(jx) * jx;
    EXPECT_LT((p * qdot).norm(), 1e-10 * (1.0 + qdot.norm())) << trial;
  }
}

// Jx qdot = K_x e makes the linearised error e_t = (1 - K dt)^t e_0; with a small dt the closed loop of a
// planar arm follows exp(-K t) to the Euler step's accuracy.
TEST(PositionTracking, PositionErrorDecaysExponentiallyInClosedLoop) {
  const Robot robot = parse_planar_chain("n=4;length=1");
  const double k = 3.0;
  StackSettings settings;
  settings.damping = Damping{Damping::Rule::None};
  settings.dt = 1e-3;
  Stack stack(robot, settings);
  stack.add(std::make_unique<PositionTask>("x", robot, robot.body_index("ee"), std::vector<int>{0, 1},
                                           Gain::scalar(k)),
            0);
  const Eigen::Vector4d q0(0.4, 0.6, -0.8, 0.9);
  StackState at_q0(robot);
  at_q0.update(q0, Eigen::Vector4d::Zero());
  stack.task(0).measure(at_q0);
  TaskReference reference;
  reference.samples.emplace_back();
  reference.samples[0].value = stack.task(0).value() + Eigen::Vector2d(0.2, -0.1);
  const int steps = 1000;
  const StackTrajectory tr = simulate(stack, {reference}, q0, steps);
  const Eigen::VectorXd& error = tr.error[0];
  for (int i = 200; i <= steps; i += 200) {
    const double predicted = error(0) * std::exp(-k * tr.t(i));
    EXPECT_NEAR(error(i), predicted, 0.03 * predicted) << "t = " << tr.t(i);
  }
  EXPECT_GT((tr.q.col(steps) - tr.q.col(0)).norm(), 0.1) << "the arm must actually move";
}

TEST(PositionTracking, SingularEllipsoidDoesNotStopIt) {
  // A stretched two-link arm (q = 0) has a rank-deficient velocity ellipsoid and a singular Jx; the
  // position task needs neither M nor an invertible Jx: the adaptive damping keeps the command finite.
  const Robot robot = parse_planar_chain("n=2;length=1");
  auto stack = position_stack(robot, {0, 1}, 1.0, Damping::Rule::Adaptive);
  std::vector<TaskTarget> targets(1);
  targets[0].value = Eigen::Vector2d(1.9, 0.1);
  Eigen::VectorXd qdot(2);
  stack->solve(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), targets, qdot);
  EXPECT_TRUE(qdot.allFinite());
  EXPECT_GT(qdot.norm(), 0.0);
}

TEST(PositionTracking, RejectsInconsistentInput) {
  const Robot robot = parse_planar_chain("n=3;length=1");
  EXPECT_THROW(PositionTask("x", robot, robot.body_index("ee"), {}, Gain::scalar(1.0)), InvalidInput)
      << "no rows";
  StackSettings bad;
  bad.damping.lambda = -1.0;
  EXPECT_THROW(Stack(robot, bad), InvalidInput);

  auto stack = position_stack(robot, {0, 1}, 1.0);
  Eigen::VectorXd qdot(3), short_qdot(2);
  const Eigen::Vector3d q(0.1, 0.2, 0.3);
  std::vector<TaskTarget> targets(1);
  EXPECT_THROW(stack->solve(q, Eigen::Vector3d::Zero(), targets, qdot), InvalidInput) << "no target";
  targets[0].value = Eigen::Vector2d(1.0, std::nan(""));
  EXPECT_THROW(stack->solve(q, Eigen::Vector3d::Zero(), targets, qdot), InvalidInput) << "non-finite target";
  targets[0].value = Eigen::Vector2d(1.0, 0.0);
  EXPECT_THROW(stack->solve(q, Eigen::Vector3d::Zero(), targets, short_qdot), InvalidInput)
      << "command of the wrong size";
  EXPECT_THROW(stack->solve(Eigen::Vector3d(0.1, std::nan(""), 0.3), Eigen::Vector3d::Zero(), targets, qdot),
               InvalidInput)
      << "non-finite q";
}

}  // namespace
}  // namespace manip::control

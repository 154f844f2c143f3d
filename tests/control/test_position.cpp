// Position-only tracking (first term of Eq:ManipTrackSecTask): the step against
// its equation, the exponential decay of the position error in closed loop, and
// its input checks.

#include <gtest/gtest.h>

#include <cmath>

#include "manip/control/position.hpp"
#include "manip/control/simulation.hpp"
#include "manip/error.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

PositionSettings undamped(double k) {
  PositionSettings s;
  s.gain_x = Gain::scalar(k);
  s.damping.rule = Damping::Rule::None;
  return s;
}

TEST(PositionTracking, StepByHand) {
  // Jx = [I 0]: qdot = (K (x_hat - x) + xdot_hat, 0) = (2 (0.5, -1) + (0.1,
  // 0.2), 0).
  TrackingState s(Dimensions{3, 2, 2});
  s.M.setIdentity();
  s.x << 1.0, 2.0;
  s.Jx << 1, 0, 0, 0, 1, 0;
  Target t;
  t.x = Eigen::Vector2d(1.5, 1.0);
  t.x_dot = Eigen::Vector2d(0.1, 0.2);
  PositionTracking c(s.dims, undamped(2.0));
  Eigen::VectorXd qdot(3);
  c.compute(s, t, qdot);
  EXPECT_LT((qdot - Eigen::Vector3d(1.1, -1.8, 0.0)).norm(), 1e-14);
  EXPECT_LT((c.task_velocity() - Eigen::Vector2d(1.1, -1.8)).norm(), 1e-14);
}

TEST(PositionTracking, MatchesTheEquationOnRedundantJacobians) {
  for (int trial = 0; trial < 5; ++trial) {
    TrackingState s(Dimensions{5, 2, 3});
    s.M.setIdentity();
    s.x = Eigen::Vector3d::Random();
    s.Jx = Eigen::MatrixXd::Random(3, 5);
    Target t;
    t.x = Eigen::Vector3d::Random();
    t.x_dot = Eigen::Vector3d::Random();
    PositionTracking c(s.dims, undamped(1.5));
    Eigen::VectorXd qdot(5);
    c.compute(s, t, qdot);
    const Eigen::VectorXd v = 1.5 * (t.x - s.x) + t.x_dot;
    EXPECT_LT((qdot - test::reference_pinv(s.Jx) * v).norm(), 1e-10 * (1.0 + v.norm())) << trial;
    EXPECT_LT((s.Jx * qdot - v).norm(), 1e-10 * (1.0 + v.norm())) << "full row rank: the task is met";
    // Minimum norm: no component in the nullspace of Jx (orthogonal to its row
    // space).
    const Eigen::MatrixXd p = Eigen::MatrixXd::Identity(5, 5) - test::reference_pinv(s.Jx) * s.Jx;
    EXPECT_LT((p * qdot).norm(), 1e-10 * (1.0 + qdot.norm())) << trial;
  }
}

// Jx qdot = K_x e makes the linearised error e_t = (1 - K dt)^t e_0; with a
// small dt the closed loop of a planar arm follows exp(-K t) to the Euler
// step's accuracy, and the controller ignores the ellipsoid.
TEST(PositionTracking, PositionErrorDecaysExponentiallyInClosedLoop) {
  const Robot robot = parse_planar_chain("n=4;length=1");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  const Eigen::Vector4d q0(0.4, 0.6, -0.8, 0.9);
  Reference ref;
  ref.x.push_back(test::state_at(provider, q0).x + Eigen::Vector2d(0.2, -0.1));
  SimulationSettings sim;
  sim.dt = 1e-3;
  sim.steps = 1000;
  const double k = 3.0;
  PositionTracking c(provider.dimensions(), undamped(k));
  const Trajectory tr = simulate(provider, c, ref, q0, sim);
  for (int i = 200; i <= sim.steps; i += 200) {
    const double predicted = tr.position_error(0) * std::exp(-k * tr.t(i));
    EXPECT_NEAR(tr.position_error(i), predicted, 0.03 * predicted) << "t = " << tr.t(i);
  }
  EXPECT_GT((tr.q.col(sim.steps) - tr.q.col(0)).norm(), 0.1) << "the arm must actually move";
}

TEST(PositionTracking, SingularEllipsoidDoesNotStopIt) {
  // A stretched arm has a rank-deficient M; the position task only needs x and
  // Jx.
  TrackingState s(Dimensions{2, 2, 2});
  s.M.setZero();
  s.x << 2.0, 0.0;
  s.Jx << 0, 0, 2, 1;
  Target t;
  t.x = Eigen::Vector2d(1.9, 0.1);
  PositionTracking c(s.dims, PositionSettings{});  // adaptive damping: finite at the singularity
  Eigen::VectorXd qdot(2);
  c.compute(s, t, qdot);
  EXPECT_TRUE(qdot.allFinite());
  EXPECT_GT(qdot.norm(), 0.0);
}

TEST(PositionTracking, RejectsInconsistentInput) {
  EXPECT_THROW(PositionTracking(Dimensions{3, 2, 0}, PositionSettings{}), InvalidInput);
  PositionSettings bad;
  bad.damping.lambda = -1.0;
  EXPECT_THROW(PositionTracking(Dimensions{3, 2, 2}, bad), InvalidInput);

  TrackingState s(Dimensions{3, 2, 2});
  s.M.setIdentity();
  s.Jx.setIdentity();
  PositionTracking c(s.dims, PositionSettings{});
  Eigen::VectorXd qdot(3), short_qdot(2);
  Target t;
  EXPECT_THROW(c.compute(s, t, qdot), InvalidInput) << "no target.x";
  t.x = Eigen::Vector2d(1.0, std::nan(""));
  EXPECT_THROW(c.compute(s, t, qdot), InvalidInput) << "non-finite target.x";
  t.x = Eigen::Vector2d(1.0, 0.0);
  EXPECT_THROW(c.compute(s, t, short_qdot), InvalidInput) << "command of the wrong size";
  s.Jx(0, 0) = std::nan("");
  EXPECT_THROW(c.compute(s, t, qdot), InvalidInput) << "non-finite Jx";
}

}  // namespace
}  // namespace manip::control

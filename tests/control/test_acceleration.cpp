// Acceleration controller (Eq:ManipSecDeriv, Eq:InvManipAcc, Eq:RefManipAcc) and the double integrator.

#include <gtest/gtest.h>

#include <random>

#include "manip/control/acceleration.hpp"
#include "manip/control/simulation.hpp"
#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

TEST(AccelerationTracking, ProviderJacobianDerivativeMatchesFiniteDifference) {
  // Jm_dot is an input of Eq:ManipSecDeriv: check the test provider's one along q + t qdot.
  const Robot robot = parse_planar_chain("n=4;length=1");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  std::mt19937 rng(3);
  const Eigen::VectorXd q = test::random_q(4, rng), qdot = test::random_q(4, rng, 1.0);
  const TrackingState s = test::state_at(provider, q, qdot);
  const double h = 1e-6;
  const Eigen::MatrixXd fd =
      (test::state_at(provider, q + h * qdot).Jm - test::state_at(provider, q - h * qdot).Jm) / (2 * h);
  EXPECT_LT((s.Jm_dot - fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + fd.cwiseAbs().maxCoeff()));
}

TEST(AccelerationTracking, StepMatchesEquation) {
  std::mt19937 rng(5);
  const Dimensions dims{5, 2, 2};
  const Robot robot = parse_planar_chain("n=5;length=1");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  const TrackingState s = test::state_at(provider, test::random_q(5, rng), test::random_q(5, rng, 1.0));
  Target t;
  t.M = test::state_at(provider, test::random_q(5, rng)).M;
  t.M_dot = SymMatrix::Identity(2, 2) * 0.3;
  t.x = s.x + Eigen::Vector2d(0.1, 0.2);
  t.x_dot = Eigen::Vector2d(0.05, -0.1);
  t.x_ddot = Eigen::Vector2d(0.2, 0.0);
  for (Priority p : {Priority::Main, Priority::Secondary}) {
    AccelerationSettings cfg;
    cfg.priority = p;
    cfg.stiffness_M = Gain::scalar(4.0);
    cfg.damping_M = Gain::diagonal(Eigen::Vector3d(1.0, 2.0, 3.0));
    cfg.stiffness_x = Gain::scalar(9.0);
    cfg.damping_x = Gain::scalar(6.0);
    cfg.nullspace_damping = 0.7;
    cfg.damping.rule = Damping::Rule::None;
    AccelerationTracking c(dims, cfg);
    Eigen::VectorXd qddot(5);
    c.compute(s, t, qddot);
    const SymMatrix log = spd::log(s.M, t.M);
    const SymMatrix mdot_hat = t.M_dot;
    const MandelVector ref =
        4.0 * mandel::vec(log) +
        Eigen::Vector3d(1.0, 2.0, 3.0).cwiseProduct(mandel::vec(mdot_hat) - s.Jm * s.qdot);
    EXPECT_LT((c.reference_acceleration() - ref).norm(), 1e-12);
    const Eigen::MatrixXd pm = test::reference_pinv(s.Jm);
    Eigen::VectorXd expected = pm * (ref - s.Jm_dot * s.qdot);
    if (p == Priority::Secondary) {
      const Eigen::MatrixXd px = test::reference_pinv(s.Jx);
      const Eigen::VectorXd ax =
          t.x_ddot + 6.0 * (t.x_dot - s.Jx * s.qdot) + 9.0 * (t.x - s.x) - s.Jx_dot * s.qdot;
      expected = px * ax + (Eigen::MatrixXd::Identity(5, 5) - px * s.Jx) * (expected - 0.7 * s.qdot);
    }
    EXPECT_LT((qddot - expected).norm(), 1e-8 * (1.0 + expected.norm())) << static_cast<int>(p);
  }
  // TaskPriority, with the metric at M through M^-1/2 (the same least squares as L^-1 . L^-T): qddot =
  // Jx^+ a_x + N ((W Jm N)^+ W (ref - Jm_dot qdot - Jm Jx^+ a_x) - K_d,null qdot). On 4 joints, J N has
  // rank 2 < D~ = 3: a least-squares solution, which depends on the metric W.
  const Robot robot4 = parse_planar_chain("n=4;length=1");
  test::VelocityEllipsoidProvider provider4(robot4, "ee", {0, 1}, {0, 1});
  const TrackingState s4 = test::state_at(provider4, test::random_q(4, rng), test::random_q(4, rng, 1.0));
  Target t4 = t;
  t4.M = test::state_at(provider4, test::random_q(4, rng)).M;
  t4.x = s4.x + Eigen::Vector2d(0.1, 0.2);
  AccelerationSettings cfg;
  cfg.priority = Priority::Secondary;
  cfg.nullspace = NullspaceLaw::TaskPriority;
  cfg.stiffness_M = Gain::scalar(4.0);
  cfg.nullspace_damping = 0.7;
  cfg.damping.rule = Damping::Rule::None;
  AccelerationTracking c(provider4.dimensions(), cfg);
  Eigen::VectorXd qddot(4);
  c.compute(s4, t4, qddot);
  const SymMatrix isqrt = spd::sym_pow(s4.M, -0.5);
  Eigen::Matrix3d w;
  for (int k = 0; k < 3; ++k) {
    const SymMatrix u = isqrt * mandel::mat(Eigen::Vector3d::Unit(k)) * isqrt;
    w.col(k) = mandel::vec(u);
  }
  const Eigen::MatrixXd px = test::reference_pinv(s4.Jx);
  const Eigen::MatrixXd n = Eigen::MatrixXd::Identity(4, 4) - px * s4.Jx;
  const Eigen::VectorXd ax =
      2.0 * (t4.x_dot - s4.Jx * s4.qdot) + (t4.x - s4.x) + t4.x_ddot - s4.Jx_dot * s4.qdot;
  const Eigen::VectorXd r = c.reference_acceleration() - s4.Jm_dot * s4.qdot - s4.Jm * px * ax;
  const Eigen::VectorXd expected =
      px * ax + n * (test::reference_pinv(w * s4.Jm * n, 2) * w * r - 0.7 * s4.qdot);
  const Eigen::VectorXd euclidean = px * ax + n * (test::reference_pinv(s4.Jm * n, 2) * r - 0.7 * s4.qdot);
  EXPECT_GT((euclidean - expected).norm(), 1e-3 * expected.norm());  // the metric matters here
  EXPECT_LT((qddot - expected).norm(), 1e-8 * (1.0 + expected.norm()));
}

TEST(AccelerationTracking, ConvergesAsMainTask) {
  const Robot robot = parse_planar_chain("n=4;length=4");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  const Eigen::Vector4d q0(0.4, 0.6, -0.8, 0.9), qd(0.1, 0.9, -0.4, 0.5);
  Reference ref;
  ref.M.push_back(test::state_at(provider, qd).M);
  SimulationSettings sim;
  sim.dt = 1e-3;
  sim.steps = 4000;
  AccelerationSettings cfg;
  cfg.stiffness_M = Gain::scalar(9.0);  // critically damped: K_d = 2 sqrt(K_p)
  cfg.damping_M = Gain::scalar(6.0);
  AccelerationTracking main_task(provider.dimensions(), cfg);
  const Trajectory a = simulate(provider, main_task, ref, q0, sim);
  EXPECT_LT(a.distance(sim.steps), 1e-3 * a.distance(0));
  EXPECT_GT(a.joint_speed.maxCoeff(), 0.0);
}

// The task-space PD acceleration a_x of the Secondary law alone: qddot = Jx^+ a_x (the position level).
class PositionOnlyAcceleration final : public Controller {
 public:
  PositionOnlyAcceleration(double kp, double kd) : kp_(kp), kd_(kd) {}
  Order order() const override { return Order::Acceleration; }
  void compute(const TrackingState& s, const Target& t, Eigen::Ref<Eigen::VectorXd> qddot) override {
    qddot = test::reference_pinv(s.Jx) * (kp_ * (t.x - s.x) - kd_ * (s.Jx * s.qdot) - s.Jx_dot * s.qdot);
  }

 private:
  double kp_, kd_;
};

// Eq:InvManipAcc with Eq:RefManipAcc as the secondary objective, 20 s on a 6-DoF planar arm (links of 1)
// moving its tip by 0.1: with the nullspace damping K_d,null = 2 (the default) the position error follows
// the position-only controller's, the distance decreases and the robot comes to rest; without it (the law
// as printed) the joint velocities in the nullspace of the position task never settle (and grow until the
// step fails, at 17.6 s with g++ 12 -O2).
TEST(AccelerationTracking, SecondaryNullspaceDampingKeepsJointVelocitiesBounded) {
  const Robot robot = parse_planar_chain("n=6;length=1");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  Eigen::VectorXd q0(6), qd(6);
  q0 << -1.45334, -0.30106, -0.900143, -0.934927, -1.67113, 0.677586;
  qd << 0.426411, 0.567771, -1.9405, 2.46969, -0.1854, -2.31456;
  Reference ref;
  ref.M.push_back(test::state_at(provider, qd).M);
  ref.x.push_back(test::state_at(provider, q0).x + Eigen::Vector2d(0.1, 0.0));
  SimulationSettings sim;
  sim.dt = 1e-3;
  sim.steps = 20000;
  AccelerationSettings cfg;
  cfg.priority = Priority::Secondary;
  cfg.stiffness_x = Gain::scalar(25.0);
  cfg.damping_x = Gain::scalar(10.0);
  PositionOnlyAcceleration position(25.0, 10.0);
  const Trajectory base = simulate(provider, position, ref, q0, sim);
  AccelerationTracking damped(provider.dimensions(), cfg);
  const Trajectory a = simulate(provider, damped, ref, q0, sim);
  const int end = sim.steps;
  std::cout << "K_d,null = 2: max |qdot| " << a.joint_speed.maxCoeff() << ", final " << a.joint_speed(end)
            << ", distance " << a.distance(0) << " -> " << a.distance(end) << "\n";
  EXPECT_LT((a.position_error - base.position_error).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(a.position_error(end), 1e-6);
  EXPECT_LT(a.distance(end), 0.6 * a.distance(0));
  EXPECT_LT(a.joint_speed.maxCoeff(), 1.0);
  EXPECT_LT(a.joint_speed.tail(end / 10).maxCoeff(), 0.02);  // at rest, not oscillating
  cfg.nullspace_damping = 0.0;
  AccelerationTracking undamped(provider.dimensions(), cfg);
  sim.steps = 16000;
  const Trajectory b = simulate(provider, undamped, ref, q0, sim);
  std::cout << "K_d,null = 0: joint speed over the last 4 s between " << b.joint_speed.tail(4000).minCoeff()
            << " and " << b.joint_speed.tail(4000).maxCoeff() << "\n";
  EXPECT_GT(b.joint_speed.tail(4000).maxCoeff(), 50.0 * a.joint_speed.tail(end / 10).maxCoeff());
}

// A poorly conditioned case (sigma(Jm) = 914, 141, 3 at q0; the position held, the target ellipsoid out of
// the nullspace's reach): the paper's law (NullspaceLaw::Projected, K_d,null = 2) diverges within 0.4 s,
// its nullspace acceleration Jm^+ Jm_dot qdot growing as qdot^2 / sigma_min(Jm). TaskPriority (the
// metric's damped least squares in the nullspace) keeps the position controller's error, bounded joint
// speeds (max 7.3 rad/s), and brings the distance down to its nearest minimum over the self-motions
// (4.104 -> 4.095), at rest after 10 s. The position error it adds (1.4e-3 m) is the double integrator's,
// O(dt qdot^2): 1.7e-4 m with dt = 1e-4.
TEST(AccelerationTracking, TaskPriorityNullspaceStaysBoundedWhereJmIsPoorlyConditioned) {
  const Robot robot = parse_planar_chain("n=4;length=4");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  const Eigen::Vector4d q0(0.1, 0.2, 0.3, 0.4), qd(1.2, -0.8, 0.9, 0.4);
  Reference ref;
  ref.M.push_back(test::state_at(provider, qd).M);
  ref.x.push_back(test::state_at(provider, q0).x);
  SimulationSettings sim;
  sim.dt = 1e-3;
  sim.steps = 10000;
  AccelerationSettings cfg;
  cfg.priority = Priority::Secondary;
  AccelerationTracking projected(provider.dimensions(), cfg);
  EXPECT_THROW(simulate(provider, projected, ref, q0, sim), ComputationError);
  cfg.nullspace = NullspaceLaw::TaskPriority;
  AccelerationTracking priority(provider.dimensions(), cfg);
  const Trajectory a = simulate(provider, priority, ref, q0, sim);
  PositionOnlyAcceleration position(1.0, 2.0);
  const Trajectory base = simulate(provider, position, ref, q0, sim);
  const int end = sim.steps;
  std::cout << "max |qdot| " << a.joint_speed.maxCoeff() << ", final " << a.joint_speed(end)
            << ", max position error " << a.position_error.maxCoeff() << ", distance " << a.distance(0)
            << " -> " << a.distance.minCoeff() << " (min), " << a.distance.maxCoeff() << " (max), "
            << a.distance(end) << "\n";
  EXPECT_LT((a.position_error - base.position_error).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT(a.joint_speed.maxCoeff(), 10.0);
  EXPECT_LT(a.joint_speed(end), 1e-3);
  EXPECT_LT(a.distance.maxCoeff(), a.distance(0) + 1e-3);
  EXPECT_LT(a.distance(end), a.distance(0) - 5e-3);
}

TEST(AccelerationTracking, RejectsANegativeNullspaceDamping) {
  AccelerationSettings cfg;
  cfg.priority = Priority::Secondary;
  cfg.nullspace_damping = -1.0;
  EXPECT_THROW(AccelerationTracking(Dimensions{4, 2, 2}, cfg), InvalidInput);
}

TEST(AccelerationTracking, RequiresTheDerivatives) {
  TrackingState s(Dimensions{4, 2, 0});
  s.Jm_dot.resize(0, 0);
  Target t;
  t.M = SymMatrix::Identity(2, 2);
  AccelerationTracking c(s.dims, AccelerationSettings{});
  Eigen::VectorXd qddot(4);
  EXPECT_THROW(c.compute(s, t, qddot), InvalidInput);
}

}  // namespace
}  // namespace manip::control

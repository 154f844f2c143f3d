// Velocity controllers: each formulation against its equation on hand-checked steps, the analytic
// gradients against finite differences, and the closed-loop properties of the stability section.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <vector>

#include "manip/control/robot_state.hpp"
#include "manip/control/simulation.hpp"
#include "manip/control/stack.hpp"
#include "manip/control/tasks.hpp"
#include "manip/control/velocity.hpp"
#include "manip/error.hpp"
#include "manip/spd/cholesky.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "manip/spd/stein.hpp"
#include "random_spd.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

// Mandel vector of a 2x2 symmetric matrix written out (Eq:MandelVector).
Eigen::Vector3d vec2(const Eigen::Matrix2d& s) { return {s(0, 0), s(1, 1), kSqrt2 * s(0, 1)}; }
// Lower-triangular entries column by column of a 2x2 matrix.
Eigen::Vector3d chol_vec2(const Eigen::Matrix2d& l) { return {l(0, 0), l(1, 0), l(1, 1)}; }
Eigen::Matrix2d mat2(const Eigen::Vector3d& v) {
  Eigen::Matrix2d s;
  s << v(0), v(2) / kSqrt2, v(2) / kSqrt2, v(1);
  return s;
}
Eigen::Matrix2d chol2(const Eigen::Matrix2d& m) { return Eigen::LLT<Eigen::Matrix2d>(m).matrixL(); }
// Log_M(X) = M^1/2 log(M^-1/2 X M^-1/2) M^1/2 through the principal square root (spd::log uses Cholesky).
Eigen::Matrix2d log_map(const Eigen::Matrix2d& m, const Eigen::Matrix2d& x) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m);
  const Eigen::Matrix2d s = es.operatorSqrt(), si = es.operatorInverseSqrt();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> inner(si * x * si);
  const Eigen::Matrix2d l = inner.eigenvectors() * inner.eigenvalues().array().log().matrix().asDiagonal() *
                            inner.eigenvectors().transpose();
  return s * l * s;
}

// A synthetic state: n = 5 joints, 2x2 ellipsoids, 2 task rows, random Jacobians.
struct Synthetic {
  Dimensions dims{5, 2, 2};
  TrackingState state{dims};
  Target target;
  explicit Synthetic(unsigned seed) {
    std::mt19937 rng(seed);
    state.q = Eigen::VectorXd::Random(5);
    state.M = manip::testing::random_spd(rng, 2, 5.0);
    state.Jm = Eigen::MatrixXd::Random(3, 5);
    state.x = Eigen::Vector2d(0.3, -0.2);
    state.Jx = Eigen::MatrixXd::Random(2, 5);
    target.M = manip::testing::random_spd(rng, 2, 8.0);
    target.x = Eigen::Vector2d(0.5, 0.1);
  }
};

TrackingSettings settings(Formulation f, Priority p) {
  TrackingSettings s;
  s.formulation = f;
  s.priority = p;
  s.damping.rule = Damping::Rule::None;
  return s;
}

TEST(ManipulabilityTracking, GeometricStepByHand) {
  // M = I, M_hat = diag(e^2, e^-1): Log_I(M_hat) = diag(2, -1), e = (2, -1, 0); Jm = [I 0] so qdot = K e.
  TrackingState s(Dimensions{4, 2, 0});
  s.Jm.setZero();
  s.Jm.leftCols(3).setIdentity();
  Target t;
  t.M = SymMatrix::Zero(2, 2);
  t.M(0, 0) = std::exp(2.0);
  t.M(1, 1) = std::exp(-1.0);
  TrackingSettings cfg = settings(Formulation::Geometric, Priority::Main);
  cfg.gain_M = Gain::scalar(0.5);
  ManipulabilityTracking c(s.dims, cfg);
  Eigen::VectorXd qdot(4);
  c.compute(s, t, qdot);
  EXPECT_LT((qdot - Eigen::Vector4d(1.0, -0.5, 0.0, 0.0)).norm(), 1e-12);
}

TEST(ManipulabilityTracking, EachFormulationMatchesItsEquation) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Synthetic sy(seed);
    const Eigen::Matrix2d m = sy.state.M, mh = sy.target.M;
    const Eigen::MatrixXd jm = sy.state.Jm;
    std::mt19937 rng(seed + 100);
    const Eigen::MatrixXd kfull = manip::testing::random_spd(rng, 3, 4.0);
    // Cholesky-Jacobian: columns dL/dq_k by central differences of the Cholesky factor along dM/dq_k.
    Eigen::MatrixXd jchol(3, 5);
    for (int k = 0; k < 5; ++k) {
      const Eigen::Matrix2d dm = mat2(jm.col(k));
      const double h = 1e-6;
      jchol.col(k) = (chol_vec2(chol2(m + h * dm)) - chol_vec2(chol2(m - h * dm))) / (2 * h);
    }
    const Eigen::Matrix2d dl = chol2(mh) - chol2(m);
    struct Case {
      Formulation f;
      Eigen::Vector3d e;
      Eigen::MatrixXd j;
    };
    const Case cases[] = {{Formulation::Geometric, vec2(log_map(m, mh)), jm},
                          {Formulation::Euclidean, vec2(mh - m), jm},
                          {Formulation::Cholesky, vec2(dl * dl.transpose()), jm},
                          {Formulation::CholeskyJacobian, chol_vec2(dl), jchol}};
    for (const Case& cs : cases) {
      for (Priority p : {Priority::Main, Priority::Secondary}) {
        TrackingSettings cfg = settings(cs.f, p);
        cfg.gain_M = Gain::full(kfull);
        cfg.gain_x = Gain::diagonal(Eigen::Vector2d(2.0, 3.0));
        ManipulabilityTracking c(sy.dims, cfg);
        Eigen::VectorXd qdot(5);
        c.compute(sy.state, sy.target, qdot);
        const Eigen::VectorXd vm = test::reference_pinv(cs.j) * (kfull * cs.e);
        Eigen::VectorXd expected = vm;
        if (p == Priority::Secondary) {
          const Eigen::MatrixXd px = test::reference_pinv(sy.state.Jx);
          const Eigen::Vector2d ex = Eigen::Vector2d(2.0, 3.0).cwiseProduct(sy.target.x - sy.state.x);
          expected = px * ex + (Eigen::MatrixXd::Identity(5, 5) - px * sy.state.Jx) * vm;
        }
        EXPECT_LT((qdot - expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + expected.norm()))
            << "seed " << seed << " formulation " << static_cast<int>(cs.f) << " priority "
            << static_cast<int>(p);
      }
    }
  }
}

// NullspaceLaw::ProjectedJacobian: qdot = Jx^+ K_x e_x + N (J N)^+ K_M e, N = I - Jx^+ Jx, for every
// formulation; with 5 joints and 2 task rows J N (3 x 5) has rank 3 = D~, with 4 joints rank 2 < D~ = 3.
TEST(ManipulabilityTracking, ProjectedJacobianLawMatchesItsEquation) {
  for (int joints : {5, 4}) {
    Synthetic sy(9);
    if (joints == 4) {
      const Robot robot = parse_planar_chain("n=4;length=1");
      test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
      sy.dims = provider.dimensions();
      sy.state = test::state_at(provider, Eigen::Vector4d(0.3, 0.8, -0.6, 1.1));
      sy.target.M = test::state_at(provider, Eigen::Vector4d(-0.2, 1.3, 0.4, -0.7)).M;
      sy.target.x = sy.state.x + Eigen::Vector2d(0.1, -0.05);
    }
    const Eigen::MatrixXd px = test::reference_pinv(sy.state.Jx);
    const Eigen::MatrixXd null = Eigen::MatrixXd::Identity(joints, joints) - px * sy.state.Jx;
    const Eigen::VectorXd ex = 2.0 * (sy.target.x - sy.state.x);
    for (Formulation f : {Formulation::Geometric, Formulation::Euclidean, Formulation::Cholesky,
                          Formulation::CholeskyJacobian}) {
      TrackingSettings cfg = settings(f, Priority::Secondary);
      cfg.gain_M = Gain::scalar(1.5);
      cfg.gain_x = Gain::scalar(2.0);
      ManipulabilityTracking projected(sy.dims, cfg);
      cfg.nullspace = NullspaceLaw::ProjectedJacobian;
      ManipulabilityTracking priority(sy.dims, cfg);
      Eigen::VectorXd a(joints), b(joints);
      projected.compute(sy.state, sy.target, a);
      priority.compute(sy.state, sy.target, b);
      // The formulation's Jacobian: Jm, or the Cholesky-factor Jacobian through spd::cholesky_derivative.
      Eigen::MatrixXd j = sy.state.Jm;
      if (f == Formulation::CholeskyJacobian) {
        for (int k = 0; k < joints; ++k) {
          const SymMatrix dm = mandel::mat(sy.state.Jm.col(k));
          j.col(k) = spd::cholesky_vec(spd::cholesky_derivative(spd::cholesky(sy.state.M), dm));
        }
      }
      const Eigen::VectorXd ke = 1.5 * Eigen::VectorXd(projected.error());
      const Eigen::VectorXd expected = px * ex + null * (test::reference_pinv(j * null, joints - 2) * ke);
      EXPECT_LT((b - expected).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + expected.norm()))
          << joints << " joints, formulation " << static_cast<int>(f);
      EXPECT_LT((sy.state.Jx * b - ex).norm(), 1e-9 * (1.0 + ex.norm()));  // the position task is kept
      EXPECT_EQ(priority.error(), projected.error());
    }
  }
}

TEST(ManipulabilityTracking, PostureObjectiveIsProjectedIntoTheManipulabilityNullspace) {
  Synthetic sy(7);
  TrackingSettings cfg = settings(Formulation::Geometric, Priority::Main);
  cfg.posture = Eigen::VectorXd::Zero(5);
  cfg.posture_gain = Eigen::VectorXd::Zero(5);
  cfg.posture_gain(0) = 3.0;  // Eq:ManipTrackNullspace experiment: only the first joint is held
  ManipulabilityTracking with(sy.dims, cfg);
  ManipulabilityTracking without(sy.dims, settings(Formulation::Geometric, Priority::Main));
  Eigen::VectorXd a(5), b(5);
  with.compute(sy.state, sy.target, a);
  without.compute(sy.state, sy.target, b);
  const Eigen::MatrixXd pm = test::reference_pinv(sy.state.Jm);
  const Eigen::VectorXd qn = cfg.posture_gain.cwiseProduct(cfg.posture - sy.state.q);
  EXPECT_LT((a - b - (Eigen::MatrixXd::Identity(5, 5) - pm * sy.state.Jm) * qn).norm(), 1e-9);
  EXPECT_LT((sy.state.Jm * (a - b)).norm(), 1e-9);  // no effect on the ellipsoid velocity
  EXPECT_GT((a - b).norm(), 1e-3);
}

TEST(ManipulabilityTracking, RejectsInconsistentInput) {
  Synthetic sy(3);
  EXPECT_THROW(
      ManipulabilityTracking(Dimensions{5, 2, 0}, settings(Formulation::Geometric, Priority::Secondary)),
      InvalidInput);
  TrackingSettings posture = settings(Formulation::Geometric, Priority::Main);
  posture.posture = Eigen::VectorXd::Zero(4);
  posture.posture_gain = Eigen::VectorXd::Ones(4);
  EXPECT_THROW(ManipulabilityTracking(sy.dims, posture), InvalidInput);
  ManipulabilityTracking c(sy.dims, settings(Formulation::Geometric, Priority::Secondary));
  Eigen::VectorXd qdot(5);
  Target no_x = sy.target;
  no_x.x.resize(0);
  EXPECT_THROW(c.compute(sy.state, no_x, qdot), InvalidInput);
  Target not_spd = sy.target;
  not_spd.M(0, 0) = -1.0;
  EXPECT_THROW(c.compute(sy.state, not_spd, qdot), InvalidInput);
  TrackingState nan_state = sy.state;
  nan_state.Jm(1, 1) = std::nan("");
  EXPECT_THROW(c.compute(nan_state, sy.target, qdot), InvalidInput);
}

// Central difference of a scalar function of q.
template <class F>
Eigen::VectorXd fd_gradient(F f, const Eigen::VectorXd& q, double h = 1e-6) {
  Eigen::VectorXd g(q.size());
  for (Eigen::Index k = 0; k < q.size(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    g(k) = (f(qp) - f(qm)) / (2 * h);
  }
  return g;
}

TEST(GradientTask, AnalyticGradientsMatchFiniteDifferences) {
  const Robot robot = parse_planar_chain("n=4;length=1");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  std::mt19937 rng(11);
  const Eigen::Vector2d u = Eigen::Vector2d(1.0, 2.0).normalized();
  const auto ellipsoid = [&](const Eigen::VectorXd& q) { return test::state_at(provider, q).M; };
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = test::random_q(4, rng, 2.5);
    const Eigen::VectorXd qd = test::random_q(4, rng, 2.5);
    const TrackingState s = test::state_at(provider, q);
    Target t;
    t.M = ellipsoid(qd);
    t.direction = Eigen::Vector2d(1.0, 2.0);
    const SymMatrix mh = t.M;
    const struct {
      Objective objective;
      std::function<double(const SymMatrix&)> value;
      double sign;
    } cases[] = {
        {Objective::SteinDivergence, [&](const SymMatrix& m) { return spd::stein_divergence(mh, m); }, -1.0},
        {Objective::Volume, [](const SymMatrix& m) { return std::sqrt(m.determinant()); }, 1.0},
        {Objective::LogVolume, [](const SymMatrix& m) { return std::log(m.determinant()); }, 1.0},
        {Objective::CompatibilityIndex,
         [&](const SymMatrix& m) { return 1.0 / std::sqrt(u.dot(Eigen::Matrix2d(m).inverse() * u)); }, 1.0},
    };
    ManipulabilitySpec spec;
    spec.tips = {"ee"};
    spec.rows = {0, 1};
    StackState at_q(robot);
    at_q.update(q, Eigen::VectorXd::Zero(4));
    for (const auto& cs : cases) {
      // The gradient task of the stacks: e = s grad f, value f, command alpha e (J = I).
      GradientTask task("f", robot, spec, cs.objective, 0.7);
      TaskTarget tt;
      tt.M = t.M;
      tt.direction = t.direction;
      task.compute(at_q, tt);
      Eigen::VectorXd qdot(4);
      task.command(at_q, tt, qdot);
      const Eigen::VectorXd fd =
          fd_gradient([&](const Eigen::VectorXd& qq) { return cs.value(ellipsoid(qq)); }, q);
      EXPECT_LT((cs.sign * task.error() - fd).norm(), 1e-5 * (1.0 + fd.norm()))
          << static_cast<int>(cs.objective);
      EXPECT_NEAR(task.value()(0), cs.value(s.M), 1e-9 * (1.0 + std::abs(cs.value(s.M))));
      EXPECT_LT((qdot - cs.sign * 0.7 * fd).norm(), 1e-5 * (1.0 + fd.norm()));  // Eq:GradientFormulation
      EXPECT_EQ(task.jacobian(), Eigen::MatrixXd::Identity(4, 4));
    }
  }
}

// The Stein baseline in the nullspace of the position task as manip-track's stack (position task, then the
// gradient task, undamped) on a 5-link planar arm, against Eq:GradientFormulation written out.
TEST(GradientTask, SecondaryStepMatchesEquation) {
  const Robot robot = parse_planar_chain("n=5;length=5");
  ManipulabilitySpec spec;
  spec.tips = {"ee"};
  spec.rows = {0, 1};
  std::mt19937 rng(5);
  const Eigen::VectorXd q = test::random_q(5, rng, 2.0);
  RobotStateProvider provider(robot, spec);
  TrackingState state(provider.dimensions());
  provider.update(q, Eigen::VectorXd::Zero(5), false, state);
  const SymMatrix m_hat = manip::testing::random_spd(rng, 2, 8.0);
  const Eigen::Vector2d x_hat = state.x + Eigen::Vector2d(0.2, -0.1);
  StackSettings settings;
  settings.damping = Damping{Damping::Rule::None};
  Stack stack(robot, settings);
  stack.add(std::make_unique<PositionTask>("x", robot, robot.body_index("ee"), std::vector<int>{0, 1},
                                           Gain::scalar(2.0)),
            0);
  stack.add(std::make_unique<GradientTask>("f", robot, spec, Objective::SteinDivergence, 0.5), 1);
  std::vector<TaskTarget> targets(2);
  targets[0].value = x_hat;
  targets[1].M = m_hat;
  Eigen::VectorXd qdot(5);
  stack.solve(q, Eigen::VectorXd::Zero(5), targets, qdot);
  const Eigen::Matrix2d g = Eigen::Matrix2d(0.5 * (state.M + m_hat)).inverse() / 2 -
                            Eigen::Matrix2d(state.M).inverse() / 2;  // gradient of Eq:SteinDiv w.r.t. M
  const Eigen::VectorXd grad = state.Jm.transpose() * vec2(g);
  const Eigen::MatrixXd px = test::reference_pinv(state.Jx);
  const Eigen::VectorXd expected =
      px * (2.0 * (x_hat - state.x)) - (Eigen::MatrixXd::Identity(5, 5) - px * state.Jx) * (0.5 * grad);
  EXPECT_LT((qdot - expected).norm(), 1e-9 * (1.0 + expected.norm()));
}

// d(M_t, M_hat) = d0 exp(-k t) for Mdot = k Log_M(M_hat) (Eq:ManipDynSys, Eq:LyapDeriv with V = d^2),
// which holds while Jm has full row rank (at least D~ joints, away from singularities) so Jm Jm^+ = I.
// Checked (1) instantaneously, d/dt d = -k d along the commanded qdot, at random configurations and random
// SPD targets, and (2) in closed loop over 0.25 s (d falls by e^-0.5) towards nearby reachable targets.
void expect_exponential_decay(const Robot& robot, const std::string& tip, std::vector<int> rows,
                              unsigned seed) {
  test::VelocityEllipsoidProvider provider(robot, tip, rows, {});
  const int n = robot.num_joints(), dim = static_cast<int>(rows.size());
  std::mt19937 rng(seed);
  const double k = 2.0, dt = 2.5e-4;
  TrackingSettings cfg;
  cfg.gain_M = Gain::scalar(k);
  cfg.damping = {Damping::Rule::Adaptive, 1e-3, 1e-4};
  ManipulabilityTracking c(provider.dimensions(), cfg);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::random_q(n, rng, 2.5);
    const TrackingState s = test::state_at(provider, q);
    Target t;
    t.M = manip::testing::random_spd(rng, dim, 20.0) * s.M.trace() / dim;
    Eigen::VectorXd qdot(n);
    c.compute(s, t, qdot);
    const double h = 1e-6;
    const double rate = (spd::distance(test::state_at(provider, q + h * qdot).M, t.M) -
                         spd::distance(test::state_at(provider, q - h * qdot).M, t.M)) /
                        (2 * h);
    const double d = spd::distance(s.M, t.M);
    EXPECT_NEAR(rate, -k * d, 1e-4 * (1.0 + d)) << "seed " << seed << " trial " << trial;
  }
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q0 = test::random_q(n, rng, 2.0);
    const Eigen::VectorXd qd = q0 + test::random_q(n, rng, 0.5);
    Reference ref;
    ref.M.push_back(test::state_at(provider, qd).M);
    SimulationSettings sim;
    sim.dt = dt;
    sim.steps = 1000;
    const Trajectory tr = simulate(provider, c, ref, q0, sim);
    const double d0 = tr.distance(0);
    ASSERT_GT(d0, 0.05);
    for (int i = 200; i <= sim.steps; i += 200)
      EXPECT_NEAR(tr.distance(i), d0 * std::exp(-k * i * dt), 0.03 * d0)
          << "seed " << seed << " trial " << trial << " step " << i;
  }
}

TEST(ManipulabilityTracking, DistanceDecaysAtThePredictedExponentialRatePlanar) {
  expect_exponential_decay(parse_planar_chain("n=4;length=4"), "ee", {0, 1}, 21);
}

TEST(ManipulabilityTracking, DistanceDecaysAtThePredictedExponentialRatePanda) {
  const Robot panda = Robot::from_urdf_file(test::control_robot_path("panda.urdf"));
  expect_exponential_decay(panda, "panda_hand_tcp", {0, 1, 2}, 22);
}

// With Jx of full row rank, Jx (I - Jx^+ Jx) = 0: the manipulability term cannot move the task, so every
// nullspace variant's position error follows the position-only controller's (up to the Euler step).
// (The projected minimum-norm manipulability velocity is not a descent direction of the distance in
// general, so only the position is compared.)
// The nullspace scenario: a 6-DoF planar arm (links of 1) moves its tip by (0.3, -0.2) with K_x = 5 while
// tracking the ellipsoid of another configuration, 1.5 s at dt = 1 ms.
struct NullspaceCase {
  Robot robot = parse_planar_chain("n=6;length=1");
  test::VelocityEllipsoidProvider provider{robot, "ee", {0, 1}, {0, 1}};
  Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.4, 0.6, -0.8, 0.9, 0.3, -0.5).finished();
  Reference ref;
  SimulationSettings sim;
  NullspaceCase() {
    const Eigen::VectorXd qd = (Eigen::VectorXd(6) << 0.2, 0.9, -0.4, 0.6, 0.5, -0.2).finished();
    ref.M.push_back(test::state_at(provider, qd).M);
    ref.x.push_back(test::state_at(provider, q0).x + Eigen::Vector2d(0.3, -0.2));
    sim.dt = 1e-3;
    sim.steps = 1500;
  }
  Trajectory run(Controller& c) { return simulate(provider, c, ref, q0, sim); }
  static TrackingSettings secondary(Formulation f, NullspaceLaw law) {
    TrackingSettings cfg;
    cfg.formulation = f;
    cfg.priority = Priority::Secondary;
    cfg.nullspace = law;
    cfg.gain_x = Gain::scalar(5.0);
    return cfg;
  }
};

TEST(Nullspace, VariantsKeepThePositionErrorAtThePositionControllersLevel) {
  NullspaceCase nc;
  test::VelocityEllipsoidProvider& provider = nc.provider;
  const Reference& ref = nc.ref;
  const SimulationSettings& sim = nc.sim;
  // The reference level of the position error: qdot = Jx^+ K_x (x_hat - x), the nullspace controllers'
  // first term with their damping.
  test::PositionLaw position(provider.dimensions(), Gain::scalar(5.0), Damping{});
  const Trajectory base = nc.run(position);
  ASSERT_LT(base.position_error(sim.steps), 1e-2 * base.position_error(0));
  // At every sample of its own run, the task velocity Jx qdot equals the position controller's K_x e (the
  // exact statement); in closed loop the error follows the position-only run up to the Euler drift of the
  // nullspace motion (joint speeds reach 40 rad/s for the geometric variant here): within 0.1 for a reach
  // of 6, where an unprojected manipulability term moves the tip by O(1).
  const auto check = [&](Controller& c, const char* name, bool closed_loop) {
    const Trajectory tr = nc.run(c);
    for (int i = 0; i <= sim.steps; i += 50) {
      const TrackingState s = test::state_at(provider, tr.q.col(i));
      Target t;
      t.M = ref.M[0];
      t.x = ref.x[0];
      Eigen::VectorXd qdot(6);
      c.compute(s, t, qdot);
      EXPECT_LT((s.Jx * qdot - 5.0 * (t.x - s.x)).norm(), 1e-6 * (1.0 + qdot.norm()))
          << name << " sample " << i;
    }
    if (closed_loop) {
      const double deviation = (tr.position_error - base.position_error).cwiseAbs().maxCoeff();
      EXPECT_LT(deviation, 0.1) << name << " max joint speed " << tr.joint_speed.maxCoeff();
    }
    EXPECT_GT((tr.q - base.q).cwiseAbs().maxCoeff(), 1e-2) << name;  // the nullspace term did act
  };
  for (Formulation f : {Formulation::Geometric, Formulation::Euclidean, Formulation::Cholesky,
                        Formulation::CholeskyJacobian}) {
    ManipulabilityTracking c(provider.dimensions(), NullspaceCase::secondary(f, NullspaceLaw::Projected));
    // The Euclidean and Cholesky baselines reach 140-170 rad/s here (the paper's "sudden changes"):
    // their Euler steps drift more, so only the per-sample property is asserted for them.
    check(c, "tracking", f == Formulation::Geometric);
    // The task-priority law asks the nullspace for all of K_M e: J N is poorly conditioned here and it
    // reaches 890 rad/s (the Euler steps then move the tip), so only the per-sample property holds.
    ManipulabilityTracking p(provider.dimensions(),
                             NullspaceCase::secondary(f, NullspaceLaw::ProjectedJacobian));
    check(p, "task priority", false);
  }
  test::GradientLaw stein(provider.dimensions(), Objective::SteinDivergence, true, 1.0, Gain::scalar(5.0),
                          Damping{});
  check(stein, "stein gradient", true);
}

// A 4-DoF planar arm tracking the ellipsoid of configuration qd for 5 s at dt = 10 ms; the redundancy
// resolution holds the initial tip position with K_x = 10 (the setting of Tab:TrackingDistances).
struct HoldTipCase {
  Robot robot;
  test::VelocityEllipsoidProvider provider;
  Reference ref;
  SimulationSettings sim;
  HoldTipCase(const char* model, const Eigen::Vector4d& qd)
      : robot(parse_planar_chain(model)), provider(robot, "ee", {0, 1}, {0, 1}) {
    ref.M.push_back(test::state_at(provider, qd).M);
    sim.dt = 1e-2;
    sim.steps = 500;
    sim.hold_initial_position = true;
  }
  Trajectory run(Controller& c, const Eigen::Vector4d& q0) { return simulate(provider, c, ref, q0, sim); }
  static TrackingSettings redundancy(NullspaceLaw law) {
    TrackingSettings cfg;
    cfg.priority = Priority::Secondary;
    cfg.nullspace = law;
    cfg.gain_x = Gain::scalar(10.0);
    return cfg;
  }
};

// NullspaceLaw::ProjectedJacobian against the paper's law on a 4-DoF planar arm (links of 1) holding its tip:
// the paper's law drives the manipulability Jacobian into a singularity (sigma_min(Jm) falls from 0.44 to
// 1e-4), where J^+ amplifies e up to the damping's bound, and stalls at d = 1.60; the task-priority law
// keeps Jm well conditioned, moves slower and ends closer. (On other configurations it is the other way
// round: asking the nullspace for all of K_M e, the task-priority law is usually the faster one.)
TEST(Nullspace, TaskPriorityLawAvoidsTheSpeedsOfThePapersLawNearAManipulabilitySingularity) {
  HoldTipCase hc("n=4;length=1", Eigen::Vector4d(-0.346507, 1.39195, 1.51379, 0.0907627));
  const Eigen::Vector4d q0(-0.213976, 2.19564, 1.07985, -2.036);
  ManipulabilityTracking paper(hc.provider.dimensions(), HoldTipCase::redundancy(NullspaceLaw::Projected));
  ManipulabilityTracking priority(hc.provider.dimensions(),
                                  HoldTipCase::redundancy(NullspaceLaw::ProjectedJacobian));
  const Trajectory a = hc.run(paper, q0), b = hc.run(priority, q0);
  const int end = hc.sim.steps;
  std::cout << "paper's law: max |qdot| " << a.joint_speed.maxCoeff() << " rad/s, d " << a.distance(0)
            << " -> " << a.distance(end) << ", max position error " << a.position_error.maxCoeff()
            << "; task priority: " << b.joint_speed.maxCoeff() << " rad/s, d -> " << b.distance(end) << ", "
            << b.position_error.maxCoeff() << "\n";
  EXPECT_LT(b.position_error.maxCoeff(), 0.005);  // links of 1: a reach of 4
  EXPECT_LT(b.position_error(end), 1e-6);
  EXPECT_LT(b.distance(end), 0.4 * b.distance(0));
  EXPECT_LT(b.distance(end), 0.5 * a.distance(end));
  EXPECT_LT(b.joint_speed.maxCoeff(), 0.5 * a.joint_speed.maxCoeff());
}

// Table Tab:TrackingDistances shape on the 4-DoF planar arm (links of length 4; the paper does not give its
// configurations): the main task reaches a much smaller distance than the redundancy resolution, which keeps
// the tip still.
TEST(Tracking, PaperTableShapeMainTaskVersusRedundancyResolution) {
  HoldTipCase hc("n=4;length=4", Eigen::Vector4d(-M_PI / 6, M_PI / 3, M_PI / 2, -M_PI / 2));
  const Eigen::Vector4d q0(M_PI / 2, -M_PI / 6, -M_PI / 4, -M_PI / 4);
  const SimulationSettings& sim = hc.sim;
  ManipulabilityTracking main_task(hc.provider.dimensions(), TrackingSettings{});
  ManipulabilityTracking redundancy(hc.provider.dimensions(),
                                    HoldTipCase::redundancy(NullspaceLaw::Projected));
  const Trajectory a = hc.run(main_task, q0);
  const Trajectory b = hc.run(redundancy, q0);
  std::cout << "main task " << a.distance(0) << " -> " << a.distance(sim.steps) << ", redundancy resolution "
            << b.distance(0) << " -> " << b.distance(sim.steps) << "\n";
  EXPECT_LT(a.distance(sim.steps), 0.05 * a.distance(0));
  EXPECT_LT(b.distance(sim.steps), b.distance(0));
  EXPECT_GT(b.distance(sim.steps), 10.0 * a.distance(sim.steps));
  EXPECT_LT(b.position_error.maxCoeff(), 0.05);              // links of 4: a reach of 16
  EXPECT_GT((a.x.col(sim.steps) - a.x.col(0)).norm(), 1.0);  // the main task moves the tip
}

TEST(Singularity, DampingKeepsStepsFiniteAndSingularEllipsoidsAreRejected) {
  const Robot robot = parse_planar_chain("n=4;length=1");
  test::VelocityEllipsoidProvider provider(robot, "ee", {0, 1}, {0, 1});
  Target t;
  t.M = test::state_at(provider, Eigen::Vector4d(0.1, 1.0, 1.0, 0.5)).M;
  t.x = Eigen::Vector2d(1.0, 1.0);
  const TrackingState near = test::state_at(provider, Eigen::Vector4d(0.2, 1e-3, -1e-3, 1e-3));
  for (Priority p : {Priority::Main, Priority::Secondary}) {
    TrackingSettings cfg;
    cfg.priority = p;
    ManipulabilityTracking damped(provider.dimensions(), cfg);
    cfg.damping.rule = Damping::Rule::None;
    ManipulabilityTracking undamped(provider.dimensions(), cfg);
    Eigen::VectorXd a(4), b(4);
    damped.compute(near, t, a);
    undamped.compute(near, t, b);
    EXPECT_TRUE(a.allFinite());
    EXPECT_LT(a.norm(), 0.2 * b.norm());  // damping bounds what the pseudo-inverse would amplify
  }
  const TrackingState stretched = test::state_at(provider, Eigen::Vector4d::Zero());  // M has rank 1
  ManipulabilityTracking c(provider.dimensions(), TrackingSettings{});
  Eigen::VectorXd qdot(4);
  EXPECT_THROW(c.compute(stretched, t, qdot), InvalidInput);
}

}  // namespace
}  // namespace manip::control

// The acceleration stack (acceleration_stack.hpp): every task's task velocity J qdot and drift Jdot qdot
// against central finite differences on the Panda; the hierarchy in acceleration (a lower level never
// disturbs a higher one); the stack of AccelerationTracking's laws against that controller, commands and
// trajectories, on a planar arm and the Panda; no allocation per step.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <iostream>
#include <memory>
#include <random>

#include "counting_allocator.hpp"
#include "manip/control/acceleration.hpp"
#include "manip/control/acceleration_stack.hpp"
#include "manip/control/robot_state.hpp"
#include "manip/control/simulation.hpp"
#include "manip/control/tasks.hpp"
#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace acceleration_stack_test {

Robot panda_robot() { return Robot::from_urdf_file(test::control_robot_path("panda.urdf")); }

struct Rates {
  Eigen::VectorXd value, velocity, drift;
  Eigen::MatrixXd jacobian;
};

// The task at (q, qdot) on a fresh state.
Rates rates_at(Task& task, const Robot& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) {
  StackState state(robot);
  state.update(q, qdot);
  task.measure(state);
  task.measure_rates(state);
  return {task.value(), task.task_velocity(), task.drift(), task.jacobian()};
}

// J qdot against the central difference of the value along q + t qdot (orientations: of the rotation, as
// the angular velocity), and Jdot qdot against that of J(q + t qdot) qdot.
void expect_rates_match_differences(Task& task, const Robot& robot, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& qdot, bool orientation = false) {
  const Rates r = rates_at(task, robot, q, qdot);
  const double h = 1e-6;
  const Rates p = rates_at(task, robot, q + h * qdot, qdot), m = rates_at(task, robot, q - h * qdot, qdot);
  Eigen::VectorXd velocity;
  if (orientation) {
    const auto rotation = [](const Eigen::VectorXd& v) {
      return Eigen::Quaterniond(v(0), v(1), v(2), v(3)).toRotationMatrix();
    };
    const Eigen::AngleAxisd step(rotation(p.value) * rotation(m.value).transpose());
    velocity = step.angle() * step.axis() / (2 * h);
  } else {
    velocity = (p.value - m.value) / (2 * h);
  }
  const Eigen::VectorXd drift = (p.jacobian * qdot - m.jacobian * qdot) / (2 * h);
  EXPECT_LT((r.velocity - velocity).norm(), 1e-6 * (1.0 + velocity.norm())) << task.name();
  EXPECT_LT((r.velocity - r.jacobian * qdot).norm(), 1e-12 * (1.0 + velocity.norm())) << task.name();
  EXPECT_LT((r.drift - drift).norm(), 1e-6 * (1.0 + drift.norm())) << task.name();
  EXPECT_GT(drift.norm() + velocity.norm(), 0.0) << task.name();
}

TEST(AccelerationStackTasks, VelocityAndDriftMatchFiniteDifferencesOnThePanda) {
  const Robot robot = panda_robot();
  const int tip = robot.body_index("panda_hand_tcp"), link5 = robot.body_index("panda_link5");
  std::mt19937 rng(21);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = test::random_q(7, rng, 2.0), qdot = test::random_q(7, rng, 1.0);
    PositionTask position("tip", robot, tip, {0, 1, 2}, Gain::scalar(1.0));
    PositionTask rows("rows", robot, link5, {2, 0}, Gain::scalar(1.0));
    PositionTask com("com", robot, kCenterOfMass, {0, 1, 2}, Gain::scalar(1.0));
    RelativePositionTask relative("relative", robot, tip, link5, {0, 1, 2}, Gain::scalar(1.0));
    OrientationTask orientation("orientation", robot, tip, Gain::scalar(1.0));
    ManipulabilitySpec spec;
    spec.tips = {"panda_hand_tcp"};
    ManipulabilityTask ellipsoid("M", robot, spec, Formulation::Geometric, Gain::scalar(1.0));
    ManipulabilitySpec force = spec;
    force.type = ManipulabilityType::Force;
    force.rows = {0, 1, 2};
    ManipulabilityTask force_ellipsoid("F", robot, force, Formulation::Geometric, Gain::scalar(1.0));
    PostureTask posture("q", 7, {1, 4, 6}, Gain::scalar(1.0), 0.3);
    for (Task* task : std::initializer_list<Task*>{&position, &rows, &com, &relative, &ellipsoid,
                                                   &force_ellipsoid, &posture})
      expect_rates_match_differences(*task, robot, q, qdot);
    expect_rates_match_differences(orientation, robot, q, qdot, true);
  }
}

TEST(AccelerationStackTasks, TasksWithoutAnAccelerationLevelAreRefused) {
  const Robot robot = panda_robot();
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  ManipulabilityTask chol("chol", robot, spec, Formulation::CholeskyJacobian, Gain::scalar(1.0));
  GradientTask gradient("volume", robot, spec, Objective::Volume, 1.0);
  StackState state(robot);
  state.update(Eigen::VectorXd::Constant(7, 0.3), Eigen::VectorXd::Zero(7));
  chol.measure(state);
  gradient.measure(state);
  EXPECT_THROW(chol.measure_rates(state), InvalidInput);
  EXPECT_THROW(gradient.measure_rates(state), InvalidInput);
}

// The metric of a manipulability task: |W vec(U)| = |U|_M = |M^-1/2 U M^-1/2|_F (Eq:SPDdist).
TEST(AccelerationStackTasks, ManipulabilityMetricIsTheAffineInvariantOne) {
  const Robot robot = panda_robot();
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  spec.rows = {0, 1, 2};
  ManipulabilityTask task("M", robot, spec, Formulation::Geometric, Gain::scalar(1.0));
  StackState state(robot);
  Eigen::VectorXd q(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  state.update(q, Eigen::VectorXd::Zero(7));
  task.measure(state);
  const SymMatrix isqrt = spd::sym_pow(task.manipulability(), -0.5);
  std::mt19937 rng(4);
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(6, 2);
  u.col(0) = test::random_q(6, rng, 1.0);
  u.col(1) = test::random_q(6, rng, 1.0);
  Eigen::MatrixXd w = u;
  task.weigh(w);
  for (int k = 0; k < 2; ++k) {
    const SymMatrix whitened = isqrt * mandel::mat(u.col(k)) * isqrt;
    EXPECT_NEAR(w.col(k).norm(), whitened.norm(), 1e-10 * whitened.norm());
  }
}

// A position task, the Panda's 6x6 ellipsoid below it and a posture below both: level 1 gets its command
// exactly (J_1 qddot = a_1), and the posture (which moves what the two leave free, the last joint) does not
// change J_2 qddot (TaskPriority, where level 2 is the least squares the posture must not disturb; K_d,null
// acts at the lowest level, so the two-level reference has none).
TEST(AccelerationStack, LowerLevelsDoNotDisturbHigherOnesInAcceleration) {
  const Robot robot = panda_robot();
  const int tip = robot.body_index("panda_hand_tcp");
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  std::mt19937 rng(8);
  Eigen::VectorXd q(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  const Eigen::VectorXd qdot = test::random_q(7, rng, 0.5);
  Eigen::VectorXd qd = q + test::random_q(7, rng, 0.3);
  const SymMatrix m_hat = manipulability(robot, spec, qd);
  for (const auto law : {NullspaceLaw::Projected, NullspaceLaw::TaskPriority}) {
    const auto make = [&](bool posture, double nullspace_damping) {
      AccelerationStackSettings settings;
      settings.law = law;
      settings.damping.rule = Damping::Rule::None;
      // Above the Gram matrices' resolution (~1e-8 sigma_max, pseudo_inverse.hpp): J_2 N_1 has rank 3, not
      // its bound 4 (the last joint moves neither the tip nor its ellipsoid), and the default 1e-9 would
      // keep a rounding-level direction.
      settings.damping.rank_tolerance = 1e-6;
      settings.nullspace_damping = nullspace_damping;
      auto stack = std::make_unique<AccelerationStack>(robot, settings);
      stack->add(
          std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(4.0)), 0,
          Gain::scalar(3.0));
      stack->add(
          std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(2.0)),
          1);
      if (posture)
        stack->add(
            std::make_unique<PostureTask>("q", 7, std::vector<int>{0, 1, 2, 3, 4, 5, 6}, Gain::scalar(5.0)),
            2);
      return stack;
    };
    std::vector<AccelerationTarget> targets(3);
    targets[0].task.value = Eigen::Vector3d(0.4, 0.1, 0.5);
    targets[0].task.velocity = Eigen::Vector3d(0.1, 0.0, -0.2);
    targets[0].acceleration = Eigen::Vector3d(0.3, -0.1, 0.0);
    targets[1].task.M = m_hat;
    targets[2].task.value = qd;
    auto three = make(true, 2.0);
    auto two = make(false, 0.0);
    Eigen::VectorXd a3(7), a2(7);
    three->solve(q, qdot, targets, a3);
    two->solve(q, qdot, {targets[0], targets[1]}, a2);
    const Eigen::MatrixXd& jx = three->task(0).jacobian();
    const Eigen::VectorXd ax = three->command(0);
    EXPECT_LT((jx * a3 - ax).norm(), 1e-9 * (1.0 + ax.norm())) << static_cast<int>(law);
    EXPECT_LT((jx * a2 - ax).norm(), 1e-9 * (1.0 + ax.norm())) << static_cast<int>(law);
    EXPECT_GT((a3 - a2).norm(), 1e-3 * a2.norm()) << static_cast<int>(law);  // the posture does act
    if (law == NullspaceLaw::TaskPriority) {
      const Eigen::MatrixXd& jm = three->task(1).jacobian();
      EXPECT_LT((jm * (a3 - a2)).norm(), 1e-9 * (1.0 + (jm * a2).norm()));
    }
  }
}

// AccelerationTracking's laws as stacks: Main = the ellipsoid alone; Secondary = the position task, then
// the ellipsoid (Projected, or TaskPriority in the metric at M), K_d,null at the lower level. The class
// solves through the same AccelerationLevels; what this compares is the tasks' J, J qdot, Jdot qdot, commands
// and metric against the provider's state and the class's own (before the class used it, the stack matched
// its former solver to 9e-15 in q and 4e-14 in qdot over these runs). The settings of the CLI's acceleration
// order: its default gains and the Adaptive damping (track_scenario.cpp).
struct Case {
  Priority priority;
  NullspaceLaw law;
};

std::unique_ptr<AccelerationStack> stack_of(const Robot& robot, const ManipulabilitySpec& spec,
                                            const RobotStateProvider& provider,
                                            const AccelerationSettings& cfg, double dt) {
  AccelerationStackSettings settings;
  settings.law = cfg.nullspace;
  settings.damping = cfg.damping;
  settings.nullspace_damping = cfg.nullspace_damping;
  settings.dt = dt;
  auto stack = std::make_unique<AccelerationStack>(robot, settings);
  int priority = 0;
  if (cfg.priority == Priority::Secondary) {
    std::vector<int> rows;
    for (const int i : provider.position_rows()) rows.push_back(spec.rows[static_cast<std::size_t>(i)]);
    stack->add(std::make_unique<PositionTask>("x", robot, robot.body_index(spec.tips.front()), rows,
                                              cfg.stiffness_x),
               priority++, cfg.damping_x);
  }
  stack->add(std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, cfg.stiffness_M),
             priority, cfg.damping_M);
  return stack;
}

// The stack's targets of a controller's target (the position task first with Secondary).
std::vector<AccelerationTarget> targets_of(const Target& target, Priority priority) {
  std::vector<AccelerationTarget> targets;
  if (priority == Priority::Secondary) {
    AccelerationTarget x;
    x.task.value = target.x;
    x.task.velocity = target.x_dot;
    x.acceleration = target.x_ddot;
    targets.push_back(x);
  }
  AccelerationTarget m;
  m.task.M = target.M;
  if (target.M_dot.size() > 0) m.task.velocity = mandel::vec(target.M_dot);
  targets.push_back(m);
  return targets;
}

void expect_stack_reproduces_controller(const Robot& robot, const ManipulabilitySpec& spec,
                                        const Eigen::VectorXd& q0, const Eigen::VectorXd& qd, int steps,
                                        unsigned seed) {
  RobotStateProvider provider(robot, spec);
  const Dimensions dims = provider.dimensions();
  const int n = dims.joints;
  std::mt19937 rng(seed);
  for (const Case c :
       {Case{Priority::Main, NullspaceLaw::Projected}, Case{Priority::Secondary, NullspaceLaw::Projected},
        Case{Priority::Secondary, NullspaceLaw::TaskPriority}}) {
    const std::string name = std::string(c.priority == Priority::Main ? "Main" : "Secondary") +
                             (c.law == NullspaceLaw::Projected ? " projected" : " task-priority");
    AccelerationSettings cfg;
    cfg.priority = c.priority;
    cfg.nullspace = c.law;
    AccelerationTracking controller(dims, cfg);
    const double dt = 1e-3;
    auto stack = stack_of(robot, spec, provider, cfg, dt);
    // Commands at random states, with every feed-forward.
    for (int trial = 0; trial < 3; ++trial) {
      TrackingState state(dims);
      const Eigen::VectorXd q = q0 + test::random_q(n, rng, 0.5), qdot = test::random_q(n, rng, 1.0);
      provider.update(q, qdot, true, state);
      Target target;
      target.M = test::state_at(provider, qd).M;
      target.M_dot = SymMatrix::Identity(dims.dim, dims.dim) * 0.2;
      if (c.priority == Priority::Secondary) {
        target.x = state.x + Eigen::VectorXd::Constant(dims.task_rows, 0.05);
        target.x_dot = Eigen::VectorXd::Constant(dims.task_rows, -0.1);
        target.x_ddot = Eigen::VectorXd::Constant(dims.task_rows, 0.2);
      }
      Eigen::VectorXd expected(n), qddot(n);
      controller.compute(state, target, expected);
      stack->solve(q, qdot, targets_of(target, c.priority), qddot);
      EXPECT_LT((qddot - expected).norm(), 1e-10 * (1.0 + expected.norm())) << name << " trial " << trial;
    }
    // Trajectories of the double integrator from rest, the position held at x(q0).
    Reference reference;
    reference.M.push_back(test::state_at(provider, qd).M);
    SimulationSettings sim;
    sim.dt = dt;
    sim.steps = steps;
    sim.hold_initial_position = c.priority == Priority::Secondary;
    const Trajectory expected = simulate(provider, controller, reference, q0, sim);
    std::vector<AccelerationReference> references(static_cast<std::size_t>(stack->num_tasks()));
    references.back().samples.resize(1);
    references.back().samples.front().task.M = reference.M.front();
    const StackTrajectory actual = simulate(*stack, references, q0, steps);
    std::cout << name << ": max |q - q_stack| " << (actual.q - expected.q).cwiseAbs().maxCoeff()
              << ", max |qdot - qdot_stack| " << (actual.qdot - expected.qdot).cwiseAbs().maxCoeff()
              << ", distance " << expected.distance(0) << " -> " << expected.distance(steps) << "\n";
    EXPECT_LT((actual.q - expected.q).cwiseAbs().maxCoeff(), 1e-10) << name;
    EXPECT_LT((actual.qdot - expected.qdot).cwiseAbs().maxCoeff(), 1e-10) << name;
    EXPECT_GT((expected.q.col(steps) - q0).norm(), 1e-3) << name;  // the robot moved
    EXPECT_LT(expected.distance(steps), expected.distance(0)) << name;
  }
}

TEST(AccelerationStack, ReproducesAccelerationTrackingOnAPlanarArm) {
  const Robot robot = parse_planar_chain("n=6;length=1");
  ManipulabilitySpec spec;
  spec.tips = {"ee"};
  spec.rows = {0, 1};
  Eigen::VectorXd q0(6), qd(6);
  q0 << -1.45334, -0.30106, -0.900143, -0.934927, -1.67113, 0.677586;
  qd << 0.426411, 0.567771, -1.9405, 2.46969, -0.1854, -2.31456;
  expect_stack_reproduces_controller(robot, spec, q0, qd, 2000, 31);
}

TEST(AccelerationStack, ReproducesAccelerationTrackingOnThePanda) {
  const Robot robot = panda_robot();
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  Eigen::VectorXd q0(7), qd(7);
  q0 << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  qd << -0.2, 0.3, -0.1, -1.6, 0.3, 1.4, 0.2;
  expect_stack_reproduces_controller(robot, spec, q0, qd, 1000, 32);
}

// The double integrator honours the stack's velocity limits on every integrated velocity, and a task
// without a reference holds its value at q0.
TEST(AccelerationStack, SimulationHonoursVelocityLimitsAndHoldsUnreferencedTasks) {
  const Robot robot = panda_robot();
  const int tip = robot.body_index("panda_hand_tcp");
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  AccelerationStackSettings settings;
  settings.dt = 1e-2;
  settings.limits.velocity = Eigen::VectorXd::Constant(7, 0.2);
  AccelerationStack stack(robot, settings);
  stack.add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(25.0)), 0,
            Gain::scalar(10.0));
  stack.add(
      std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(25.0)), 1,
      Gain::scalar(10.0));
  Eigen::VectorXd q0(7), qd(7);
  q0 << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  qd << -0.2, 0.3, -0.1, -1.6, 0.3, 1.4, 0.2;
  std::vector<AccelerationReference> references(2);
  references[1].samples.resize(1);
  references[1].samples[0].task.M = manipulability(robot, spec, qd);
  const StackTrajectory run = simulate(stack, references, q0, 300);
  EXPECT_LE(run.qdot.cwiseAbs().maxCoeff(), 0.2 + 1e-12);
  EXPECT_TRUE(run.limited.any());
  const Eigen::VectorXd x0 = run.value[0].col(0);
  EXPECT_LT((run.value[0].col(300) - x0).norm(), 2e-3);  // the tip is held
  std::cout << "limited steps " << run.limited.count() << " of 300, tip drift "
            << (run.value[0].col(300) - x0).norm() << " m\n";
}

TEST(AccelerationStack, RefusesBadInput) {
  const Robot robot = panda_robot();
  AccelerationStackSettings settings;
  settings.nullspace_damping = -1.0;
  EXPECT_THROW(AccelerationStack(robot, settings), InvalidInput);
  settings.nullspace_damping = 2.0;
  AccelerationStack stack(robot, settings);
  const int tip = robot.body_index("panda_hand_tcp");
  EXPECT_THROW(
      stack.add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
                0, Gain::diagonal(Eigen::Vector2d(1.0, 2.0))),
      InvalidInput);
  stack.add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)), 0);
  std::vector<AccelerationTarget> targets(1);
  targets[0].task.value = Eigen::Vector3d(0.4, 0.1, 0.5);
  targets[0].acceleration = Eigen::Vector2d(0.0, 0.0);
  Eigen::VectorXd qddot(7);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
  EXPECT_THROW(stack.solve(q, Eigen::VectorXd::Zero(7), targets, qddot), InvalidInput);
  targets[0].acceleration.resize(0);
  stack.solve(q, Eigen::VectorXd::Zero(7), targets, qddot);
  EXPECT_TRUE(qddot.allFinite());
  EXPECT_THROW(stack.solve(q, Eigen::VectorXd::Zero(7), {}, qddot), InvalidInput);
}

// A step of the Panda's two- and three-level acceleration stacks allocates nothing, under both laws.
TEST(AccelerationStack, StepAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  const Robot robot = panda_robot();
  const int tip = robot.body_index("panda_hand_tcp");
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  for (const auto law : {NullspaceLaw::Projected, NullspaceLaw::TaskPriority}) {
    AccelerationStackSettings settings;
    settings.law = law;
    AccelerationStack stack(robot, settings);
    stack.add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
              0);
    stack.add(std::make_unique<OrientationTask>("R", robot, tip, Gain::scalar(1.0)), 1);
    stack.add(
        std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(1.0)), 2);
    stack.add(std::make_unique<PostureTask>("q", 7, std::vector<int>{0, 3}, Gain::scalar(1.0)), 3);
    std::vector<AccelerationTarget> targets(4);
    targets[0].task.value = Eigen::Vector3d(0.4, 0.1, 0.5);
    targets[1].task.value = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
    targets[2].task.M = SymMatrix::Identity(6, 6);
    targets[3].task.value = Eigen::Vector2d(0.0, -1.5);
    Eigen::VectorXd q(7);
    q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
    Eigen::VectorXd qdot = Eigen::VectorXd::Zero(7), qddot = Eigen::VectorXd::Zero(7);
    stack.solve(q, qdot, targets, qddot);  // warm-up: the levels are built on the first solve
    const long count = manip::testing::count_allocations([&] {
      for (int step = 0; step < 3; ++step) {
        stack.solve(q, qdot, targets, qddot);
        qdot += 0.01 * qddot;
        q += 0.01 * qdot;
      }
    });
    EXPECT_EQ(count, 0);
    EXPECT_TRUE(qddot.allFinite());
  }
}

}  // namespace acceleration_stack_test
}  // namespace manip::control

// Tasks and the task stack: every task's Jacobian against central finite differences of its value and its
// error against its definition; the stacks of today's controllers against those controllers; the hierarchy
// (a lower level never disturbs a higher one); limits never exceeded; a floating-base balance stack.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>

#include "manip/control/robot_state.hpp"
#include "manip/control/stack.hpp"
#include "manip/control/stack_simulation.hpp"
#include "manip/control/tasks.hpp"
#include "manip/control/velocity.hpp"
#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"
#include "random_spd.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

Robot panda() { return Robot::from_urdf_file(test::control_robot_path("panda.urdf")); }

// Two planar 3-link arms on one root, bases 1 m apart along y: a dual-arm system of one tree.
Robot dual_planar() {
  std::vector<Body> bodies(1);
  bodies[0].name = "world";
  for (int arm = 0; arm < 2; ++arm) {
    int parent = 0;
    for (int k = 0; k < 3; ++k) {
      Body b;
      b.name = std::string(arm == 0 ? "left" : "right") + std::to_string(k + 1);
      b.joint_name = b.name + "_joint";
      b.parent = parent;
      b.type = JointType::Revolute;
      b.placement.translation() =
          k == 0 ? Eigen::Vector3d(0.0, arm == 0 ? 0.5 : -0.5, 0.0) : Eigen::Vector3d(1.0, 0.0, 0.0);
      b.inertia.mass = 1.0;
      b.inertia.com = Eigen::Vector3d(0.5, 0.0, 0.0);
      b.inertia.inertia = Eigen::Vector3d(0.01, 0.1, 0.1).asDiagonal();
      parent = static_cast<int>(bodies.size());
      bodies.push_back(b);
    }
    Body tip;
    tip.name = arm == 0 ? "left_tip" : "right_tip";
    tip.joint_name = tip.name + "_fixed";
    tip.parent = parent;
    tip.placement.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
    bodies.push_back(tip);
  }
  return Robot(std::move(bodies), false, "dual_planar");
}

// The task's value at q (a fresh state: tasks read only the state they are given).
Eigen::VectorXd value_at(Task& task, const Robot& robot, const Eigen::VectorXd& q) {
  StackState state(robot);
  state.update(q, Eigen::VectorXd::Zero(q.size()));
  task.measure(state);
  return task.value();
}

// Central differences of the task's value (positions, vec(M), q_S) against its Jacobian.
void expect_jacobian_matches_differences(Task& task, const Robot& robot, const Eigen::VectorXd& q) {
  value_at(task, robot, q);
  const Eigen::MatrixXd jacobian = task.jacobian();
  const double h = 1e-6;
  for (int k = 0; k < robot.num_joints(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    const Eigen::VectorXd fd = (value_at(task, robot, qp) - value_at(task, robot, qm)) / (2 * h);
    EXPECT_LT((fd - jacobian.col(k)).norm(), 1e-6 * (1.0 + jacobian.col(k).norm()))
        << task.name() << " column " << k;
  }
}

TEST(Tasks, PositionJacobiansMatchFiniteDifferences) {
  const Robot robot = panda();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = test::random_q(7, rng, 2.0);
    PositionTask tip("tip", robot, robot.body_index("panda_hand_tcp"), {0, 1, 2}, Gain::scalar(1.0));
    PositionTask some("rows", robot, robot.body_index("panda_link5"), {2, 0}, Gain::scalar(1.0));
    PositionTask com("com", robot, kCenterOfMass, {0, 1}, Gain::scalar(1.0));
    expect_jacobian_matches_differences(tip, robot, q);
    expect_jacobian_matches_differences(some, robot, q);
    expect_jacobian_matches_differences(com, robot, q);
  }
}

// A position task on the tip of a manipulability (or gradient) task takes its rows of the tip Jacobian
// from that task's J_t in a stack, whatever the order the tasks were added in, and computes them itself
// when the spec lacks one of its rows: either way its Jacobian is the tip Jacobian's rows, bit for bit.
TEST(Tasks, APositionTaskOnAnEllipsoidsTipTakesItsJacobianRowsInAStack) {
  const Robot robot = panda();
  const int tip = robot.body_index("panda_hand_tcp");
  Eigen::VectorXd q(7);
  q << 0.3, -0.5, 0.2, -1.9, 0.4, 1.6, -0.2;
  StackState state(robot);
  state.update(q, Eigen::VectorXd::Zero(7));
  Jacobian jac(6, 7);
  tip_jacobian(robot, state.data, tip, jac);
  ManipulabilitySpec mixed;
  mixed.tips = {"panda_hand_tcp"};
  mixed.rows = {5, 1, 0};  // covers x and y, not z
  for (const bool position_first : {true, false}) {
    Stack stack(robot, StackSettings{});
    auto xy = std::make_unique<PositionTask>("xy", robot, tip, std::vector<int>{1, 0}, Gain::scalar(1.0));
    auto xz = std::make_unique<PositionTask>("xz", robot, tip, std::vector<int>{0, 2}, Gain::scalar(1.0));
    auto m =
        std::make_unique<ManipulabilityTask>("M", robot, mixed, Formulation::Geometric, Gain::scalar(1.0));
    if (position_first) stack.add(std::move(xy), 0);
    stack.add(std::move(m), 1);
    if (!position_first) stack.add(std::move(xy), 0);
    stack.add(std::move(xz), 2);
    stack.measure(q, Eigen::VectorXd::Zero(7));
    ASSERT_NE(stack.state().shared(tip), nullptr);
    const Task& a = stack.task(position_first ? 0 : 1);
    const Task& b = stack.task(2);
    EXPECT_EQ(a.jacobian().row(0), jac.row(1));
    EXPECT_EQ(a.jacobian().row(1), jac.row(0));
    EXPECT_EQ(b.jacobian().row(0), jac.row(0));
    EXPECT_EQ(b.jacobian().row(1), jac.row(2));
    const Eigen::Vector3d p = state.data.pose[static_cast<std::size_t>(tip)].translation();
    EXPECT_EQ(a.value(), Eigen::Vector2d(p(1), p(0)));
  }
  // A state of its own (not a stack's) keeps nothing: the offering task may not outlive the step.
  ManipulabilityTask alone("M", robot, mixed, Formulation::Geometric, Gain::scalar(1.0));
  alone.measure(state);
  EXPECT_EQ(state.shared(tip), nullptr);
}

TEST(Tasks, RelativePositionJacobianMatchesFiniteDifferencesAndIsTheDifference) {
  const Robot robot = dual_planar();
  std::mt19937 rng(3);
  const Eigen::VectorXd q = test::random_q(6, rng);
  RelativePositionTask rel("rel", robot, robot.body_index("right_tip"), robot.body_index("left_tip"), {0, 1},
                           Gain::scalar(1.0));
  expect_jacobian_matches_differences(rel, robot, q);
  Data data(robot);
  forward_kinematics(robot, data, q);
  const Eigen::Vector3d d = data.pose[static_cast<std::size_t>(robot.body_index("right_tip"))].translation() -
                            data.pose[static_cast<std::size_t>(robot.body_index("left_tip"))].translation();
  value_at(rel, robot, q);
  EXPECT_LT((rel.value() - d.head<2>()).norm(), 1e-14);
}

TEST(Tasks, OrientationJacobianIsTheAngularVelocityAndTheErrorRotatesOntoTheTarget) {
  const Robot robot = panda();
  std::mt19937 rng(5);
  const Eigen::VectorXd q = test::random_q(7, rng, 2.0);
  const int body = robot.body_index("panda_hand_tcp");
  OrientationTask task("orientation", robot, body, Gain::scalar(1.0));
  const auto rotation = [&](const Eigen::VectorXd& qq) {
    Data data(robot);
    forward_kinematics(robot, data, qq);
    return Eigen::Matrix3d(data.pose[static_cast<std::size_t>(body)].linear());
  };
  value_at(task, robot, q);
  const Eigen::MatrixXd jacobian = task.jacobian();
  const double h = 1e-6;
  for (int k = 0; k < 7; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    const Eigen::AngleAxisd step(rotation(qp) * rotation(qm).transpose());  // exp(2h [w_k])
    EXPECT_LT((step.angle() * step.axis() / (2 * h) - jacobian.col(k)).norm(), 1e-6) << "column " << k;
  }
  // e is the rotation vector taking R to R_hat: exp([e]) R = R_hat.
  const Eigen::Matrix3d r_hat = rotation(test::random_q(7, rng, 2.0));
  const Eigen::Quaterniond quat(r_hat);
  TaskTarget target;
  target.value = Eigen::Vector4d(quat.w(), quat.x(), quat.y(), quat.z());
  StackState state(robot);
  state.update(q, Eigen::VectorXd::Zero(7));
  task.compute(state, target);
  const Eigen::Vector3d e = task.error();
  EXPECT_LT((Eigen::AngleAxisd(e.norm(), e.normalized()).toRotationMatrix() * rotation(q) - r_hat).norm(),
            1e-12);
}

TEST(Tasks, ManipulabilityJacobianMatchesFiniteDifferencesAndTheErrorIsTheLog) {
  const Robot robot = panda();
  std::mt19937 rng(7);
  const Eigen::VectorXd q = test::random_q(7, rng, 2.0);
  for (const auto type :
       {ManipulabilityType::Velocity, ManipulabilityType::Force, ManipulabilityType::Dynamic}) {
    ManipulabilitySpec spec;
    spec.type = type;
    spec.tips = {"panda_hand_tcp"};
    spec.rows = task_rows::translation;
    ManipulabilityTask task("M", robot, spec, Formulation::Geometric, Gain::scalar(1.0));
    expect_jacobian_matches_differences(task, robot, q);
    TaskTarget target;
    target.M = manip::testing::random_spd(rng, 3, 2.0);
    StackState state(robot);
    state.update(q, Eigen::VectorXd::Zero(7));
    task.compute(state, target);
    const SymMatrix m = mandel::mat(task.value());
    EXPECT_LT((task.error() - mandel::vec(spd::log(m, target.M))).norm(), 1e-12);
    EXPECT_NEAR(task.error_norm(), spd::distance(m, target.M), 1e-12);
  }
  // The system ellipsoid of two tips through a grasp matrix (Eq:MultipleArmsVelocityMapping).
  const Robot dual = dual_planar();
  ManipulabilitySpec spec;
  spec.type = ManipulabilityType::Force;
  spec.tips = {"left_tip", "right_tip"};
  spec.rows = task_rows::planar;
  spec.grasp = Eigen::MatrixXd(2, 4);
  spec.grasp << 1, 0, 1, 0, 0, 1, 0, 1;
  ManipulabilityTask system("system", dual, spec, Formulation::Geometric, Gain::scalar(1.0));
  expect_jacobian_matches_differences(system, dual, test::random_q(6, rng));
}

TEST(Tasks, PostureSelectsJointsAndItsDerivativeTermDampsThePreviousVelocity) {
  PostureTask task("posture", 4, {2, 0}, Gain::diagonal(Eigen::Vector2d(2.0, 3.0)), 0.5);
  const Robot robot = planar_chain({1, 1, 1, 1});
  StackState state(robot);
  state.update(Eigen::Vector4d(0.1, 0.2, 0.3, 0.4), Eigen::Vector4d(1.0, -1.0, 2.0, 0.0));
  TaskTarget target;
  target.value = Eigen::Vector2d(1.0, 1.0);
  task.compute(state, target);
  EXPECT_EQ(task.value(), Eigen::Vector2d(0.3, 0.1));
  Eigen::VectorXd v(2);
  task.command(state, target, v);
  EXPECT_NEAR(v(0), 2.0 * 0.7 - 0.5 * 2.0, 1e-15);
  EXPECT_NEAR(v(1), 3.0 * 0.9 - 0.5 * 1.0, 1e-15);
  expect_jacobian_matches_differences(task, robot, Eigen::Vector4d(0.3, -0.2, 0.5, 1.0));
  EXPECT_THROW(PostureTask("p", 4, {4}, Gain::scalar(1.0)), InvalidInput);
  EXPECT_THROW(PostureTask("p", 4, {1, 1}, Gain::scalar(1.0)), InvalidInput);
}

TEST(Tasks, BadTargetsNameTheTask) {
  const Robot robot = panda();
  PositionTask task("left_hand", robot, robot.body_index("panda_hand"), {0, 1, 2}, Gain::scalar(1.0));
  StackState state(robot);
  state.update(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
  TaskTarget target;
  target.value = Eigen::Vector2d(0, 0);
  try {
    task.compute(state, target);
    FAIL() << "accepted a 2-entry target for 3 rows";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("left_hand"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PositionTask("x", robot, 0, {3}, Gain::scalar(1.0)), InvalidInput);
  EXPECT_THROW(PositionTask("x", robot, 0, {0, 1}, Gain::diagonal(Eigen::Vector3d::Ones())), InvalidInput);
}

// ---------------------------------------------------------------------------------------------------------
// Today's controllers as stacks: the same joint velocities.

struct ControllerCase {
  Robot robot;
  std::string tip;
  std::vector<int> rows;
  Eigen::VectorXd q;
};

ControllerCase planar4() {
  return {planar_chain({4, 4, 4, 4}), "ee", task_rows::planar, Eigen::Vector4d(0.4, 0.6, -0.5, 0.8)};
}
ControllerCase panda6() {
  Eigen::VectorXd q(7);
  q << 0.3, -0.4, 0.2, -1.9, 0.1, 1.6, 0.5;
  return {panda(), "panda_hand_tcp", task_rows::full, q};
}

TEST(Stack, ReproducesTheNullspaceControllerOfEqManipTrackSecTask) {
  for (ControllerCase c : {planar4(), panda6()}) {
    ManipulabilitySpec spec;
    spec.tips = {c.tip};
    spec.rows = c.rows;
    RobotStateProvider provider(c.robot, spec);
    TrackingState s(provider.dimensions());
    provider.update(c.q, Eigen::VectorXd::Zero(c.q.size()), false, s);
    std::mt19937 rng(2);
    Target target;
    target.M = manip::testing::random_spd(rng, s.dims.dim, 3.0);
    target.x = s.x + 0.1 * Eigen::VectorXd::Ones(s.x.size());
    for (const auto law :
         {NullspaceLaw::Projected, NullspaceLaw::ProjectedJacobian, NullspaceLaw::TaskPriority}) {
      TrackingSettings settings;
      settings.priority = Priority::Secondary;
      settings.gain_M = Gain::scalar(2.0);
      settings.gain_x = Gain::scalar(3.0);
      // The controller has no TaskPriority (the stack's law): the stack's is compared with its
      // ProjectedJacobian, which omits the subtraction.
      settings.nullspace = law == NullspaceLaw::TaskPriority ? NullspaceLaw::ProjectedJacobian : law;
      ManipulabilityTracking controller(s.dims, settings);
      Eigen::VectorXd expected(c.q.size());
      controller.compute(s, target, expected);

      StackSettings stack_settings;
      stack_settings.law = law;
      Stack stack(c.robot, stack_settings);
      std::vector<int> position_rows;
      for (const int i : provider.position_rows())
        position_rows.push_back(c.rows[static_cast<std::size_t>(i)]);
      stack.add(std::make_unique<PositionTask>("x", c.robot, c.robot.body_index(c.tip), position_rows,
                                               Gain::scalar(3.0)),
                0);
      stack.add(
          std::make_unique<ManipulabilityTask>("M", c.robot, spec, Formulation::Geometric, Gain::scalar(2.0)),
          1);
      std::vector<TaskTarget> targets(2);
      targets[0].value = target.x;
      targets[1].M = target.M;
      Eigen::VectorXd qdot(c.q.size());
      stack.solve(c.q, Eigen::VectorXd::Zero(c.q.size()), targets, qdot);
      if (law != NullspaceLaw::TaskPriority) {
        EXPECT_LT((qdot - expected).norm(), 1e-10 * (1.0 + expected.norm())) << c.robot.source();
      } else {
        // The stack's task-priority law also removes what the position task's velocity already does to M
        // (v - J qdot_1); the controller's does not. Both keep the position task's velocity.
        EXPECT_LT((s.Jx * (qdot - expected)).norm(), 1e-9 * (1.0 + expected.norm())) << c.robot.source();
      }
    }
  }
}

TEST(Stack, ReproducesTheMainTaskControllerWithAndWithoutAPostureInItsNullspace) {
  const Robot robot = planar_chain({1, 1, 1, 1, 1, 1});
  ManipulabilitySpec spec;
  spec.tips = {"ee"};
  spec.rows = task_rows::planar;
  RobotStateProvider provider(robot, spec);
  TrackingState s(provider.dimensions());
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.5, 0.3, -0.4, 0.6, 0.2, -0.3).finished();
  provider.update(q, Eigen::VectorXd::Zero(6), false, s);
  Target target;
  target.M = (SymMatrix(2, 2) << 20.0, -5.0, -5.0, 8.0).finished();
  for (const bool posture : {false, true}) {
    TrackingSettings settings;
    settings.gain_M = Gain::scalar(1.5);
    Eigen::VectorXd gains = Eigen::VectorXd::Zero(6);
    gains(0) = 4.0;
    if (posture) {
      settings.posture = Eigen::VectorXd::Constant(6, 0.1);
      settings.posture_gain = gains;
    }
    ManipulabilityTracking controller(s.dims, settings);
    Eigen::VectorXd expected(6);
    controller.compute(s, target, expected);

    Stack stack(robot, StackSettings{});
    stack.add(
        std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(1.5)), 0);
    std::vector<TaskTarget> targets(1);
    targets[0].M = target.M;
    if (posture) {
      // Eq:ManipTrackNullspace: only the first joint's error is compensated.
      stack.add(std::make_unique<PostureTask>("q1", 6, std::vector<int>{0}, Gain::scalar(4.0)), 1);
      targets.emplace_back();
      targets[1].value = Eigen::VectorXd::Constant(1, 0.1);
    }
    Eigen::VectorXd qdot(6);
    stack.solve(q, Eigen::VectorXd::Zero(6), targets, qdot);
    EXPECT_LT((qdot - expected).norm(), 1e-10 * (1.0 + expected.norm())) << "posture " << posture;
  }
}

TEST(Stack, ReproducesTheGradientBaselines) {
  ControllerCase c = planar4();
  ManipulabilitySpec spec;
  spec.tips = {c.tip};
  spec.rows = c.rows;
  RobotStateProvider provider(c.robot, spec);
  TrackingState s(provider.dimensions());
  provider.update(c.q, Eigen::VectorXd::Zero(4), false, s);
  Target target;
  target.M = (SymMatrix(2, 2) << 20.0, -5.0, -5.0, 8.0).finished();
  target.direction = Eigen::Vector2d(0.6, 0.8);
  target.x = s.x;
  for (const auto objective :
       {Objective::SteinDivergence, Objective::Volume, Objective::LogVolume, Objective::CompatibilityIndex}) {
    test::GradientLaw controller(s.dims, objective, true, 0.3, Gain::scalar(1.0), Damping{});
    Eigen::VectorXd expected(4);
    controller.compute(s, target, expected);
    Stack stack(c.robot, StackSettings{});
    stack.add(std::make_unique<PositionTask>("x", c.robot, c.robot.body_index("ee"), std::vector<int>{0, 1},
                                             Gain::scalar(1.0)),
              0);
    stack.add(std::make_unique<GradientTask>("f", c.robot, spec, objective, 0.3), 1);
    std::vector<TaskTarget> targets(2);
    targets[0].value = target.x;
    targets[1].M = target.M;
    targets[1].direction = target.direction;
    Eigen::VectorXd qdot(4);
    stack.solve(c.q, Eigen::VectorXd::Zero(4), targets, qdot);
    EXPECT_LT((qdot - expected).norm(), 1e-10 * (1.0 + expected.norm())) << static_cast<int>(objective);
  }
}

// ---------------------------------------------------------------------------------------------------------

// Panda: tip position (level 0), tip orientation (level 1), a 3x3 ellipsoid (level 2).
std::unique_ptr<Stack> three_levels(const Robot& robot, NullspaceLaw law) {
  StackSettings settings;
  settings.law = law;
  settings.damping.rule = Damping::Rule::None;
  auto stack = std::make_unique<Stack>(robot, settings);
  const int tip = robot.body_index("panda_hand_tcp");
  stack->add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
             0);
  stack->add(std::make_unique<OrientationTask>("R", robot, tip, Gain::scalar(1.0)), 1);
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  spec.rows = task_rows::translation;
  stack->add(
      std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(1.0)), 2);
  return stack;
}

TEST(Stack, ALowerLevelNeverDisturbsAHigherOne) {
  const Robot robot = panda();
  std::mt19937 rng(13);
  for (const auto law : {NullspaceLaw::Projected, NullspaceLaw::TaskPriority}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = test::random_q(7, rng, 2.0);
      std::vector<TaskTarget> targets(3);
      targets[0].value = Eigen::Vector3d(0.4, 0.1, 0.5);
      const Eigen::Quaterniond r = Eigen::Quaterniond::UnitRandom();
      targets[1].value = Eigen::Vector4d(r.w(), r.x(), r.y(), r.z());
      targets[2].M = manip::testing::random_spd(rng, 3, 2.0);
      auto full = three_levels(robot, law);
      Eigen::VectorXd qdot(7);
      full->solve(q, Eigen::VectorXd::Zero(7), targets, qdot);
      // The same stack without its lowest level, and with only its first.
      StackSettings settings = full->settings();
      Stack two(robot, settings), one(robot, settings);
      const int tip = robot.body_index("panda_hand_tcp");
      for (Stack* s : {&two, &one})
        s->add(std::make_unique<PositionTask>("x", robot, tip, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)),
               0);
      two.add(std::make_unique<OrientationTask>("R", robot, tip, Gain::scalar(1.0)), 1);
      Eigen::VectorXd qdot2(7), qdot1(7);
      two.solve(q, Eigen::VectorXd::Zero(7), {targets[0], targets[1]}, qdot2);
      one.solve(q, Eigen::VectorXd::Zero(7), {targets[0]}, qdot1);
      const Eigen::MatrixXd& jx = full->task(0).jacobian();
      const Eigen::MatrixXd& jr = full->task(1).jacobian();
      EXPECT_LT((jx * (qdot - qdot1)).norm(), 1e-9 * (1.0 + qdot.norm())) << "trial " << trial;
      EXPECT_LT((jr * (qdot - qdot2)).norm(), 1e-9 * (1.0 + qdot.norm())) << "trial " << trial;
      EXPECT_GT((qdot - qdot2).norm(), 1e-6) << "the lowest level did nothing";
    }
  }
}

TEST(Stack, JointLimitsAreNeverExceeded) {
  const Robot robot = planar_chain({1, 1, 1, 1});
  StackSettings settings;
  settings.dt = 0.05;
  settings.limits.lower = Eigen::Vector4d(-0.2, -0.3, -1.0, -1.0);
  settings.limits.upper = Eigen::Vector4d(0.2, 0.3, 1.0, 1.0);
  settings.limits.velocity = Eigen::Vector4d(0.5, 0.5, 0.5, 0.5);
  Stack stack(robot, settings);
  ManipulabilitySpec spec;
  spec.tips = {"ee"};
  spec.rows = task_rows::planar;
  stack.add(std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(5.0)),
            0);
  TaskTarget target;
  target.M = (SymMatrix(2, 2) << 9.0, 0.0, 0.0, 0.2).finished();
  const StackTrajectory r =
      simulate(stack, {TaskReference{{target}, {}}}, Eigen::Vector4d(0.1, 0.2, 0.3, 0.4), 200);
  for (Eigen::Index t = 0; t < r.q.cols(); ++t) {
    EXPECT_TRUE((r.q.col(t).array() >= settings.limits.lower.array() - 1e-12).all()) << "sample " << t;
    EXPECT_TRUE((r.q.col(t).array() <= settings.limits.upper.array() + 1e-12).all()) << "sample " << t;
    EXPECT_TRUE((r.qdot.col(t).cwiseAbs().array() <= 0.5 + 1e-12).all()) << "sample " << t;
  }
  EXPECT_TRUE(r.limited.any());
}

// A floating-base biped: feet held (position and orientation), the CoM's horizontal position held
// (Eq:JacobianBalancing), the CoM's velocity ellipsoid tracked in their nullspace (Eq:CoMtracking) with the
// task-priority law. (With the paper's projected law the distance grows here, 0.0159 -> 0.0231 in 3 s:
// N J^+ K e need not decrease d once J^+ K e leaves the nullspace.)
Robot biped() {
  std::vector<Body> bodies(1);
  bodies[0].name = "pelvis";
  bodies[0].inertia.mass = 3.0;
  bodies[0].inertia.inertia = Eigen::Matrix3d::Identity() * 0.05;
  const auto chain = [&](const std::string& side, const Eigen::Vector3d& origin, const Eigen::Vector3d& step,
                         const std::vector<Eigen::Vector3d>& axes) {
    int parent = 0;
    for (std::size_t k = 0; k < axes.size(); ++k) {
      Body b;
      b.name = side + std::to_string(k + 1);
      b.joint_name = b.name + "_joint";
      b.parent = parent;
      b.type = JointType::Revolute;
      b.axis = axes[k];
      b.placement.translation() = k == 0 ? origin : step;
      b.inertia.mass = 0.5;
      b.inertia.com = 0.5 * step;
      b.inertia.inertia = Eigen::Matrix3d::Identity() * 0.01;
      parent = static_cast<int>(bodies.size());
      bodies.push_back(b);
    }
    Body end;
    end.name = side + "_end";
    end.joint_name = end.name + "_fixed";
    end.parent = parent;
    end.placement.translation() = step;
    bodies.push_back(end);
  };
  const std::vector<Eigen::Vector3d> leg = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitX()};
  chain("lleg", Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0, 0, -0.2), leg);
  chain("rleg", Eigen::Vector3d(0, -0.1, 0), Eigen::Vector3d(0, 0, -0.2), leg);
  const std::vector<Eigen::Vector3d> arm = {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(),
                                            Eigen::Vector3d::UnitY()};
  chain("larm", Eigen::Vector3d(0, 0.15, 0.3), Eigen::Vector3d(0, 0, -0.15), arm);
  chain("rarm", Eigen::Vector3d(0, -0.15, 0.3), Eigen::Vector3d(0, 0, -0.15), arm);
  return Robot(std::move(bodies), true, "biped");
}

// Damping::ByLevel: a level whose tasks share a unit gets the scale-aware rule, a level that mixes units
// (positions in m with an orientation in rad) the absolute one; a lone ellipsoid level is damped as under
// Damping::relative() itself.
TEST(Stack, ByLevelDampingJudgesEachLevelInItsOwnUnit) {
  const Robot robot = biped();
  StackSettings settings;
  settings.damping = Damping::by_level();
  Stack stack(robot, settings);
  const int foot = robot.body_index("lleg_end");
  stack.add(
      std::make_unique<PositionTask>("foot/x", robot, foot, std::vector<int>{0, 1, 2}, Gain::scalar(1.0)), 0);
  stack.add(std::make_unique<OrientationTask>("foot/R", robot, foot, Gain::scalar(1.0)), 0);
  stack.add(
      std::make_unique<PositionTask>("com", robot, kCenterOfMass, std::vector<int>{0, 1}, Gain::scalar(1.0)),
      1);
  stack.add(std::make_unique<RelativePositionTask>("hands", robot, robot.body_index("larm_end"),
                                                   robot.body_index("rarm_end"), std::vector<int>{0, 1, 2},
                                                   Gain::scalar(1.0)),
            1);
  ManipulabilitySpec spec;
  spec.center_of_mass = true;
  spec.rows = task_rows::translation;
  stack.add(
      std::make_unique<ManipulabilityTask>("com/M", robot, spec, Formulation::Geometric, Gain::scalar(1.0)),
      2);
  const Damping relative = Damping::relative();
  const Damping absolute;
  ASSERT_EQ(stack.num_levels(), 0);  // formed at the first solve or level_damping
  EXPECT_EQ(stack.level_damping(0).rule, Damping::Rule::Adaptive);
  EXPECT_EQ(stack.level_damping(0).threshold, absolute.threshold);
  for (const int l : {1, 2}) {
    EXPECT_EQ(stack.level_damping(l).rule, Damping::Rule::Relative) << l;
    EXPECT_EQ(stack.level_damping(l).lambda, relative.lambda) << l;
    EXPECT_EQ(stack.level_damping(l).threshold, relative.threshold) << l;
  }
  EXPECT_THROW(stack.level_damping(3), InvalidInput);
  // Only a stack resolves the rule: a pseudo-inverse refuses it.
  PseudoInverse pinv(2, 3);
  EXPECT_THROW(pinv.compute(Eigen::MatrixXd::Identity(2, 3), Damping::by_level()), InvalidInput);
}

TEST(Stack, FloatingBaseKeepsFeetAndCentreOfMassWhileTrackingTheCentreOfMassEllipsoid) {
  const Robot robot = biped();
  ASSERT_EQ(robot.num_joints(), 6 + 16);
  StackSettings settings;
  settings.damping.threshold = 1e-3;  // the CoM Jacobian of a 7 kg robot of 0.2 m links is small
  settings.law = NullspaceLaw::TaskPriority;
  Stack stack(robot, settings);
  for (const std::string foot : {"lleg_end", "rleg_end"}) {
    stack.add(std::make_unique<PositionTask>(foot + "/x", robot, robot.body_index(foot),
                                             std::vector<int>{0, 1, 2}, Gain::scalar(10.0)),
              0);
    stack.add(
        std::make_unique<OrientationTask>(foot + "/R", robot, robot.body_index(foot), Gain::scalar(10.0)), 0);
  }
  stack.add(
      std::make_unique<PositionTask>("com", robot, kCenterOfMass, std::vector<int>{0, 1}, Gain::scalar(10.0)),
      0);
  ManipulabilitySpec spec;
  spec.center_of_mass = true;
  spec.rows = task_rows::translation;
  stack.add(
      std::make_unique<ManipulabilityTask>("com/M", robot, spec, Formulation::Geometric, Gain::scalar(5.0)),
      1);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(robot.num_joints());
  q0.segment(6, 16) << 0.05, -0.3, 0.6, -0.3, 0.0, -0.05, -0.3, 0.6, -0.3, 0.0, 0.3, 0.2, -0.4, 0.3, -0.2,
      -0.4;
  // The desired ellipsoid is the CoM's at another arm posture (feet and CoM's projection unchanged by
  // construction of the primary task, so that it is reachable in its nullspace).
  Eigen::VectorXd q_arms = q0;
  q_arms.tail(6) << 1.2, 0.6, -1.0, -0.8, -0.5, -1.1;
  ManipulabilityWorkspace probe(robot, spec);
  probe.compute(q_arms);
  TaskTarget desired;
  desired.M = probe.manipulability();
  std::vector<TaskReference> references(stack.num_tasks());
  references.back().samples = {desired};
  const StackTrajectory r = simulate(stack, references, q0, 300);
  const Eigen::Index last = r.t.size() - 1;
  for (int i = 0; i < stack.num_tasks() - 1; ++i)
    EXPECT_LT(r.error[static_cast<std::size_t>(i)].maxCoeff(), 1e-5) << stack.task(i).name();
  const Eigen::VectorXd& d = r.error.back();
  EXPECT_LT(d(last), 0.6 * d(0)) << "the CoM ellipsoid did not approach its target";
  for (Eigen::Index t = 1; t <= last; ++t) EXPECT_LE(d(t), d(t - 1) + 1e-9) << "sample " << t;
}

}  // namespace
}  // namespace manip::control

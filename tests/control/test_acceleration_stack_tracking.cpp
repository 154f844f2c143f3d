// manip-track's acceleration order as an acceleration stack (TrackBatch::make_acceleration_controller,
// acceleration_stack_tracking.hpp) in simulation.cpp's loop: the batch's runs against AccelerationTracking
// over RobotStateProvider (the controller the flag path ran before), on a planar arm and the Panda, Main and
// Secondary with both of its laws; the precision gain, which AccelerationTracking ignored, acts; the
// adapter's step allocates nothing; a failing run fails as before.

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "counting_allocator.hpp"
#include "manip/control/acceleration.hpp"
#include "manip/control/robot_state.hpp"
#include "manip/control/simulation.hpp"
#include "manip/control/track_scenario.hpp"
#include "manip/error.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace acceleration_stack_tracking_test {

struct Case {
  Priority priority;
  NullspaceLaw law;
};

const std::vector<Case> kCases = {{Priority::Main, NullspaceLaw::Projected},
                                  {Priority::Secondary, NullspaceLaw::Projected},
                                  {Priority::Secondary, NullspaceLaw::TaskPriority}};

std::string label(const std::string& robot, const Case& c) {
  return robot + (c.priority == Priority::Main ? " main" : " nullspace ") +
         (c.priority == Priority::Main ? "" : law_name(c.law));
}

// A reference run of `samples` samples (dt 0.01): M from M0 growing along the run, x from x0 moving 5 mm per
// sample along the first position row.
TrackTarget moving_run(const SymMatrix& m0, const Eigen::VectorXd& x0, int samples) {
  TrackTarget t;
  t.kind = TrackTarget::Kind::Reference;
  t.label = "moving";
  t.dt = 0.01;
  t.t = Eigen::VectorXd::LinSpaced(samples, 0.0, 0.01 * (samples - 1));
  for (int k = 0; k < samples; ++k) {
    t.M.push_back(m0 * (1.0 + 0.01 * k));
    Eigen::VectorXd x = x0;
    x(0) += 0.005 * k;
    t.x.push_back(x);
  }
  return t;
}

// AccelerationTracking with the batch's settings (the controller the flag path ran before).
AccelerationTracking old_controller(const TrackBatch& b) {
  AccelerationSettings cfg;
  cfg.priority = b.priority;
  cfg.stiffness_M = b.gain_M;
  cfg.damping_M = b.gain_Md;
  cfg.stiffness_x = b.gain_x;
  cfg.damping_x = b.gain_xd;
  cfg.nullspace_damping = b.nullspace_damping;
  cfg.nullspace = b.nullspace_law;
  cfg.damping = b.damping;
  return AccelerationTracking(b.dims, cfg);
}

// The batch's run 0 against AccelerationTracking over RobotStateProvider.
void expect_reproduces(const TrackBatch& b, const std::string& name) {
  AccelerationTracking old = old_controller(b);
  RobotStateProvider provider(*b.robot, b.spec);
  const TrackCase& k = b.cases.front();
  const Trajectory expected = simulate(provider, old, k.reference, k.q0, k.simulation);
  const Trajectory got = b.simulate(0).trajectory;
  const int steps = k.simulation.steps;
  ASSERT_EQ(got.q.cols(), steps + 1) << name;
  EXPECT_LT((got.q - expected.q).cwiseAbs().maxCoeff(), 1e-12) << name;
  EXPECT_LT((got.qdot - expected.qdot).cwiseAbs().maxCoeff(), 1e-10) << name;
  EXPECT_LT((got.x - expected.x).cwiseAbs().maxCoeff(), 1e-12) << name;
  ASSERT_EQ(got.distance.size(), expected.distance.size()) << name;
  EXPECT_LT((got.distance - expected.distance).cwiseAbs().maxCoeff(), 1e-12) << name;
  ASSERT_EQ(got.position_error.size(), expected.position_error.size()) << name;
  if (got.position_error.size() > 0) {
    EXPECT_LT((got.position_error - expected.position_error).cwiseAbs().maxCoeff(), 1e-12) << name;
  }
  EXPECT_EQ(got.limited, expected.limited) << name;
  EXPECT_GT((got.q.col(steps) - got.q.col(0)).norm(), 1e-3) << name;  // the controller did act
}

TEST(AccelerationStackTracking, ReproducesAccelerationTrackingOnAPlanarArm) {
  for (const Case& c : kCases) {
    for (const bool moving : {false, true}) {
      TrackScenario s;
      s.robot = std::make_shared<const Robot>(planar_chain({1.0, 1.0, 1.0, 1.0}));
      s.robot_name = "planar";
      s.tip = "ee";
      s.acceleration = true;
      s.priority = c.priority;
      s.nullspace_law = c.law;
      s.q0 = {Eigen::Vector4d(0.3, 0.5, 0.4, -0.6)};
      s.steps = 40;
      s.gain_M = 3.0;
      s.gain_Md = 4.0;
      s.gain_x = 2.0;
      s.gain_xd = 3.0;
      s.nullspace_damping = 1.5;
      s.limits.velocity = Eigen::Vector4d::Constant(0.4);  // acts within the 40 steps
      if (moving) {  // a reference with x and M (x's feed-forward velocity from its samples)
        s.reference = true;
        s.targets = {moving_run((SymMatrix(2, 2) << 2.0, 0.5, 0.5, 1.0).finished(), Eigen::Vector2d(2.8, 2.5),
                                41)};  // x(q0) = (2.84, 2.51)
      } else {
        s.target_q = Eigen::Vector4d(0.9, -0.2, 0.7, 0.1);
        s.hold_position = c.priority == Priority::Secondary;
      }
      expect_reproduces(resolve(s), label("planar", c) + (moving ? " moving" : " fixed"));
    }
  }
}

TEST(AccelerationStackTracking, ReproducesAccelerationTrackingOnThePanda) {
  const auto panda =
      std::make_shared<const Robot>(Robot::from_urdf_file(test::control_robot_path("panda.urdf")));
  for (const Case& c : kCases) {
    TrackScenario s;
    s.robot = panda;
    s.robot_name = "panda";
    s.tip = "panda_hand_tcp";
    s.task_rows = Eigen::Vector3d(0, 1, 2);
    s.acceleration = true;
    s.priority = c.priority;
    s.nullspace_law = c.law;
    s.q0 = {(Eigen::VectorXd(7) << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5).finished()};
    s.target_q = (Eigen::VectorXd(7) << -0.2, 0.3, -0.1, -1.6, 0.3, 1.4, 0.2).finished();
    s.hold_position = c.priority == Priority::Secondary;
    s.steps = 60;
    s.gain_M = 20.0;  // the Panda's ellipsoid is small: a gain that moves it within the run
    s.damping_lambda = 0.05;
    const TrackBatch b = resolve(s);
    ASSERT_GT(b.limits.velocity.size(), 0);  // the model's limits
    expect_reproduces(b, label("panda", c));
  }
}

// --gain-M-precision at acceleration order: the sample's K_M is K_p of Eq:RefManipAcc (AccelerationTracking
// read only its settings' K_p and ran such a flag with the scalar gain).
TEST(AccelerationStackTracking, ThePrecisionGainIsTheEllipsoidsStiffness) {
  TrackScenario s;
  s.robot = std::make_shared<const Robot>(planar_chain({1.0, 1.0, 1.0}));
  s.robot_name = "planar";
  s.tip = "ee";
  s.acceleration = true;
  s.q0 = {Eigen::Vector3d(0.3, 0.5, 0.4)};
  s.steps = 20;
  s.reference = true;
  TrackTarget run =
      moving_run((SymMatrix(2, 2) << 2.0, 0.5, 0.5, 1.0).finished(), Eigen::Vector2d(1.9, 1.0), 21);
  run.x.clear();
  run.M_cov = std::vector<MandelMatrix>(21, MandelMatrix::Identity(3, 3) * 0.25);  // K_M = 4 gain_M
  s.targets = {run};
  s.gain_M = 1.5;
  TrackScenario scaled = s;
  s.gain_M_precision = PrecisionGain::Full;
  scaled.gain_M = 6.0;
  const Trajectory precision = resolve(s).simulate(0).trajectory;
  const Trajectory scalar = resolve(scaled).simulate(0).trajectory;
  EXPECT_LT((precision.q - scalar.q).cwiseAbs().maxCoeff(), 1e-12);
  s.gain_M_precision = PrecisionGain::None;
  const Trajectory plain = resolve(s).simulate(0).trajectory;
  EXPECT_GT((plain.q - precision.q).cwiseAbs().maxCoeff(), 1e-3);
}

// A failing run fails at the same step with the same message as before: an overflowing gain (step 0, in the
// pseudo-inverse) and the paper's projected law where Jm is poorly conditioned (the case of
// tests/cli/test_manip_track.cpp, which diverges at step 45).
TEST(AccelerationStackTracking, AFailingRunFailsAsBefore) {
  for (const bool overflow : {true, false}) {
    TrackScenario s;
    s.robot = std::make_shared<const Robot>(planar_chain({4.0, 4.0, 4.0, 4.0}));
    s.robot_name = "planar";
    s.tip = "ee";
    s.acceleration = true;
    s.q0 = {Eigen::Vector4d(0.1, 0.2, 0.3, 0.4)};
    s.target_q = Eigen::Vector4d(1.2, -0.8, 0.9, 0.4);
    s.steps = 300;
    if (overflow) {
      s.gain_M = 1e308;
    } else {
      s.priority = Priority::Secondary;
      s.hold_position = true;
    }
    const TrackBatch b = resolve(s);
    const auto message = [](const std::function<void()>& run) {
      try {
        run();
      } catch (const ComputationError& e) {
        return std::string(e.what());
      }
      return std::string("(no failure)");
    };
    AccelerationTracking old = old_controller(b);
    RobotStateProvider provider(*b.robot, b.spec);
    const TrackCase& k = b.cases.front();
    const std::string expected =
        message([&] { (void)simulate(provider, old, k.reference, k.q0, k.simulation); });
    EXPECT_EQ(expected.rfind(overflow ? "simulation step 0: " : "simulation step 45: ", 0), 0u) << expected;
    EXPECT_EQ(message([&] { (void)b.simulate(0); }), expected);
  }
}

// The adapter's provider update and command (the step of simulation.cpp's loop) allocate nothing, with and
// without the feed-forward channels.
TEST(AccelerationStackTracking, TheStepAllocatesNothing) {
  if (!manip::testing::kCountsAllocations) GTEST_SKIP() << "sanitizer build: malloc is the sanitizer's";
  for (const Case& c : kCases) {
    for (const bool feed_forward : {false, true}) {
      TrackScenario s;
      s.robot = std::make_shared<const Robot>(Robot::from_urdf_file(test::control_robot_path("panda.urdf")));
      s.robot_name = "panda";
      s.tip = "panda_hand_tcp";
      s.task_rows = Eigen::Vector3d(0, 1, 2);
      s.acceleration = true;
      s.priority = c.priority;
      s.nullspace_law = c.law;
      s.q0 = {(Eigen::VectorXd(7) << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5).finished()};
      s.target_M = {Eigen::Vector3d(0.2, 0.01, 0.0), Eigen::Vector3d(0.01, 0.1, 0.0),
                    Eigen::Vector3d(0.0, 0.0, 0.05)};
      s.hold_position = c.priority == Priority::Secondary;
      const TrackBatch b = resolve(s);
      const auto tracking = b.make_acceleration_controller();
      TrackingState state(b.dims);
      Target target;
      target.M = (SymMatrix(3, 3) << 0.2, 0.01, 0.0, 0.01, 0.1, 0.0, 0.0, 0.0, 0.05).finished();
      target.x = Eigen::Vector3d(0.4, 0.1, 0.5);
      if (feed_forward) {
        target.x_dot = Eigen::Vector3d(0.1, 0.0, 0.0);
        target.x_ddot = Eigen::Vector3d(0.0, 0.1, 0.0);
        target.M_dot = SymMatrix::Identity(3, 3) * 0.01;
      }
      Eigen::VectorXd q = b.q0.front(), qdot = Eigen::VectorXd::Zero(7), qddot = Eigen::VectorXd::Zero(7);
      tracking->provider().update(q, qdot, true, state);
      tracking->controller().compute(state, target, qddot);  // warm-up (lazy statics)
      const long count = manip::testing::count_allocations([&] {
        for (int step = 0; step < 3; ++step) {
          tracking->provider().update(q, qdot, true, state);
          tracking->controller().compute(state, target, qddot);
          qdot += 0.01 * qddot;
          q += 0.01 * qdot;
        }
      });
      EXPECT_EQ(count, 0) << label("panda", c) << (feed_forward ? " feed-forward" : "");
      EXPECT_TRUE(qddot.allFinite());
    }
  }
}

}  // namespace acceleration_stack_tracking_test
}  // namespace manip::control

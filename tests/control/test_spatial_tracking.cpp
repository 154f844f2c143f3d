// Spatial manipulability tracking under the scale-aware damping (issue 16, "Spatial tracking that
// converges"): the Panda's tip ellipsoid (velocity, translation rows, in m^2) tracks the ellipsoid of
// another configuration as the main task (Eq:ManipTrackFirstTask) under Damping::relative(), the absolute
// Adaptive rule (0.05 / 0.05), no damping, and Damping::by_level() (a task file's default), which damps a
// lone ellipsoid level as relative() does.

#include <gtest/gtest.h>

#include <memory>

#include "manip/control/stack.hpp"
#include "manip/control/stack_simulation.hpp"
#include "manip/control/tasks.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

struct Outcome {
  double first, last, max_speed;  // distances d(M, M_hat) at t = 0 and 2 s, max |qdot| (rad/s)
};

// K_M = 3/s, 200 steps of 0.01 s from q0 towards the ellipsoid of q0 + 0.5 (1, ..., -1) rad.
Outcome track_panda(const Damping& damping) {
  const Robot robot = Robot::from_urdf_file(test::control_robot_path("panda.urdf"));
  ManipulabilitySpec spec;
  spec.tips = {"panda_hand_tcp"};
  spec.rows = task_rows::translation;
  StackSettings settings;
  settings.damping = damping;
  Stack stack(robot, settings);
  stack.add(std::make_unique<ManipulabilityTask>("M", robot, spec, Formulation::Geometric, Gain::scalar(3.0)),
            0);
  Eigen::VectorXd q0(7);
  q0 << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8;
  const Eigen::VectorXd q_target = q0 + 0.5 * Eigen::VectorXd::LinSpaced(7, 1.0, -1.0);
  ManipulabilityWorkspace probe(robot, spec);
  probe.compute(q_target);
  std::vector<TaskReference> references(1);
  references[0].samples.resize(1);
  references[0].samples[0].M = probe.manipulability();
  const StackTrajectory r = simulate(stack, references, q0, 200);
  const Eigen::VectorXd& d = r.error[0];
  return {d(0), d(d.size() - 1), r.joint_speed.maxCoeff()};
}

// Measured (g++ 12, Release): relative 1.544 -> 0.0052 at <= 3.96 rad/s; absolute -> 0.031 at <= 6.6 rad/s;
// undamped -> 0.25 at 439 rad/s. What is asserted holds under perturbations of q0: shifting q0(3) by
// k 1e-14 (k = -6..6) or by 1e-6 to 1e-2 moves relative's end by at most 3 % (0.0052-0.0053) and
// absolute's not at all (0.031-0.032), but relative's peak speed is bistable, 3.96 or 7.86 rad/s (8.2 at
// 1e-2), so it is bounded, not compared with absolute's. The undamped run crosses a singularity at hundreds
// of rad/s, after which its end is chaotic (a rounding change moved it from 0.25 to 0.043, a 1-ulp change
// of q0 from 2.46 to 0.0031 on another build): only its speed is asserted.
TEST(SpatialTracking, PandaConvergesFurtherUnderTheScaleAwareRule) {
  const Outcome relative = track_panda(Damping::relative());
  const Outcome absolute = track_panda(Damping{Damping::Rule::Adaptive, 0.05, 0.05});
  const Outcome none = track_panda(Damping{Damping::Rule::None});
  const Outcome by_level = track_panda(Damping::by_level());  // a task file's default: one ellipsoid level
  EXPECT_EQ(by_level.last, relative.last);
  EXPECT_EQ(by_level.max_speed, relative.max_speed);
  EXPECT_LT(relative.last, 0.01 * relative.first);
  EXPECT_LT(relative.last, 0.3 * absolute.last);
  EXPECT_LT(relative.max_speed, 10.0);
  EXPECT_GT(none.max_speed, 100.0);  // the damping is what bounds it
}

}  // namespace
}  // namespace manip::control

// The kinematic simulation loop: samples, references, limits, reference gains and failures.

#include <gtest/gtest.h>

#include <random>

#include "manip/control/simulation.hpp"
#include "manip/control/velocity.hpp"
#include "manip/error.hpp"
#include "manip/spd/geometry.hpp"
#include "test_support.hpp"

namespace manip::control {
namespace {

struct Planar {
  Robot robot = parse_planar_chain("n=4;length=4");
  test::VelocityEllipsoidProvider provider{robot, "ee", {0, 1}, {0, 1}};
  Eigen::Vector4d q0{0.4, 0.6, -0.8, 0.9};
  Reference ref;
  Planar() { ref.M.push_back(test::state_at(provider, Eigen::Vector4d(-0.3, 1.2, 0.5, -0.6)).M); }
};

TEST(Simulation, RecordsNPlusOneSamplesWithDiagnostics) {
  Planar p;
  ManipulabilityTracking c(p.provider.dimensions(), TrackingSettings{});
  SimulationSettings sim;
  sim.dt = 0.01;
  sim.steps = 25;
  const Trajectory tr = simulate(p.provider, c, p.ref, p.q0, sim);
  ASSERT_EQ(tr.q.cols(), 26);
  ASSERT_EQ(tr.M.size(), 26u);
  EXPECT_EQ(tr.q.col(0), Eigen::VectorXd(p.q0));
  EXPECT_DOUBLE_EQ(tr.t(25), 0.25);
  EXPECT_EQ(tr.position_error.size(), 0);  // no position target
  for (int i = 0; i <= 25; ++i) {
    const TrackingState s = test::state_at(p.provider, tr.q.col(i));
    EXPECT_NEAR(tr.distance(i), spd::distance(s.M, p.ref.M[0]), 1e-12);
    EXPECT_LT((tr.x.col(i) - s.x).norm(), 1e-12);
    if (i > 0) {
      EXPECT_LT((tr.q.col(i) - tr.q.col(i - 1) - sim.dt * tr.qdot.col(i)).norm(), 1e-14);
      EXPECT_NEAR(tr.step_change(i), (tr.q.col(i) - tr.q.col(i - 1)).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_NEAR(tr.joint_speed(i), tr.qdot.col(i).norm(), 1e-15);
    }
  }
  EXPECT_LT(tr.distance(25), tr.distance(0));
}

TEST(Simulation, TimeVaryingReferenceUsesOneSamplePerStepAndHoldsTheLast) {
  Planar p;
  p.ref.M.push_back(test::state_at(p.provider, Eigen::Vector4d(0.3, 0.2, 0.1, 0.0)).M);
  ManipulabilityTracking c(p.provider.dimensions(), TrackingSettings{});
  SimulationSettings sim;
  sim.steps = 3;
  const Trajectory tr = simulate(p.provider, c, p.ref, p.q0, sim);
  EXPECT_NEAR(tr.distance(0), spd::distance(tr.M[0], p.ref.M[0]), 1e-12);
  EXPECT_NEAR(tr.distance(3), spd::distance(tr.M[3], p.ref.M[1]), 1e-12);
}

TEST(Simulation, LimitsAreNeverExceeded) {
  Planar p;
  TrackingSettings cfg;
  cfg.gain_M = Gain::scalar(20.0);
  ManipulabilityTracking c(p.provider.dimensions(), cfg);
  SimulationSettings sim;
  sim.steps = 200;
  sim.limits.velocity = Eigen::VectorXd::Constant(4, 0.5);
  sim.limits.lower = Eigen::VectorXd::Constant(4, -1.0);
  sim.limits.upper = Eigen::VectorXd::Constant(4, 1.0);
  const Trajectory tr = simulate(p.provider, c, p.ref, p.q0, sim);
  EXPECT_LE(tr.qdot.cwiseAbs().maxCoeff(), 0.5 + 1e-12);
  EXPECT_LE(tr.q.maxCoeff(), 1.0 + 1e-12);
  EXPECT_GE(tr.q.minCoeff(), -1.0 - 1e-12);
  EXPECT_TRUE(tr.limited.any());
  // Unlimited, the same run leaves the box: the limits were active, not idle.
  sim.limits = JointLimits{};
  const Trajectory free = simulate(p.provider, c, p.ref, p.q0, sim);
  EXPECT_GT(free.q.cwiseAbs().maxCoeff(), 1.0);
}

TEST(Simulation, ReferenceGainOverridesTheControllerGain) {
  Planar p;
  TrackingSettings cfg;
  cfg.gain_M = Gain::scalar(3.0);
  ManipulabilityTracking own(p.provider.dimensions(), cfg);
  ManipulabilityTracking overridden(p.provider.dimensions(), TrackingSettings{});
  Reference with_gain = p.ref;
  with_gain.gain_M.push_back(Gain::scalar(3.0));
  SimulationSettings sim;
  sim.steps = 20;
  const Trajectory a = simulate(p.provider, own, p.ref, p.q0, sim);
  const Trajectory b = simulate(p.provider, overridden, with_gain, p.q0, sim);
  const Trajectory c = simulate(p.provider, overridden, p.ref, p.q0, sim);
  EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_GT((a.q - c.q).cwiseAbs().maxCoeff(), 1e-3);
}

// Returns NaN Jacobians from the given update on, as a broken model would.
class BrokenProvider final : public StateProvider {
 public:
  BrokenProvider(StateProvider& inner, int from) : inner_(inner), from_(from) {}
  Dimensions dimensions() const override { return inner_.dimensions(); }
  void update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
              bool derivatives, TrackingState& s) override {
    inner_.update(q, qdot, derivatives, s);
    if (++calls_ > from_) s.Jm(0, 0) = std::nan("");
  }

 private:
  StateProvider& inner_;
  int from_, calls_ = 0;
};

TEST(Simulation, RejectsBadInputAndNeverPassesNaN) {
  Planar p;
  ManipulabilityTracking c(p.provider.dimensions(), TrackingSettings{});
  SimulationSettings sim;
  EXPECT_THROW(simulate(p.provider, c, p.ref, Eigen::VectorXd::Zero(3), sim), InvalidInput);
  Reference bad = p.ref;
  bad.M[0](0, 0) = -1.0;
  EXPECT_THROW(simulate(p.provider, c, bad, p.q0, sim), InvalidInput);
  Reference wrong_x = p.ref;
  wrong_x.x.push_back(Eigen::VectorXd::Zero(3));
  EXPECT_THROW(simulate(p.provider, c, wrong_x, p.q0, sim), InvalidInput);
  sim.dt = 0.0;
  EXPECT_THROW(simulate(p.provider, c, p.ref, p.q0, sim), InvalidInput);
  sim.dt = 0.01;
  BrokenProvider broken(p.provider, 3);
  EXPECT_THROW(simulate(broken, c, p.ref, p.q0, sim), InvalidInput);
}

}  // namespace
}  // namespace manip::control

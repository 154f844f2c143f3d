// One control step of the geometric nullspace controller (Eq:ManipTrackSecTask): the 4-DoF planar arm
// with a 2x2 ellipsoid and the Panda with a 6x6 ellipsoid, both holding the tip position. "Controller"
// times ManipulabilityTracking::compute on a given state; "Step" adds the state update (kinematics and
// manipulability Jacobian from the test provider).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "../control/kinematic_provider.hpp"
#include "manip/control/velocity.hpp"

namespace {

using manip::control::ManipulabilityTracking;
using manip::control::Priority;
using manip::control::Target;
using manip::control::TrackingSettings;
using manip::control::TrackingState;

struct Setup {
  manip::Robot robot;
  manip::test::VelocityEllipsoidProvider provider;
  TrackingState state;
  Target target;
  ManipulabilityTracking controller;
  Eigen::VectorXd q, qdot;

  Setup(manip::Robot r, const char* tip, std::vector<int> erows, std::vector<int> trows, Eigen::VectorXd q0,
        const Eigen::VectorXd& qd)
      : robot(std::move(r)),
        provider(robot, tip, std::move(erows), std::move(trows)),
        state(provider.dimensions()),
        controller(provider.dimensions(), secondary()),
        q(std::move(q0)),
        qdot(Eigen::VectorXd::Zero(q.size())) {
    provider.update(qd, qdot, false, state);
    target.M = state.M;
    provider.update(q, qdot, false, state);
    target.x = state.x;
  }
  static TrackingSettings secondary() {
    TrackingSettings s;
    s.priority = Priority::Secondary;
    return s;
  }
};

// data/robots/<file>, relative to this source file (tests/bench/).
std::string robot_path(const std::string& file) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind('/')) + "/../../data/robots/" + file;
}

Setup planar() {
  return Setup(manip::parse_planar_chain("n=4;length=4"), "ee", {0, 1}, {0, 1},
               Eigen::Vector4d(0.4, 0.6, -0.8, 0.9), Eigen::Vector4d(-0.3, 1.2, 0.5, -0.6));
}

Setup panda() {
  Eigen::VectorXd q(7), qd(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5;
  qd << -0.2, 0.3, -0.1, -1.6, 0.3, 1.4, 0.2;
  return Setup(manip::Robot::from_urdf_file(robot_path("panda.urdf")), "panda_hand_tcp", {0, 1, 2, 3, 4, 5},
               {0, 1, 2}, q, qd);
}

void run_controller(benchmark::State& bench, Setup s) {
  for (auto _ : bench) {
    s.controller.compute(s.state, s.target, s.qdot);
    benchmark::DoNotOptimize(s.qdot.data());
  }
}

void run_step(benchmark::State& bench, Setup s) {
  for (auto _ : bench) {
    s.provider.update(s.q, s.qdot, false, s.state);
    s.controller.compute(s.state, s.target, s.qdot);
    benchmark::DoNotOptimize(s.qdot.data());
  }
}

void BM_GeometricNullspaceController_Planar4_2x2(benchmark::State& b) { run_controller(b, planar()); }
void BM_GeometricNullspaceController_Panda_6x6(benchmark::State& b) { run_controller(b, panda()); }
void BM_GeometricNullspaceStep_Planar4_2x2(benchmark::State& b) { run_step(b, planar()); }
void BM_GeometricNullspaceStep_Panda_6x6(benchmark::State& b) { run_step(b, panda()); }

BENCHMARK(BM_GeometricNullspaceController_Planar4_2x2);
BENCHMARK(BM_GeometricNullspaceController_Panda_6x6);
BENCHMARK(BM_GeometricNullspaceStep_Planar4_2x2);
BENCHMARK(BM_GeometricNullspaceStep_Panda_6x6);

}  // namespace

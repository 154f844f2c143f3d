// One control step of the geometric nullspace controller (Eq:ManipTrackSecTask): the 4-DoF planar arm
// with a 2x2 ellipsoid and the Panda with a 6x6 ellipsoid, both holding the tip position. "Step" is what
// manip-track runs: the stack of TrackBatch::make_stack (position task, then the manipulability task in its
// nullspace) under the flags' defaults but --damping adaptive, its state update (the stack's kinematics and
// manipulability Jacobian) and its command. "ControllerStep" is what manip-track ran before the stacks:
// RobotStateProvider and ManipulabilityTracking ("Step" measured the test provider, kinematic_provider.hpp,
// with that controller); "Controller" the controller's compute alone on a given state. Each *_Plain is the
// step written plainly from the equations with dynamic Eigen types (plain_redundancy_step.hpp), its peer in
// the same run; the program prints the ratios (peer_ratio.hpp). Issue 20's goal: planar step >= 4x faster
// than its plain peer.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../control/kinematic_provider.hpp"
#include "manip/control/robot_state.hpp"
#include "manip/control/stack_tracking.hpp"
#include "manip/control/track_scenario.hpp"
#include "manip/control/velocity.hpp"
#include "peer_ratio.hpp"
#include "plain_redundancy_step.hpp"

namespace {

using manip::control::ManipulabilityTracking;
using manip::control::Priority;
using manip::control::Target;
using manip::control::TrackingSettings;
using manip::control::TrackingState;

struct Setup {
  std::shared_ptr<const manip::Robot> shared;
  const manip::Robot& robot;
  std::string tip;
  std::vector<int> erows, trows;
  manip::test::VelocityEllipsoidProvider provider;
  TrackingState state;
  Target target;
  ManipulabilityTracking controller;
  std::unique_ptr<manip::control::StackTracking> stack;             // manip-track's step
  std::unique_ptr<manip::control::RobotStateProvider> robot_state;  // its state update before the stacks
  Eigen::VectorXd q, qdot;

  Setup(manip::Robot r, const char* tip_name, std::vector<int> ellipsoid_rows, std::vector<int> task_rows,
        Eigen::VectorXd q0, const Eigen::VectorXd& qd)
      : shared(std::make_shared<const manip::Robot>(std::move(r))),
        robot(*shared),
        tip(tip_name),
        erows(std::move(ellipsoid_rows)),
        trows(std::move(task_rows)),
        provider(robot, tip, erows, trows),
        state(provider.dimensions()),
        controller(provider.dimensions(), secondary()),
        q(std::move(q0)),
        qdot(Eigen::VectorXd::Zero(q.size())) {
    provider.update(qd, qdot, false, state);
    target.M = state.M;
    provider.update(q, qdot, false, state);
    target.x = state.x;
    // manip-track --priority nullspace --hold-position --target-M (the ellipsoid of qd) --damping adaptive
    // (the plain peer's rule and the controller's default; the flags' default, relative, damps the planar
    // arm's J_m here and computes another command).
    manip::control::TrackScenario scenario;
    scenario.robot = shared;
    scenario.robot_name = "bench";
    scenario.tip = tip;
    scenario.task_rows.resize(static_cast<Eigen::Index>(erows.size()));
    for (std::size_t i = 0; i < erows.size(); ++i)
      scenario.task_rows(static_cast<Eigen::Index>(i)) = erows[i];
    scenario.q0 = {q};
    for (Eigen::Index i = 0; i < target.M.rows(); ++i)
      scenario.target_M.emplace_back(target.M.row(i).transpose());
    scenario.hold_position = true;
    scenario.priority = Priority::Secondary;
    scenario.model_limits = false;
    scenario.damping = manip::control::Damping::Rule::Adaptive;
    const manip::control::TrackBatch batch = manip::control::resolve(scenario);
    stack = batch.make_stack();
    robot_state = std::make_unique<manip::control::RobotStateProvider>(robot, batch.spec);
  }
  static TrackingSettings secondary() {
    TrackingSettings s;
    s.priority = Priority::Secondary;
    return s;
  }
};

std::string robot_path(const std::string& file) { return MANIP_SOURCE_DIR "/data/robots/" + file; }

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

void run_controller_step(benchmark::State& bench, Setup s) {
  for (auto _ : bench) {
    s.robot_state->update(s.q, s.qdot, false, s.state);
    s.controller.compute(s.state, s.target, s.qdot);
    benchmark::DoNotOptimize(s.qdot.data());
  }
}

void run_step(benchmark::State& bench, Setup s) {
  manip::control::StateProvider& provider = s.stack->provider();
  manip::control::Controller& law = s.stack->controller();
  for (auto _ : bench) {
    provider.update(s.q, s.qdot, false, s.state);
    law.compute(s.state, s.target, s.qdot);
    benchmark::DoNotOptimize(s.qdot.data());
  }
}

// The plain peer of run_step; skips with an error unless it, the stack and the controller compute the same
// command.
void run_plain_step(benchmark::State& bench, Setup s) {
  manip::bench::PlainRedundancyStep plain(s.robot, s.robot.body_index(s.tip), s.erows, s.trows, s.target.M,
                                          s.target.x);
  s.provider.update(s.q, s.qdot, false, s.state);
  s.controller.compute(s.state, s.target, s.qdot);
  const Eigen::VectorXd expected = s.qdot;
  s.stack->provider().update(s.q, Eigen::VectorXd::Zero(s.q.size()), false, s.state);
  s.stack->controller().compute(s.state, s.target, s.qdot);
  const Eigen::VectorXd qdot = plain.step(s.q);
  if (!((qdot - expected).norm() <= 1e-9 * expected.norm()) ||
      !((qdot - s.qdot).norm() <= 1e-9 * expected.norm())) {
    bench.SkipWithError("the plain step, the stack and the controller disagree");
    return;
  }
  for (auto _ : bench) benchmark::DoNotOptimize(plain.step(s.q).data());
}

void BM_GeometricNullspaceController_Planar4_2x2(benchmark::State& b) { run_controller(b, planar()); }
void BM_GeometricNullspaceController_Panda_6x6(benchmark::State& b) { run_controller(b, panda()); }
void BM_GeometricNullspaceStep_Planar4_2x2(benchmark::State& b) { run_step(b, planar()); }
void BM_GeometricNullspaceStep_Panda_6x6(benchmark::State& b) { run_step(b, panda()); }
void BM_GeometricNullspaceControllerStep_Planar4_2x2(benchmark::State& b) {
  run_controller_step(b, planar());
}
void BM_GeometricNullspaceControllerStep_Panda_6x6(benchmark::State& b) { run_controller_step(b, panda()); }
void BM_GeometricNullspaceStep_Planar4_2x2_Plain(benchmark::State& b) { run_plain_step(b, planar()); }
void BM_GeometricNullspaceStep_Panda_6x6_Plain(benchmark::State& b) { run_plain_step(b, panda()); }

BENCHMARK(BM_GeometricNullspaceController_Planar4_2x2);
BENCHMARK(BM_GeometricNullspaceController_Panda_6x6);
BENCHMARK(BM_GeometricNullspaceStep_Planar4_2x2);
BENCHMARK(BM_GeometricNullspaceStep_Panda_6x6);
BENCHMARK(BM_GeometricNullspaceControllerStep_Planar4_2x2);
BENCHMARK(BM_GeometricNullspaceControllerStep_Panda_6x6);
BENCHMARK(BM_GeometricNullspaceStep_Planar4_2x2_Plain);
BENCHMARK(BM_GeometricNullspaceStep_Panda_6x6_Plain);

}  // namespace

int main(int argc, char** argv) { return manip::bench::run_with_peer_ratios(argc, argv, {"_Plain"}); }

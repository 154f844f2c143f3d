// Kinematics and manipulability Jacobians on the hot path (GUIDE section 7). Each iteration computes, from
// q: forward kinematics, the tip Jacobian, dJ/dq, M and its Mandel manipulability Jacobian J_m
// (ManipulabilityWorkspace::compute; the WithTimeDerivative ones compute_derivative, adding dM/dt and
// d/dt J_m). Goals: 4-DoF planar (2x2) < 0.3 us, Panda 6x6 velocity < 2 us, dynamic < 8 us (issue 20).

#include <benchmark/benchmark.h>

#include <string>

#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace {

using manip::ManipulabilitySpec;
using manip::ManipulabilityType;

std::string robot_file(const char* name) { return std::string(MANIP_SOURCE_DIR "/data/robots/") + name; }

void run(benchmark::State& state, const manip::Robot& robot, const ManipulabilitySpec& spec) {
  manip::ManipulabilityWorkspace ws(robot, spec);
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(robot.num_joints(), 0.3, 1.2);
  q(robot.num_joints() - 1) = -0.7;
  for (auto _ : state) {
    ws.compute(q);
    benchmark::DoNotOptimize(ws.manipulability_jacobian().data());
    q(0) += 1e-9;  // a new configuration each time
  }
}

ManipulabilitySpec spec(ManipulabilityType type, std::string tip, std::vector<int> rows) {
  ManipulabilitySpec s;
  s.type = type;
  s.tips = {std::move(tip)};
  s.rows = std::move(rows);
  return s;
}

void BM_Planar4VelocityXY(benchmark::State& state) {
  const manip::Robot robot = manip::parse_planar_chain("n=4;length=4;mass=1");
  run(state, robot, spec(ManipulabilityType::Velocity, "ee", manip::task_rows::planar));
}
BENCHMARK(BM_Planar4VelocityXY);

void BM_PandaVelocityTranslation(benchmark::State& state) {
  const manip::Robot robot = manip::Robot::from_urdf_file(robot_file("panda.urdf"));
  run(state, robot, spec(ManipulabilityType::Velocity, "panda_hand_tcp", manip::task_rows::translation));
}
BENCHMARK(BM_PandaVelocityTranslation);

void BM_PandaVelocityFull(benchmark::State& state) {
  const manip::Robot robot = manip::Robot::from_urdf_file(robot_file("panda.urdf"));
  run(state, robot, spec(ManipulabilityType::Velocity, "panda_hand_tcp", manip::task_rows::full));
}
BENCHMARK(BM_PandaVelocityFull);

void BM_PandaDynamicFull(benchmark::State& state) {
  const manip::Robot robot = manip::Robot::from_urdf_file(robot_file("panda.urdf"));
  run(state, robot, spec(ManipulabilityType::Dynamic, "panda_hand_tcp", manip::task_rows::full));
}
BENCHMARK(BM_PandaDynamicFull);

// compute_derivative (J_m and its time derivative) of the Panda's full ellipsoid of `type`.
void run_with_time_derivative(benchmark::State& state, ManipulabilityType type) {
  const manip::Robot robot = manip::Robot::from_urdf_file(robot_file("panda.urdf"));
  manip::ManipulabilityWorkspace ws(robot, spec(type, "panda_hand_tcp", manip::task_rows::full));
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, 0.3, 1.2);
  const Eigen::VectorXd qdot = Eigen::VectorXd::LinSpaced(7, -0.5, 0.5);
  for (auto _ : state) {
    ws.compute_derivative(q, qdot);
    benchmark::DoNotOptimize(ws.manipulability_jacobian_dot().data());
    q(0) += 1e-9;
  }
}

void BM_PandaVelocityFullWithTimeDerivative(benchmark::State& state) {
  run_with_time_derivative(state, ManipulabilityType::Velocity);
}
BENCHMARK(BM_PandaVelocityFullWithTimeDerivative);

void BM_PandaDynamicFullWithTimeDerivative(benchmark::State& state) {
  run_with_time_derivative(state, ManipulabilityType::Dynamic);
}
BENCHMARK(BM_PandaDynamicFullWithTimeDerivative);

}  // namespace

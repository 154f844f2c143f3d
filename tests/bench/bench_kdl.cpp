// The kinematics module beside orocos-kdl on the Panda (data/robots/panda.urdf, tip panda_hand_tcp), in one
// run; each NAME_Kdl is the peer of NAME and the program prints the ratios (peer_ratio.hpp). Issue 20's
// goals: KDL / ours >= 2 for FK + J and for the inertia matrix, >= 5 for the dJ/dq tensor. tests/kdl checks
// that both compute the same quantities.
//   FkJacobian          forward_kinematics + tip_jacobian  |  ChainFkSolverPos_recursive +
//   ChainJntToJacSolver JacobianDerivative  the same + jacobian_joint_derivative (6 x n*n)  |
//   ChainJntToJacDotSolver, n calls
//                       with qdot = e_k (each computes its own J)
//   Inertia             forward_kinematics + inertia_matrix  |  ChainDynParam::JntToMass

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <string>

#include "kdl_chain.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "peer_ratio.hpp"

namespace {

struct Panda {
  manip::Robot robot = manip::Robot::from_urdf_file(MANIP_SOURCE_DIR "/data/robots/panda.urdf");
  int tip = robot.body_index("panda_hand_tcp");
  KDL::Chain chain = manip::test::kdl_chain(robot, tip);
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(robot.num_joints(), 0.3, 1.2);
};

void BM_FkJacobian_Panda(benchmark::State& state) {
  Panda p;
  manip::Data data(p.robot);
  manip::Jacobian jac(6, p.robot.num_joints());
  for (auto _ : state) {
    manip::forward_kinematics(p.robot, data, p.q);
    manip::tip_jacobian(p.robot, data, p.tip, jac);
    benchmark::DoNotOptimize(jac.data());
    p.q(0) += 1e-9;  // a new configuration each time
  }
}

void BM_FkJacobian_Panda_Kdl(benchmark::State& state) {
  Panda p;
  KDL::ChainFkSolverPos_recursive fk(p.chain);
  KDL::ChainJntToJacSolver jac_solver(p.chain);
  KDL::JntArray q(p.chain.getNrOfJoints());
  q.data = p.q;
  KDL::Frame frame;
  KDL::Jacobian jac(p.chain.getNrOfJoints());
  for (auto _ : state) {
    fk.JntToCart(q, frame);
    jac_solver.JntToJac(q, jac);
    benchmark::DoNotOptimize(&frame);
    benchmark::DoNotOptimize(jac.data.data());
    q(0) += 1e-9;
  }
}

void BM_JacobianDerivative_Panda(benchmark::State& state) {
  Panda p;
  const int n = p.robot.num_joints();
  manip::Data data(p.robot);
  manip::Jacobian jac(6, n);
  Eigen::MatrixXd djac(6, n * n);
  for (auto _ : state) {
    manip::forward_kinematics(p.robot, data, p.q);
    manip::tip_jacobian(p.robot, data, p.tip, jac);
    manip::jacobian_joint_derivative(jac, djac);
    benchmark::DoNotOptimize(djac.data());
    p.q(0) += 1e-9;
  }
}

void BM_JacobianDerivative_Panda_Kdl(benchmark::State& state) {
  Panda p;
  const unsigned n = p.chain.getNrOfJoints();
  KDL::ChainJntToJacDotSolver solver(p.chain);
  solver.setHybridRepresentation();
  KDL::JntArrayVel qv(n);
  qv.q.data = p.q;
  KDL::Jacobian djac(n);
  for (auto _ : state) {
    for (unsigned k = 0; k < n; ++k) {
      qv.qdot.data.setUnit(k);
      solver.JntToJacDot(qv, djac);
      benchmark::DoNotOptimize(djac.data.data());
    }
    qv.q(0) += 1e-9;
  }
}

void BM_Inertia_Panda(benchmark::State& state) {
  Panda p;
  manip::Data data(p.robot);
  for (auto _ : state) {
    manip::forward_kinematics(p.robot, data, p.q);
    manip::inertia_matrix(p.robot, data);
    benchmark::DoNotOptimize(data.inertia.data());
    p.q(0) += 1e-9;
  }
}

void BM_Inertia_Panda_Kdl(benchmark::State& state) {
  Panda p;
  KDL::ChainDynParam dyn(p.chain, KDL::Vector(0.0, 0.0, -9.81));
  KDL::JntArray q(p.chain.getNrOfJoints());
  q.data = p.q;
  KDL::JntSpaceInertiaMatrix mass(p.chain.getNrOfJoints());
  for (auto _ : state) {
    dyn.JntToMass(q, mass);
    benchmark::DoNotOptimize(mass.data.data());
    q(0) += 1e-9;
  }
}

BENCHMARK(BM_FkJacobian_Panda);
BENCHMARK(BM_FkJacobian_Panda_Kdl);
BENCHMARK(BM_JacobianDerivative_Panda);
BENCHMARK(BM_JacobianDerivative_Panda_Kdl);
BENCHMARK(BM_Inertia_Panda);
BENCHMARK(BM_Inertia_Panda_Kdl);

}  // namespace

int main(int argc, char** argv) { return manip::bench::run_with_peer_ratios(argc, argv, {"_Kdl"}); }

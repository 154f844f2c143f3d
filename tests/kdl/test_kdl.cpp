// orocos-kdl as an independent oracle: forward kinematics, the hybrid Jacobian (KDL is linear-first too),
// dJ/dq_k (ChainJntToJacDotSolver with qdot = e_k) and the joint-space inertia on the Panda and the planar
// arms, to 1e-10.

#include <gtest/gtest.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_chain.hpp"
#include "kinematics_test_models.hpp"

namespace manip {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kTol = 1e-10;

MatrixXd to_eigen(const KDL::Jacobian& j) { return j.data; }

void check_against_kdl(const std::string& file, const std::string& tip_name) {
  const Robot robot = Robot::from_urdf_file(test::robot_path(file));
  const int tip = robot.body_index(tip_name);
  const KDL::Chain chain = test::kdl_chain(robot, tip);
  const int n = robot.num_joints();
  ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), n);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::ChainJntToJacDotSolver jac_dot_solver(chain);
  jac_dot_solver.setHybridRepresentation();
  KDL::ChainDynParam dyn(chain, KDL::Vector(0.0, 0.0, -9.81));

  Data data(robot);
  Jacobian jac;
  MatrixXd djac;
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const VectorXd q = test::random_configuration(robot, rng);
    forward_kinematics(robot, data, q);
    tip_jacobian(robot, data, tip, jac);
    jacobian_joint_derivative(jac, djac);
    inertia_matrix(robot, data);

    KDL::JntArray kq(static_cast<unsigned>(n));
    kq.data = q;
    KDL::Frame frame;
    ASSERT_GE(fk.JntToCart(kq, frame), 0);
    const Eigen::Isometry3d& pose = data.pose[static_cast<std::size_t>(tip)];
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(frame.p(r), pose.translation()(r), kTol);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(frame.M(r, c), pose.linear()(r, c), kTol);
    }

    KDL::Jacobian kjac(static_cast<unsigned>(n));
    ASSERT_GE(jac_solver.JntToJac(kq, kjac), 0);
    EXPECT_LT((to_eigen(kjac) - jac).cwiseAbs().maxCoeff(), kTol);

    for (int k = 0; k < n; ++k) {
      KDL::JntArrayVel qv(static_cast<unsigned>(n));
      qv.q.data = q;
      qv.qdot.data = VectorXd::Unit(n, k);
      KDL::Jacobian kdot(static_cast<unsigned>(n));
      ASSERT_GE(jac_dot_solver.JntToJacDot(qv, kdot), 0);
      EXPECT_LT((to_eigen(kdot) - djac.middleCols(k * n, n)).cwiseAbs().maxCoeff(), kTol) << "dJ/dq_" << k;
    }

    KDL::JntSpaceInertiaMatrix mass(static_cast<unsigned>(n));
    ASSERT_GE(dyn.JntToMass(kq, mass), 0);
    EXPECT_LT((mass.data - data.inertia).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST(Kdl, PandaAgrees) { check_against_kdl("panda.urdf", "panda_hand_tcp"); }

TEST(Kdl, PlanarArmsAgree) {
  for (int n : {3, 4, 5, 6, 8}) {
    SCOPED_TRACE(n);
    check_against_kdl("planar_" + std::to_string(n) + "dof.urdf", "ee");
  }
}

}  // namespace
}  // namespace manip

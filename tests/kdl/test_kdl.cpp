// orocos-kdl as an independent oracle: forward kinematics, the hybrid Jacobian (KDL is linear-first too),
// dJ/dq_k (ChainJntToJacDotSolver with qdot = e_k) and the joint-space inertia on the Panda and the planar
// arms, to 1e-10. KDL has no mimic joints: a model with them is compared with KDL's chain of all its
// moving joints fed the coupled motion coordinates, contracted by C = d(motion)/dq (J = J_kdl C,
// dJ/dq_k = dJ_kdl/dt(C e_k) C, Lambda = C^T Lambda_kdl C).

#include <gtest/gtest.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <fstream>
#include <sstream>

#include "kdl_chain.hpp"
#include "kinematics_test_models.hpp"

namespace manip {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kTol = 1e-10;

MatrixXd to_eigen(const KDL::Jacobian& j) { return j.data; }

/// C restricted to the moving joints from the root to `tip` (KDL's joints): path motions x n.
MatrixXd path_coupling(const Robot& robot, int tip) {
  std::vector<int> path;
  for (int b = tip; b > 0; b = robot.body(b).parent)
    if (robot.body(b).motion >= 0) path.insert(path.begin(), b);
  MatrixXd c = MatrixXd::Zero(static_cast<Eigen::Index>(path.size()), robot.num_joints());
  for (std::size_t r = 0; r < path.size(); ++r) {
    const Body& b = robot.body(path[r]);
    c(static_cast<Eigen::Index>(r), b.joint) = b.multiplier;
  }
  return c;
}

/// Motion coordinates of the joints on the path to `tip`.
VectorXd path_motion(const Robot& robot, int tip, const VectorXd& q) {
  std::vector<double> out;
  for (int b = tip; b > 0; b = robot.body(b).parent) {
    const Body& body = robot.body(b);
    if (body.motion >= 0) out.insert(out.begin(), body.multiplier * q(body.joint) + body.offset);
  }
  return Eigen::Map<const VectorXd>(out.data(), static_cast<Eigen::Index>(out.size()));
}

void check_against_kdl(const Robot& robot, const std::string& tip_name) {
  const int tip = robot.body_index(tip_name);
  const KDL::Chain chain = test::kdl_chain(robot, tip);
  const int n = robot.num_joints();
  const MatrixXd coupling = path_coupling(robot, tip);
  const auto nk = static_cast<unsigned>(coupling.rows());
  ASSERT_EQ(chain.getNrOfJoints(), nk);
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
    frame_jacobian_derivative(robot, data, tip, data.pose[static_cast<std::size_t>(tip)].translation(), jac,
                              djac);
    inertia_matrix(robot, data);

    KDL::JntArray kq(nk);
    const VectorXd motion = path_motion(robot, tip, q);
    kq.data = motion;  // a copy into KDL's buffer: a moved VectorXd would hand KDL's allocation to our free
    KDL::Frame frame;
    ASSERT_GE(fk.JntToCart(kq, frame), 0);
    const Eigen::Isometry3d& pose = data.pose[static_cast<std::size_t>(tip)];
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(frame.p(r), pose.translation()(r), kTol);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(frame.M(r, c), pose.linear()(r, c), kTol);
    }

    KDL::Jacobian kjac(nk);
    ASSERT_GE(jac_solver.JntToJac(kq, kjac), 0);
    EXPECT_LT((to_eigen(kjac) * coupling - jac).cwiseAbs().maxCoeff(), kTol);

    for (int k = 0; k < n; ++k) {
      KDL::JntArrayVel qv(nk);
      qv.q.data = kq.data;
      qv.qdot.data = coupling.col(k);
      KDL::Jacobian kdot(nk);
      ASSERT_GE(jac_dot_solver.JntToJacDot(qv, kdot), 0);
      EXPECT_LT((to_eigen(kdot) * coupling - djac.middleCols(k * n, n)).cwiseAbs().maxCoeff(), kTol)
          << "dJ/dq_" << k;
    }

    KDL::JntSpaceInertiaMatrix mass(nk);
    ASSERT_GE(dyn.JntToMass(kq, mass), 0);
    EXPECT_LT((coupling.transpose() * mass.data * coupling - data.inertia).cwiseAbs().maxCoeff(), kTol);
  }
}

void check_against_kdl(const std::string& file, const std::string& tip_name) {
  check_against_kdl(Robot::from_urdf_file(test::robot_path(file)), tip_name);
}

TEST(Kdl, PandaAgrees) { check_against_kdl("panda.urdf", "panda_hand_tcp"); }

TEST(Kdl, PandaWithAMimicJointAgreesWithTheExpandedChain) {
  // A chain, so that KDL's inertia is the whole robot's: panda_joint7 = -0.5 panda_joint5 + 0.2.
  std::ifstream in(test::robot_path("panda.urdf"));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string joint7 = "<joint name=\"panda_joint7\" type=\"revolute\">";
  const std::size_t at = xml.find(joint7);
  ASSERT_NE(at, std::string::npos);
  xml.insert(at + joint7.size(), "<mimic joint=\"panda_joint5\" multiplier=\"-0.5\" offset=\"0.2\"/>");
  const Robot robot = Robot::from_urdf_string(xml, false, "panda with a mimic");
  ASSERT_EQ(robot.num_joints(), 6);
  check_against_kdl(robot, "panda_hand_tcp");
}

TEST(Kdl, PlanarArmsAgree) {
  for (int n : {3, 4, 5, 6, 8}) {
    SCOPED_TRACE(n);
    check_against_kdl("planar_" + std::to_string(n) + "dof.urdf", "ee");
  }
}

}  // namespace
}  // namespace manip

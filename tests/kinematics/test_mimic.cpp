// Mimic joints (URDF <mimic>): coupled, not degrees of freedom. The coupled model equals the expanded
// one (every joint independent) fed the coupled motion coordinates, J = J_m C and Lambda = C^T Lambda_m C;
// its derivatives agree with central finite differences (the FiniteDifferences suite runs on the Panda
// with fingers and a random tree with couplings; NAO's hands here); bad couplings are ModelErrors.

#include <gtest/gtest.h>

#include "kinematics_test_models.hpp"
#include "manip/error.hpp"

namespace manip {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::finite_difference;
using test::relative_error;

const std::string kNao = std::string(MANIP_SOURCE_DIR) + "/data/robots/nao_v50.urdf";

/// C = d(motion)/dq, num_motions x n.
MatrixXd coupling_matrix(const Robot& robot) {
  MatrixXd c = MatrixXd::Zero(robot.num_motions(), robot.num_joints());
  for (int m = 0; m < robot.num_motions(); ++m) {
    const Body& b = robot.body(robot.motion_body(m));
    c(m, b.joint) = b.multiplier;
  }
  return c;
}

TEST(Mimic, PandaFingersAreOneDegreeOfFreedomAndMoveTogether) {
  const Robot robot = Robot::from_urdf_file(test::robot_path("panda_gripper.urdf"));
  EXPECT_EQ(robot.num_joints(), 8);
  EXPECT_EQ(robot.num_motions(), 9);
  EXPECT_TRUE(robot.has_mimic());
  const Body& right = robot.body(robot.body_index("panda_rightfinger"));
  EXPECT_EQ(right.joint, 7);
  EXPECT_EQ(robot.body(robot.joint_body(7)).joint_name, "panda_finger_joint1");
  Data data(robot);
  VectorXd q = VectorXd::Zero(8);
  q(3) = -1.5;
  q(7) = 0.03;
  forward_kinematics(robot, data, q);
  const Eigen::Isometry3d hand = data.pose[static_cast<std::size_t>(robot.body_index("panda_hand"))];
  const auto in_hand = [&](const char* link) -> Eigen::Vector3d {
    return (hand.inverse() * data.pose[static_cast<std::size_t>(robot.body_index(link))]).translation();
  };
  EXPECT_LT((in_hand("panda_leftfinger") - Eigen::Vector3d(0.0, 0.03, 0.0584)).norm(), 1e-12);
  EXPECT_LT((in_hand("panda_rightfinger") - Eigen::Vector3d(0.0, -0.03, 0.0584)).norm(), 1e-12);
}

TEST(Mimic, ChainsResolveToTheRootLeader) {
  const Robot robot = test::mimic_tree(7);
  const Robot plain = test::random_tree(7);
  EXPECT_EQ(robot.num_motions(), plain.num_joints());
  EXPECT_EQ(robot.num_joints(), plain.num_joints() - 3);
  int mimics = 0;
  for (int m = 0; m < robot.num_motions(); ++m) {
    const Body& b = robot.body(robot.motion_body(m));
    if (b.mimic.joint.empty()) continue;
    ++mimics;
    const Body& leader = robot.body(robot.joint_body(b.joint));
    EXPECT_TRUE(leader.mimic.joint.empty()) << b.joint_name << " resolves to a mimic";
  }
  EXPECT_EQ(mimics, 3);
  // The mimic of a mimic: motion = 1.3 (-0.7 q + 0.3) - 0.1.
  const Body& last = robot.body(robot.motion_body(robot.num_motions() - 1));
  EXPECT_NEAR(last.multiplier, 1.3 * -0.7, 1e-15);
  EXPECT_NEAR(last.offset, 1.3 * 0.3 - 0.1, 1e-15);
}

void check_against_expanded(const Robot& robot, const std::vector<std::string>& tips) {
  const Robot full = test::expanded(robot);
  ASSERT_FALSE(full.has_mimic());
  ASSERT_EQ(full.num_joints(), robot.num_motions());
  const MatrixXd c = coupling_matrix(robot);
  Data data(robot), full_data(full);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const VectorXd q = test::random_configuration(robot, rng);
    forward_kinematics(robot, data, q);
    forward_kinematics(full, full_data, test::motion_coordinates(robot, q));
    for (int b = 0; b < robot.num_bodies(); ++b)
      ASSERT_LT((data.pose[static_cast<std::size_t>(b)].matrix() -
                 full_data.pose[static_cast<std::size_t>(b)].matrix())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12)
          << robot.body(b).name;
    for (const std::string& tip : tips) {
      Jacobian jac, full_jac;
      tip_jacobian(robot, data, robot.body_index(tip), jac);
      tip_jacobian(full, full_data, full.body_index(tip), full_jac);
      EXPECT_LT((jac - full_jac * c).cwiseAbs().maxCoeff(), 1e-12) << tip;
    }
    center_of_mass(robot, data);
    center_of_mass(full, full_data);
    EXPECT_LT((data.com_jacobian - full_data.com_jacobian * c).cwiseAbs().maxCoeff(), 1e-12);
    inertia_matrix(robot, data);
    inertia_matrix(full, full_data);
    EXPECT_LT(relative_error(data.inertia, c.transpose() * full_data.inertia * c), 1e-12);
  }
}

TEST(Mimic, CoupledModelIsTheExpandedModelContracted) {
  check_against_expanded(test::mimic_tree(7), test::leaves(test::mimic_tree(7)));
  check_against_expanded(Robot::from_urdf_file(test::robot_path("panda_gripper.urdf")),
                         {"panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"});
}

TEST(Mimic, NaoHandsAgreeWithFiniteDifferences) {
  const Robot nao = Robot::from_urdf_file(kNao);
  EXPECT_EQ(nao.num_motions(), 42);
  EXPECT_EQ(nao.num_joints(), 25);  // 42 moving joints, 17 of them mimic a hand or LHipYawPitch
  check_against_expanded(nao, {"r_gripper", "RFinger13_link", "l_sole"});
  const int finger = nao.body_index("RFinger13_link");
  std::mt19937 rng(12);
  const VectorXd q = test::random_configuration(nao, rng);
  const VectorXd qdot = test::random_configuration(nao, rng);
  Data shared(nao);  // one workspace for every evaluation: NAO's buffers are large
  const auto at = [&](const VectorXd& x) {
    forward_kinematics(nao, shared, x);
    return &shared;
  };
  const auto tip_terms = [&](const VectorXd& x, int which) -> MatrixXd {
    auto data = at(x);
    Jacobian jac, jac_dot;
    MatrixXd djac, djac_dot;
    frame_jacobian_time_derivatives(nao, *data, finger,
                                    data->pose[static_cast<std::size_t>(finger)].translation(), qdot, jac,
                                    djac, jac_dot, djac_dot);
    if (which == 0) return MatrixXd(data->pose[static_cast<std::size_t>(finger)].translation());
    if (which == 1) return jac;
    if (which == 2) return djac;
    return which == 3 ? MatrixXd(jac_dot) : djac_dot;
  };
  const auto j_of = [&](const VectorXd& x) { return tip_terms(x, 1); };
  const auto dj_of = [&](const VectorXd& x) { return tip_terms(x, 2); };
  EXPECT_LT(relative_error(tip_terms(q, 1).topRows<3>(),
                           finite_difference([&](const VectorXd& x) { return tip_terms(x, 0); }, q)),
            1e-6);
  EXPECT_LT(relative_error(tip_terms(q, 2), finite_difference(j_of, q)), 1e-6);
  EXPECT_LT(relative_error(tip_terms(q, 3), test::directional_difference(j_of, q, qdot)), 1e-6);
  EXPECT_LT(relative_error(tip_terms(q, 4), test::directional_difference(dj_of, q, qdot)), 1e-6);

  // Each finite difference evaluates only the function it differentiates.
  const auto dyn = [&](const VectorXd& x, bool derivatives) {
    auto data = at(x);
    if (derivatives) {
      center_of_mass_derivative(nao, *data);
      inertia_matrix_derivative(nao, *data);
    } else {
      center_of_mass(nao, *data);
      inertia_matrix(nao, *data);
    }
    return data;
  };
  Data d_data(nao);
  Data* d = &d_data;
  forward_kinematics(nao, *d, q);
  center_of_mass_time_derivatives(nao, *d, qdot);
  inertia_matrix_time_derivatives(nao, *d, qdot);
  const auto com = [&](const VectorXd& x) { return MatrixXd(dyn(x, false)->com); };
  const auto jcom = [&](const VectorXd& x) { return MatrixXd(dyn(x, false)->com_jacobian); };
  const auto djcom = [&](const VectorXd& x) { return dyn(x, true)->com_jacobian_derivative; };
  const auto inertia = [&](const VectorXd& x) { return dyn(x, false)->inertia; };
  const auto dinertia = [&](const VectorXd& x) { return dyn(x, true)->inertia_derivative; };
  EXPECT_LT(relative_error(d->com_jacobian, finite_difference(com, q)), 1e-6);
  EXPECT_LT(relative_error(d->com_jacobian_derivative, finite_difference(jcom, q)), 1e-6);
  EXPECT_LT(relative_error(d->com_jacobian_dot, test::directional_difference(jcom, q, qdot)), 1e-6);
  EXPECT_LT(relative_error(d->com_jacobian_derivative_dot, test::directional_difference(djcom, q, qdot)),
            1e-6);
  EXPECT_LT(relative_error(d->inertia_derivative, finite_difference(inertia, q)), 1e-6);
  EXPECT_LT(relative_error(d->inertia_dot, test::directional_difference(inertia, q, qdot)), 1e-6);
  EXPECT_LT(relative_error(d->inertia_derivative_dot, test::directional_difference(dinertia, q, qdot)), 1e-6);
}

// ------------------------------------------------------------------------------------- bad couplings

std::string model_error(const std::string& joints) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>" + joints + "</robot>";
  try {
    Robot::from_urdf_string(xml, false, "m.urdf");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "<no ModelError>";
}

std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type, const std::string& mimic, const std::string& limit = "-1 1") {
  const std::size_t space = limit.find(' ');
  std::string out = "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
                    "\"/><child link=\"" + child + "\"/><axis xyz=\"0 0 1\"/>";
  if (type != "fixed")
    out += "<limit lower=\"" + limit.substr(0, space) + "\" upper=\"" + limit.substr(space + 1) +
           "\" effort=\"1\" velocity=\"1\"/>";
  if (!mimic.empty()) out += mimic;
  return out + "</joint>";
}

TEST(Mimic, BadCouplingsAreModelErrorsNamingTheJoint) {
  EXPECT_EQ(model_error(joint("j1", "a", "b", "revolute", "") +
                        joint("j2", "b", "c", "revolute", "<mimic joint=\"nope\"/>")),
            "m.urdf: mimic joint 'j2': unknown leader joint 'nope'");
  EXPECT_EQ(model_error(joint("j1", "a", "b", "revolute", "<mimic joint=\"j2\"/>") +
                        joint("j2", "b", "c", "revolute", "<mimic joint=\"j1\"/>")),
            "m.urdf: mimic joint 'j1': the mimic couplings form a cycle ('j1' -> 'j2' -> 'j1')");
  EXPECT_EQ(model_error(joint("j1", "a", "b", "fixed", "") +
                        joint("j2", "b", "c", "revolute", "<mimic joint=\"j1\"/>")),
            "m.urdf: mimic joint 'j2': leader joint 'j1' is fixed");
  EXPECT_EQ(model_error(joint("j1", "a", "b", "revolute", "") +
                        joint("j2", "b", "c", "fixed", "<mimic joint=\"j1\"/>")),
            "m.urdf: fixed joint 'j2' cannot mimic 'j1'");
  EXPECT_EQ(model_error(joint("j1", "a", "b", "revolute", "", "0 1") +
                        joint("j2", "b", "c", "revolute", "<mimic joint=\"j1\" offset=\"3\"/>", "-1 1")),
            "m.urdf: the limits of mimic joint 'j2' leave joint 'j1' no position");
}

TEST(Mimic, MimicLimitsNarrowTheLeadersLimits) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>" +
      joint("j1", "a", "b", "revolute", "", "-1 1") +
      joint("j2", "b", "c", "revolute", "<mimic joint=\"j1\" multiplier=\"-2\" offset=\"0.5\"/>", "-1 1") +
      "</robot>";
  const Robot robot = Robot::from_urdf_string(xml);
  ASSERT_EQ(robot.num_joints(), 1);
  // -1 <= -2 q + 0.5 <= 1  <=>  -0.25 <= q <= 0.75; |-2 qdot| <= 1.
  EXPECT_DOUBLE_EQ(robot.q_min()(0), -0.25);
  EXPECT_DOUBLE_EQ(robot.q_max()(0), 0.75);
  EXPECT_DOUBLE_EQ(robot.qdot_max()(0), 0.5);
  EXPECT_DOUBLE_EQ(robot.effort_max()(0), 1.0);
  const Robot gripper = Robot::from_urdf_file(test::robot_path("panda_gripper.urdf"));
  EXPECT_DOUBLE_EQ(gripper.q_min()(7), 0.0);
  EXPECT_DOUBLE_EQ(gripper.q_max()(7), 0.04);
}

}  // namespace
}  // namespace manip

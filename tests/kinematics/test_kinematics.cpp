// Forward kinematics, Jacobians and their derivatives, CoM and inertia: closed forms and central finite
// differences on the planar arms, the Panda (fixed and floating base) and a random branched tree.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "kinematics_test_models.hpp"
#include "manip/error.hpp"

namespace manip {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::finite_difference;
using test::relative_error;

constexpr double kFdTol = 1e-6;

MatrixXd tip_position(const Robot& robot, int body, const VectorXd& q) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  return data.pose[static_cast<std::size_t>(body)].translation();
}

MatrixXd tip_rotation(const Robot& robot, int body, const VectorXd& q) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  return data.pose[static_cast<std::size_t>(body)].linear();
}

MatrixXd jacobian_at(const Robot& robot, int body, const VectorXd& q) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  Jacobian jac;
  tip_jacobian(robot, data, body, jac);
  return jac;
}

MatrixXd jacobian_derivative_at(const Robot& robot, int body, const VectorXd& q) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  Jacobian jac;
  MatrixXd djac;
  frame_jacobian_derivative(robot, data, body, data.pose[static_cast<std::size_t>(body)].translation(), jac,
                            djac);
  return djac;
}

/// d2J/dq2 (6 x n^3) through motion coordinates: jacobian_joint_second_derivative on the motion Jacobian,
/// contracted to q (the identity contraction for a robot without mimic joints).
MatrixXd jacobian_second_derivative_at(const Robot& robot, int body, const VectorXd& q) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  Jacobian jac;
  MatrixXd djac, d2jac;
  motion_jacobian(robot, data, body, data.pose[static_cast<std::size_t>(body)].translation(), jac);
  jacobian_joint_derivative(jac, djac);
  jacobian_joint_second_derivative(jac, djac, d2jac);
  const Eigen::Index n = robot.num_joints();
  MatrixXd out(6, n * n * n);
  contract_to_joints(robot, d2jac, 3, false, out);
  return out;
}

struct Dynamics {
  MatrixXd com, com_jacobian, com_jacobian_derivative, com_jacobian_dot, com_jacobian_derivative_dot, inertia,
      inertia_derivative, inertia_dot, inertia_derivative_dot;
};

Dynamics dynamics_at(const Robot& robot, const VectorXd& q, const VectorXd& qdot) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  center_of_mass_time_derivatives(robot, data, qdot);
  inertia_matrix_time_derivatives(robot, data, qdot);
  return {data.com,
          data.com_jacobian,
          data.com_jacobian_derivative,
          data.com_jacobian_dot,
          data.com_jacobian_derivative_dot,
          data.inertia,
          data.inertia_derivative,
          data.inertia_dot,
          data.inertia_derivative_dot};
}

TEST(PlanarChain, ForwardKinematicsAndJacobianMatchClosedForm) {
  const std::vector<double> lengths = {4.0, 3.0, 2.0, 1.5};
  const Robot robot = planar_chain(lengths);
  const VectorXd q = (VectorXd(4) << 0.3, -0.7, 1.1, 0.4).finished();
  Data data(robot);
  forward_kinematics(robot, data, q);
  double angle = 0.0, x = 0.0, y = 0.0;
  MatrixXd expected = MatrixXd::Zero(6, 4);
  for (int k = 0; k < 4; ++k) {
    angle += q(k);
    x += lengths[static_cast<std::size_t>(k)] * std::cos(angle);
    y += lengths[static_cast<std::size_t>(k)] * std::sin(angle);
  }
  const int ee = robot.body_index("ee");
  EXPECT_NEAR(data.pose[static_cast<std::size_t>(ee)].translation().x(), x, 1e-12);
  EXPECT_NEAR(data.pose[static_cast<std::size_t>(ee)].translation().y(), y, 1e-12);
  // Column k: z x (p_ee - p_k), angular z.
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d r = data.pose[static_cast<std::size_t>(ee)].translation() - data.origin.col(k);
    expected(0, k) = -r.y();
    expected(1, k) = r.x();
    expected(5, k) = 1.0;
  }
  Jacobian jac;
  tip_jacobian(robot, data, ee, jac);
  EXPECT_LT((jac - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PlanarChain, CompactDescriptionAndUrdfGiveTheSameModel) {
  const Robot compact = parse_planar_chain("n=4;length=4;mass=1");
  const Robot listed = parse_planar_chain("lengths=4,4,4,4;masses=1,1,1,1");
  const Robot urdf = Robot::from_urdf_file(test::robot_path("planar_4dof.urdf"));
  ASSERT_EQ(compact.num_joints(), 4);
  std::mt19937 rng(11);
  const VectorXd q = test::random_configuration(compact, rng);
  const VectorXd qdot = test::random_configuration(compact, rng);
  const Dynamics a = dynamics_at(compact, q, qdot), b = dynamics_at(listed, q, qdot),
                 c = dynamics_at(urdf, q, qdot);
  EXPECT_LT((a.inertia - c.inertia).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((a.inertia - b.inertia).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((jacobian_at(compact, compact.body_index("ee"), q) - jacobian_at(urdf, urdf.body_index("ee"), q))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  // Thin rods of mass 1 and length 4: a single link's inertia about its joint is m L^2 / 3.
  const Robot one = parse_planar_chain("n=1;length=4;mass=1");
  const Dynamics d = dynamics_at(one, VectorXd::Zero(1), VectorXd::Zero(1));
  EXPECT_NEAR(d.inertia(0, 0), 16.0 / 3.0, 1e-12);
}

TEST(PlanarChain, BadDescriptionsAreModelErrors) {
  EXPECT_THROW(parse_planar_chain("n=4"), ModelError);
  EXPECT_THROW(parse_planar_chain("n=4;length=abc"), ModelError);
  EXPECT_THROW(parse_planar_chain("n=2.5;length=1"), ModelError);
  EXPECT_THROW(parse_planar_chain("lengths=1,2;masses=1"), ModelError);
  EXPECT_THROW(parse_planar_chain("links=3"), ModelError);
  EXPECT_THROW(parse_planar_chain("lengths=1,-2"), ModelError);
  EXPECT_THROW(parse_planar_chain(""), ModelError);
}

TEST(FiniteDifferences, JacobianIsTheDerivativeOfForwardKinematics) {
  for (const test::TestModel& model : test::test_models()) {
    std::mt19937 rng(1);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorXd q = test::random_configuration(model.robot, rng);
      for (const std::string& tip : model.tips) {
        SCOPED_TRACE(model.name + " tip " + tip);
        const int body = model.robot.body_index(tip);
        const MatrixXd jac = jacobian_at(model.robot, body, q);
        const MatrixXd dp =
            finite_difference([&](const VectorXd& x) { return tip_position(model.robot, body, x); }, q);
        const MatrixXd dr =
            finite_difference([&](const VectorXd& x) { return tip_rotation(model.robot, body, x); }, q);
        const Eigen::Matrix3d r = tip_rotation(model.robot, body, q);
        for (int k = 0; k < model.robot.num_joints(); ++k) {
          EXPECT_LT(relative_error(jac.col(k).head<3>(), dp.col(k)), kFdTol) << "joint " << k;
          // dR/dq_k R^T = [w_k x]
          const Eigen::Matrix3d skew = dr.middleCols(3 * k, 3) * r.transpose();
          const Eigen::Vector3d w(skew(2, 1), skew(0, 2), skew(1, 0));
          EXPECT_LT(relative_error(jac.col(k).tail<3>(), w), kFdTol) << "joint " << k;
        }
      }
    }
  }
}

TEST(FiniteDifferences, JacobianJointDerivatives) {
  for (const test::TestModel& model : test::test_models()) {
    std::mt19937 rng(2);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorXd q = test::nonsingular_configuration(model.robot, model.tips, rng);
      const VectorXd qdot = test::random_configuration(model.robot, rng);
      for (const std::string& tip : model.tips) {
        SCOPED_TRACE(model.name + " tip " + tip);
        const int body = model.robot.body_index(tip);
        Data data(model.robot);
        forward_kinematics(model.robot, data, q);
        MatrixXd djac, djac_dot;
        Jacobian jac, jac_dot;
        frame_jacobian_time_derivatives(model.robot, data, body,
                                        data.pose[static_cast<std::size_t>(body)].translation(), qdot, jac,
                                        djac, jac_dot, djac_dot);
        EXPECT_LT((jac - jacobian_at(model.robot, body, q)).cwiseAbs().maxCoeff(), 1e-15);
        const MatrixXd d2jac = jacobian_second_derivative_at(model.robot, body, q);
        const auto j_of = [&](const VectorXd& x) { return jacobian_at(model.robot, body, x); };
        const auto dj_of = [&](const VectorXd& x) { return jacobian_derivative_at(model.robot, body, x); };
        EXPECT_LT(relative_error(djac, finite_difference(j_of, q)), kFdTol);
        // d2J block (j + k n) = d/dq_k (dJ/dq_j): the finite difference of dJ/dq stacks exactly that way.
        EXPECT_LT(relative_error(d2jac, finite_difference(dj_of, q)), kFdTol);
        EXPECT_LT(relative_error(jac_dot, test::directional_difference(j_of, q, qdot)), kFdTol);
        EXPECT_LT(relative_error(djac_dot, test::directional_difference(dj_of, q, qdot)), kFdTol);
      }
    }
  }
}

TEST(FiniteDifferences, CenterOfMassAndInertia) {
  for (const test::TestModel& model : test::test_models()) {
    SCOPED_TRACE(model.name);
    std::mt19937 rng(3);
    for (int trial = 0; trial < 3; ++trial) {
      const VectorXd q = test::random_configuration(model.robot, rng);
      const VectorXd qdot = test::random_configuration(model.robot, rng);
      const Dynamics d = dynamics_at(model.robot, q, qdot);
      const auto com = [&](const VectorXd& x) { return dynamics_at(model.robot, x, qdot).com; };
      const auto jcom = [&](const VectorXd& x) { return dynamics_at(model.robot, x, qdot).com_jacobian; };
      const auto inertia = [&](const VectorXd& x) { return dynamics_at(model.robot, x, qdot).inertia; };
      const auto dinertia = [&](const VectorXd& x) {
        return dynamics_at(model.robot, x, qdot).inertia_derivative;
      };
      EXPECT_LT(relative_error(d.com_jacobian, finite_difference(com, q)), kFdTol);
      EXPECT_LT(relative_error(d.com_jacobian_derivative, finite_difference(jcom, q)), kFdTol);
      const auto djcom = [&](const VectorXd& x) {
        return dynamics_at(model.robot, x, qdot).com_jacobian_derivative;
      };
      EXPECT_LT(relative_error(d.com_jacobian_dot, test::directional_difference(jcom, q, qdot)), kFdTol);
      EXPECT_LT(relative_error(d.com_jacobian_derivative_dot, test::directional_difference(djcom, q, qdot)),
                kFdTol);
      EXPECT_LT(relative_error(d.inertia_derivative, finite_difference(inertia, q)), kFdTol);
      EXPECT_LT(relative_error(d.inertia_dot, test::directional_difference(inertia, q, qdot)), kFdTol);
      EXPECT_LT(relative_error(d.inertia_derivative_dot, test::directional_difference(dinertia, q, qdot)),
                kFdTol);
      EXPECT_LT((d.inertia - d.inertia.transpose()).cwiseAbs().maxCoeff(), 1e-12);
      // Positive definite, except on the floating Panda (see FloatingBase below).
      if (model.name != "panda_floating") {
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(d.inertia).eigenvalues().minCoeff(), 0.0);
      }
    }
  }
}

/// Eq:InertiaMat written plainly: sum over the massive bodies of J_b^T diag(m_b I, R_b I_b R_b^T) J_b with
/// J_b the (mimic-contracted) Jacobian at b's CoM; the peer of the composite-rigid-body inertia_matrix.
MatrixXd inertia_by_jacobians(const Robot& robot, const VectorXd& q) {
  Data data(robot);
  forward_kinematics(robot, data, q);
  MatrixXd inertia = MatrixXd::Zero(robot.num_joints(), robot.num_joints());
  for (int b = 0; b < robot.num_bodies(); ++b) {
    const LinkInertia& link = robot.body(b).inertia;
    if (link.mass == 0.0) continue;
    const Eigen::Isometry3d& pose = data.pose[static_cast<std::size_t>(b)];
    Jacobian jac;
    frame_jacobian(robot, data, b, pose * link.com, jac);
    Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
    m.topLeftCorner<3, 3>() = link.mass * Eigen::Matrix3d::Identity();
    m.bottomRightCorner<3, 3>() = pose.linear() * link.inertia * pose.linear().transpose();
    inertia += jac.transpose() * m * jac;
  }
  return inertia;
}

TEST(CompositeRigidBody, InertiaEqualsTheSumOverBodiesOfTheirJacobians) {
  for (const test::TestModel& model : test::test_models()) {
    SCOPED_TRACE(model.name);
    std::mt19937 rng(5);
    for (int trial = 0; trial < 3; ++trial) {
      VectorXd q = test::random_configuration(model.robot, rng);
      // Far from the world origin (the composite inertias are taken about it), on the floating base.
      if (model.name == "panda_floating") q.head<3>() << 40.0, -25.0, 10.0;
      Data data(model.robot);
      forward_kinematics(model.robot, data, q);
      inertia_matrix(model.robot, data);
      EXPECT_LT(relative_error(data.inertia, inertia_by_jacobians(model.robot, q)), 1e-12);
    }
  }
}

TEST(FloatingBase, VirtualJointsMoveTheWholeRobot) {
  const Robot fixed = Robot::from_urdf_file(test::robot_path("panda.urdf"));
  const Robot floating = Robot::from_urdf_file(test::robot_path("panda.urdf"), true);
  ASSERT_EQ(floating.num_joints(), fixed.num_joints() + 6);
  EXPECT_EQ(floating.body(floating.joint_body(0)).name, "floating_base_x");
  std::mt19937 rng(4);
  const VectorXd q = test::random_configuration(fixed, rng);
  VectorXd qf = VectorXd::Zero(floating.num_joints());
  qf.tail(fixed.num_joints()) = q;
  qf.head<3>() << 0.1, -0.2, 0.3;
  const MatrixXd jf = jacobian_at(floating, floating.body_index("panda_hand_tcp"), qf);
  const MatrixXd j = jacobian_at(fixed, fixed.body_index("panda_hand_tcp"), q);
  EXPECT_LT((jf.rightCols(fixed.num_joints()) - j).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((jf.block<3, 3>(0, 0) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  // The floating robot's CoM Jacobian: unit translation columns, and finite differences elsewhere.
  Data data(floating);
  forward_kinematics(floating, data, qf);
  center_of_mass_derivative(floating, data);
  EXPECT_LT((data.com_jacobian.leftCols<3>() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  const auto com = [&](const VectorXd& x) {
    Data d(floating);
    forward_kinematics(floating, d, x);
    center_of_mass(floating, d);
    return MatrixXd(d.com);
  };
  const auto jcom = [&](const VectorXd& x) {
    Data d(floating);
    forward_kinematics(floating, d, x);
    center_of_mass(floating, d);
    return MatrixXd(d.com_jacobian);
  };
  EXPECT_LT(relative_error(data.com_jacobian, finite_difference(com, qf)), kFdTol);
  EXPECT_LT(relative_error(data.com_jacobian_derivative, finite_difference(jcom, qf)), kFdTol);
  // The massless virtual joints move the whole robot: the translational block is the total mass. The
  // last virtual rotation (about the base z axis) and panda_joint1 share one axis, so their difference
  // is a null motion of the inertia.
  inertia_matrix(floating, data);
  EXPECT_LT((data.inertia.topLeftCorner<3, 3>() - floating.total_mass() * Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  VectorXd null_motion = VectorXd::Zero(floating.num_joints());
  null_motion(5) = 1.0;
  null_motion(6) = -1.0;
  EXPECT_LT((data.inertia * null_motion).norm(), 1e-12);
  EXPECT_GT((data.inertia * VectorXd::Unit(floating.num_joints(), 7)).norm(), 1e-3);
}

// ------------------------------------------------------------------------------------- bad models

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "<no ModelError>";
}

constexpr const char* kHeader =
    "<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>";

TEST(BadModels, MissingFileNamesTheFile) {
  const std::string msg = message_of([] { Robot::from_urdf_file("/nonexistent/arm.urdf"); });
  EXPECT_NE(msg.find("/nonexistent/arm.urdf"), std::string::npos) << msg;
}

TEST(BadModels, UrdfParseErrorNamesTheSource) {
  const std::string msg =
      message_of([] { Robot::from_urdf_string("<robot name=\"x\"><link", false, "arm.urdf"); });
  EXPECT_NE(msg.find("arm.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("parse"), std::string::npos) << msg;
}

TEST(BadModels, UnknownTipLinkNamesTheLink) {
  const Robot robot = planar_chain({1.0, 1.0});
  const std::string msg = message_of([&] { robot.body_index("gripper"); });
  EXPECT_NE(msg.find("'gripper'"), std::string::npos) << msg;
}

TEST(BadModels, FloatingAndPlanarJointsAreUnsupported) {
  for (const char* type : {"floating", "planar"}) {
    const std::string xml = std::string(kHeader) + "<joint name=\"j\" type=\"" + type +
                            "\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>";
    const std::string msg = message_of([&] { Robot::from_urdf_string(xml, false, "bad.urdf"); });
    EXPECT_NE(msg.find("bad.urdf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'j'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(type), std::string::npos) << msg;
  }
}

TEST(BadModels, ContinuousJointIsARevolute) {
  const std::string xml = std::string(kHeader) +
                          "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/>"
                          "<origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/></joint></robot>";
  const Robot robot = Robot::from_urdf_string(xml);
  ASSERT_EQ(robot.num_joints(), 1);
  EXPECT_EQ(robot.body(1).type, JointType::Revolute);
}

TEST(BadModels, ZeroOrNegativeMassFailsOnlyWhenDynamicsAreAsked) {
  const Robot massless = planar_chain({1.0, 1.0});
  Data data(massless);
  forward_kinematics(massless, data, VectorXd::Zero(2));
  EXPECT_THROW(inertia_matrix(massless, data), ModelError);
  EXPECT_THROW(center_of_mass(massless, data), ModelError);

  const Robot last_massless = planar_chain({1.0, 1.0}, {1.0, 0.0});
  Data ldata(last_massless);
  forward_kinematics(last_massless, ldata, VectorXd::Zero(2));
  const std::string msg = message_of([&] { inertia_matrix(last_massless, ldata); });
  EXPECT_NE(msg.find("zero mass"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'joint2'"), std::string::npos) << msg;
  center_of_mass(last_massless, ldata);  // kinematic quantities need only a positive total mass
  EXPECT_NEAR(ldata.com.x(), 0.5, 1e-12);

  const Robot negative = planar_chain({1.0, 1.0}, {1.0, -1.0});
  Data ndata(negative);
  forward_kinematics(negative, ndata, VectorXd::Zero(2));
  const std::string nmsg = message_of([&] { inertia_matrix(negative, ndata); });
  EXPECT_NE(nmsg.find("negative mass"), std::string::npos) << nmsg;
  EXPECT_NE(nmsg.find("'link2'"), std::string::npos) << nmsg;
}

TEST(BadModels, WrongConfigurationSizeIsInvalidInput) {
  const Robot robot = planar_chain({1.0, 1.0});
  Data data(robot);
  EXPECT_THROW(forward_kinematics(robot, data, VectorXd::Zero(3)), InvalidInput);
  EXPECT_THROW(forward_kinematics(robot, data, VectorXd::Constant(2, NAN)), InvalidInput);
}

}  // namespace
}  // namespace manip

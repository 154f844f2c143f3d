// Manipulability ellipsoids against their definitions, and manipulability Jacobians and their time
// derivatives against central finite differences: velocity, force, dynamic, weighted, multi-arm and CoM,
// on the planar arms, the Panda (fixed and floating base) and a random branched tree.

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "kinematics_test_models.hpp"
#include "manip/error.hpp"
#include "manip/manipulability/manipulability.hpp"
#include "manip/spd/mandel.hpp"

namespace manip {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::relative_error;

constexpr double kFdTol = 1e-6;

struct Case {
  std::string name;
  const Robot* robot;
  ManipulabilitySpec spec;
};

MatrixXd m_at(const Robot& robot, const ManipulabilitySpec& spec, const VectorXd& q) {
  return manipulability(robot, spec, q);
}

MatrixXd tensor_at(const Robot& robot, const ManipulabilitySpec& spec, const VectorXd& q) {
  ManipulabilityWorkspace ws(robot, spec);
  ws.compute(q);
  return ws.tensor();
}

/// Checks dM/dq, J_m, dM/dt, d/dt(dM/dq) and d/dt J_m at `trials` seeded configurations.
void check_derivatives(const Case& c, int trials = 3) {
  SCOPED_TRACE(c.name);
  const Robot& robot = *c.robot;
  std::mt19937 rng(17);
  ManipulabilityWorkspace ws(robot, c.spec);
  for (int t = 0; t < trials; ++t) {
    const VectorXd q = c.spec.center_of_mass
                           ? test::random_configuration(robot, rng)
                           : test::nonsingular_configuration(robot, c.spec.tips, rng, c.spec.rows);
    const VectorXd qdot = test::random_configuration(robot, rng);
    ws.compute_derivative(q, qdot);
    const auto m_of = [&](const VectorXd& x) { return m_at(robot, c.spec, x); };
    const auto tensor_of = [&](const VectorXd& x) { return tensor_at(robot, c.spec, x); };
    const auto jm_of = [&](const VectorXd& x) { return manipulability_jacobian(robot, c.spec, x); };
    EXPECT_LT(relative_error(ws.tensor(), test::finite_difference(m_of, q)), kFdTol);
    for (int k = 0; k < robot.num_joints(); ++k) {
      const MatrixXd block = ws.tensor().middleCols(k * ws.dim(), ws.dim());
      EXPECT_LT((block - block.transpose()).cwiseAbs().maxCoeff(),
                1e-14 * (1.0 + block.cwiseAbs().maxCoeff()));
      EXPECT_LT(relative_error(ws.manipulability_jacobian().col(k), mandel::vec(block)), 1e-14);
    }
    EXPECT_LT(relative_error(ws.manipulability_dot(), test::directional_difference(m_of, q, qdot)), kFdTol);
    EXPECT_LT(relative_error(ws.tensor_dot(), test::directional_difference(tensor_of, q, qdot)), kFdTol);
    EXPECT_LT(relative_error(ws.manipulability_jacobian_dot(), test::directional_difference(jm_of, q, qdot)),
              kFdTol);
    // vec(dM/dt) = J_m qdot (the Mandel form of Eq:ManipJacobian).
    EXPECT_LT(
        (mandel::vec(ws.manipulability_dot()) - ws.manipulability_jacobian() * qdot).cwiseAbs().maxCoeff(),
        1e-10 * (1.0 + ws.manipulability_dot().norm()));
  }
}

ManipulabilitySpec spec(ManipulabilityType type, std::vector<std::string> tips, std::vector<int> rows,
                        VectorXd weights = {}) {
  ManipulabilitySpec s;
  s.type = type;
  s.tips = std::move(tips);
  s.rows = std::move(rows);
  s.weights = std::move(weights);
  return s;
}

ManipulabilitySpec com_spec(ManipulabilityType type, std::vector<int> rows) {
  ManipulabilitySpec s;
  s.type = type;
  s.center_of_mass = true;
  s.rows = std::move(rows);
  return s;
}

constexpr ManipulabilityType kTypes[] = {ManipulabilityType::Velocity, ManipulabilityType::Force,
                                         ManipulabilityType::Dynamic};

std::string type_name(ManipulabilityType t) {
  return t == ManipulabilityType::Velocity ? "velocity"
                                           : (t == ManipulabilityType::Force ? "force" : "dynamic");
}

VectorXd panda_limits(ManipulabilityType t) {
  VectorXd w(7);
  if (t == ManipulabilityType::Velocity)
    w << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  else
    w << 87, 87, 87, 87, 12, 12, 12;
  return w;
}

TEST(ManipulabilityJacobian, PlanarArms) {
  for (int n : {3, 4, 5, 6, 8}) {
    const Robot robot = Robot::from_urdf_file(test::robot_path("planar_" + std::to_string(n) + "dof.urdf"));
    VectorXd weights = VectorXd::LinSpaced(n, 0.5, 2.0);
    for (ManipulabilityType t : kTypes) {
      const std::string name = "planar" + std::to_string(n) + " " + type_name(t);
      check_derivatives({name, &robot, spec(t, {"ee"}, task_rows::planar)});
      check_derivatives({name + " weighted", &robot, spec(t, {"ee"}, task_rows::planar, weights)});
      check_derivatives({name + " com", &robot, com_spec(t, task_rows::planar)});
    }
  }
}

TEST(ManipulabilityJacobian, Panda) {
  const Robot robot = Robot::from_urdf_file(test::robot_path("panda.urdf"));
  for (ManipulabilityType t : kTypes) {
    for (const auto& rows : {task_rows::translation, task_rows::rotation, task_rows::full}) {
      const std::string name = "panda " + type_name(t) + " rows " + std::to_string(rows.size()) +
                               (rows[0] == 3 ? " rotation" : "");
      check_derivatives({name, &robot, spec(t, {"panda_hand_tcp"}, rows)});
      check_derivatives({name + " weighted", &robot, spec(t, {"panda_hand_tcp"}, rows, panda_limits(t))});
    }
    check_derivatives({"panda com " + type_name(t), &robot, com_spec(t, task_rows::translation)});
  }
}

TEST(ManipulabilityJacobian, FloatingBaseCenterOfMass) {
  const Robot robot = Robot::from_urdf_file(test::robot_path("panda.urdf"), true);
  // Dynamic needs a positive definite Lambda, which the floating Panda lacks (test_kinematics).
  for (ManipulabilityType t : {ManipulabilityType::Velocity, ManipulabilityType::Force})
    check_derivatives({"floating panda com " + type_name(t), &robot, com_spec(t, task_rows::translation)});
}

/// Grasp matrix of C contacts at `contacts` around an object at the origin, rows {0..5}:
/// G_i = [I 0; [r_i x] I] maps contact twists... here in the wrench form, columns per contact.
MatrixXd grasp_matrix(const std::vector<Eigen::Vector3d>& contacts) {
  MatrixXd g = MatrixXd::Zero(6, 6 * static_cast<Eigen::Index>(contacts.size()));
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Vector3d& r = contacts[i];
    Eigen::Matrix3d skew;
    skew << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    auto gi = g.middleCols(6 * static_cast<Eigen::Index>(i), 6);
    gi.topLeftCorner<3, 3>().setIdentity();
    gi.bottomRightCorner<3, 3>().setIdentity();
    gi.bottomLeftCorner<3, 3>() = skew;
  }
  return g;
}

TEST(ManipulabilityJacobian, RandomTreeSingleAndMultiTip) {
  const Robot robot = test::random_tree(7);
  const std::vector<std::string> tips = test::leaves(robot);
  ASSERT_GE(tips.size(), 2u);
  const std::vector<std::string> two = {tips[0], tips[1]};
  for (ManipulabilityType t : kTypes) {
    check_derivatives({"tree " + type_name(t), &robot, spec(t, {tips[0]}, task_rows::full)});
    ManipulabilitySpec translation = spec(t, two, task_rows::translation);
    translation.grasp = MatrixXd(3, 6);
    translation.grasp << MatrixXd::Identity(3, 3), MatrixXd::Identity(3, 3);
    check_derivatives({"tree two-tip translation " + type_name(t), &robot, translation});
    ManipulabilitySpec full = spec(t, two, task_rows::full);
    full.grasp = grasp_matrix({Eigen::Vector3d(0.1, 0.0, 0.05), Eigen::Vector3d(-0.1, 0.02, 0.0)});
    check_derivatives({"tree two-tip full " + type_name(t), &robot, full});
  }
}

// ------------------------------------------------------------------------- ellipsoid definitions

TEST(Ellipsoids, MatchTheirDefinitions) {
  const Robot robot = Robot::from_urdf_file(test::robot_path("panda.urdf"));
  std::mt19937 rng(21);
  const VectorXd q = test::nonsingular_configuration(robot, {"panda_hand_tcp"}, rng);
  Data data(robot);
  forward_kinematics(robot, data, q);
  Jacobian jac;
  tip_jacobian(robot, data, robot.body_index("panda_hand_tcp"), jac);
  inertia_matrix(robot, data);
  const MatrixXd lambda_inv = data.inertia.inverse();
  const MatrixXd jt = jac.topRows<3>();
  const auto m = [&](ManipulabilityType t, VectorXd w = {}) {
    return MatrixXd(
        manipulability(robot, spec(t, {"panda_hand_tcp"}, task_rows::translation, std::move(w)), q));
  };
  const double tol = 1e-10;
  EXPECT_LT(relative_error(m(ManipulabilityType::Velocity), jt * jt.transpose()), tol);
  EXPECT_LT(relative_error(m(ManipulabilityType::Force), (jt * jt.transpose()).inverse()), tol);
  const MatrixXd upsilon = jt * lambda_inv;
  EXPECT_LT(relative_error(m(ManipulabilityType::Dynamic), upsilon * upsilon.transpose()), tol);
  // Actuator contribution (section "Actuators contribution").
  const VectorXd wq = panda_limits(ManipulabilityType::Velocity),
                 wt = panda_limits(ManipulabilityType::Force);
  const MatrixXd wq2 = wq.array().square().matrix().asDiagonal();
  const MatrixXd omega = wt.array().square().inverse().matrix().asDiagonal();
  EXPECT_LT(relative_error(m(ManipulabilityType::Velocity, wq), jt * wq2 * jt.transpose()), tol);
  EXPECT_LT(relative_error(m(ManipulabilityType::Force, wt), (jt * omega * jt.transpose()).inverse()), tol);
  EXPECT_LT(
      relative_error(m(ManipulabilityType::Dynamic, wt), upsilon * omega.inverse() * upsilon.transpose()),
      tol);
}

TEST(Ellipsoids, MultiArmMatchesGraspDefinition) {
  const Robot robot = test::random_tree(7);
  const std::vector<std::string> tips = test::leaves(robot);
  std::mt19937 rng(22);
  const VectorXd q = test::random_configuration(robot, rng);
  ManipulabilitySpec s = spec(ManipulabilityType::Velocity, {tips[0], tips[1]}, task_rows::full);
  s.grasp = grasp_matrix({Eigen::Vector3d(0.1, 0.0, 0.05), Eigen::Vector3d(-0.1, 0.02, 0.0)});
  Data data(robot);
  forward_kinematics(robot, data, q);
  Jacobian j1, j2;
  tip_jacobian(robot, data, robot.body_index(tips[0]), j1);
  tip_jacobian(robot, data, robot.body_index(tips[1]), j2);
  MatrixXd ja(12, robot.num_joints());
  ja << j1, j2;
  // Eq:MultipleArmsVelocityMapping: M = G^+T J_a J_a^T G^+.
  const MatrixXd gpinv = s.grasp.completeOrthogonalDecomposition().pseudoInverse();
  EXPECT_LT(relative_error(manipulability(robot, s, q), gpinv.transpose() * ja * ja.transpose() * gpinv),
            1e-10);
}

TEST(Ellipsoids, CenterOfMassUsesTheComJacobian) {
  const Robot robot = Robot::from_urdf_file(test::robot_path("planar_4dof.urdf"));
  const VectorXd q = (VectorXd(4) << 0.2, 0.4, -0.3, 0.9).finished();
  Data data(robot);
  forward_kinematics(robot, data, q);
  center_of_mass(robot, data);
  const MatrixXd jc = data.com_jacobian.topRows<2>();
  EXPECT_LT(
      relative_error(manipulability(robot, com_spec(ManipulabilityType::Velocity, task_rows::planar), q),
                     jc * jc.transpose()),
      1e-12);
}

TEST(Ellipsoids, SharedKinematicsGiveTheSameTerms) {
  // compute(Data&) on forward kinematics done by the caller (a stack's shared state) equals compute(q),
  // for each type, a tip and the CoM; a workspace of another robot is refused.
  const Robot robot = Robot::from_urdf_file(test::robot_path("panda.urdf"));
  std::mt19937 rng(5);
  const VectorXd q = test::nonsingular_configuration(robot, {"panda_hand_tcp"}, rng);
  for (const auto t :
       {ManipulabilityType::Velocity, ManipulabilityType::Force, ManipulabilityType::Dynamic}) {
    for (const auto& sp :
         {spec(t, {"panda_hand_tcp"}, task_rows::full), com_spec(t, task_rows::translation)}) {
      SCOPED_TRACE(type_name(t) + (sp.center_of_mass ? " com" : " tip"));
      ManipulabilityWorkspace own(robot, sp), shared(robot, sp);
      own.compute(q);
      Data data(robot);
      forward_kinematics(robot, data, q);
      shared.compute(data);
      EXPECT_EQ(&shared.data(), &data);
      EXPECT_LT(relative_error(shared.manipulability(), own.manipulability()), 1e-15);
      EXPECT_LT(relative_error(shared.manipulability_jacobian(), own.manipulability_jacobian()), 1e-15);
    }
  }
  const Robot planar = Robot::from_urdf_file(test::robot_path("planar_4dof.urdf"));
  Data other(planar);
  ManipulabilityWorkspace ws(robot, spec(ManipulabilityType::Velocity, {"panda_hand_tcp"}, task_rows::full));
  EXPECT_THROW(ws.compute(other), InvalidInput);
}

// ------------------------------------------------------------------------------------ bad specs

TEST(BadSpecs, AreReportedClearly) {
  const Robot robot = Robot::from_urdf_file(test::robot_path("planar_4dof.urdf"));
  EXPECT_THROW(
      ManipulabilityWorkspace(robot, spec(ManipulabilityType::Velocity, {"hand"}, task_rows::planar)),
      ModelError);
  EXPECT_THROW(ManipulabilityWorkspace(robot, spec(ManipulabilityType::Velocity, {"ee"}, {0, 6})),
               InvalidInput);
  EXPECT_THROW(ManipulabilityWorkspace(robot, spec(ManipulabilityType::Velocity, {"ee"}, {0, 0})),
               InvalidInput);
  EXPECT_THROW(ManipulabilityWorkspace(robot, spec(ManipulabilityType::Velocity, {"ee", "link2"}, {0, 1})),
               InvalidInput);
  EXPECT_THROW(
      ManipulabilityWorkspace(robot, spec(ManipulabilityType::Velocity, {"ee"}, {0, 1}, VectorXd::Ones(3))),
      InvalidInput);
  EXPECT_THROW(
      ManipulabilityWorkspace(robot, spec(ManipulabilityType::Velocity, {"ee"}, {0, 1}, -VectorXd::Ones(4))),
      InvalidInput);
  EXPECT_THROW(ManipulabilityWorkspace(robot, com_spec(ManipulabilityType::Velocity, {0, 3})), InvalidInput);
  ManipulabilitySpec rank_deficient = spec(ManipulabilityType::Velocity, {"ee", "link2"}, {0, 1});
  rank_deficient.grasp = MatrixXd::Zero(2, 4);
  EXPECT_THROW(ManipulabilityWorkspace(robot, rank_deficient), InvalidInput);
  const Robot massless = planar_chain({1.0, 1.0});
  EXPECT_THROW(ManipulabilityWorkspace(massless, spec(ManipulabilityType::Dynamic, {"ee"}, {0, 1})),
               ModelError);
  // The stretched planar arm is singular in the xy plane: the force ellipsoid does not exist there.
  ManipulabilityWorkspace force(robot, spec(ManipulabilityType::Force, {"ee"}, task_rows::planar));
  EXPECT_THROW(force.compute(VectorXd::Zero(4)), ComputationError);
  EXPECT_THROW(force.compute(VectorXd::Zero(3)), InvalidInput);
}

}  // namespace
}  // namespace manip

#pragma once
// Shared by the kinematics, manipulability and KDL tests: the robot models under test, seeded random
// configurations, and central finite differences.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"

namespace manip::test {

inline std::string robot_path(const std::string& file) {
  return std::string(MANIP_SOURCE_DIR) + "/data/robots/" + file;
}

/// A model under test with the tip links its tests use.
struct TestModel {
  std::string name;
  Robot robot;
  std::vector<std::string> tips;
};

/// prefix followed by the number i ("b3"), built without operator+ (GCC 12 -Wrestrict false positive).
inline std::string numbered(const char* prefix, int i) {
  std::string out(prefix);
  out += std::to_string(i);
  return out;
}

/// A seeded random tree of `count` bodies: random parents (so it branches), revolute, prismatic and fixed
/// joints with random axes and placements, and random positive masses and SPD inertias.
inline Robot random_tree(unsigned seed, int count = 12) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Body> bodies(static_cast<std::size_t>(count));
  bodies[0].name = "b0";
  for (int i = 1; i < count; ++i) {
    Body& b = bodies[static_cast<std::size_t>(i)];
    b.name = numbered("b", i);
    b.joint_name = numbered("j", i);
    // Bodies 1..5 form a chain of moving joints; the others branch off it or off each other from body 3
    // on, so that every leaf is moved by several joints.
    b.parent = i <= 5 ? i - 1 : 3 + static_cast<int>(rng() % static_cast<unsigned>(i - 3));
    const int kind = static_cast<int>(rng() % 10);
    b.type = kind < 6 ? JointType::Revolute : (kind < 9 || i <= 5 ? JointType::Prismatic : JointType::Fixed);
    if (i == 1) b.type = JointType::Revolute;
    if (i == 2) b.type = JointType::Prismatic;
    b.axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    b.placement = Eigen::Isometry3d::Identity();
    b.placement.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    b.placement.translation() = 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    b.inertia.mass = 1.25 + 0.75 * u(rng);
    b.inertia.com = 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    Eigen::Matrix3d a;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a(r, c) = 0.3 * u(rng);
    b.inertia.inertia = a * a.transpose() + 0.01 * Eigen::Matrix3d::Identity();
  }
  return Robot(std::move(bodies), false, "random_tree");
}

/// random_tree(seed) with mimic couplings of every kind: a joint mimicking a descendant, one mimicking an
/// ancestor, a mimic of a mimic (resolved to the root leader), multipliers other than 1 and offsets.
inline Robot mimic_tree(unsigned seed, int count = 12) {
  std::vector<Body> bodies = random_tree(seed, count).bodies();
  std::vector<int> moving;
  for (int b = 1; b < count; ++b)
    if (bodies[static_cast<std::size_t>(b)].type != JointType::Fixed) moving.push_back(b);
  const auto mimic = [&](int follower, int leader, double multiplier, double offset) {
    bodies[static_cast<std::size_t>(follower)].mimic = {bodies[static_cast<std::size_t>(leader)].joint_name,
                                                        multiplier, offset};
  };
  const std::size_t last = moving.size() - 1;
  mimic(moving[1], moving[3], -0.7, 0.3);        // an ancestor mimics a descendant of the chain
  mimic(moving[last], moving[1], 1.3, -0.1);     // a mimic of a mimic
  mimic(moving[last - 1], moving[0], 0.5, 0.2);  // a leaf mimics the first joint
  return Robot(std::move(bodies), false, "mimic_tree");
}

/// The same bodies without their mimic couplings: every joint independent, q = the motion coordinates.
inline Robot expanded(const Robot& robot) {
  std::vector<Body> bodies = robot.bodies();
  for (Body& b : bodies) b.mimic = {};
  return Robot(std::move(bodies), false, robot.source() + " expanded");
}

/// The motion coordinates of q: multiplier * q(joint) + offset per moving joint (robot.hpp).
inline Eigen::VectorXd motion_coordinates(const Robot& robot, const Eigen::VectorXd& q) {
  Eigen::VectorXd out(robot.num_motions());
  for (int m = 0; m < robot.num_motions(); ++m) {
    const Body& b = robot.body(robot.motion_body(m));
    out(m) = b.multiplier * q(b.joint) + b.offset;
  }
  return out;
}

/// Number of moving joints between the root and body b.
inline int support_depth(const Robot& robot, int b) {
  int depth = 0;
  for (; b >= 0; b = robot.body(b).parent) depth += robot.body(b).joint >= 0 ? 1 : 0;
  return depth;
}

/// Leaves of a robot (bodies without children), the natural tips of a random tree, deepest first.
inline std::vector<std::string> leaves(const Robot& robot) {
  std::vector<bool> has_child(static_cast<std::size_t>(robot.num_bodies()), false);
  for (int b = 1; b < robot.num_bodies(); ++b)
    has_child[static_cast<std::size_t>(robot.body(b).parent)] = true;
  std::vector<int> bodies;
  for (int b = 1; b < robot.num_bodies(); ++b)
    if (!has_child[static_cast<std::size_t>(b)]) bodies.push_back(b);
  std::stable_sort(bodies.begin(), bodies.end(),
                   [&](int a, int b) { return support_depth(robot, a) > support_depth(robot, b); });
  std::vector<std::string> out;
  for (int b : bodies) out.push_back(robot.body(b).name);
  return out;
}

/// The planar arms (URDF), the Panda, the Panda on a floating base, a random branched tree, and two
/// models with mimic joints: the Panda with its fingers and the random tree with couplings.
inline std::vector<TestModel> test_models() {
  std::vector<TestModel> out;
  for (int n : {3, 4, 5, 6, 8})
    out.push_back({"planar" + std::to_string(n),
                   Robot::from_urdf_file(robot_path("planar_" + std::to_string(n) + "dof.urdf")),
                   {"ee", "link2"}});
  out.push_back(
      {"panda", Robot::from_urdf_file(robot_path("panda.urdf")), {"panda_hand_tcp", "panda_link4"}});
  out.push_back(
      {"panda_floating", Robot::from_urdf_file(robot_path("panda.urdf"), true), {"panda_hand_tcp"}});
  Robot tree = random_tree(7);
  std::vector<std::string> tips = leaves(tree);
  out.push_back({"random_tree", std::move(tree), std::move(tips)});
  out.push_back({"panda_gripper",
                 Robot::from_urdf_file(robot_path("panda_gripper.urdf")),
                 {"panda_hand_tcp", "panda_rightfinger"}});
  Robot coupled = mimic_tree(7);
  std::vector<std::string> coupled_tips = leaves(coupled);
  out.push_back({"mimic_tree", std::move(coupled), std::move(coupled_tips)});
  return out;
}

/// Seeded random configuration in [-pi, pi]^n (prismatic joints in [-0.5, 0.5]).
inline Eigen::VectorXd random_configuration(const Robot& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(robot.num_joints());
  for (int j = 0; j < robot.num_joints(); ++j)
    q(j) = robot.body(robot.joint_body(j)).type == JointType::Prismatic ? 0.5 * u(rng) : 3.14159 * u(rng);
  return q;
}

/// A random configuration where the `rows` x n tip Jacobian of every tip has singular values >= 1e-2
/// (kinematics_test_models.cpp: its SVD is compiled once, not in every test file).
Eigen::VectorXd nonsingular_configuration(const Robot& robot, const std::vector<std::string>& tips,
                                          std::mt19937& rng, const std::vector<int>& rows = {});

/// Central finite difference of f at q: n blocks side by side, block k = (f(q + h e_k) - f(q - h e_k)) / 2h.
inline Eigen::MatrixXd finite_difference(const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& f,
                                         const Eigen::VectorXd& q, double h = 1e-6) {
  const Eigen::MatrixXd f0 = f(q);
  const Eigen::Index n = q.size(), c = f0.cols();
  Eigen::MatrixXd out(f0.rows(), c * n);
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    out.middleCols(k * c, c) = (f(qp) - f(qm)) / (2.0 * h);
  }
  return out;
}

/// Central finite difference of f along the curve q + t qdot at t = 0.
inline Eigen::MatrixXd directional_difference(const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& f,
                                              const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                              double h = 1e-6) {
  return (f(q + h * qdot) - f(q - h * qdot)) / (2.0 * h);
}

/// max |a - b| / (1 + max |b|): the relative error the finite-difference tests bound.
inline double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

}  // namespace manip::test

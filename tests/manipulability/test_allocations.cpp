// Counting allocator: after construction, computing M, its manipulability Jacobian and the Jacobian of
// the 7-joint Panda (and the time derivatives) allocates nothing (GUIDE sections 3 and 7).
//
// counting_allocator.hpp replaces the allocator of this test executable; sanitizer builds skip the test.

#include <gtest/gtest.h>

#include "counting_allocator.hpp"
#include "kinematics_test_models.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace manip {
namespace {

using manip::testing::count_allocations;

TEST(Allocations, CounterSeesHeapAllocations) {
  if (!manip::testing::kCountsAllocations)
    GTEST_SKIP() << "sanitizer build: malloc is intercepted by the sanitizer";
  // The counter itself must work, or the zero counts below would prove nothing.
  EXPECT_GE(count_allocations([] {
              Eigen::MatrixXd m = Eigen::MatrixXd::Random(7, 7);
              ASSERT_GT(m.size(), 0);
            }),
            1);
  EXPECT_GE(count_allocations([] {
              auto p = std::make_unique<int>(3);
              ASSERT_EQ(*p, 3);
            }),
            1);
}

/// Every manipulability type, rows, weights, the CoM and two tips on a Panda model, then the kinematics
/// layer alone: after construction, nothing allocates.
void expect_no_allocations(const Robot& robot) {
  const Eigen::Index n = robot.num_joints();
  std::mt19937 rng(31);
  const Eigen::VectorXd q1 = test::random_configuration(robot, rng),
                        q2 = test::random_configuration(robot, rng);
  const Eigen::VectorXd qdot = test::random_configuration(robot, rng);

  ManipulabilitySpec base;
  base.tips = {"panda_hand_tcp"};
  std::vector<ManipulabilitySpec> specs;
  for (ManipulabilityType t :
       {ManipulabilityType::Velocity, ManipulabilityType::Force, ManipulabilityType::Dynamic}) {
    for (const auto& rows : {task_rows::translation, task_rows::full}) {
      ManipulabilitySpec s = base;
      s.type = t;
      s.rows = rows;
      specs.push_back(s);
      s.weights = Eigen::VectorXd::LinSpaced(n, 1.0, 3.0);
      specs.push_back(s);
    }
  }
  ManipulabilitySpec com;
  com.center_of_mass = true;
  com.rows = task_rows::translation;
  specs.push_back(com);
  ManipulabilitySpec two = base;
  two.tips = {"panda_hand_tcp", "panda_link4"};
  two.rows = task_rows::translation;
  two.grasp = Eigen::MatrixXd(3, 6);
  two.grasp << Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(3, 3);
  specs.push_back(two);

  for (const ManipulabilitySpec& spec : specs) {
    ManipulabilityWorkspace ws(robot, spec);
    double sink = 0.0;
    const long count = count_allocations([&] {
      for (const Eigen::VectorXd* q : {&q1, &q2}) {
        ws.compute(*q);
        sink += ws.manipulability()(0, 0) + ws.manipulability_jacobian()(0, 0) + ws.task_jacobian()(0, 0);
        ws.compute_derivative(*q, qdot);
        sink += ws.manipulability_jacobian_dot()(0, 0);
      }
    });
    EXPECT_EQ(count, 0) << "type " << static_cast<int>(spec.type) << " rows " << spec.rows.size() << " tips "
                        << spec.tips.size() << " com " << spec.center_of_mass;
    EXPECT_TRUE(std::isfinite(sink));
  }

  // The kinematics layer alone: FK, Jacobian and its derivatives into preallocated outputs.
  Data data(robot);
  Jacobian jac(6, n), jac_dot(6, n);
  Eigen::MatrixXd djac(6, n * n), djac_dot(6, n * n);
  const int tip = robot.body_index("panda_hand_tcp");
  EXPECT_EQ(count_allocations([&] {
              forward_kinematics(robot, data, q1);
              tip_jacobian(robot, data, tip, jac);
              if (!robot.has_mimic()) jacobian_joint_derivative(jac, djac);
              const Eigen::Vector3d point = data.pose[static_cast<std::size_t>(tip)].translation();
              frame_jacobian_time_derivatives(robot, data, tip, point, qdot, jac, djac, jac_dot, djac_dot);
              center_of_mass_time_derivatives(robot, data, qdot);
              inertia_matrix_time_derivatives(robot, data, qdot);
            }),
            0);
}

TEST(Allocations, PandaComputeAllocatesNothingAfterConstruction) {
  if (!manip::testing::kCountsAllocations)
    GTEST_SKIP() << "sanitizer build: malloc is intercepted by the sanitizer";
  expect_no_allocations(Robot::from_urdf_file(test::robot_path("panda.urdf")));
}

TEST(Allocations, PandaWithMimicFingersComputeAllocatesNothing) {
  if (!manip::testing::kCountsAllocations)
    GTEST_SKIP() << "sanitizer build: malloc is intercepted by the sanitizer";
  expect_no_allocations(Robot::from_urdf_file(test::robot_path("panda_gripper.urdf")));
}

}  // namespace
}  // namespace manip

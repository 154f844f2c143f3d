// The project's own models (data/robots/{allegro_right,nao_v50,baxter}.urdf, written by
// scripts/generate-robot-models.py) agree with the public URDFs they come from (../shared/robots): the
// same bodies, joints, limits and couplings, the same forward kinematics of every body and the same
// joint-space inertia on random configurations. Skipped where ../shared is absent.

#include <gtest/gtest.h>

#include <filesystem>

#include "kinematics_test_models.hpp"
#include "manip/error.hpp"

namespace manip {
namespace {

void expect_same_model(const std::string& file) {
  const std::string shared = std::string(MANIP_SOURCE_DIR) + "/../shared/robots/" + file;
  if (!std::filesystem::exists(shared)) GTEST_SKIP() << shared << " is absent (../shared)";
  const Robot ours = Robot::from_urdf_file(test::robot_path(file));
  const Robot theirs = Robot::from_urdf_file(shared);
  ASSERT_EQ(ours.num_bodies(), theirs.num_bodies());
  ASSERT_EQ(ours.num_joints(), theirs.num_joints());
  ASSERT_EQ(ours.num_motions(), theirs.num_motions());
  EXPECT_EQ(ours.total_mass(), theirs.total_mass());
  EXPECT_EQ(ours.q_min(), theirs.q_min());
  EXPECT_EQ(ours.q_max(), theirs.q_max());
  EXPECT_EQ(ours.qdot_max(), theirs.qdot_max());
  EXPECT_EQ(ours.effort_max(), theirs.effort_max());
  for (int b = 0; b < ours.num_bodies(); ++b) {
    EXPECT_EQ(ours.body(b).name, theirs.body(b).name);
    EXPECT_EQ(ours.body(b).joint_name, theirs.body(b).joint_name);
    EXPECT_EQ(ours.body(b).joint, theirs.body(b).joint);
    EXPECT_EQ(ours.body(b).multiplier, theirs.body(b).multiplier);
  }
  Data a(ours), b(theirs);
  std::mt19937 rng(21);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::random_configuration(ours, rng);
    forward_kinematics(ours, a, q);
    forward_kinematics(theirs, b, q);
    for (int i = 0; i < ours.num_bodies(); ++i)
      EXPECT_EQ(a.pose[static_cast<std::size_t>(i)].matrix(), b.pose[static_cast<std::size_t>(i)].matrix())
          << ours.body(i).name;
    if (ours.total_mass() > 0.0) {
      center_of_mass(ours, a);
      center_of_mass(theirs, b);
      EXPECT_EQ(a.com, b.com);
    }
    const bool dynamics = [&] {
      try {
        ours.require_dynamics();
        return true;
      } catch (const ModelError&) {
        return false;
      }
    }();
    if (dynamics) {
      inertia_matrix(ours, a);
      inertia_matrix(theirs, b);
      EXPECT_EQ(a.inertia, b.inertia);
    }
  }
}

TEST(GeneratedModels, AllegroRightAgreesWithItsSource) { expect_same_model("allegro_right.urdf"); }
TEST(GeneratedModels, NaoAgreesWithItsSource) { expect_same_model("nao_v50.urdf"); }
TEST(GeneratedModels, BaxterAgreesWithItsSource) { expect_same_model("baxter.urdf"); }

}  // namespace
}  // namespace manip

// URDF joint limits in the model, per q index: the Panda's against the numbers of its file, unbounded
// where the URDF gives none (continuous joints, velocity or effort 0, floating-base virtual joints), and
// bad limits as ModelErrors naming the joint.

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include "kinematics_test_models.hpp"
#include "manip/error.hpp"

namespace manip {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct FileLimit {
  std::string joint;
  double lower, upper, effort, velocity;
};

/// The <limit> of every revolute or prismatic joint of a URDF file, read with a regular expression
/// (independently of urdfdom), in file order.
std::vector<FileLimit> limits_in_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::regex joint(
      R"re(<joint name="([^"]+)" type="(revolute|prismatic)">[^]*?<limit lower="([^"]+)" )re"
      R"re(upper="([^"]+)" effort="([^"]+)" velocity="([^"]+)"/>)re");
  std::vector<FileLimit> out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), joint); it != std::sregex_iterator(); ++it)
    out.push_back(
        {(*it)[1], std::stod((*it)[3]), std::stod((*it)[4]), std::stod((*it)[5]), std::stod((*it)[6])});
  return out;
}

TEST(JointLimits, PandaLimitsAreTheFilesNumbers) {
  const std::string path = test::robot_path("panda.urdf");
  const std::vector<FileLimit> file = limits_in_file(path);
  ASSERT_EQ(file.size(), 7u);
  for (bool floating : {false, true}) {
    const Robot robot = Robot::from_urdf_file(path, floating);
    const int shift = floating ? 6 : 0;
    ASSERT_EQ(robot.num_joints(), 7 + shift);
    for (int j = 0; j < shift; ++j) {
      EXPECT_EQ(robot.q_min()(j), -kInf);
      EXPECT_EQ(robot.q_max()(j), kInf);
      EXPECT_EQ(robot.qdot_max()(j), kInf);
      EXPECT_EQ(robot.effort_max()(j), kInf);
    }
    for (int j = 0; j < 7; ++j) {
      const FileLimit& f = file[static_cast<std::size_t>(j)];
      const int q = j + shift;
      SCOPED_TRACE(f.joint);
      EXPECT_EQ(robot.body(robot.joint_body(q)).joint_name, f.joint);
      EXPECT_EQ(robot.q_min()(q), f.lower);
      EXPECT_EQ(robot.q_max()(q), f.upper);
      EXPECT_EQ(robot.qdot_max()(q), f.velocity);
      EXPECT_EQ(robot.effort_max()(q), f.effort);
      EXPECT_EQ(robot.body(robot.joint_body(q)).limits.upper, f.upper);
    }
  }
  // Spot checks, in case the regular expression and the loader shared a mistake.
  const Robot panda = Robot::from_urdf_file(path);
  EXPECT_EQ(panda.q_max()(3), -0.0698);
  EXPECT_EQ(panda.q_min()(5), -0.0175);
  EXPECT_EQ(panda.effort_max()(6), 12.0);
  EXPECT_EQ(panda.qdot_max()(0), 2.175);
}

std::string urdf(const std::string& type, const std::string& limit) {
  return "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"" + type +
         "\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>" + limit + "</joint></robot>";
}

std::string model_error(const std::string& xml) {
  try {
    Robot::from_urdf_string(xml, false, "l.urdf");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "<no ModelError>";
}

TEST(JointLimits, UnboundedWhereTheUrdfGivesNone) {
  const Robot continuous = Robot::from_urdf_string(
      urdf("continuous", "<limit lower=\"-1\" upper=\"1\" effort=\"3\" velocity=\"2\"/>"));
  EXPECT_EQ(continuous.q_min()(0), -kInf);
  EXPECT_EQ(continuous.q_max()(0), kInf);
  EXPECT_EQ(continuous.qdot_max()(0), 2.0);
  EXPECT_EQ(continuous.effort_max()(0), 3.0);
  const Robot bare = Robot::from_urdf_string(urdf("continuous", ""));
  EXPECT_EQ(bare.qdot_max()(0), kInf);
  EXPECT_EQ(bare.effort_max()(0), kInf);
  // The Allegro hand's URDF writes effort="0" velocity="0" for "not specified".
  const Robot zeros = Robot::from_urdf_string(
      urdf("revolute", "<limit lower=\"-0.5\" upper=\"1\" effort=\"0\" velocity=\"0\"/>"));
  EXPECT_EQ(zeros.q_min()(0), -0.5);
  EXPECT_EQ(zeros.q_max()(0), 1.0);
  EXPECT_EQ(zeros.qdot_max()(0), kInf);
  EXPECT_EQ(zeros.effort_max()(0), kInf);
  const Robot planar = planar_chain({1.0, 1.0});
  EXPECT_EQ(planar.q_max()(1), kInf);
}

TEST(JointLimits, BadLimitsAreModelErrorsNamingTheJoint) {
  EXPECT_EQ(model_error(urdf("revolute", "<limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>")),
            "l.urdf: joint 'j': lower limit 1.000000 above upper limit -1.000000");
  EXPECT_EQ(model_error(urdf("prismatic", "<limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"-2\"/>")),
            "l.urdf: joint 'j': negative velocity limit -2.000000");
  EXPECT_EQ(model_error(urdf("prismatic", "<limit lower=\"0\" upper=\"1\" effort=\"-1\" velocity=\"2\"/>")),
            "l.urdf: joint 'j': negative effort limit -1.000000");
}

}  // namespace
}  // namespace manip

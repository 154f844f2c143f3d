// Loading URDF models: trees that are not trees (cycles, links with two parents), very deep chains,
// urdfdom's own diagnostics (one ModelError line, nothing on stderr), paths that are not files.

#include <gtest/gtest.h>

#include <string>

#include "kinematics_test_models.hpp"
#include "manip/error.hpp"

namespace manip {
namespace {

std::string model_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "<no ModelError>";
}

std::string link(const std::string& name) { return "<link name=\"" + name + "\"/>"; }

std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "fixed", const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + extra + "</joint>";
}

std::string robot(const std::string& body) {
  return "<?xml version=\"1.0\"?><robot name=\"r\">" + body + "</robot>";
}

TEST(UrdfLoading, LinkWithTwoParentJointsIsAModelErrorNamingIt) {
  // The cycle of issue 18: a -> b -> c -> b. urdfdom accepts it (a is the only link without a parent).
  const std::string xml = robot(link("a") + link("b") + link("c") + joint("j1", "a", "b") +
                                joint("j2", "b", "c") + joint("j3", "c", "b"));
  const std::string msg = model_error([&] { Robot::from_urdf_string(xml, false, "cycle.urdf"); });
  EXPECT_NE(msg.find("cycle.urdf: link 'b' has two parent joints 'j1' and 'j3'"), std::string::npos) << msg;
}

TEST(UrdfLoading, DiamondIsAModelErrorNamingTheSharedLink) {
  const std::string xml = robot(link("a") + link("b") + link("c") + link("d") + joint("ab", "a", "b") +
                                joint("ac", "a", "c") + joint("bd", "b", "d") + joint("cd", "c", "d"));
  const std::string msg = model_error([&] { Robot::from_urdf_string(xml, false, "diamond.urdf"); });
  EXPECT_NE(msg.find("link 'd' has two parent joints 'bd' and 'cd'"), std::string::npos) << msg;
}

TEST(UrdfLoading, CycleDetachedFromTheRootIsAModelErrorNamingALink) {
  const std::string xml =
      robot(link("a") + link("b") + link("c") + joint("j1", "b", "c") + joint("j2", "c", "b"));
  const std::string msg = model_error([&] { Robot::from_urdf_string(xml, false, "loop.urdf"); });
  EXPECT_NE(msg.find("loop.urdf: link 'b' is not connected to the root link 'a'"), std::string::npos) << msg;
}

TEST(UrdfLoading, ChainOfAHundredThousandLinksLoads) {
  constexpr int kLinks = 100000;
  std::string body = link("l0");
  for (int i = 1; i <= kLinks; ++i) {
    const std::string name = test::numbered("l", i);
    body += link(name);
    body += joint(test::numbered("j", i), test::numbered("l", i - 1), name, "continuous",
                  "<origin xyz=\"0.01 0 0\"/><axis xyz=\"0 0 1\"/>");
  }
  const Robot deep = Robot::from_urdf_string(robot(body), false, "deep.urdf");
  ASSERT_EQ(deep.num_bodies(), kLinks + 1);
  EXPECT_EQ(deep.num_joints(), kLinks);
  const int tip = deep.body_index(test::numbered("l", kLinks));
  EXPECT_EQ(tip, kLinks);
  EXPECT_TRUE(deep.supports(0, tip));
}

TEST(UrdfLoading, UrdfdomErrorsAreOneModelErrorLineAndNothingOnStderr) {
  const std::string xml = robot(link("a") + link("b") + joint("j", "a", "b", "revolute"));
  testing::internal::CaptureStderr();
  const std::string msg = model_error([&] { Robot::from_urdf_string(xml, false, "nolimit.urdf"); });
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed, "");
  EXPECT_EQ(msg,
            "nolimit.urdf: URDF parse error: Joint [j] is of type REVOLUTE but it does not specify limits");
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

// urdfdom 3.0 formats some messages with the document's text as the printf format: before, "%n" in a
// document aborted the process and "%s" read the stack (found by fuzz_urdf_loader, 2026-12-24); and an
// element urdfdom reports and drops (an inertial whose origin does not parse) was accepted, leaving the
// link without its mass.
TEST(UrdfLoading, PrintfDirectivesInTheDocumentAreTextAndDroppedElementsAreRefused) {
  const auto with_inertial_origin = [](const std::string& xyz) {
    return robot("<link name=\"a\"><inertial><origin xyz=\"" + xyz +
                 "\"/><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" "
                 "izz=\"1\"/></inertial></link>");
  };
  std::string strings;
  for (int i = 0; i < 20; ++i) strings += "%s";
  for (const std::string& directives : {std::string("%n%n%n%n"), strings, std::string("x")}) {
    SCOPED_TRACE(directives);
    const std::string msg = model_error(
        [&] { Robot::from_urdf_string(with_inertial_origin(directives + " 0 0"), false, "bad.urdf"); });
    EXPECT_EQ(msg.rfind("bad.urdf: URDF parse error: ", 0), 0u) << msg;
  }
  // A valid document with a '%' in a name keeps the name.
  const Robot r =
      Robot::from_urdf_string(robot(link("a%s") + link("b%n") + joint("j%d", "a%s", "b%n")), false, "p.urdf");
  EXPECT_EQ(r.body(1).name, "b%n");
  const std::string shown = model_error(
      [&] { Robot::from_urdf_string(robot(link("a") + link("b") + joint("j%n", "a", "b", "revolute"))); });
  EXPECT_NE(shown.find("Joint [j?n]"), std::string::npos) << shown;
  EXPECT_NE(shown.find("('%' shown as '?')"), std::string::npos) << shown;
}

TEST(UrdfLoading, ValidModelPrintsNothing) {
  testing::internal::CaptureStderr();
  const Robot r = Robot::from_urdf_string(robot(link("a") + link("b") + joint("j", "a", "b")));
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.num_bodies(), 2);
}

TEST(UrdfLoading, DirectoryIsReportedAsADirectory) {
  const std::string dir = std::string(MANIP_SOURCE_DIR) + "/data/robots";
  const std::string msg = model_error([&] { Robot::from_urdf_file(dir); });
  EXPECT_EQ(msg, dir + ": is a directory, not a URDF file");
}

TEST(UrdfLoading, QIsDepthFirstWithSiblingsByJointName) {
  // File order and link names disagree with the joint names on purpose.
  const std::string revolute =
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";
  const std::string xml =
      robot(link("root") + link("z") + link("y") + link("x") + link("w") +
            joint("b_joint", "root", "z", "revolute", revolute) +
            joint("a_joint", "root", "y", "revolute", revolute) +
            joint("c_joint", "y", "x", "revolute", revolute) + joint("d_joint", "root", "w", "fixed"));
  const Robot r = Robot::from_urdf_string(xml);
  std::vector<std::string> order;
  for (int j = 0; j < r.num_joints(); ++j) order.push_back(r.body(r.joint_body(j)).joint_name);
  EXPECT_EQ(order, (std::vector<std::string>{"a_joint", "c_joint", "b_joint"}));
  std::vector<std::string> leaves;
  for (int b : r.leaves()) leaves.push_back(r.body(b).name);
  EXPECT_EQ(leaves, (std::vector<std::string>{"x", "z", "w"}));
}

}  // namespace
}  // namespace manip

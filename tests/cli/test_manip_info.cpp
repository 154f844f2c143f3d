// End-to-end tests of manip-info: the Panda (text and --summary json, against its URDF's numbers), the
// Panda with mimic fingers, a planar description, and bad robots refused with one line and exit 2.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

using Result = manip::testing::ToolResult;

class ManipInfo : public manip::testing::CliTest {
 protected:
  static std::string robot(const std::string& file) {
    std::string out = "'";
    out += MANIP_SOURCE_DIR;
    out += "/data/robots/";
    out += file;
    return out + "'";
  }
  nlohmann::json json(const std::string& args) const {
    const Result r = run("manip-info", args + " --summary json");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    return nlohmann::json::parse(r.out);
  }
};

TEST_F(ManipInfo, PandaAsText) {
  const Result r = run("manip-info", robot("panda.urdf"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("degrees of freedom: 7 (7 moving joints"), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find("  q3  panda_joint4  revolute  panda_link3 -> panda_link4  [-3.0718, -0.0698]  2.175  87\n"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  -  panda_hand_tcp_joint  fixed  panda_hand -> panda_hand_tcp\n"),
            std::string::npos);
  EXPECT_NE(r.out.find("\nleaves: panda_hand_tcp\n"), std::string::npos) << r.out;
}

TEST_F(ManipInfo, PandaAsJson) {
  const nlohmann::json j = json(robot("panda.urdf"));
  EXPECT_EQ(j["tool"], "manip-info");
  EXPECT_EQ(j["dof"], 7);
  EXPECT_EQ(j["q"][0], "panda_joint1");
  EXPECT_EQ(j["q"][6], "panda_joint7");
  EXPECT_EQ(j["q_max"][3], -0.0698);
  EXPECT_EQ(j["q_min"][5], -0.0175);
  EXPECT_EQ(j["qdot_max"][4], 2.61);
  EXPECT_EQ(j["effort_max"][0], 87.0);
  EXPECT_EQ(j["leaves"], nlohmann::json::array({"panda_hand_tcp"}));
  EXPECT_EQ(j["links"].size(), 11u);
  EXPECT_EQ(j["joints"].size(), 10u);
  EXPECT_NEAR(j["total_mass"].get<double>(), 16.7921, 1e-3);
  const nlohmann::json floating = json(robot("panda.urdf") + " --floating-base");
  EXPECT_EQ(floating["dof"], 13);
  EXPECT_EQ(floating["q"][0], "floating_base_x");
  EXPECT_TRUE(floating["q_max"][0].is_null());
}

TEST_F(ManipInfo, MimicFingersAreOneCoordinate) {
  const nlohmann::json j = json(robot("panda_gripper.urdf"));
  EXPECT_EQ(j["dof"], 8);
  EXPECT_EQ(j["moving_joints"], 9);
  EXPECT_EQ(j["q"][7], "panda_finger_joint1");
  EXPECT_EQ(j["leaves"], nlohmann::json::array({"panda_leftfinger", "panda_rightfinger", "panda_hand_tcp"}));
  nlohmann::json finger2;
  for (const auto& joint : j["joints"])
    if (joint["name"] == "panda_finger_joint2") finger2 = joint;
  ASSERT_FALSE(finger2.is_null());
  EXPECT_EQ(finger2["q"], 7);
  EXPECT_EQ(finger2["mimic"]["joint"], "panda_finger_joint1");
  EXPECT_EQ(finger2["mimic"]["leader"], "panda_finger_joint1");
  EXPECT_EQ(finger2["mimic"]["multiplier"], 1.0);
  EXPECT_EQ(finger2["upper"], 0.04);
  const Result text = run("manip-info", robot("panda_gripper.urdf"));
  EXPECT_NE(text.out.find("~q7  panda_finger_joint2  prismatic"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("mimics panda_finger_joint1 (motion = 1 q7 + 0)"), std::string::npos) << text.out;
}

TEST_F(ManipInfo, PlanarDescription) {
  const nlohmann::json j = json("'planar:n=3;length=2;mass=1'");
  EXPECT_EQ(j["dof"], 3);
  EXPECT_EQ(j["total_mass"], 3.0);
  EXPECT_EQ(j["leaves"], nlohmann::json::array({"ee"}));
  EXPECT_TRUE(j["q_max"][0].is_null());
}

// --q: every body's world position and the centre of mass at that configuration (the stick figures of
// scripts/paper): a 2-link planar arm of 1 m links, unit masses at mid-link, turned by pi/2.
TEST_F(ManipInfo, PositionsAtAConfiguration) {
  const nlohmann::json j = json("'planar:n=2;length=1;mass=1' --q=1.5707963267948966,0");
  const nlohmann::json& p = j["positions"];
  EXPECT_NEAR(p["bodies"]["ee"][0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(p["bodies"]["ee"][1].get<double>(), 2.0, 1e-12);
  EXPECT_NEAR(p["bodies"]["link2"][1].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(p["com"][1].get<double>(), 1.0, 1e-12);  // (0.5 + 1.5) / 2
  EXPECT_TRUE(json(robot("allegro_right.urdf") + " --q=0,0,0,0,0.3,0,0,0,0,0,0,0,0,0,0,0")["positions"]["com"]
                  .is_null());  // no inertia in the model
  EXPECT_EQ(refused("manip-info", "'planar:n=2;length=1' --q=1,2,3 --summary json").err,
            "manip-info: --q: expected 2 values, got 3\n");
  EXPECT_EQ(refused("manip-info", "'planar:n=2;length=1' --q=1,2").err,
            "manip-info: --q: needs --summary json\n");
}

TEST_F(ManipInfo, BadRobotsAreRefused) {
  EXPECT_EQ(refused("manip-info", "missing.urdf").err, "manip-info: missing.urdf: cannot open URDF file\n");
  const std::string dir = std::string(MANIP_SOURCE_DIR) + "/data/robots";
  EXPECT_EQ(refused("manip-info", "'" + dir + "'").err,
            "manip-info: " + dir + ": is a directory, not a URDF file\n");
  write("bad.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"revolute\">"
        "<parent link=\"a\"/><child link=\"b\"/></joint></robot>");
  EXPECT_EQ(refused("manip-info", "bad.urdf").err,
            "manip-info: bad.urdf: URDF parse error: Joint [j] is of type REVOLUTE but it does not specify "
            "limits\n");
  EXPECT_NE(refused("manip-info", "'planar:n=0;length=1'").err.find("field 'n'"), std::string::npos);
  EXPECT_EQ(run("manip-info", "").code, 2);
}

}  // namespace

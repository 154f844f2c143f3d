// manip-track --task: the example task files of data/examples run through the CLI -- a dual-arm stack (two
// Pandas side by side: the left arm tracks the system's force ellipsoid through the grasp matrix, the right
// keeps the relative position and tracks it in the nullspace) and a floating-base biped (feet and CoM held,
// the CoM ellipsoid tracked in their nullspace) -- converge with their primary tasks held; bad task files
// are refused with one line naming the file and field, exit 2 and no output.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"

namespace {

namespace fs = std::filesystem;
using manip::formats::read_trajectory;

const std::string kExamples = std::string(MANIP_SOURCE_DIR) + "/data/examples/";

class ManipTrackTask : public manip::testing::CliTest {
 protected:
  manip::testing::ToolResult track(const std::string& args) const { return run("manip-track", args); }
  double final(const manip::formats::Run& run, const std::string& task) const {
    const Eigen::VectorXd& e = run.diagnostics.at("error." + task);
    return e(e.size() - 1);
  }
  double max(const manip::formats::Run& run, const std::string& task) const {
    return run.diagnostics.at("error." + task).maxCoeff();
  }
};

TEST_F(ManipTrackTask, DualArmTracksTheSystemForceEllipsoidWhileKeepingTheRelativePosition) {
  const auto r = track("--task " + kExamples + "dual_panda.task.json -o dual.h5 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = read_trajectory(work("dual.h5"));
  ASSERT_EQ(out.runs.size(), 1u);
  const auto& run = out.runs.front();
  const Eigen::VectorXd& d = run.diagnostics.at("error.system");
  EXPECT_LT(final(run, "system"), 0.2 * d(0)) << "the system ellipsoid did not converge";
  EXPECT_LT(max(run, "dx"), 1e-3) << "the relative position was not kept (m)";
  EXPECT_LT(run.diagnostics.at("joint_speed").maxCoeff(), 10.0);
  // The standard channels: the first manipulability task's ellipsoids, the joints of both arms.
  ASSERT_TRUE(run.M && run.q);
  EXPECT_EQ(run.q->cols(), 14);
  EXPECT_EQ(run.M->size(), static_cast<std::size_t>(run.t.size()));
  EXPECT_EQ(out.meta.joint_names.front(), "left/panda_joint1");
  EXPECT_TRUE(run.tasks.at("system").M.has_value());
  EXPECT_EQ(run.tasks.at("dx").value.cols(), 3);
}

TEST_F(ManipTrackTask, FloatingBaseHoldsFeetAndCentreOfMassWhileItsEllipsoidApproachesTheTarget) {
  const auto r = track("--task " + kExamples + "biped_com.task.json -o biped.h5 --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto run = read_trajectory(work("biped.h5")).runs.front();
  const Eigen::VectorXd& d = run.diagnostics.at("error.com_M");
  EXPECT_LT(d(d.size() - 1), 0.5 * d(0));
  for (Eigen::Index t = 1; t < d.size(); ++t) ASSERT_LE(d(t), d(t - 1) + 1e-9) << "sample " << t;
  for (const std::string task : {"left_foot", "left_foot_R", "right_foot", "right_foot_R", "com_xy"})
    EXPECT_LT(max(run, task), 1e-5) << task;
  EXPECT_EQ(run.q->cols(), 22) << "6 virtual joints and 16 of the biped";
  // The floating base moves: the feet are held by the legs and the base.
  EXPECT_GT((run.q->row(run.q->rows() - 1).head(6) - run.q->row(0).head(6)).norm(), 1e-4);
}

// The default damping ("by-level": each level of one unit by the scale-aware rule) on the Allegro hand of
// scripts/paper/allegro_hand.sh: the thumb's ellipsoid (~1e-3 (m/s)^2) converges while the followers hold;
// the absolute rule ("adaptive") damps it at every step, and the hand barely moves.
TEST_F(ManipTrackTask, DefaultDampingMovesTheAllegroHandWhereTheAbsoluteRuleDoesNot) {
  std::string text = manip::testing::read_text(std::string(MANIP_SOURCE_DIR) +
                                               "/data/paper/allegro_hand/allegro_hand.task.json");
  const std::string robot = R"("../../robots/allegro_right.urdf")";
  text.replace(text.find(robot), robot.size(),
               "\"" + std::string(MANIP_SOURCE_DIR) + "/data/robots/allegro_right.urdf\"");
  write("default.json", text);
  const std::string solver = R"("solver": {"law": "task-priority"})";
  ASSERT_NE(text.find(solver), std::string::npos);
  text.replace(text.find(solver), solver.size(),
               R"("solver": {"law": "task-priority", "damping": "adaptive"})");
  write("adaptive.json", text);
  ASSERT_EQ(track("--task default.json -o default.h5 --quiet").code, 0);
  ASSERT_EQ(track("--task adaptive.json -o adaptive.h5 --quiet").code, 0);
  const auto fast = read_trajectory(work("default.h5")).runs.front();
  const auto slow = read_trajectory(work("adaptive.h5")).runs.front();
  const Eigen::VectorXd& d = fast.diagnostics.at("error.system");
  EXPECT_LT(final(fast, "system"), 0.75 * d(0));
  for (const std::string finger : {"index", "middle", "ring"}) EXPECT_LT(max(fast, finger), 1e-4) << finger;
  EXPECT_GT(final(slow, "system"), 0.99 * d(0));
  EXPECT_LT(slow.diagnostics.at("joint_speed").maxCoeff(), 1e-3);
}

TEST_F(ManipTrackTask, BadTaskFilesAreRefusedNamingTheField) {
  const std::string model = std::string(MANIP_SOURCE_DIR) + "/data/robots/panda.urdf";
  const auto with = [&](const std::string& tasks, const std::string& extra = "",
                        const std::string& q0 = "[0, 0, 0, -1.5, 0, 1.5, 0]") {
    return R"({"format": "manip-task", "version": 1, "robot": ")" + model + R"(", "q0": )" + q0 + "," +
           extra + R"( "tasks": [)" + tasks + "]}";
  };
  const std::string hold = R"({"name": "tip", "type": "position", "link": "panda_hand_tcp", "hold": true})";
  write("version.json", R"({"format": "manip-task", "version": 2})");
  write("key.json", with(hold, R"( "colour": 1,)"));
  write("link.json", with(R"({"name": "tip", "type": "position", "link": "hand", "hold": true})"));
  write(
      "rows.json",
      with(R"({"name": "tip", "type": "position", "link": "panda_hand_tcp", "rows": [0, 4], "hold": true})"));
  write("target.json",
        with(R"({"name": "tip", "type": "position", "link": "panda_hand_tcp", "target": [1, 2]})"));
  write("none.json", with(R"({"name": "tip", "type": "position", "link": "panda_hand_tcp"})"));
  write("twice.json", with(hold + "," + hold));
  write("q0.json", with(hold, "", "[0, 0]"));
  write("bylevel.json", with(hold, R"( "solver": {"damping": "by-level", "damping_lambda": 0.1},)"));
  const std::pair<const char*, const char*> cases[] = {
      {"version.json", "version.json: /version: expected 1"},
      {"key.json", "key.json: /colour: unknown key"},
      {"link.json", "tasks[0] 'tip': links: no link 'hand'"},
      {"rows.json", "tasks[0] 'tip': task 'tip': position rows are 0, 1, 2"},
      {"target.json",
       "tasks[0] 'tip': reference sample 0: task 'tip': expected a finite target value of size 3"},
      {"none.json", "none.json: /tasks/0: expected one of 'target', 'reference' and \"hold\": true"},
      {"twice.json", "tasks[1] 'tip': name: given twice"},
      {"q0.json", "q0[0]: expected 7 finite joint positions"},
      {"bylevel.json", "bylevel.json: /solver/damping: the by-level rule takes no damping_lambda"}};
  for (const auto& [file, message] : cases) {
    const auto r = refused("manip-track", std::string("--task ") + file + " -o out.h5");
    EXPECT_NE(r.err.find(message), std::string::npos) << file << ": " << r.err;
  }
  const auto combined = refused("manip-track", "--task key.json --robot planar:n=2 -o out.h5");
  EXPECT_NE(combined.err.find("--robot cannot be combined"), std::string::npos) << combined.err;
}

TEST_F(ManipTrackTask, AReferenceWithUnevenTimeStepsIsRefused) {
  manip::formats::Trajectory ref;
  manip::formats::Run run;
  run.t = Eigen::Vector3d(0.0, 0.2, 0.3);
  run.x = Eigen::MatrixXd::Zero(3, 2);
  ref.runs.push_back(run);
  manip::formats::write_trajectory(work("uneven.h5"), ref);
  write("task.json",
        R"({"format": "manip-task", "version": 1, "robot": "planar:n=3;length=1", "q0": [0.1, 0.2, 0.3],
    "tasks": [{"name": "tip", "type": "position", "link": "ee", "rows": [0, 1],
               "reference": {"file": "uneven.h5", "channel": "x"}}]})");
  const auto r = refused("manip-track", "--task task.json -o out.h5");
  EXPECT_NE(r.err.find("uneven.h5: /runs/0000/t: uneven time steps"), std::string::npos) << r.err;
}

}  // namespace

// Issue 18's manip-track items: each refused or reported as it should be (each failed before its fix).
class ManipTrackChecks : public manip::testing::CliTest {};

TEST_F(ManipTrackChecks, InvalidValuesAreRefusedNotReplacedByDefaults) {
  const std::string task = "--robot 'planar:n=3;length=1' --target-M '2,0;0,1' --q0 0.3,0.5,0.4 -o out.h5";
  EXPECT_NE(refused("manip-track", task + " --steps -1").err.find("--steps: expected N >= 0, got -1"),
            std::string::npos);
  EXPECT_NE(refused("manip-track", task + " --dt 0").err.find("--dt: expected a period > 0 s, got 0"),
            std::string::npos);
  EXPECT_NE(refused("manip-track", task + " --gain-M 2 --gain-M-diag 1,1,1").err.find("give one of them"),
            std::string::npos);
  EXPECT_NE(refused("manip-track", task + " --steps 2000000000").err.find("GB"), std::string::npos);
}

TEST_F(ManipTrackChecks, AFixedTargetIsADatasetOfTheRun) {
  const auto r = run("manip-track",
                     "--robot 'planar:n=3;length=1' --target-M '2,0.5;0.5,1' --hold-position "
                     "--priority nullspace --q0 0.3,0.5,0.4 --steps 5 -o fixed.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = read_trajectory(work("fixed.h5")).runs.front();
  ASSERT_TRUE(out.M_target && out.x_target);
  EXPECT_EQ(*out.M_target, (manip::SymMatrix(2, 2) << 2.0, 0.5, 0.5, 1.0).finished());
  EXPECT_EQ(*out.x_target, out.x->row(0).transpose()) << "the held position is the initial one";
}

TEST_F(ManipTrackChecks, AReferenceOnAnUnevenGridIsRefused) {
  write("path.csv", "t,x,y\n0,1,1\n0.2,1.1,1\n0.3,1.2,1\n");
  const auto r =
      refused("manip-track", "--robot 'planar:n=3;length=1' --path path.csv --q0 0.3,0.5,0.4 -o out.h5");
  EXPECT_NE(r.err.find("path.csv: column 't': uneven time steps"), std::string::npos) << r.err;
}

TEST_F(ManipTrackChecks, AFailedComputationNamesTheStepNotTheOutputFile) {
  const auto overflow =
      run("manip-track",
          "--robot 'planar:n=3;length=1' --target-M '2,0;0,1' --q0 0.3,0.5,0.4 --gain-M 1e300 -o z.h5");
  EXPECT_EQ(overflow.code, 1) << overflow.err;
  EXPECT_EQ(overflow.err.find("z.h5"), std::string::npos) << overflow.err;
  EXPECT_NE(overflow.err.find("step"), std::string::npos) << overflow.err;
  write("path.csv", "t,x,y\n0,2,0\n0.1,2.1,0\n0.2,2.2,0\n");
  const auto singular =
      run("manip-track", "--robot 'planar:n=3;length=1' --path path.csv --q0 0,0,0 -o z.h5");
  EXPECT_EQ(singular.code, 1) << singular.err;
  EXPECT_NE(singular.err.find("simulation step 0: the ellipsoid M is not positive definite at q = (0, 0, 0)"),
            std::string::npos)
      << singular.err;
  EXPECT_FALSE(std::filesystem::exists(work("z.h5")));
}

TEST_F(ManipTrackChecks, DivergenceIsReportedAndStrictFails) {
  // Near-singular start with a strong gain and no damping: fast joints.
  const std::string task =
      "--robot 'planar:n=3;length=1' --target-M '2.5,0;0,0.05' --q0 0.01,0.01,0.01 --gain-M 50 --damping "
      "none "
      "--steps 20";
  const auto r = run("manip-track", task + " -o fast.h5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("manip-track: warning: run 0: joint speed"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("\"warnings\":[\"run 0: joint speed"), std::string::npos) << r.out;
  const auto quiet = run("manip-track", task + " -o quiet.h5 --quiet --summary json");
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "");  // --quiet silences the warning; the summary still has it
  EXPECT_NE(quiet.out.find("\"warnings\":[\"run 0: joint speed"), std::string::npos) << quiet.out;
  const auto strict = run("manip-track", task + " --strict -o strict.h5");
  EXPECT_EQ(strict.code, 1) << strict.err;
  EXPECT_FALSE(std::filesystem::exists(work("strict.h5")));
}

// The default, --damping by-level, is recorded as the rule it chose: relative for the velocity controllers,
// adaptive for the acceleration-based one and when a damping parameter is given without a rule.
TEST_F(ManipTrackChecks, ByLevelDampingIsRecordedAsTheRuleItChose) {
  const std::string task =
      "--robot 'planar:n=3;length=1' --target-M '2.5,0;0,0.5' --q0 0.3,0.5,0.2 --steps 5 -o out.h5";
  const std::pair<const char*, const char*> cases[] = {
      {"", "--damping relative --damping-lambda 0.1 --damping-threshold 0.01"},
      {" --order acceleration", "--damping adaptive --damping-lambda 0.05 --damping-threshold 0.05"},
      {" --damping-lambda 0.2", "--damping adaptive --damping-lambda 0.2 --damping-threshold 0.05"}};
  for (const auto& [extra, recorded] : cases) {
    const auto r = run("manip-track", task + extra);
    ASSERT_EQ(r.code, 0) << extra << ": " << r.err;
    const std::string command = read_trajectory(work("out.h5")).runs.front().meta.command;
    EXPECT_NE(command.find(recorded), std::string::npos) << extra << ": " << command;
  }
}

TEST_F(ManipTrackChecks, RelativeDampingTakesItsOwnDefaults) {
  // --damping relative without --damping-lambda/-threshold resolves to Damping::relative()'s (0.1, 0.01),
  // not the absolute rule's 0.05: the run's command line records them.
  const auto r =
      run("manip-track",
          "--robot 'planar:n=3;length=1' --target-M '2.5,0;0,0.5' --q0 0.3,0.5,0.2 --damping relative "
          "--steps 5 -o rel.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string command = read_trajectory(work("rel.h5")).runs.front().meta.command;
  EXPECT_NE(command.find("--damping relative --damping-lambda 0.1 --damping-threshold 0.01"),
            std::string::npos)
      << command;
}

TEST_F(ManipTrackChecks, ATreeNeedsItsTipAndTheModelsLimitsHold) {
  const std::string gripper = std::string(MANIP_SOURCE_DIR) + "/data/robots/panda_gripper.urdf";
  const auto r =
      refused("manip-track", "--robot " + gripper + " --hold-position --q0 0,0,0,-1.5,0,1.5,0,0.01 -o o.h5");
  EXPECT_NE(r.err.find("--tip is required"), std::string::npos) << r.err;
  const std::string panda = std::string(MANIP_SOURCE_DIR) + "/data/robots/panda.urdf";
  const auto outside = refused(
      "manip-track", "--robot " + panda + " --hold-position --q0 0,0,0,0,0,1.5,0 --task-rows 0,1,2 -o o.h5");
  EXPECT_NE(outside.err.find("joint 'panda_joint4' at 0 is outside its limits"), std::string::npos)
      << outside.err;
  const auto off = run("manip-track", "--robot " + panda +
                                          " --hold-position --q0 0,0,0,0,0,1.5,0 --task-rows 0,1,2 --steps 2 "
                                          "--no-model-limits -o o.h5");
  EXPECT_EQ(off.code, 0) << off.err;
}

TEST_F(ManipTrackTask, ThePandasFingersMoveTogether) {
  const std::string gripper = std::string(MANIP_SOURCE_DIR) + "/data/robots/panda_gripper.urdf";
  write("grip.json", R"({"format": "manip-task", "version": 1, "robot": ")" + gripper + R"(",
    "q0": [0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.5, 0.005], "simulation": {"dt": 0.01, "steps": 200},
    "tasks": [{"name": "tip", "type": "position", "link": "panda_hand_tcp", "hold": true},
              {"name": "open", "type": "posture", "joints": ["panda_finger_joint1"], "priority": 1, "gain": 5,
               "target": [0.03]}]})");
  const auto r = track("--task grip.json -o grip.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto run = read_trajectory(work("grip.h5")).runs.front();
  ASSERT_EQ(run.q->cols(), 8) << "the mimic finger is not a coordinate";
  const manip::Robot robot = manip::Robot::from_urdf_file(gripper);
  manip::Data data(robot);
  const int left = robot.body_index("panda_leftfinger"), right = robot.body_index("panda_rightfinger");
  for (const Eigen::Index k : {Eigen::Index{0}, run.q->rows() - 1}) {
    manip::forward_kinematics(robot, data, run.q->row(k).transpose());
    const double gap = (data.pose[static_cast<std::size_t>(left)].translation() -
                        data.pose[static_cast<std::size_t>(right)].translation())
                           .norm();
    EXPECT_NEAR(gap, 2.0 * (*run.q)(k, 7), 1e-12) << "both fingers move by the coordinate, sample " << k;
  }
  EXPECT_NEAR((*run.q)(run.q->rows() - 1, 7), 0.03, 1e-4);
  EXPECT_LT(run.diagnostics.at("error.tip").maxCoeff(), 1e-6);
}

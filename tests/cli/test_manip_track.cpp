// End-to-end tests of manip-track on real files: the teacher following a C-shaped path, the 5-DoF student
// tracking a reference in the nullspace of its position task, a fixed target as main task, batches
// independent of the thread count, task files, the summary; and each class of bad input refused with exit
// code 2, one line on stderr and no file left behind.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/kinematics/kinematics.hpp"
#include "manip/kinematics/robot.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace {

namespace fs = std::filesystem;
using manip::formats::read_trajectory;

const std::string kData = std::string(MANIP_SOURCE_DIR) + "/data/";

using manip::testing::read_text;
using Result = manip::testing::ToolResult;

// The diagnostics a re-run must reproduce exactly: all but the wall-clock diagnostics/step_time.
std::map<std::string, Eigen::VectorXd> deterministic(std::map<std::string, Eigen::VectorXd> diagnostics) {
  EXPECT_EQ(diagnostics.erase("step_time"), 1u) << "manip-track records diagnostics/step_time";
  return diagnostics;
}

class ManipTrack : public manip::testing::CliTest {
 protected:
  fs::path path(const std::string& name) const { return work(name); }

  Result run(const std::string& args) const { return CliTest::run("manip-track", args); }

  // Exit code 2, one line "manip-track: <...message...>" on stderr, nothing on stdout, no new file.
  void expect_refused(const std::string& args, const std::string& message) const {
    EXPECT_NE(refused("manip-track", args).err.find(message), std::string::npos) << args;
  }

  // A reference for the 5-DoF planar student (links of 5): hold the tip of q0 and take the ellipsoid of
  // another configuration (one Eq:ManipTrackSecTask brings closer; it does not for every target); M_cov = I
  // (Mandel, 3 x 3). 101 samples, 0.05 s apart.
  void write_reference(const std::string& name, int dim = 2) const {
    const manip::Robot robot = manip::parse_planar_chain("n=5;length=5");
    manip::ManipulabilitySpec spec;
    spec.tips = {"ee"};
    spec.rows = manip::task_rows::planar;
    const Eigen::VectorXd q0 = student_q0();
    manip::Data data(robot);
    manip::forward_kinematics(robot, data, q0);
    const Eigen::Vector2d tip = data.pose.back().translation().head<2>();
    const Eigen::VectorXd qd = (Eigen::VectorXd(5) << -0.5, 1.0, 1.5, -1.5, -0.8).finished();
    manip::SymMatrix target = manip::manipulability(robot, spec, qd);
    if (dim == 3) target = Eigen::Vector3d(1, 2, 3).asDiagonal();
    manip::formats::Trajectory ref;
    ref.meta.units = "SI";
    manip::formats::Run run;
    const int n = 101;
    run.t = Eigen::VectorXd::LinSpaced(n, 0.0, 5.0);
    run.x = Eigen::MatrixXd(n, 2);
    run.M.emplace();
    run.M_cov.emplace();
    const int mandel = dim * (dim + 1) / 2;
    for (int k = 0; k < n; ++k) {
      run.x->row(k) = tip.transpose();
      run.M->push_back(target);
      run.M_cov->push_back(manip::MandelMatrix::Identity(mandel, mandel));
    }
    ref.runs.push_back(run);
    manip::formats::write_trajectory(path(name), ref);
  }
  static Eigen::VectorXd student_q0() {
    return (Eigen::VectorXd(5) << 1.57, -0.52, -0.78, -0.78, 0.3).finished();
  }
  static std::string student_q0_text() { return "1.57,-0.52,-0.78,-0.78,0.3"; }
};

TEST_F(ManipTrack, TeacherFollowsTheCShapedPath) {
  const Result r =
      run("--robot 'planar:n=3;length=5' --path " + kData + "c-shape/path-1.csv --q0 0.35,1,0.9 -o demo.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files(), (std::set<std::string>{"demo.h5"}));
  const auto demo = read_trajectory(path("demo.h5"));
  EXPECT_EQ(demo.meta.robot, "planar:n=3;length=5");
  EXPECT_EQ(demo.meta.tip, "ee");
  EXPECT_EQ(demo.meta.manipulability, "velocity");
  EXPECT_EQ(demo.meta.task_rows, (std::vector<int>{0, 1}));
  ASSERT_EQ(demo.runs.size(), 1u);
  const auto& run0 = demo.runs[0];
  ASSERT_EQ(run0.t.size(), 101);  // the path's 101 samples: 100 steps + the initial one
  EXPECT_NEAR(run0.t(100), 10.0, 1e-9);
  ASSERT_TRUE(run0.q && run0.x && run0.M);
  EXPECT_EQ(run0.q->cols(), 3);
  EXPECT_EQ(run0.M->front().rows(), 2);
  // The tip follows the path: compare x with the CSV rows themselves, and the recorded error.
  std::ifstream csv(kData + "c-shape/path-1.csv");
  std::string line;
  std::getline(csv, line);
  double worst = 0.0;
  for (int k = 0; std::getline(csv, line); ++k) {
    double t, x, y;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &x, &y), 3);
    worst = std::max(worst, (Eigen::Vector2d(x, y) - run0.x->row(k).transpose()).norm());
  }
  EXPECT_LT(worst, 0.05);  // the C spans about 10 m
  EXPECT_LT(run0.diagnostics.at("position_error").maxCoeff(), 0.05);
  EXPECT_GT((run0.x->row(0) - run0.x->row(50)).norm(), 1.0) << "the tip must actually move";
  EXPECT_EQ(run0.diagnostics.count("distance"), 0u) << "no ellipsoid target in teacher mode";
}

TEST_F(ManipTrack, TeacherPathsPairedWithTheirInitialConfigurations) {
  std::string args = "--robot 'planar:n=3;length=5' --q0-file " + kData + "c-shape/q0.csv --pair -o demos.h5";
  for (int k = 1; k <= 4; ++k) args += " --path " + kData + "c-shape/path-" + std::to_string(k) + ".csv";
  const Result r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto demos = read_trajectory(path("demos.h5"));
  ASSERT_EQ(demos.runs.size(), 4u);
  EXPECT_EQ(demos.runs[1].q->row(0), Eigen::RowVector3d(0.3, 1.05, 0.9));
  EXPECT_EQ(demos.runs[3].q->row(0), Eigen::RowVector3d(0.33, 1.02, 0.95));
  for (const auto& run0 : demos.runs) EXPECT_LT(run0.diagnostics.at("position_error").maxCoeff(), 0.05);
}

TEST_F(ManipTrack, StudentTracksTheReferenceInTheNullspace) {
  write_reference("ref.h5");
  const std::string common = "--robot 'planar:n=5;length=5' --reference ref.h5 --q0 " + student_q0_text();
  const Result r = run(common +
                       " --controller geometric --priority nullspace --gain-M 1 "
                       "--gain-M-precision diagonal -o student.h5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto student = read_trajectory(path("student.h5"));
  ASSERT_EQ(student.runs.size(), 1u);
  const auto& d = student.runs[0].diagnostics;
  ASSERT_EQ(d.at("distance").size(), 101);
  EXPECT_LT(d.at("distance")(100), 0.5 * d.at("distance")(0)) << r.out;
  // The tip stays put: within 1% of the 25 m reach during the first-order transient, 1 cm at the end.
  EXPECT_LT(d.at("position_error").maxCoeff(), 0.25) << r.out;
  EXPECT_LT(d.at("position_error")(100), 0.01) << r.out;

  const Result position = run(common + " --controller position -o position.h5 --summary json");
  ASSERT_EQ(position.code, 0) << position.err;
  const auto s = nlohmann::json::parse(position.out)["runs"][0];
  EXPECT_NEAR(s["final_distance"].get<double>(), d.at("distance")(0), 0.1 * d.at("distance")(0))
      << "without the manipulability term the ellipsoid stays where it was";
}

TEST_F(ManipTrack, FixedTargetAsMainTask) {
  const Result r =
      run("--robot " + kData +
          "robots/planar_4dof.urdf --task-rows 0,1 --target-q 1.2,-0.8,0.9,0.4 --q0 0.5,0.6,-0.3,0.8 "
          "--dt 0.01 --steps 300 --gain-M 3 -o fixed.h5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = nlohmann::json::parse(r.out)["runs"][0];
  EXPECT_GT(s["initial_distance"].get<double>(), 0.5);
  EXPECT_LT(s["final_distance"].get<double>(), 0.05 * s["initial_distance"].get<double>());
  const auto fixed = read_trajectory(path("fixed.h5"));
  EXPECT_EQ(fixed.runs[0].t.size(), 301);
  EXPECT_EQ(fixed.runs[0].diagnostics.count("position_error"), 0u);
}

TEST_F(ManipTrack, BatchInInputOrderWhateverTheThreadCount) {
  const std::string args =
      "--robot 'planar:n=4;length=4' --target-M '20,5;5,10' --hold-position --priority nullspace "
      "--q0 0.1,0.2,0.3,0.4 --q0 1,-0.5,0.5,0.2 --steps 40";
  const Result one = run(args + " --threads 1 -o one.h5");
  const Result two = run(args + " --threads 2 -o two.h5");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  const auto a = read_trajectory(path("one.h5")), b = read_trajectory(path("two.h5"));
  ASSERT_EQ(a.runs.size(), 2u);
  ASSERT_EQ(b.runs.size(), 2u);
  EXPECT_EQ(a.runs[0].q->row(0), Eigen::RowVector4d(0.1, 0.2, 0.3, 0.4));
  EXPECT_EQ(a.runs[1].q->row(0), Eigen::RowVector4d(1, -0.5, 0.5, 0.2));
  EXPECT_NE(*a.runs[0].q, *a.runs[1].q);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(*a.runs[i].q, *b.runs[i].q);
    EXPECT_EQ(*a.runs[i].M, *b.runs[i].M);
    EXPECT_EQ(deterministic(a.runs[i].diagnostics), deterministic(b.runs[i].diagnostics));
    const auto& command = a.runs[i].meta.command;
    EXPECT_EQ(command.substr(0, command.rfind(" -o ")),
              b.runs[i].meta.command.substr(0, b.runs[i].meta.command.rfind(" -o ")));
  }
}

TEST_F(ManipTrack, TaskFileWithAFlagOverride) {
  write("task.json", R"({"robot": "planar:n=4;length=4", "q0": [[0.1, 0.2, 0.3, 0.4]],
    "target-q": "1.2,-0.8,0.9,0.4", "steps": 50, "gain-M": 2, "output": "task.h5"})");
  const Result r = run("--config task.json --steps 10");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto out = read_trajectory(path("task.h5"));
  ASSERT_EQ(out.runs.size(), 1u);
  EXPECT_EQ(out.runs[0].t.size(), 11) << "the flag overrides the file";
  const std::string& command = out.runs[0].meta.command;
  EXPECT_NE(command.find("--gain-M 2 "), std::string::npos) << command;
  EXPECT_NE(command.find("--steps 10 "), std::string::npos) << command;
  EXPECT_NE(command.find("--q0 0.1,0.2,0.3,0.4 "), std::string::npos) << command;

  // The run's command reproduces it.
  const std::string again = command.substr(std::string("manip-track ").size());
  const Result rerun = run(again.substr(0, again.rfind(" -o ")) + " -o again.h5");
  ASSERT_EQ(rerun.code, 0) << rerun.err;
  const auto again_run = read_trajectory(path("again.h5")).runs[0];
  EXPECT_EQ(*again_run.q, *out.runs[0].q);
  EXPECT_EQ(*again_run.M, *out.runs[0].M);
  EXPECT_EQ(deterministic(again_run.diagnostics), deterministic(out.runs[0].diagnostics));

  write("bad.json", R"({"robot": "planar:n=4;length=4", "gains": 2})");
  expect_refused("--config bad.json -o x.h5", "bad.json: key 'gains': unknown");
}

TEST_F(ManipTrack, SummaryFieldsPerRun) {
  const Result r = run(
      "--robot 'planar:n=4;length=4' --target-q 1.2,-0.8,0.9,0.4 --q0 0.1,0.2,0.3,0.4 --q0 0.5,0.6,-0.3,0.8 "
      "--hold-position --priority nullspace --steps 20 -o s.h5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["output"], "s.h5");
  ASSERT_EQ(summary["runs"].size(), 2u);
  const auto out = read_trajectory(path("s.h5"));
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& s = summary["runs"][i];
    const auto& d = out.runs[i].diagnostics;
    EXPECT_EQ(s["initial_distance"].get<double>(), d.at("distance")(0));
    EXPECT_EQ(s["final_distance"].get<double>(), d.at("distance")(20));
    EXPECT_EQ(s["final_position_error"].get<double>(), d.at("position_error")(20));
    EXPECT_EQ(s["max_joint_speed"].get<double>(), d.at("joint_speed").maxCoeff());
    EXPECT_EQ(s["max_step_change"].get<double>(), d.at("step_change").maxCoeff());
    EXPECT_GT(s["max_step_change"].get<double>(), 0.0);
  }
}

TEST_F(ManipTrack, StepTimeIsRecordedPerControlStep) {
  const Result r =
      run("--robot 'planar:n=4;length=4' --target-q 1.2,-0.8,0.9,0.4 --q0 0.1,0.2,0.3,0.4 "
          "--hold-position --priority nullspace --steps 30 -o timed.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto timed = read_trajectory(path("timed.h5"));
  const Eigen::VectorXd& step_time = timed.runs[0].diagnostics.at("step_time");
  ASSERT_EQ(step_time.size(), 31);
  EXPECT_EQ(step_time(0), 0.0) << "the initial sample has no step";
  // A 4-DoF step takes microseconds; even a loaded machine does not make it take a second.
  EXPECT_GT(step_time.tail(30).minCoeff(), 0.0);
  EXPECT_LT(step_time.maxCoeff(), 1.0);
}

TEST_F(ManipTrack, NullspaceLawAndNullspaceDampingReachTheControllers) {
  // The redundancy-resolution scenario of scripts/paper/first_task.sh (Tab:TrackingDistances), 100 steps.
  const std::string task =
      "--robot 'planar:n=4;length=4' --target-M '20,-40;-40,150' --q0 -1.5707963,0.5235988,1.5707963,1.4 "
      "--hold-position --priority nullspace --gain-x 8 --gain-M 5 ";
  const auto track = [&](const std::string& args, const std::string& name) {
    const Result r = run(task + args + " -o " + name);
    EXPECT_EQ(r.code, 0) << r.err;
    return read_trajectory(path(name)).runs.at(0);
  };
  const auto projected = track("--steps 100", "projected.h5");
  const auto priority = track("--steps 100 --nullspace-law task-priority", "priority.h5");
  const auto damped = track("--steps 100 --order acceleration", "damped.h5");
  EXPECT_NE(*projected.q, *priority.q) << "the law changes the nullspace motion";
  for (const auto* run : {&projected, &priority, &damped})
    EXPECT_LT(run->diagnostics.at("distance")(100), 0.6 * run->diagnostics.at("distance")(0));
  for (const auto* run : {&projected, &damped})
    EXPECT_LT(run->diagnostics.at("position_error").maxCoeff(), 2e-2) << "the tip is held (drift 0.011 m)";
  EXPECT_NE(priority.meta.command.find("--nullspace-law task-priority "), std::string::npos)
      << priority.meta.command;
  EXPECT_NE(damped.meta.command.find("--nullspace-damping 2 "), std::string::npos) << damped.meta.command;

  // Without the damping (the law as printed) the nullspace velocities do not settle; 40 steps show the
  // option reaches the controller.
  const auto undamped = track("--steps 40 --order acceleration --nullspace-damping 0", "undamped.h5");
  EXPECT_NE(undamped.q->row(40), damped.q->row(40));

  expect_refused(
      "--robot 'planar:n=4;length=4' --target-M '20,-40;-40,150' --q0 0,0.5,1,1.4 "
      "--nullspace-law task-priority -o x.h5",
      "--nullspace-law task-priority: only with --priority nullspace");
  expect_refused(task + "--order acceleration --nullspace-damping -1 -o x.h5",
                 "--nullspace-damping: must be finite and >= 0");
}

// The poorly conditioned acceleration case of tests/control/test_acceleration.cpp at the tool's defaults
// (dt = 0.01 s): the paper's law fails (exit 1 at step 45, non-finite), task-priority holds the tip
// (distance 4.104 -> 4.097, at most 5.1 rad/s).
TEST_F(ManipTrack, AccelerationTaskPriorityRunsWhereTheProjectedLawDiverges) {
  const std::string task =
      "--robot 'planar:n=4;length=4' --q0 0.1,0.2,0.3,0.4 --target-q 1.2,-0.8,0.9,0.4 --hold-position "
      "--priority nullspace --order acceleration --steps 300 ";
  const Result projected = run(task + "-o projected.h5");
  EXPECT_EQ(projected.code, 1);
  EXPECT_NE(projected.err.find("non-finite"), std::string::npos) << projected.err;
  const Result r = run(task + "--nullspace-law task-priority -o priority.h5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto run0 = read_trajectory(path("priority.h5")).runs.at(0);
  const Eigen::VectorXd& distance = run0.diagnostics.at("distance");
  EXPECT_LT(distance(300), distance(0));
  EXPECT_LT(run0.diagnostics.at("position_error").maxCoeff(), 2e-2);
  EXPECT_NE(run0.meta.command.find("--nullspace-law task-priority "), std::string::npos) << run0.meta.command;
}

TEST_F(ManipTrack, ReferenceOfTheWrongDimensionIsRefused) {
  write_reference("ref3.h5", 3);
  expect_refused(
      "--robot 'planar:n=5;length=5' --reference ref3.h5 --q0 " + student_q0_text() + " -o out.h5",
      "ref3.h5: /runs/0000/M: 3 x 3 ellipsoids, but the task of planar:n=5;length=5 (--task-rows 0,1) "
      "gives 2 x 2");
}

TEST_F(ManipTrack, UnknownTipIsRefused) {
  expect_refused("--robot 'planar:n=4;length=4' --tip hand --target-q 1,1,1,1 --q0 0,1,0,1 -o out.h5",
                 "hand");
}

TEST_F(ManipTrack, InitialConfigurationOfTheWrongLengthIsRefused) {
  expect_refused("--robot 'planar:n=5;length=5' --target-q 1,1,1,1,1 --q0 0.1,0.2,0.3 -o out.h5",
                 "--q0 #1: expected 5 joint positions (planar:n=5;length=5 has 5 joints), got 3");
}

TEST_F(ManipTrack, NonSpdTargetIsRefused) {
  expect_refused("--robot 'planar:n=4;length=4' --target-M '1,2;2,1' --q0 0,1,0,1 -o out.h5", "--target-M");
  expect_refused("--robot 'planar:n=4;length=4' --target-M '1,0;0,nan' --q0 0,1,0,1 -o out.h5",
                 "--target-M row 2: entry 2: expected a finite number, got 'nan'");
}

TEST_F(ManipTrack, MissingReferenceIsRefused) {
  expect_refused("--robot 'planar:n=5;length=5' --reference none.h5 --q0 " + student_q0_text() + " -o out.h5",
                 "none.h5: no such file");
}

TEST_F(ManipTrack, ExistingOutputSurvivesAFailedRun) {
  write("out.h5", "previous result");
  expect_refused("--robot 'planar:n=4;length=4' --target-q 1,1,1 --q0 0,1,0,1 -o out.h5",
                 "--target-q: expected 4 joint positions");
  EXPECT_EQ(read_text(path("out.h5")), "previous result");
}

}  // namespace

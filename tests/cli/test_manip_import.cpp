// End-to-end tests of manip-import: real CSV files in, a trajectory file out, and every bad input refused
// with exit code 2, one line on stderr and no file left behind.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

namespace fs = std::filesystem;

using manip::testing::read_text;
using Result = manip::testing::ToolResult;

class ManipImport : public manip::testing::CliTest {
 protected:
  ManipImport() {
    write("demo1.csv", "t,j1,j2,j3\n0,0.1,0.2,0.3\n0.1,0.11,0.21,0.31\n0.2,0.12,0.22,0.32\n");
    write("demo2.csv", "t,j1,j2,j3\n0,1,2,3\n0.5,1.5,2.5,3.5\n");
  }

  Result run(const std::string& args) const { return CliTest::run("manip-import", args); }

  // A failure: exit code 2, exactly the one line "manip-import: <message>" on stderr, nothing on stdout,
  // and no file other than the inputs.
  void expect_refused(const std::string& args, const std::string& message) const {
    EXPECT_EQ(refused("manip-import", args).err, "manip-import: " + message + "\n");
  }
};

TEST_F(ManipImport, ImportsEachCsvAsARun) {
  const Result r = run("demo1.csv demo2.csv -o demos.h5 --robot panda --tip panda_link8");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(files(), (std::set<std::string>{"demo1.csv", "demo2.csv", "demos.h5"}));
  const auto tr = manip::formats::read_trajectory(work() / "demos.h5");
  EXPECT_EQ(tr.meta.robot, "panda");
  EXPECT_EQ(tr.meta.tip, "panda_link8");
  EXPECT_EQ(tr.meta.units, "SI");
  EXPECT_EQ(tr.meta.joint_names, (std::vector<std::string>{"j1", "j2", "j3"}));
  EXPECT_NE(tr.meta.command.find("manip-import demo1.csv demo2.csv -o demos.h5"), std::string::npos);
  ASSERT_EQ(tr.runs.size(), 2u);
  EXPECT_EQ(tr.runs[0].t, (Eigen::Vector3d(0, 0.1, 0.2)));
  EXPECT_EQ(tr.runs[0].q->row(2), (Eigen::RowVector3d(0.12, 0.22, 0.32)));
  EXPECT_EQ(tr.runs[1].t, (Eigen::Vector2d(0, 0.5)));
  EXPECT_EQ(tr.runs[1].q->row(1), (Eigen::RowVector3d(1.5, 2.5, 3.5)));
  EXPECT_FALSE(tr.runs[0].x || tr.runs[0].M);
}

TEST_F(ManipImport, ReproducesTheExampleDemonstrations) {
  const fs::path examples = fs::path(MANIP_SOURCE_DIR) / "data" / "examples";
  const Result r = run((examples / "demo1.csv").string() + " " + (examples / "demo2.csv").string() +
                       " -o demos.h5 --robot data/robots/planar_3dof.urdf --tip ee");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto made = manip::formats::read_trajectory(work() / "demos.h5");
  const auto committed = manip::formats::read_trajectory(examples / "demos.h5");
  EXPECT_EQ(made.meta.joint_names, committed.meta.joint_names);
  EXPECT_EQ(made.meta.tip, committed.meta.tip);
  ASSERT_EQ(made.runs.size(), committed.runs.size());
  for (std::size_t i = 0; i < made.runs.size(); ++i) {
    EXPECT_EQ(made.runs[i].t, committed.runs[i].t);
    EXPECT_EQ(*made.runs[i].q, *committed.runs[i].q);
  }
}

TEST_F(ManipImport, SummaryIsOneJsonLine) {
  const Result r = run("demo1.csv demo2.csv -o demos.h5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["runs"], 2);
  EXPECT_EQ(summary["steps"], 5);
  EXPECT_EQ(summary["output"], "demos.h5");
  EXPECT_EQ(summary["joints"], nlohmann::json({"j1", "j2", "j3"}));
}

// Recorded joint trajectories of a 3-DoF planar arm (links of 5 m) -> x and M at every sample, checked
// against the planar arm's forward kinematics and J J^T written here; then manip-fit takes the file.
TEST_F(ManipImport, ComputesTipPositionAndEllipsoidThenFits) {
  std::ostringstream csv;
  csv << "t,q1,q2,q3\n";
  std::vector<Eigen::Vector3d> qs;
  for (int i = 0; i < 20; ++i) {
    qs.emplace_back(0.3 + 0.05 * i, 0.8 - 0.02 * i, -0.4 + 0.03 * i);
    csv << 0.01 * (i + 1) << "," << qs.back()(0) << "," << qs.back()(1) << "," << qs.back()(2) << "\n";
  }
  write("teacher1.csv", csv.str());
  write("teacher2.csv", csv.str());
  const Result r =
      run("teacher1.csv teacher2.csv -o demos.h5 --robot 'planar:n=3;length=5' --ellipsoid velocity");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto tr = manip::formats::read_trajectory(work() / "demos.h5");
  EXPECT_EQ(tr.meta.robot, "planar:n=3;length=5");
  EXPECT_EQ(tr.meta.tip, "ee");
  EXPECT_EQ(tr.meta.manipulability, "velocity");
  EXPECT_EQ(tr.meta.task_rows, (std::vector<int>{0, 1}));
  ASSERT_EQ(tr.runs.size(), 2u);
  const manip::formats::Run& run0 = tr.runs[0];
  ASSERT_TRUE(run0.x && run0.M);
  ASSERT_EQ(run0.x->rows(), 20);
  ASSERT_EQ(run0.x->cols(), 2);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d& q = qs[static_cast<std::size_t>(i)];
    const Eigen::Vector3d a(q(0), q(0) + q(1), q(0) + q(1) + q(2));  // absolute link angles
    Eigen::Matrix<double, 2, 3> j;
    for (int c = 0; c < 3; ++c) {
      j(0, c) = -5.0 * a.tail(3 - c).array().sin().sum();
      j(1, c) = 5.0 * a.tail(3 - c).array().cos().sum();
    }
    const Eigen::Vector2d x(5.0 * a.array().cos().sum(), 5.0 * a.array().sin().sum());
    EXPECT_LT((run0.x->row(i).transpose() - x).norm(), 1e-5) << "sample " << i;  // CSV rounding of q
    EXPECT_LT(((*run0.M)[static_cast<std::size_t>(i)] - j * j.transpose()).norm(),
              1e-4 * (j * j.transpose()).norm())
        << "sample " << i;
  }
  const Result fit = CliTest::run("manip-fit", "demos.h5 -o model.json --channel x,M -K 2");
  EXPECT_EQ(fit.code, 0) << fit.err;
  EXPECT_TRUE(fs::exists(work() / "model-x.json") && fs::exists(work() / "model-M.json"));
}

TEST_F(ManipImport, BadKinematicsOptionsAreRefused) {
  expect_refused("demo1.csv -o demos.h5 --ellipsoid velocity", "--ellipsoid: needs --robot");
  expect_refused("demo1.csv -o demos.h5 --robot 'planar:n=3;length=5' --ellipsoid speed",
                 "--ellipsoid: expected velocity, force or dynamic, got 'speed'");
  expect_refused("demo1.csv -o demos.h5 --robot 'planar:n=2;length=5' --ellipsoid velocity",
                 "demo1.csv: 3 joint columns, but the robot has 2 joints");
  expect_refused("demo1.csv -o demos.h5 --robot 'planar:n=3;length=5' --ellipsoid velocity --task-rows 0,7",
                 "--task-rows: expected row indices in 0..5, got '0,7'");
  expect_refused("demo1.csv -o demos.h5 --task-rows 0,1", "--task-rows: only with --ellipsoid");
  // A tree has no default tip (Baxter's last link, sonar_ring, is moved by no joint).
  const std::string baxter = (fs::path(MANIP_SOURCE_DIR) / "data" / "robots" / "baxter.urdf").string();
  const Result tree =
      refused("manip-import", "demo1.csv -o demos.h5 --robot " + baxter + " --ellipsoid velocity");
  EXPECT_EQ(tree.err.rfind("manip-import: --tip is required: " + baxter + " has several leaves (", 0), 0u)
      << tree.err;
  EXPECT_NE(tree.err.find("sonar_ring)"), std::string::npos) << tree.err;
}

TEST_F(ManipImport, BadNumberIsRefusedWithLineAndColumn) {
  write("bad.csv", "t,j1,j2,j3\n0,1,2,3\n0.1,1,2x,3\n");
  expect_refused("demo1.csv bad.csv -o demos.h5",
                 "bad.csv:3:7: column 'j2': expected a finite number, got '2x'");
}

TEST_F(ManipImport, TimeNotIncreasingIsRefused) {
  write("bad.csv", "t,j1,j2,j3\n0,1,2,3\n0,1,2,3\n");
  expect_refused("bad.csv -o demos.h5", "bad.csv:3:1: time not strictly increasing (0 after 0)");
}

TEST_F(ManipImport, RowOfTheWrongLengthIsRefused) {
  write("bad.csv", "t,j1,j2,j3\n0,1,2\n");
  expect_refused("bad.csv -o demos.h5", "bad.csv:2:6: expected 4 fields (t and 3 joints), got 3");
}

TEST_F(ManipImport, DifferentJointColumnsAreRefused) {
  write("other.csv", "t,j1,j2\n0,1,2\n");
  expect_refused("demo1.csv other.csv -o demos.h5",
                 "other.csv:1:1: joint columns differ from those of demo1.csv");
}

TEST_F(ManipImport, MissingInputIsRefused) {
  expect_refused("demo1.csv none.csv -o demos.h5", "none.csv: no such file");
}

TEST_F(ManipImport, InputIsNeverOverwritten) {
  const std::string before = read_text(work() / "demo1.csv");
  expect_refused("demo1.csv demo2.csv -o ./demo2.csv", "./demo2.csv: refusing to overwrite an input file");
  EXPECT_EQ(read_text(work() / "demo1.csv"), before);
}

TEST_F(ManipImport, ExistingOutputSurvivesAFailedRun) {
  write("demos.h5", "previous result");
  write("bad.csv", "t,j1\n0,nan\n");
  expect_refused("bad.csv -o demos.h5", "bad.csv:2:3: column 'j1': expected a finite number, got 'nan'");
  EXPECT_EQ(read_text(work() / "demos.h5"), "previous result");
}

TEST_F(ManipImport, Hdf5CannotGoToStdout) {
  expect_refused("demo1.csv -o -", "-o -: this output is HDF5 and cannot go to stdout");
}

TEST_F(ManipImport, UsageErrorsExitWithTwo) {
  expect_refused("-o demos.h5", "csv is required (see --help)");
  expect_refused("demo1.csv -o demos.h5 --summary yaml", "--summary: yaml not in {json} (see --help)");
}

TEST_F(ManipImport, HelpAndVersion) {
  const Result help = run("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("-o,--output FILE REQUIRED"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--summary"), std::string::npos);
  const Result version = run("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_TRUE(std::regex_match(version.out, std::regex("manip-import [0-9]+\\.[0-9]+\\.[0-9]+\n")))
      << version.out;
}

}  // namespace

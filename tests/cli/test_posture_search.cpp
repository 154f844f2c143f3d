// The posture search (issue 19): manip-track --q0-sample (uniform within the Panda's limits, a grid,
// around a posture) and manip-compare --sort/--top ranking the runs; each bad value refused with exit
// code 2 and one line.

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

using manip::formats::read_trajectory;
using manip::testing::read_text;

const std::string kPanda = std::string(MANIP_SOURCE_DIR) + "/data/robots/panda.urdf";

class PostureSearch : public manip::testing::CliTest {
 protected:
  const std::string panda = "--robot " + kPanda +
                            " --task-rows 0,1,2 --target-q 0.3,-0.5,0.2,-2,0.1,1.8,0.6 " +
                            "--gain-M 3 --steps 10 --quiet";

  void expect_ok(const std::string& tool, const std::string& args) const {
    const auto r = run(tool, args);
    ASSERT_EQ(r.code, 0) << tool << " " << args << "\n" << r.err;
  }
  void expect_refused(const std::string& tool, const std::string& args, const std::string& message) const {
    const auto r = refused(tool, args);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
};

TEST_F(PostureSearch, UniformPosturesLieWithinThePandasLimitsAfterTheGivenOne) {
  const std::string given = "0,-0.785,0,-2.356,0,1.571,0.785";
  expect_ok("manip-track", panda + " --q0 " + given + " --q0-sample uniform:6 --q0-seed 4 -o a.h5");
  expect_ok("manip-track", panda + " --q0 " + given + " --q0-sample uniform:6 --q0-seed 4 -o b.h5");
  expect_ok("manip-track", panda + " --q0 " + given + " --q0-sample uniform:6 --q0-seed 5 -o c.h5");
  const auto a = read_trajectory(work("a.h5"));
  ASSERT_EQ(a.runs.size(), 7u);
  EXPECT_NE(a.runs[0].meta.command.find("--q0 " + given), std::string::npos) << "the given posture first";
  const auto b = read_trajectory(work("b.h5"));
  const auto c = read_trajectory(work("c.h5"));
  Eigen::VectorXd lower(7), upper(7);  // data/robots/panda.urdf
  lower << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  upper << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  for (std::size_t i = 1; i < a.runs.size(); ++i) {
    const Eigen::VectorXd q0 = a.runs[i].q->row(0).transpose();
    EXPECT_TRUE((q0.array() >= lower.array() - 1e-12).all() && (q0.array() <= upper.array() + 1e-12).all())
        << q0.transpose();
    EXPECT_EQ(*a.runs[i].q, *b.runs[i].q) << "the same seed samples the same postures";
    EXPECT_NE(a.runs[i].q->row(0), c.runs[i].q->row(0)) << "another seed, other postures";
  }
}

TEST_F(PostureSearch, GridAndAroundOnThePlanarArm) {
  const std::string arm = "--robot 'planar:n=3;length=1' --target-M '0.5,0.1;0.1,0.3' --steps 5 --quiet";
  // An even K: an odd one over symmetric limits holds the stretched arm, singular (the batch fails).
  expect_ok("manip-track", arm + " --q0-sample grid:4 --q-min -1,-1,-1 --q-max 1,1,1 -o grid.h5");
  const auto grid = read_trajectory(work("grid.h5"));
  ASSERT_EQ(grid.runs.size(), 64u);
  EXPECT_LT((grid.runs[1].q->row(0) - Eigen::RowVector3d(-1, -1, -1.0 / 3.0)).norm(), 1e-15);
  EXPECT_EQ(grid.runs[63].q->row(0), Eigen::RowVector3d(1, 1, 1));
  expect_ok("manip-track", arm + " --q0 0.3,0.4,0.5 --q0-sample around:5:0.1 -o around.h5");
  const auto around = read_trajectory(work("around.h5"));
  ASSERT_EQ(around.runs.size(), 6u);
  for (const auto& r : around.runs)
    EXPECT_LE((r.q->row(0) - Eigen::RowVector3d(0.3, 0.4, 0.5)).cwiseAbs().maxCoeff(), 0.1 + 1e-12);
}

TEST_F(PostureSearch, CompareRanksTheRunsByAColumnAndKeepsTheTop) {
  expect_ok("manip-track",
            panda + " --q0 0,-0.785,0,-2.356,0,1.571,0.785 --q0-sample around:8:0.4 -o search.h5");
  expect_ok("manip-compare", "search.h5 --format json -o all.json");
  expect_ok("manip-compare", "search.h5 --sort final_distance --top 3 --format json -o top.json");
  const auto all = nlohmann::json::parse(read_text(work("all.json")));
  const auto top = nlohmann::json::parse(read_text(work("top.json")));
  ASSERT_EQ(all.size(), 9u);
  ASSERT_EQ(top.size(), 3u);
  std::vector<double> finals;
  for (const auto& row : all) finals.push_back(row["final_distance"].get<double>());
  std::sort(finals.begin(), finals.end());
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(top[i]["final_distance"].get<double>(), finals[i]);
    const auto& label = top[i]["run"].get<std::string>();
    const auto same = std::find_if(all.begin(), all.end(), [&](const auto& r) { return r["run"] == label; });
    ASSERT_NE(same, all.end());
    EXPECT_EQ(*same, top[i]) << "a ranked row is the row of its run";
  }
}

TEST_F(PostureSearch, BadValuesAreRefused) {
  const std::string arm = "--robot 'planar:n=3;length=1' --target-M '0.5,0.1;0.1,0.3' -o out.h5";
  expect_refused(
      "manip-track", arm + " --q0-sample uniform:5",
      "--q0-sample 'uniform:5': planar:n=3;length=1 has no position limits; give --q-min and --q-max");
  expect_refused("manip-track", arm + " --q0-sample sobol:5",
                 "--q0-sample 'sobol:5': expected uniform:N, grid:K or around:N:SPREAD");
  expect_refused("manip-track", arm + " --q0-sample uniform:0 --q-min -1,-1,-1 --q-max 1,1,1",
                 "--q0-sample 'uniform:0': expected a count from 1 to 10^7, got '0'");
  expect_refused("manip-track", arm + " --q0-sample around:5:-1 --q0 0,0,0",
                 "--q0-sample 'around:5:-1': expected a spread >= 0 (rad or m), got '-1'");
  expect_refused("manip-track", arm + " --q0-sample around:5:0.1",
                 "--q0-sample around: needs --q0 (the configuration sampled around)");
  expect_refused("manip-track", arm + " --q0 0,0,0 --q0-seed 3", "--q0-seed: needs --q0-sample");
  expect_refused("manip-track", arm + " --q0-sample grid:200 --q-min -1,-1,-1 --q-max 1,1,1",
                 "--q0-sample 'grid:200': posture sampling on a grid: 200^3 postures, more than 10^6");
  write("x.h5", "");
  expect_refused("manip-compare", "x.h5 --top 3", "--top: needs --sort");
  expect_refused("manip-compare", "x.h5 --sort colour", "--sort");
}

}  // namespace

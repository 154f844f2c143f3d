// End-to-end tests of manip-compare on real trajectory files: the table's measures against a reference,
// the three formats, the time per step from diagnostics/step_time; the scenario mode running several
// controllers on one tracking task (measures from the runs, their trajectories reproducible by manip-track,
// gain overrides, task files); and bad input refused with exit code 2, one line and no output file.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/spd/geometry.hpp"

namespace {

using manip::SymMatrix;
namespace formats = manip::formats;

SymMatrix diag(double a, double b) {
  SymMatrix m = SymMatrix::Zero(2, 2);
  m(0, 0) = a;
  m(1, 1) = b;
  return m;
}

// A run of 5 samples whose ellipsoid moves geometrically from diag(4, 1) to diag(1, 1) * 4^(rate*t).
formats::Run result(double rate) {
  formats::Run run;
  run.t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.4);
  run.q = Eigen::MatrixXd::Zero(5, 2);
  run.x = Eigen::MatrixXd::Zero(5, 2);
  run.M.emplace();
  for (int i = 0; i < 5; ++i) {
    run.q->row(i) << 0.1 * i * rate, 0.0;  // largest step 0.1 * rate
    run.x->row(i) << 0.01 * i, 0.0;        // drifts 0.04 m in total
    run.M->push_back(diag(std::pow(4.0, 1.0 - rate * i / 4.0), 1.0));
  }
  return run;
}

void save(const manip::testing::fs::path& path, std::vector<formats::Run> runs) {
  formats::Trajectory t;
  t.meta.units = "SI";
  t.runs = std::move(runs);
  formats::write_trajectory(path, t);
}

class ManipCompare : public manip::testing::CliTest {
 protected:
  ManipCompare() {
    formats::Run ref;
    ref.t = Eigen::VectorXd::Zero(1);
    ref.M.emplace(1, diag(1.0, 1.0));
    save(work() / "ref.h5", {ref});
    save(work() / "fast.h5", {result(1.0)});
    save(work() / "slow.h5", {result(0.5), result(0.25)});
  }
  // The JSON table of a manip-compare run that must succeed (an empty array if it failed).
  nlohmann::json json_table(const std::string& args) const {
    const auto r = run("manip-compare", args + " --format json");
    EXPECT_EQ(r.code, 0) << args << ": " << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::array();
  }
};

TEST_F(ManipCompare, JsonTableHasTheMeasures) {
  const auto table = json_table("fast=fast.h5 slow=slow.h5 --reference ref.h5 --tolerance 0.5");
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[0]["run"], "fast");
  EXPECT_EQ(table[1]["run"], "slow#0");
  EXPECT_EQ(table[2]["run"], "slow#1");
  const double d0 = std::log(4.0);  // d(diag(4,1), I)
  EXPECT_NEAR(table[0]["initial_distance"].get<double>(), d0, 1e-12);
  EXPECT_NEAR(table[0]["final_distance"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(table[1]["final_distance"].get<double>(), 0.5 * d0, 1e-12);
  // fast: d_t = d0 (1 - t/4) <= 0.5 first at t = 3 (d0/4 = 0.35); slow#1: d0 (1 - t/16) never.
  EXPECT_EQ(table[0]["steps_to_tolerance"], 3);
  EXPECT_TRUE(table[2]["steps_to_tolerance"].is_null());
  EXPECT_NEAR(table[0]["max_step_change"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(table[1]["max_step_change"].get<double>(), 0.05, 1e-12);
  // Without a position target there is no position error (it was the drift under that name).
  EXPECT_TRUE(table[0]["max_position_error"].is_null());
  EXPECT_TRUE(table[0]["final_position_error"].is_null());
  EXPECT_NEAR(table[0]["max_drift"].get<double>(), 0.04, 1e-12);
  EXPECT_TRUE(table[0]["time_per_step"].is_null());
}

TEST_F(ManipCompare, FixedTargetsOfTheRunAreItsReference) {
  formats::Run targeted = result(1.0);
  targeted.M_target = diag(1.0, 1.0);
  targeted.x_target = Eigen::Vector2d(0.04, 0.0);
  save(work() / "target.h5", {targeted});
  const auto table = json_table("target.h5");
  ASSERT_EQ(table.size(), 1u);
  EXPECT_NEAR(table[0]["initial_distance"].get<double>(), std::log(4.0), 1e-12);
  EXPECT_NEAR(table[0]["final_distance"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(table[0]["max_position_error"].get<double>(), 0.04, 1e-12);
  EXPECT_NEAR(table[0]["final_position_error"].get<double>(), 0.0, 1e-12);
  const auto md = run("manip-compare", "target.h5");
  EXPECT_NE(md.out.find("| max position error [m] | final position error [m] | max drift from x_0 [m] |"),
            std::string::npos)
      << md.out;
}

// Saves a reference of `count` samples from t = `start` to 0.4 s on the geodesic that result(1.0) follows
// in time, with x on its straight line: at equal times every distance and position error is zero.
void save_reference_on_grid(const manip::testing::fs::path& path, int count, double start) {
  std::vector<formats::Run> runs(1);
  formats::Run& ref = runs.front();
  ref.t = Eigen::VectorXd::LinSpaced(count, start, 0.4);
  ref.x.emplace(count, 2);
  ref.M.emplace();
  for (int i = 0; i < count; ++i) {
    ref.x->row(i) << 0.1 * ref.t(i), 0.0;
    ref.M->push_back(diag(std::pow(4.0, 1.0 - ref.t(i) / 0.4), 1.0));
  }
  save(path, std::move(runs));
}

TEST_F(ManipCompare, ReferenceOnAnotherGridIsComparedAtEqualTimes) {
  // Samples at 0.05 s (index k of the run is index 2k of the reference), and only the two ends (the run's
  // middle samples lie on the geodesic between them); matched by index, both gave distances up to log 4.
  for (const int count : {9, 2}) {
    save_reference_on_grid(work() / "grid.h5", count, 0.0);
    const auto table = json_table("fast.h5 --reference grid.h5 --tolerance 1e-9");
    ASSERT_EQ(table.size(), 1u);
    EXPECT_NEAR(table[0]["initial_distance"].get<double>(), 0.0, 1e-12) << count;
    EXPECT_NEAR(table[0]["final_distance"].get<double>(), 0.0, 1e-12) << count;
    EXPECT_EQ(table[0]["steps_to_tolerance"], 0) << count;
    EXPECT_NEAR(table[0]["max_position_error"].get<double>(), 0.0, 1e-12) << count;
  }
  // Before the reference starts there is nothing to compare with.
  save_reference_on_grid(work() / "late.h5", 3, 0.1);
  const auto late = refused("manip-compare", "fast.h5 --reference late.h5 -o t.md");
  EXPECT_NE(late.err.find("fast.h5 (fast.h5): t[0]: time 0 s is before the reference's first time 0.1 s"),
            std::string::npos)
      << late.err;
}

TEST_F(ManipCompare, TimePerStepIsTheMeanOverTheSteps) {
  formats::Run timed = result(1.0);
  timed.diagnostics["step_time"] = (Eigen::VectorXd(5) << 0.0, 1e-6, 2e-6, 3e-6, 6e-6).finished();
  save(work() / "timed.h5", {timed});
  const auto table = json_table("timed.h5");
  ASSERT_EQ(table.size(), 1u);
  EXPECT_NEAR(table[0]["time_per_step"].get<double>(), 3e-6, 1e-18) << "sample 0 is not a step";
  const auto md = run("manip-compare", "timed.h5");
  EXPECT_NE(md.out.find("| 3 |\n"), std::string::npos) << "microseconds in Markdown: " << md.out;
}

TEST_F(ManipCompare, MarkdownAndCsvToFiles) {
  ASSERT_EQ(run("manip-compare", "fast=fast.h5 --reference ref.h5 -o table.md").code, 0);
  const std::string md = manip::testing::read_text(work() / "table.md");
  EXPECT_NE(md.find("| run | steps | initial distance"), std::string::npos) << md;
  EXPECT_NE(md.find("| fast | 4 | 1.386 | 0 |"), std::string::npos) << md;
  const auto csv = run("manip-compare", "fast.h5 --reference ref.h5 --format csv");
  ASSERT_EQ(csv.code, 0) << csv.err;
  EXPECT_EQ(csv.out.substr(0, 16), "run,steps,initia");
  EXPECT_NE(csv.out.find("\nfast.h5,4,1.386,0,"), std::string::npos) << csv.out;
}

TEST_F(ManipCompare, BadInputIsRefusedAndLeavesNothing) {
  formats::Run big;
  big.t = Eigen::VectorXd::Zero(1);
  big.M.emplace(1, SymMatrix::Identity(3, 3));
  save(work() / "ref3.h5", {big});
  manip::testing::fs::create_directories(work() / "folder");
  const auto before = files();
  struct Case {
    std::string args, message;
  };
  for (const Case& c :
       {Case{"fast=missing.h5 -o t.md", "missing.h5"},
        Case{"fast=fast.h5 --reference ref3.h5 -o t.md", "but the reference's are 3x3"},
        Case{"=fast.h5 -o t.md", "expected LABEL=FILE"},
        Case{"fast.h5 --reference ref.h5 --reference-run 3 -o t.md", "the file has 1 runs"},
        Case{"fast.h5 -o fast.h5", "fast.h5"},
        Case{"fast.h5 -o folder", "folder: is a directory (expected an output file name)"},
        Case{"fast.h5 --tolerance nan", "--tolerance: expected a finite number > 0, got 'nan'"},
        Case{"fast.h5 --tolerance 1e999", "expected a finite number > 0, got '1e999'"}}) {
    const auto r = run("manip-compare", c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(files(), before) << c.args;
  }
}

// The scenario of the paper's Table 1 on the 4-DoF planar arm: a fixed target ellipsoid as main task (the
// tip position held by the position controller only), two initial configurations.
const std::string kTask =
    "--robot 'planar:n=4;length=4' --target-q 1.2,-0.8,0.9,0.4 --hold-position --gain-M 3 "
    "--q0 0.5,0.6,-0.3,0.8 --q0 0.1,0.2,0.3,0.4 --steps 100 --dt 0.01";

TEST_F(ManipCompare, ControllersOnOneTaskSideBySide) {
  const auto table =
      json_table("--controllers geometric,euclidean,position " + kTask + " --trajectories all.h5");
  ASSERT_EQ(table.size(), 6u);
  const char* labels[] = {"geometric#0", "geometric#1", "euclidean#0",
                          "euclidean#1", "position#0",  "position#1"};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(table[i]["run"], labels[i]);
    EXPECT_EQ(table[i]["steps"], 100);
    EXPECT_GT(table[i]["time_per_step"].get<double>(), 0.0) << labels[i];
  }
  for (std::size_t c = 0; c < 2; ++c) {
    const double d0 = table[c]["initial_distance"].get<double>();
    EXPECT_GT(d0, 1.0);
    EXPECT_EQ(table[2 + c]["initial_distance"].get<double>(), d0) << "same scenario";
    EXPECT_LT(table[c]["final_distance"].get<double>(), 0.1 * d0) << "the geometric main task converges";
    EXPECT_GT(table[c]["max_step_change"].get<double>(), 0.0);
    EXPECT_GT(table[c]["max_position_error"].get<double>(), 0.1) << "the main task moves the tip";
    // The tip is already where the position controller should keep it: nothing moves.
    EXPECT_NEAR(table[4 + c]["final_distance"].get<double>(), d0, 1e-12);
    EXPECT_EQ(table[4 + c]["max_step_change"].get<double>(), 0.0);
    EXPECT_EQ(table[4 + c]["max_position_error"].get<double>(), 0.0);
  }

  // One run per controller x case, in table order, each reproducible by manip-track from its command.
  const auto all = formats::read_trajectory(work() / "all.h5");
  ASSERT_EQ(all.runs.size(), 6u);
  EXPECT_EQ(all.meta.robot, "planar:n=4;length=4");
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string name = std::string(labels[i]).substr(0, std::string(labels[i]).find('#'));
    EXPECT_NE(all.runs[i].meta.command.find("--controller " + name + " "), std::string::npos)
        << all.runs[i].meta.command;
  }
  const std::string& command = all.runs[3].meta.command;
  const std::string args = command.substr(std::string("manip-track ").size());
  const auto again = run("manip-track", args.substr(0, args.rfind(" -o ")) + " -o again.h5");
  ASSERT_EQ(again.code, 0) << again.err;
  const auto rerun = formats::read_trajectory(work() / "again.h5");
  EXPECT_EQ(*rerun.runs[0].q, *all.runs[3].q);
  EXPECT_EQ(rerun.runs[0].diagnostics.at("distance"), all.runs[3].diagnostics.at("distance"));
}

TEST_F(ManipCompare, PerControllerGainOverride) {
  const auto table =
      json_table("--controllers geometric,geometric:gain-M=6 " + kTask + " --trajectories gains.h5");
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table[2]["run"], "geometric:gain-M=6#0");
  for (std::size_t c = 0; c < 2; ++c)
    EXPECT_LT(table[2 + c]["final_distance"].get<double>(), table[c]["final_distance"].get<double>())
        << "a larger K_M converges faster";
  const auto runs = formats::read_trajectory(work() / "gains.h5");
  EXPECT_NE(runs.runs[0].meta.command.find("--gain-M 3 "), std::string::npos) << runs.runs[0].meta.command;
  EXPECT_NE(runs.runs[2].meta.command.find("--gain-M 6 "), std::string::npos) << runs.runs[2].meta.command;
}

TEST_F(ManipCompare, TaskFileOfManipTrack) {
  // A manip-track task file: its "controller" and "output" keys are not used; "controllers" may be in it.
  write("task.json", R"({"robot": "planar:n=4;length=4", "q0": [[0.5, 0.6, -0.3, 0.8]],
    "target-q": "1.2,-0.8,0.9,0.4", "steps": 20, "controller": "stein", "output": "task.h5",
    "controllers": ["geometric", "cholesky"]})");
  const auto r = run("manip-compare", "--config task.json --format csv -o table.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files().count("table.csv"), 1u);
  EXPECT_EQ(files().count("task.h5"), 0u) << "manip-track's output key is not used";
  const std::string csv = manip::testing::read_text(work() / "table.csv");
  EXPECT_NE(csv.find("\ngeometric,20,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\ncholesky,20,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("stein"), std::string::npos) << csv;
  const auto flag = run("manip-compare", "--config task.json --controllers euclidean --format csv");
  ASSERT_EQ(flag.code, 0) << flag.err;
  EXPECT_NE(flag.out.find("\neuclidean,20,"), std::string::npos)
      << "the flag overrides the file: " << flag.out;
  EXPECT_EQ(flag.out.find("geometric"), std::string::npos) << flag.out;
}

TEST_F(ManipCompare, BadScenarioInputIsRefused) {
  write("task.json",
        R"({"robot": "planar:n=4;length=4", "q0": [[0.5, 0.6, -0.3, 0.8]], "target-q": "1,1,1,1"})");
  struct Case {
    std::string args, message;
  };
  for (const Case& c :
       {Case{"--controllers geometric,fancy " + kTask + " -o t.md",
             "--controllers entry 2 'fancy': unknown controller 'fancy' (expected one of geometric, "
             "euclidean"},
        Case{"--controllers geometric:gain-M=-1 " + kTask + " -o t.md",
             "--controllers entry 1 'geometric:gain-M=-1': gain-M: expected a finite number > 0, got '-1'"},
        Case{"--controllers geometric:damping=1 " + kTask + " -o t.md",
             "expected overrides gain-M=K or gain-x=K"},
        Case{"--controllers geometric,geometric " + kTask + " -o t.md", "'geometric' is given twice"},
        Case{"--controllers geometric --controller euclidean " + kTask + " -o t.md",
             "--controller: manip-compare runs the controllers of --controllers"},
        Case{"fast.h5 --controllers geometric " + kTask + " -o t.md",
             "give result files or --controllers, not both"},
        Case{"-o t.md", "expected result files ([LABEL=]FILE ...) or --controllers LIST"},
        Case{"fast.h5 --robot 'planar:n=4;length=4' -o t.md",
             "--robot: a tracking-task option, only with --controllers"},
        Case{"fast.h5 --trajectories all.h5 -o t.md", "--trajectories: only with --controllers"},
        Case{"--controllers geometric --robot 'planar:n=4;length=4' --target-q 1,1,1,1 --q0 0.1,0.2 -o t.md",
             "--q0 #1: expected 4 joint positions"},
        Case{"--controllers volume,stein:gain-M=0.1 " + kTask + " --gain-M-diag 1,1,1 -o t.md",
             "--gain-M and --gain-M-diag: give one of them"},
        Case{"--controllers volume --robot 'planar:n=4;length=4' --target-q 1.2,-0.8,0.9,0.4 --hold-position "
             "--q0 0.5,0.6,-0.3,0.8 --steps 10 --gain-M-diag 1,1,1 -o t.md",
             "--controller volume: a gradient baseline takes a scalar --gain-M"},
        Case{"--controllers geometric --config task.json --trajectories task.json -o t.md", "task.json"},
        Case{"--controllers geometric --config missing.json -o t.md", "missing.json"},
        Case{"--controllers geometric " + kTask + " --manipulability dynamic -o t.md",
             "a planar arm needs link masses, e.g. 'planar:n=4;length=4;mass=1'"},
        Case{"--controllers geometric " + kTask + " --trajectories t.h5 -o t.h5",
             "t.h5: named as two outputs; one would overwrite the other"}}) {
    const auto r = refused("manip-compare", c.args);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
  }
}

// Scenario mode with a manip-track task file (issue 15): a row per case, measured from the runs
// manip-track --task writes; with --controllers, each formulation applied to the manipulability task.
TEST_F(ManipCompare, TaskFileScenarioMode) {
  write("stack.json", R"({"format": "manip-task", "version": 1, "robot": "planar:n=4;length=4",
    "tasks": [{"name": "tip", "type": "position", "link": "ee", "rows": [0, 1], "hold": true},
              {"name": "ellipsoid", "type": "manipulability", "priority": 1, "links": ["ee"], "rows": [0, 1],
               "gain": 2, "target": [[3, 0.5], [0.5, 1.5]]}],
    "q0": [[0.5, 0.6, -0.3, 0.8], [0.2, 0.9, 0.4, -0.6]], "simulation": {"dt": 0.01, "steps": 30}})");
  ASSERT_EQ(run("manip-track", "--task stack.json -o stack.h5 --quiet").code, 0);
  const auto tracked = formats::read_trajectory(work("stack.h5"));
  const auto table = json_table("--task stack.json");
  ASSERT_EQ(table.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& run = tracked.runs[i];
    const Eigen::VectorXd& d = run.diagnostics.at("error.ellipsoid");
    const Eigen::VectorXd& p = run.diagnostics.at("error.tip");
    EXPECT_EQ(table[i]["run"], "stack.json#" + std::to_string(i));
    EXPECT_EQ(table[i]["steps"], 30);
    EXPECT_DOUBLE_EQ(table[i]["initial_distance"].get<double>(), d(0));
    EXPECT_DOUBLE_EQ(table[i]["final_distance"].get<double>(), d(30));
    EXPECT_DOUBLE_EQ(table[i]["max_position_error"].get<double>(), p.maxCoeff());
  }

  const auto both = json_table(
      "--task stack.json --controllers geometric,euclidean:gain-M=4 "
      "--trajectories all.h5");
  ASSERT_EQ(both.size(), 4u);
  EXPECT_EQ(both[2]["run"], "euclidean:gain-M=4#0");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(both[i]["final_distance"], table[i]["final_distance"]) << "geometric is the file's own";
    EXPECT_NE(both[2 + i]["final_distance"], table[i]["final_distance"]);
  }
  const auto all = formats::read_trajectory(work("all.h5"));
  ASSERT_EQ(all.runs.size(), 4u);
  EXPECT_EQ(all.runs[3].tasks.at("ellipsoid").M->size(), 31u);

  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--task stack.json --controllers stein",
            "--controllers 'stein': with --task, a controller is the formulation of the task file's "
            "manipulability tasks: geometric, euclidean, cholesky or cholesky-jacobian"},
           {"--task stack.json --robot 'planar:n=4;length=4'",
            "--task: the task file describes the whole scenario; --robot cannot be combined with it"},
           {"fast.h5 --task stack.json", "give result files or --task, not both"},
           {"--task missing.json", "missing.json"}}) {
    const auto r = refused("manip-compare", args + " -o t.md");
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
  }
}

}  // namespace

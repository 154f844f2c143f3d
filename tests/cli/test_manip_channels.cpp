// Named channels end to end (issue 15): a task stack's runs (manip-track --task: two planar arms, the
// system's force ellipsoid through the grasp matrix and the relative position of the tips) -> manip-fit of
// tasks/dx/value and tasks/system/M -> manip-regress -> a task file whose references read those channels
// back; and every bad channel refused with one line naming the file, run and channel.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "manip/formats/model_file.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace {

namespace formats = manip::formats;
using nlohmann::json;

// Two 3-link planar arms side by side; the left tracks the system's force ellipsoid (priority 0), the
// right keeps the tips' relative position (priority 1). REFERENCES: the two tasks' targets.
std::string task_file(const std::string& q0, const std::string& system_target, const std::string& dx_target,
                      const std::string& system_gain = "2", const std::string& simulation = "") {
  return R"({"format": "manip-task", "version": 1,
  "robots": [{"name": "left", "model": "planar:n=3;length=3", "base": {"position": [0, 1, 0]}},
             {"name": "right", "model": "planar:n=3;length=3", "base": {"position": [0, -1, 0]}}],
  "tasks": [
    {"name": "system", "type": "manipulability", "priority": 0, "gain": )" +
         system_gain + R"(, "links": ["left/ee", "right/ee"], "rows": [0, 1],
     "grasp": [[1, 0, 1, 0], [0, 1, 0, 1]], "ellipsoid": "force",
     "joints": ["left/joint1", "left/joint2", "left/joint3"], )" +
         system_target + R"(},
    {"name": "dx", "type": "relative_position", "priority": 1, "gain": 5, "links": ["right/ee", "left/ee"],
     "rows": [0, 1], "joints": ["right/joint1", "right/joint2", "right/joint3"], )" +
         dx_target + R"(}],
  "q0": )" +
         q0 + R"(,)" + simulation + R"( "solver": {"law": "task-priority"}})";
}

class ManipChannels : public manip::testing::CliTest {
 protected:
  // Three teacher runs (demonstrations) from three initial postures towards one force ellipsoid.
  ManipChannels() {
    write("teacher.json", task_file("[[-0.5, 0.6, 0.5, 0.5, -0.6, -0.5], [-0.6, 0.7, 0.5, 0.6, -0.7, -0.5], "
                                    "[-0.4, 0.5, 0.6, 0.4, -0.5, -0.6]]",
                                    R"("target": [[0.4, 0.05], [0.05, 0.03]])", R"("hold": true)", "2",
                                    R"( "simulation": {"dt": 0.02, "steps": 40},)"));
    const auto r = run("manip-track", "--task teacher.json -o demos.h5 --quiet");
    EXPECT_EQ(r.code, 0) << r.err;
  }

  void expect_refused(const std::string& tool, const std::string& args, const std::string& message) const {
    EXPECT_EQ(refused(tool, args).err, tool + ": " + message + "\n");
  }
};

TEST_F(ManipChannels, TaskChannelsAreFittedRegressedAndReadBackByATaskFile) {
  const auto fit =
      run("manip-fit", "demos.h5 -o model.json --channel tasks/dx/value,tasks/system/M -K 3 --summary json");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_EQ(json::parse(fit.out)["outputs"],
            json({"model-tasks-dx-value.json", "model-tasks-system-M.json"}));
  const auto dx_model = formats::read_model(work("model-tasks-dx-value.json"));
  EXPECT_EQ(dx_model.factor_names, (std::vector<std::string>{"t", "tasks/dx/value"}));
  EXPECT_EQ(dx_model.factors[1].dim, 2);
  const auto m_model = formats::read_model(work("model-tasks-system-M.json"));
  EXPECT_EQ(m_model.factor_names, (std::vector<std::string>{"t", "tasks/system/M"}));
  EXPECT_EQ(m_model.factors[1].kind, manip::spd::Factor::Kind::Spd);

  const auto regress = run("manip-regress",
                           "model-tasks-dx-value.json model-tasks-system-M.json -o reference.h5 --step 0.02 "
                           "--summary json");
  ASSERT_EQ(regress.code, 0) << regress.err;
  EXPECT_EQ(json::parse(regress.out)["channels"], json({"tasks/dx/value", "tasks/system/M"}));
  const auto demos = formats::read_trajectory(work("demos.h5"));
  const auto reference = formats::read_trajectory(work("reference.h5")).runs.at(0);
  ASSERT_EQ(reference.t.size(), 41);
  EXPECT_FALSE(reference.x || reference.M) << "the channels are written under their own names";
  const auto& dx = reference.tasks.at("dx");
  const auto& system = reference.tasks.at("system");
  ASSERT_TRUE(dx.value_cov && system.M && system.M_cov && !dx.M && !system.value_cov);
  for (Eigen::Index k = 0; k < reference.t.size(); ++k) {
    // The regressed mean lies among the demonstrations (2 mm / a distance of 0.05 of slack).
    double lo = 1e9, hi = -1e9, nearest = 1e9, farthest = 0;
    for (const auto& demo : demos.runs) {
      const double v = demo.tasks.at("dx").value(k, 0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      const auto& m = demo.tasks.at("system").M->at(static_cast<std::size_t>(k));
      const double d = manip::spd::distance(m, system.M->at(static_cast<std::size_t>(k)));
      nearest = std::min(nearest, d);
      farthest = std::max(farthest, d);
    }
    EXPECT_GE(dx.value(k, 0), lo - 2e-3) << "sample " << k;
    EXPECT_LE(dx.value(k, 0), hi + 2e-3) << "sample " << k;
    EXPECT_LE(nearest, 0.05 + farthest) << "sample " << k;
    EXPECT_TRUE(system.value.row(k).transpose().isApprox(
        manip::mandel::vec(system.M->at(static_cast<std::size_t>(k))), 1e-12))
        << "the value of a manipulability task is vec(M)";
  }

  // A student reads the references back by channel name, sample k the target of step k.
  const std::string q0 = "[-0.55, 0.65, 0.5, 0.55, -0.65, -0.5]";
  const std::string system_reference =
      R"("reference": {"file": "reference.h5", "channel": "tasks/system/M"})";
  const std::string dx_reference = R"("reference": {"file": "reference.h5", "channel": "tasks/dx/value"})";
  write("student.json", task_file(q0, system_reference, dx_reference));
  const auto track = run("manip-track", "--task student.json -o student.h5 --quiet");
  ASSERT_EQ(track.code, 0) << track.err;
  const auto student = formats::read_trajectory(work("student.h5")).runs.at(0);
  ASSERT_EQ(student.t.size(), reference.t.size()) << "the reference's grid is the simulation's";
  const Eigen::VectorXd& e = student.diagnostics.at("error.system");
  const Eigen::VectorXd& edx = student.diagnostics.at("error.dx");
  for (const Eigen::Index k : {Eigen::Index{0}, Eigen::Index{20}, e.size() - 1}) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_NEAR(e(k), manip::spd::distance(student.M->at(i), system.M->at(i)), 1e-9)
        << "sample " << k << ": the error is the distance to the regressed ellipsoid";
    EXPECT_NEAR(edx(k), (student.tasks.at("dx").value.row(k) - dx.value.row(k)).norm(), 1e-9) << k;
  }
  // A precision gain reads the channel's covariance, tasks/system/M_cov (Eq:FullGainMat).
  write("precision.json",
        task_file(q0, system_reference, dx_reference, R"({"precision": "diagonal", "scale": 0.01})",
                  R"( "simulation": {"dt": 0.02, "steps": 0},)"));
  const auto precision = run("manip-track", "--task precision.json -o precision.h5 --quiet");
  EXPECT_EQ(precision.code, 0) << precision.err;
}

TEST_F(ManipChannels, BadChannelsAreRefusedNamingFileRunAndChannel) {
  const std::string has = "the run has x, M, tasks/dx/value, tasks/system/value, tasks/system/M";
  expect_refused("manip-fit", "demos.h5 -o model.json --channel tasks/dx",
                 "--channel: unknown channel 'tasks/dx' (expected x, M, tasks/NAME/value or tasks/NAME/M)");
  expect_refused("manip-fit", "demos.h5 -o model.json --channel tasks/dy/value",
                 "demos.h5: /runs/0000/tasks/dy/value: missing channel (--channel tasks/dy/value needs it in "
                 "every run; " +
                     has + ")");
  expect_refused("manip-fit", "demos.h5 -o model.json --channel tasks/dx/M",
                 "demos.h5: /runs/0000/tasks/dx/M: missing channel (--channel tasks/dx/M needs it in every "
                 "run; " +
                     has + ")");

  // Wrong shape: the relative position with another number of rows in a second file.
  auto other = formats::read_trajectory(work("demos.h5"));
  for (auto& run : other.runs) run.tasks.at("dx").value = run.tasks.at("dx").value.leftCols(1).eval();
  for (auto& run : other.runs) run.x = run.tasks.at("dx").value;
  formats::write_trajectory(work("narrow.h5"), other);
  expect_refused("manip-fit", "demos.h5 narrow.h5 -o model.json --channel tasks/dx/value",
                 "narrow.h5: /runs/0000/tasks/dx/value: dimension 1, but demos.h5: /runs/0000 has 2");

  // A model whose output names a task's value but is an SPD factor cannot be regressed.
  ASSERT_EQ(run("manip-fit", "demos.h5 -o m.json --channel tasks/system/M -K 2").code, 0);
  json edited = json::parse(manip::testing::read_text(work("m.json")));
  const std::string from = "tasks/system/M", to = "tasks/system/value";
  std::string text = edited.dump();
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  write("wrong.json", text);
  expect_refused("manip-regress", "wrong.json -o reference.h5",
                 "wrong.json: /factors/1: cannot map factor 'tasks/system/value' (spd, dim 2) to an output "
                 "channel: expected x or tasks/NAME/value (euclidean), M or tasks/NAME/M (spd)");

  // A task file's reference: a channel the file does not have, one of the wrong shape, a precision gain
  // without the channel's covariance (the Cholesky baseline regresses none).
  ASSERT_EQ(run("manip-regress", "m.json -o reference.h5 --step 0.02").code, 0);
  ASSERT_EQ(
      run("manip-fit", "demos.h5 -o cholesky.json --channel tasks/system/M -K 2 --baseline cholesky").code,
      0);
  ASSERT_EQ(run("manip-regress", "cholesky.json -o cholesky.h5 --step 0.02").code, 0);
  write("no_cov.json", task_file("[-0.55, 0.65, 0.5, 0.55, -0.65, -0.5]",
                                 R"("reference": {"file": "cholesky.h5", "channel": "tasks/system/M"})",
                                 R"("hold": true)", R"({"precision": "diagonal"})"));
  expect_refused(
      "manip-track", "--task no_cov.json -o out.h5",
      "no_cov.json: /tasks/0/reference: cholesky.h5: /runs/0000/tasks/system/M_cov: missing, needed "
      "by the precision gain");
  write("missing.json",
        task_file("[-0.55, 0.65, 0.5, 0.55, -0.65, -0.5]",
                  R"("reference": {"file": "reference.h5", "channel": "tasks/sys/M"})", R"("hold": true)"));
  expect_refused("manip-track", "--task missing.json -o out.h5",
                 "missing.json: /tasks/0/reference/channel: reference.h5: /runs/0000/tasks/sys/M: no such "
                 "channel in tasks/system/value, tasks/system/M");
  write("shape.json", task_file("[-0.55, 0.65, 0.5, 0.55, -0.65, -0.5]", R"("hold": true)",
                                R"("reference": {"file": "reference.h5", "channel": "tasks/system/value"})"));
  const auto shape = refused("manip-track", "--task shape.json -o out.h5");
  EXPECT_NE(shape.err.find("tasks[1] 'dx'"), std::string::npos) << shape.err;
  write("name.json", task_file("[-0.55, 0.65, 0.5, 0.55, -0.65, -0.5]", R"("hold": true)",
                               R"("reference": {"file": "reference.h5", "channel": "dx"})"));
  expect_refused("manip-track", "--task name.json -o out.h5",
                 "name.json: /tasks/1/reference/channel: expected x, M, q, tasks/NAME/value or "
                 "tasks/NAME/M, got 'dx'");
}

}  // namespace

// manip-import: recorded demonstrations (CSV, one file per demonstration) -> trajectory file (HDF5).
//   manip-import demo1.csv demo2.csv -o demos.h5 [--robot panda --tip panda_link8]
//   manip-import demo1.csv -o demos.h5 --robot planar:n=3;length=5 --ellipsoid velocity   (adds x and M)

#include <algorithm>
#include <charconv>
#include <optional>
#include <string>
#include <vector>

#include "common/tool.hpp"
#include "manip/error.hpp"
#include "manip/formats/csv_import.hpp"
#include "manip/formats/robot_spec.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/manipulability/manipulability.hpp"

namespace {

// "0,1,5" -> row indices in 0..5 of the 6-row tip Jacobian.
std::vector<int> parse_task_rows(const std::string& text) {
  std::vector<int> rows;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    int r = -1;
    const auto [ptr, error] = std::from_chars(text.data() + start, text.data() + end, r);
    if (error != std::errc() || ptr != text.data() + end || r < 0 || r > 5)
      throw manip::InvalidInput("--task-rows: expected row indices in 0..5, got '" + text + "'");
    rows.push_back(r);
    if (end == text.size()) return rows;
    start = end + 1;
  }
}

// The kinematic channels of a recorded run: x (the tip position's linear rows among spec.rows, as
// manip-track records it) and M (the ellipsoid of spec) at every sample of q. `where` names the file.
void add_kinematics(const manip::Robot& robot, const manip::ManipulabilitySpec& spec,
                    manip::formats::Run& run, const std::string& where) {
  if (run.q->cols() != robot.num_joints()) {
    throw manip::InvalidInput(where + ": " + std::to_string(run.q->cols()) +
                              " joint columns, but the robot has " + std::to_string(robot.num_joints()) +
                              " joints");
  }
  manip::ManipulabilityWorkspace ws(robot, spec);
  const int body = robot.body_index(spec.tips.front());
  std::vector<int> linear;
  for (const int r : spec.rows)
    if (r < 3) linear.push_back(r);
  const Eigen::Index n = run.t.size();
  run.x.emplace(n, static_cast<Eigen::Index>(linear.size()));
  run.M.emplace();
  run.M->reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    try {
      ws.compute(run.q->row(i).transpose());
    } catch (const manip::ComputationError& e) {
      throw manip::ComputationError(where + ": sample " + std::to_string(i) + ": " + e.what());
    }
    const Eigen::Vector3d p = ws.data().pose[static_cast<std::size_t>(body)].translation();
    for (std::size_t j = 0; j < linear.size(); ++j) (*run.x)(i, static_cast<Eigen::Index>(j)) = p(linear[j]);
    run.M->push_back(ws.manipulability());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Imports recorded demonstrations into a trajectory file: each CSV file (header 't,<joint>,...', time "
      "in s, joint positions in rad or m) becomes one run with channels t and q, in the order given. With "
      "--ellipsoid, each run also gets x (tip position) and M (manipulability ellipsoid) at every sample, "
      "computed on --robot."};
  std::vector<std::string> inputs;
  std::string output, robot_spec, tip, ellipsoid, rows_text;
  app.add_option("csv", inputs, "Demonstration CSV files, one run each")->required()->type_name("FILE");
  app.add_option("-o,--output", output, "Trajectory file to write (HDF5); must not be one of the inputs")
      ->required()
      ->type_name("FILE");
  app.add_option(
      "--robot", robot_spec,
      "Robot recorded in the file's 'robot' attribute (default: none); with --ellipsoid, the model "
      "x and M are computed on: a URDF file or 'planar:n=N;length=L' / 'planar:lengths=l1,...'");
  app.add_option(
      "--tip", tip,
      "Tip link recorded in the file's 'tip' attribute (default: none; with --ellipsoid, the model's "
      "last link)");
  app.add_option(
      "--ellipsoid", ellipsoid,
      "Compute x and M for every sample: ellipsoid type velocity, force or dynamic (needs --robot; "
      "default: none, t and q only)");
  app.add_option("--task-rows", rows_text,
                 "With --ellipsoid: rows of the tip Jacobian, 0-2 linear (m), 3-5 angular (default: 0,1 for "
                 "planar arms, 0-5 otherwise); x is the linear ones")
      ->type_name("LIST");

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    for (const auto& input : inputs) ctx.add_input(input);
    std::optional<manip::Robot> robot;
    manip::ManipulabilitySpec spec;
    if (!ellipsoid.empty()) {
      if (robot_spec.empty()) throw manip::InvalidInput("--ellipsoid: needs --robot");
      const bool planar = manip::formats::is_planar_spec(robot_spec);
      if (!planar) ctx.add_input(robot_spec);
      robot.emplace(manip::formats::load_robot(robot_spec));
      tip = manip::formats::tip_or_only_leaf(*robot, robot_spec, tip);
      robot->body_index(tip);
      if (ellipsoid == "velocity") {
        spec.type = manip::ManipulabilityType::Velocity;
      } else if (ellipsoid == "force") {
        spec.type = manip::ManipulabilityType::Force;
      } else if (ellipsoid == "dynamic") {
        spec.type = manip::ManipulabilityType::Dynamic;
      } else {
        throw manip::InvalidInput("--ellipsoid: expected velocity, force or dynamic, got '" + ellipsoid +
                                  "'");
      }
      spec.tips = {tip};
      spec.rows = planar ? manip::task_rows::planar : manip::task_rows::full;
      if (!rows_text.empty()) spec.rows = parse_task_rows(rows_text);
    } else if (!rows_text.empty()) {
      throw manip::InvalidInput("--task-rows: only with --ellipsoid");
    }
    auto out = ctx.output(output, manip::tool::OutputKind::Binary);
    manip::formats::Trajectory trajectory;
    trajectory.meta.robot = robot_spec;
    trajectory.meta.tip = tip;
    if (robot) {
      trajectory.meta.manipulability = ellipsoid;
      trajectory.meta.task_rows = spec.rows;
    }
    trajectory.meta.units = "SI";
    trajectory.meta.command = ctx.command_line();
    std::size_t steps = 0;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      manip::formats::Run run = manip::formats::read_demonstration_csv(inputs[i]);
      if (i == 0) {
        trajectory.meta.joint_names = run.meta.joint_names;
      } else if (run.meta.joint_names != trajectory.meta.joint_names) {
        throw manip::InvalidInput(inputs[i] + ":1:1: joint columns differ from those of " + inputs[0]);
      }
      run.meta.joint_names.clear();
      if (robot) add_kinematics(*robot, spec, run, inputs[i]);
      steps += static_cast<std::size_t>(run.t.size());
      trajectory.runs.push_back(std::move(run));
      ctx.progress("reading", i + 1, inputs.size());
    }
    manip::formats::write_trajectory(out.file(), trajectory);
    out.commit();
    ctx.summary() = {{"tool", ctx.name()},
                     {"output", output},
                     {"runs", trajectory.runs.size()},
                     {"steps", steps},
                     {"joints", trajectory.meta.joint_names}};
  });
}

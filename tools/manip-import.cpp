// manip-import: recorded demonstrations (CSV, one file per demonstration) -> trajectory file (HDF5).
//   manip-import demo1.csv demo2.csv -o demos.h5 [--robot panda --tip panda_link8]

#include <string>
#include <vector>

#include "common/tool.hpp"
#include "manip/error.hpp"
#include "manip/formats/csv_import.hpp"
#include "manip/formats/trajectory_file.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Imports recorded demonstrations into a trajectory file: each CSV file (header 't,<joint>,...', time "
      "in s, "
      "joint positions in rad or m) becomes one run with channels t and q, in the order given."};
  std::vector<std::string> inputs;
  std::string output, robot, tip;
  app.add_option("csv", inputs, "Demonstration CSV files, one run each")->required()->type_name("FILE");
  app.add_option("-o,--output", output, "Trajectory file to write (HDF5); must not be one of the inputs")
      ->required()
      ->type_name("FILE");
  app.add_option("--robot", robot, "Robot model recorded in the file's 'robot' attribute (default: none)");
  app.add_option("--tip", tip, "Tip link recorded in the file's 'tip' attribute (default: none)");

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    for (const auto& input : inputs) ctx.add_input(input);
    auto out = ctx.output(output, manip::tool::OutputKind::Binary);
    manip::formats::Trajectory trajectory;
    trajectory.meta.robot = robot;
    trajectory.meta.tip = tip;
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

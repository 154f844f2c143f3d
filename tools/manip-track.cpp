// manip-track: simulates manipulability tracking (paper, "Tracking Manipulability Ellipsoids") of a
// reference profile, a fixed ellipsoid or a Cartesian path, for one or many initial configurations.
//   manip-track --robot "planar:n=5;length=5" --reference ref.h5 --priority nullspace --q0 ... -o out.h5
//   manip-track --robot "planar:n=3;length=5" --path path-1.csv --q0 0.35,1,0.9 -o demo-1.h5   (teacher)

#include <string>

#include "common/tool.hpp"
#include "common/track_config.hpp"
#include "manip/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Simulates manipulability tracking and writes one run per case (t, q, x, M and the diagnostics "
      "distance, position_error, joint_speed, step_change, limited, step_time) to a trajectory file; each "
      "run's "
      "'command' attribute is the fully resolved command line reproducing it. A path alone makes the "
      "robot a teacher: the output is a demonstration file for manip-fit."};
  manip::tool::TrackOptions options;
  std::string output;
  manip::tool::add_track_options(app, options);
  app.add_option("-o,--output", output,
                 "Trajectory file to write (HDF5); must not be one of the inputs. Required")
      ->type_name("FILE");

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    if (!options.config.empty()) {
      ctx.add_input(options.config);
      manip::tool::apply_config(app, options.config);
    }
    const manip::tool::TrackProblem problem = manip::tool::resolve(options, ctx);
    if (output.empty())
      throw manip::InvalidInput("-o,--output is required (or the task file's key 'output')");
    auto out = ctx.output(output, manip::tool::OutputKind::Binary);
    const auto results = manip::tool::simulate_all(problem, options.threads);
    manip::formats::write_trajectory(
        out.file(), manip::tool::to_trajectory(problem, results, ctx.command_line(), output));
    out.commit();
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& r : results) runs.push_back(manip::tool::run_summary(r.trajectory));
    ctx.summary() = {{"tool", ctx.name()}, {"output", output}, {"runs", runs}};
  });
}

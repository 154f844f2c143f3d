// manip-track: simulates manipulability tracking (paper, "Tracking Manipulability Ellipsoids") of a
// reference profile, a fixed ellipsoid or a Cartesian path, for one or many initial configurations.
//   manip-track --robot "planar:n=5;length=5" --reference ref.h5 --priority nullspace --q0 ... -o out.h5
//   manip-track --robot "planar:n=3;length=5" --path path-1.csv --q0 0.35,1,0.9 -o demo-1.h5   (teacher)

#include <iostream>
#include <optional>
#include <string>

#include "common/stack_run.hpp"
#include "common/tool.hpp"
#include "common/track_config.hpp"
#include "manip/error.hpp"
#include "manip/formats/shard.hpp"
#include "manip/formats/task_file.hpp"
#include "manip/formats/text_file.hpp"

namespace {

// manip-track --task FILE: the scenario of a task file (formats/README.md, "Task file").
// Reports the runs that passed the divergence bounds (stderr and the summary's "warnings").
void warn(const std::vector<std::string>& lines, manip::tool::ToolContext& ctx) {
  for (const auto& line : lines) ctx.warn(line);
  ctx.summary()["warnings"] = lines;
}

// --file-version and --compress: the trajectory file's version (default 1, a group per run, which the
// plotting scripts read; 2 stacks the runs) and its compression (version 2 only).
struct FileOptions {
  int version = 0;
  bool compress = false;
};

manip::formats::WriteOptions write_options(const FileOptions& o) {
  if (o.compress && o.version == manip::formats::kTrajectoryVersion)
    throw manip::InvalidInput("--compress needs --file-version 2 (version 1 files are not compressed)");
  const int version = o.version    ? o.version
                      : o.compress ? manip::formats::kTrajectoryBatchVersion
                                   : manip::formats::kTrajectoryVersion;
  return {version, o.compress};
}

// With --shard, the summary's "shard": where the file's runs sit in the batch.
void shard_summary(const std::optional<manip::formats::ShardInfo>& info, manip::tool::ToolContext& ctx) {
  if (!info) return;
  ctx.summary()["shard"] = {{"shard", manip::formats::shard_text(info->shard)},
                            {"cases", info->cases},
                            {"first_run", manip::formats::shard_range(info->cases, info->shard).begin}};
}

void track_task_file(const std::string& path, const std::string& output,
                     const manip::tool::TrackOptions& options, const FileOptions& file,
                     manip::tool::ToolContext& ctx) {
  ctx.add_input(path);
  const manip::formats::TaskFile task = manip::formats::read_task_file(path);
  for (const auto& input : task.inputs) ctx.add_input(input.string());
  if (output.empty()) throw manip::InvalidInput("-o,--output is required");
  // A shard's batch is the task file: its digest over the file's text.
  std::optional<manip::formats::ShardInfo> shard;
  std::optional<manip::formats::CaseRange> range;
  if (!options.shard.empty()) {
    const std::size_t cases = task.scenario.q0.size();
    shard = manip::formats::ShardInfo{manip::formats::parse_shard(options.shard, "--shard"), cases,
                                      manip::formats::batch_digest(manip::formats::read_text_file(path))};
    range = manip::formats::shard_range(cases, shard->shard);
  }
  auto out = ctx.output(output, manip::tool::OutputKind::Binary);
  const auto results = manip::tool::simulate_cases(task.scenario, options.threads, ctx, range);
  std::vector<const Eigen::VectorXd*> speed, step, time;
  for (const auto& r : results) {
    speed.push_back(&r.joint_speed);
    step.push_back(&r.step_change);
    time.push_back(&r.t);
  }
  const auto warnings =
      manip::tool::divergence_warnings(options, speed, step, time, range ? range->begin : 0);
  auto trajectory =
      manip::tool::stack_trajectory(task.scenario, results, task.robot_name, ctx.command_line());
  trajectory.shard = shard;
  manip::formats::write_trajectory(out.file(), trajectory, write_options(file));
  out.commit();
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : results) runs.push_back(manip::tool::stack_summary(task.scenario, r));
  ctx.summary() = {{"tool", ctx.name()}, {"output", output}, {"runs", runs}};
  shard_summary(shard, ctx);
  warn(warnings, ctx);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Simulates manipulability tracking and writes one run per case (t, q, x, M and the diagnostics "
      "distance, position_error, joint_speed, step_change, limited, step_time) to a trajectory file; each "
      "run's "
      "'command' attribute is the fully resolved command line reproducing it. A path alone makes the "
      "robot a teacher: the output is a demonstration file for manip-fit."};
  manip::tool::TrackOptions options;
  std::string output, task_file;
  app.add_option(
         "--task", task_file,
         "Task file (JSON, formats/README.md \"Task file\"): robots with base poses, a stack of tasks with "
         "priorities, gains and references, q0, limits, simulation; replaces every option below but "
         "--threads")
      ->type_name("FILE");
  manip::tool::add_track_options(app, options);
  manip::tool::add_divergence_options(app, options);
  app.add_option("--shard", options.shard,
                 "Simulate only shard K of N (1 <= K <= N): the K-th of N contiguous blocks of the cases in "
                 "case order, sizes differing by at most one; the runs keep their case indices as names and "
                 "manip-merge joins the N files (default: all cases)")
      ->type_name("K/N");
  FileOptions file;
  app.add_option(
         "--file-version", file.version,
         "Trajectory file version: 1 (a group per run) or 2 (runs stacked in /batch, chunked; "
         "formats/README.md; runs of unequal length stay in version 1). Default: 1, or 2 with --compress")
      ->check(CLI::IsMember({1, 2}));
  app.add_flag("--compress", file.compress,
               "Compress the stacked datasets (HDF5 shuffle + deflate, level 1; implies --file-version 2)");
  app.add_option("-o,--output", output,
                 "Trajectory file to write (HDF5); must not be one of the inputs. Required")
      ->type_name("FILE");

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    if (!task_file.empty()) {
      for (const CLI::Option* option : app.get_options())
        if (option->count() > 0 && !option->check_name("--task") && !option->check_name("--output") &&
            !option->check_name("--threads") && !option->check_name("--shard") &&
            !option->check_name("--quiet") && !option->check_name("--summary") &&
            !option->check_name("--file-version") && !option->check_name("--compress"))
          throw manip::InvalidInput("--task: the task file describes the whole scenario; " +
                                    option->get_name() + " cannot be combined with it");
      track_task_file(task_file, output, options, file, ctx);
      return;
    }
    if (!options.config.empty()) {
      ctx.add_input(options.config);
      manip::tool::apply_config(app, options.config);
    }
    const manip::tool::TrackProblem problem = manip::tool::resolve(options, ctx);
    if (output.empty())
      throw manip::InvalidInput("-o,--output is required (or the task file's key 'output')");
    auto out = ctx.output(output, manip::tool::OutputKind::Binary);
    const auto results = manip::tool::simulate_all(problem, options.threads, &ctx);
    std::vector<const Eigen::VectorXd*> speed, step, time;
    for (const auto& r : results) {
      speed.push_back(&r.trajectory.joint_speed);
      step.push_back(&r.trajectory.step_change);
      time.push_back(&r.trajectory.t);
    }
    const auto warnings =
        manip::tool::divergence_warnings(options, speed, step, time, problem.batch.first_case);
    const auto trajectory = manip::tool::to_trajectory(problem, results, ctx.command_line(), output);
    manip::formats::write_trajectory(out.file(), trajectory, write_options(file));
    out.commit();
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& r : results) runs.push_back(manip::tool::run_summary(r.trajectory));
    ctx.summary() = {{"tool", ctx.name()}, {"output", output}, {"runs", runs}};
    shard_summary(problem.shard, ctx);
    warn(warnings, ctx);
  });
}

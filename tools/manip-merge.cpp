// manip-merge: joins the shard files of one batch (manip-track --shard K/N, manip-compare --shard with
// --trajectories) in case order into one trajectory file, the file one run on one machine writes (apart
// from the wall-clock diagnostics/step_time and the command attributes).
//   manip-merge shard-1.h5 shard-2.h5 shard-3.h5 -o all.h5

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "common/tool.hpp"
#include "manip/error.hpp"
#include "manip/formats/shard.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

using manip::InvalidInput;
using manip::formats::Trajectory;

// The file-level metadata that must agree between shards (the command differs by --shard and -o).
void require_same_metadata(const Trajectory& a, const std::string& a_path, const Trajectory& b,
                           const std::string& b_path) {
  const auto& x = a.meta;
  const auto& y = b.meta;
  const std::pair<const char*, bool> fields[] = {{"robot", x.robot == y.robot},
                                                 {"tip", x.tip == y.tip},
                                                 {"manipulability", x.manipulability == y.manipulability},
                                                 {"task_rows", x.task_rows == y.task_rows},
                                                 {"units", x.units == y.units},
                                                 {"joint_names", x.joint_names == y.joint_names}};
  for (const auto& [name, same] : fields)
    if (!same) throw InvalidInput(b_path + ": attribute '" + name + "' differs from " + a_path + "'s");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Joins the N shard files of one batch (manip-track --shard K/N, manip-compare --shard K/N "
      "--trajectories) in case order into one trajectory file, identical to the file of the whole batch run "
      "at once apart from diagnostics/step_time (wall clock) and the command attributes (the file's is "
      "this command; each run's names its shard's output). Refuses a missing or repeated shard, and "
      "shards of different batches (settings, cases, robot or partition)."};
  std::vector<std::string> inputs;
  std::string output;
  app.add_option("shards", inputs, "Shard files, in any order; every shard 1..N exactly once")
      ->type_name("FILE")
      ->required();
  int version = 0;
  bool compress = false;
  app.add_option(
         "--file-version", version,
         "Trajectory file version: 1 (a group per run) or 2 (runs stacked in /batch; formats/README.md). "
         "Default: 2 if a shard is version 2 (or with --compress), else 1")
      ->check(CLI::IsMember({1, 2}));
  app.add_flag("--compress", compress,
               "Compress the stacked datasets (HDF5 shuffle + deflate, level 1; implies --file-version 2)");
  app.add_option("-o,--output", output, "Merged trajectory file (HDF5); must not be one of the inputs")
      ->type_name("FILE")
      ->required();

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    if (compress && version == manip::formats::kTrajectoryVersion)
      throw InvalidInput("--compress needs --file-version 2 (version 1 files are not compressed)");
    for (const auto& input : inputs) ctx.add_input(input);
    auto out = ctx.output(output, manip::tool::OutputKind::Binary);
    std::vector<Trajectory> shards;
    std::map<std::size_t, std::size_t> by_index;  // shard K -> position in inputs
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      shards.push_back(manip::formats::read_trajectory(inputs[i]));
      const Trajectory& s = shards.back();
      if (!s.shard)
        throw InvalidInput(inputs[i] + ": not a shard file (no attribute 'shard'; written without --shard)");
      const Trajectory& first = shards.front();
      if (s.shard->shard.count != first.shard->shard.count || s.shard->cases != first.shard->cases)
        throw InvalidInput(inputs[i] + ": shard " + manip::formats::shard_text(s.shard->shard) + " of " +
                           std::to_string(s.shard->cases) + " cases, but " + inputs[0] + " is shard " +
                           manip::formats::shard_text(first.shard->shard) + " of " +
                           std::to_string(first.shard->cases) + " cases: not one partition of one batch");
      if (s.shard->batch != first.shard->batch)
        throw InvalidInput(inputs[i] + ": another batch than " + inputs[0] + " (attribute 'batch' " +
                           s.shard->batch + ", not " + first.shard->batch +
                           "): the resolved settings of the cases differ");
      require_same_metadata(first, inputs[0], s, inputs[i]);
      const auto [it, inserted] = by_index.emplace(s.shard->shard.index, i);
      if (!inserted)
        throw InvalidInput(inputs[it->second] + " and " + inputs[i] + " are both shard " +
                           manip::formats::shard_text(s.shard->shard) + " (overlapping shards)");
      ctx.progress("reading", i + 1, inputs.size());
    }
    const std::size_t count = shards.front().shard->shard.count;
    std::string missing;
    for (std::size_t k = 1; k <= count; ++k)
      if (by_index.count(k) == 0) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
    if (!missing.empty())
      throw InvalidInput("missing shard(s) " + missing + " of " + std::to_string(count) +
                         " (given: " + std::to_string(inputs.size()) + " files)");

    Trajectory merged;
    merged.meta = shards.front().meta;
    merged.meta.command = ctx.command_line();
    for (const auto& [k, i] : by_index)
      for (auto& run : shards[i].runs) merged.runs.push_back(std::move(run));
    int written = version ? version : compress ? manip::formats::kTrajectoryBatchVersion : 1;
    if (version == 0)
      for (const auto& s : shards) written = std::max(written, s.version);
    manip::formats::write_trajectory(out.file(), merged, {written, compress});
    out.commit();
    ctx.summary() = {
        {"tool", ctx.name()}, {"output", output}, {"shards", count}, {"runs", merged.runs.size()}};
  });
}

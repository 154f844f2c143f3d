// manip-compare: tracking results side by side as a table (Markdown, CSV or JSON) of the paper's tracking
// measures (Table TrackingComp, Table CompCost), either from trajectory files against one reference or by
// running several controllers on one tracking task (the options and --config of manip-track).
//   manip-compare geometric=geo.h5 euclidean=eucl.h5 --reference ref.h5 --tolerance 0.1 -o table.md
//   manip-compare --controllers geometric,euclidean:gain-M=0.5 --config task.json --trajectories all.h5
//   manip-compare --task dual_panda.task.json --controllers geometric,euclidean -o table.md

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/comparison.hpp"
#include "common/stack_run.hpp"
#include "common/tool.hpp"
#include "common/track_config.hpp"
#include "manip/error.hpp"
#include "manip/formats/shard.hpp"
#include "manip/formats/task_file.hpp"
#include "manip/formats/text_file.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

using manip::InvalidInput;

struct Input {
  std::string label, path;
};

Input parse_input(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos) return {arg, arg};
  if (eq == 0 || eq + 1 == arg.size()) {
    throw InvalidInput("input '" + arg + "': expected LABEL=FILE or FILE");
  }
  return {arg.substr(0, eq), arg.substr(eq + 1)};
}

/// One entry of --controllers: NAME[:gain-M=K][:gain-x=K], labelled by its text.
struct ControllerSpec {
  std::string label, name;
  std::optional<double> gain_M, gain_x;
};

ControllerSpec parse_controller(const std::string& text, std::size_t index) {
  const std::string where = "--controllers entry " + std::to_string(index + 1) + " '" + text + "'";
  ControllerSpec spec;
  spec.label = text;
  std::size_t start = 0;
  for (bool first = true;; first = false) {
    const auto end = text.find(':', start);
    const std::string part = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (first) {
      const auto& names = manip::tool::controller_names();
      if (std::find(names.begin(), names.end(), part) == names.end()) {
        std::string expected;
        for (const auto& n : names) expected += (expected.empty() ? "" : ", ") + n;
        throw InvalidInput(where + ": unknown controller '" + part + "' (expected one of " + expected + ")");
      }
      spec.name = part;
    } else {
      const auto eq = part.find('=');
      const std::string key = part.substr(0, eq);
      std::optional<double>* gain = key == "gain-M" ? &spec.gain_M : key == "gain-x" ? &spec.gain_x : nullptr;
      if (gain == nullptr || eq == std::string::npos)
        throw InvalidInput(where + ": expected overrides gain-M=K or gain-x=K after the name, got '" + part +
                           "'");
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(part.substr(eq + 1), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != part.size() - eq - 1 || !std::isfinite(value) || !(value > 0.0))
        throw InvalidInput(where + ": " + key + ": expected a finite number > 0, got '" +
                           part.substr(eq + 1) + "'");
      *gain = value;
    }
    if (end == std::string::npos) return spec;
    start = end + 1;
  }
}

/// The label of case `i` of `count` cases of a source labelled `label` ("label#i" when there are several).
std::string case_label(const std::string& label, std::size_t i, std::size_t count) {
  return count == 1 ? label : label + "#" + std::to_string(i);
}

/// With --task, a controller is a formulation of the task file's manipulability tasks.
manip::control::Formulation task_formulation(const ControllerSpec& spec) {
  using F = manip::control::Formulation;
  if (spec.name == "geometric") return F::Geometric;
  if (spec.name == "euclidean") return F::Euclidean;
  if (spec.name == "cholesky") return F::Cholesky;
  if (spec.name == "cholesky-jacobian") return F::CholeskyJacobian;
  throw InvalidInput("--controllers '" + spec.label +
                     "': with --task, a controller is the formulation of the task file's manipulability "
                     "tasks: geometric, euclidean, cholesky or cholesky-jacobian");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Compares tracking results: for every run of every trajectory file, or of every controller of "
      "--controllers run on one tracking task, the initial and final affine-invariant distance to the "
      "reference ellipsoids, the steps until the distance falls to the tolerance, the largest single-step "
      "change of q, the largest and final position error (to --reference's x, the run's position target or "
      "x_target; n/a without one), the largest drift from the initial tip position, and the time per "
      "control step when recorded; printed as one table. Against --reference, runs are compared at equal "
      "times (geodesic interpolation between its samples)."};
  std::vector<std::string> args, controllers;
  std::string output = "-", format = "markdown", trajectories, shard, sort;
  std::size_t top = 0;
  double tolerance = 0.1;
  app.add_option("results", args,
                 "Tracking results as LABEL=FILE (or FILE, labelled by its path); compared against "
                 "--reference (one --reference-run, default 0) or, without it, their own diagnostics")
      ->type_name("[LABEL=]FILE");
  app.add_option("--controllers", controllers,
                 "Instead of result files: run each controller on the tracking task given by the options "
                 "below (as manip-track); NAME[:gain-M=K][:gain-x=K], comma-separated, NAME as manip-track's "
                 "--controller; the row label is the entry's text")
      ->delimiter(',')
      ->type_name("LIST");
  std::string task_path;
  app.add_option("--task", task_path,
                 "Scenario mode with a task file (formats/README.md \"Task file\", as manip-track --task): a "
                 "row per case; with --controllers, each controller (a formulation geometric, euclidean, "
                 "cholesky or cholesky-jacobian; gain-M and gain-x as scalar gains) applied to every "
                 "manipulability task (and position task) of the file")
      ->type_name("FILE");
  app.add_option("--trajectories", trajectories,
                 "With --controllers or --task: also write every run (one per controller x case, in table "
                 "order, each with the command reproducing it: manip-track's, or manip-compare's with "
                 "--task) to this trajectory file (HDF5)")
      ->type_name("FILE");
  app.add_option("--shard", shard,
                 "With --controllers: only shard K of N (1 <= K <= N) of the table's rows (controller x "
                 "case, in table order): the K-th of N contiguous blocks, sizes differing by at most one; "
                 "--trajectories' runs keep their row indices as names and manip-merge joins the N files")
      ->type_name("K/N");
  app.add_option("--sort", sort,
                 "Rank the rows by this column, ascending (ties in input order, n/a last), e.g. "
                 "final_distance over the postures of a posture search (default: input order)")
      ->check(CLI::IsMember(manip::tool::rank_columns()));
  app.add_option("--top", top, "With --sort: keep only the first K rows (default: all)")->type_name("K");
  app.add_option("--tolerance", tolerance,
                 "Distance (affine-invariant, dimensionless) counted as reached (default 0.1)")
      ->check(manip::tool::positive_number());
  app.add_option("--format", format, "Table format: markdown, csv or json (default markdown)")
      ->check(CLI::IsMember({"markdown", "csv", "json"}));
  app.add_option("-o,--output", output, "Where to write the table; '-' for stdout (default)")
      ->type_name("FILE");
  manip::tool::TrackOptions task;
  CLI::App* task_group = app.add_option_group(
      "Tracking task",
      "With --controllers: the task every controller runs (manip-track's options and --config; "
      "a task file's keys 'controller' and 'output' are not used)");
  manip::tool::add_track_options(*task_group, task);
  // In file mode the two reference options mean less than in manip-track: one run, compared at equal times.
  app.get_option("--reference")
      ->description(
          "Reference profile (trajectory file) the results are compared against at equal times (geodesic "
          "interpolation between its samples, its last sample held after its end); with --controllers, "
          "the task's reference as in manip-track");
  app.get_option("--reference-run")
      ->description(
          "File mode: the one run of --reference compared against (default 0); with --controllers, the "
          "runs tracked as in manip-track (default all)");

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    if (!task_path.empty()) {
      if (!args.empty()) throw InvalidInput("give result files or --task, not both");
      for (const CLI::Option* option : task_group->get_options()) {
        if (option->count() > 0 && !option->check_name("--threads"))
          throw InvalidInput("--task: the task file describes the whole scenario; " + option->get_name() +
                             " cannot be combined with it");
      }
    }
    if (!task.config.empty()) {
      ctx.add_input(task.config);
      manip::tool::apply_config(app, task.config, {"controller", "output"});
    }
    if (!args.empty() && !controllers.empty())
      throw InvalidInput("give result files or --controllers, not both");
    if (args.empty() && controllers.empty() && task_path.empty())
      throw InvalidInput("expected result files ([LABEL=]FILE ...) or --controllers LIST (or --task FILE)");
    const auto table_format = format == "csv"    ? manip::tool::TableFormat::Csv
                              : format == "json" ? manip::tool::TableFormat::Json
                                                 : manip::tool::TableFormat::Markdown;
    std::vector<manip::tool::RunMeasures> rows;
    if (top > 0 && sort.empty()) throw InvalidInput("--top: needs --sort");

    if (controllers.empty() && task_path.empty()) {
      for (const CLI::Option* option : task_group->get_options()) {
        if (option->count() > 0 && !option->check_name("--reference") &&
            !option->check_name("--reference-run"))
          throw InvalidInput(option->get_name() + ": a tracking-task option, only with --controllers");
      }
      if (!trajectories.empty()) throw InvalidInput("--trajectories: only with --controllers");
      if (!shard.empty()) throw InvalidInput("--shard: only with --controllers");
      if (task.reference_run.size() > 1)
        throw InvalidInput("--reference-run: compare against one run of the reference");
      const int reference_run = task.reference_run.empty() ? 0 : task.reference_run.front();
      std::vector<Input> inputs;
      for (const auto& arg : args) {
        inputs.push_back(parse_input(arg));
        ctx.add_input(inputs.back().path);
      }
      if (!task.reference.empty()) ctx.add_input(task.reference);
      auto out = ctx.output(output, manip::tool::OutputKind::Json);
      std::optional<manip::formats::Run> reference;
      if (!task.reference.empty()) {
        auto ref = manip::formats::read_trajectory(task.reference);
        if (reference_run < 0 || static_cast<std::size_t>(reference_run) >= ref.runs.size()) {
          throw InvalidInput(task.reference + ": --reference-run " + std::to_string(reference_run) +
                             ": the file has " + std::to_string(ref.runs.size()) + " runs");
        }
        reference = std::move(ref.runs[static_cast<std::size_t>(reference_run)]);
      }
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        const auto results = manip::formats::read_trajectory(inputs[i].path);
        for (std::size_t r = 0; r < results.runs.size(); ++r) {
          const std::string label = case_label(inputs[i].label, r, results.runs.size());
          rows.push_back(manip::tool::measure(results.runs[r], reference ? &*reference : nullptr, tolerance,
                                              inputs[i].path + " (" + label + ")"));
          rows.back().label = label;
        }
        ctx.progress("reading", i + 1, inputs.size());
      }
      if (!sort.empty()) manip::tool::rank(rows, sort, top);
      out.write(manip::tool::format_table(rows, table_format, tolerance));
      out.commit();
      ctx.summary() = {{"tool", ctx.name()}, {"runs", rows.size()}, {"output", output}};
      return;
    }

    if (app.get_option("--controller")->count() > 0)
      throw InvalidInput("--controller: manip-compare runs the controllers of --controllers");
    std::vector<ControllerSpec> specs;
    std::set<std::string> labels;
    for (std::size_t i = 0; i < controllers.size(); ++i) {
      specs.push_back(parse_controller(controllers[i], i));
      if (!labels.insert(specs.back().label).second)
        throw InvalidInput("--controllers: '" + specs.back().label + "' is given twice");
    }
    // Each source (a controller on the flags' task, or on the task file, or the task file itself) gives
    // `per_source` runs; simulate(range) gives those of the source's cases in `range`.
    struct Source {
      std::string label, settings;  // settings: what a shard's batch digest covers
      std::function<manip::formats::Trajectory(manip::formats::CaseRange)> simulate;
    };
    std::vector<Source> sources;
    std::vector<manip::tool::TrackProblem> problems;
    std::optional<manip::formats::TaskFile> file;
    std::vector<manip::control::Scenario> scenarios;
    std::size_t per_source = 0;
    if (!task_path.empty()) {
      ctx.add_input(task_path);
      file = manip::formats::read_task_file(task_path);
      for (const auto& input : file->inputs) ctx.add_input(input.string());
      const std::string text = manip::formats::read_text_file(task_path);
      std::vector<std::string> source_labels;
      if (specs.empty()) {
        source_labels.push_back(task_path);
        scenarios.push_back(file->scenario);
      }
      for (const auto& spec : specs) {
        source_labels.push_back(spec.label);
        scenarios.push_back(
            manip::tool::with_controller(file->scenario, task_formulation(spec), spec.gain_M, spec.gain_x));
      }
      per_source = file->scenario.q0.size();
      for (std::size_t k = 0; k < scenarios.size(); ++k) {
        sources.push_back({source_labels[k], text, [&, k](manip::formats::CaseRange range) {
                             const auto results =
                                 manip::tool::simulate_cases(scenarios[k], task.threads, ctx, range);
                             return manip::tool::stack_trajectory(scenarios[k], results, file->robot_name,
                                                                  ctx.command_line());
                           }});
      }
    } else {
      for (const auto& spec : specs) {
        manip::tool::TrackOptions o = task;
        o.controller = spec.name;
        if (spec.gain_M) o.gain_M = *spec.gain_M;
        if (spec.gain_x) o.gain_x = *spec.gain_x;
        problems.push_back(manip::tool::resolve(o, ctx));
      }
      per_source = problems.front().batch.cases.size();
      for (std::size_t k = 0; k < problems.size(); ++k) {
        sources.push_back({specs[k].label, manip::tool::settings_text(problems[k]),
                           [&, k](manip::formats::CaseRange range) {
                             manip::tool::keep_cases(problems[k], range);
                             const auto results = manip::tool::simulate_all(problems[k], task.threads);
                             return manip::tool::to_trajectory(
                                 problems[k], results, ctx.command_line(),
                                 trajectories.empty() ? "out.h5" : trajectories);
                           }});
      }
    }
    // Rows are source x case, source outer; a shard keeps a contiguous block of them.
    const std::size_t row_count = per_source * sources.size();
    std::optional<manip::formats::ShardInfo> shard_info;
    manip::formats::CaseRange kept{0, row_count};
    if (!shard.empty()) {
      std::string batch;
      for (const Source& source : sources) batch += source.label + "\n" + source.settings + "\n";
      shard_info = manip::formats::ShardInfo{manip::formats::parse_shard(shard, "--shard"), row_count,
                                             manip::formats::batch_digest(batch)};
      kept = manip::formats::shard_range(row_count, shard_info->shard);
    }
    auto out = ctx.output(output, manip::tool::OutputKind::Json);
    std::optional<manip::tool::OutputFile> runs_out;
    if (!trajectories.empty()) runs_out.emplace(ctx.output(trajectories, manip::tool::OutputKind::Binary));

    manip::formats::Trajectory all;
    all.shard = shard_info;
    for (std::size_t k = 0; k < sources.size(); ++k) {
      const std::size_t first = k * per_source;
      if (kept.end <= first || kept.begin >= first + per_source) continue;
      const manip::formats::CaseRange range{std::max(kept.begin, first) - first,
                                            std::min(kept.end, first + per_source) - first};
      manip::formats::Trajectory runs = sources[k].simulate(range);
      for (std::size_t i = 0; i < runs.runs.size(); ++i) {
        const std::string label = case_label(sources[k].label, range.begin + i, per_source);
        rows.push_back(manip::tool::measure(runs.runs[i], nullptr, tolerance, label));
        rows.back().label = label;
      }
      if (all.runs.empty()) all.meta = runs.meta;
      for (auto& run : runs.runs) all.runs.push_back(std::move(run));
      ctx.progress("controllers", k + 1, sources.size());
    }
    if (!sort.empty()) manip::tool::rank(rows, sort, top);
    nlohmann::json row_runs = nlohmann::json::array();
    for (const auto& row : rows) row_runs.push_back(row.label);
    out.write(manip::tool::format_table(rows, table_format, tolerance));
    if (runs_out) manip::formats::write_trajectory(runs_out->file(), all);
    out.commit();
    if (runs_out) runs_out->commit();
    ctx.summary() = {
        {"tool", ctx.name()},
        {"runs", rows.size()},
        {"labels", row_runs},
        {"output", output},
        {"trajectories", trajectories.empty() ? nlohmann::json(nullptr) : nlohmann::json(trajectories)}};
  });
}

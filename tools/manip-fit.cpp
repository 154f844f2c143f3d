// manip-fit: demonstrations (trajectory files) -> Gaussian mixture model(s) of a channel against time.
//   manip-fit demos.h5 -o model.json --channel M -K 5
//   manip-fit demos.h5 more.h5 -o model.json --channel x,M --K-range 2:8   (model-x.json, model-M.json)
//   manip-fit runs.h5 -o model.json --channel tasks/dx/value,tasks/system/M   (a stack's task channels)

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/tool.hpp"
#include "manip/error.hpp"
#include "manip/formats/channel.hpp"
#include "manip/formats/gmm_model.hpp"
#include "manip/formats/model_file.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/learning/cholesky_baseline.hpp"
#include "manip/learning/gmm.hpp"

namespace {

using manip::InvalidInput;
using nlohmann::json;
namespace formats = manip::formats;
namespace learning = manip::learning;
namespace spd = manip::spd;
using manip::SymMatrix;

struct Demo {
  std::string path;
  formats::Trajectory trajectory;
};

std::string run_path(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "/runs/%04zu", i);
  return name;
}

// The points (t; channel) of every run of every demonstration file, one column per time step, on the
// manifold time x R^d (a Euclidean channel) or time x SPD(D) (an SPD channel).
struct Data {
  spd::ProductManifold manifold;
  Eigen::MatrixXd points;
  std::size_t runs = 0;
  double t_min = 0, t_max = 0;
};

Data collect(const std::vector<Demo>& demos, const formats::ChannelName& channel) {
  const bool euclidean = channel.kind == formats::ChannelName::Kind::Euclidean;
  std::optional<int> dim;
  std::string first;  // where dim was seen first
  std::vector<Eigen::VectorXd> columns;
  std::size_t runs = 0;
  for (const auto& demo : demos) {
    for (std::size_t r = 0; r < demo.trajectory.runs.size(); ++r) {
      const formats::Run& run = demo.trajectory.runs[r];
      const std::string where = demo.path + ": " + run_path(r) + "/" + channel.name;
      const Eigen::MatrixXd* values = formats::euclidean_channel(run, channel);
      const std::vector<SymMatrix>* ellipsoids = formats::spd_channel(run, channel);
      if (values == nullptr && ellipsoids == nullptr)
        throw InvalidInput(where + ": missing channel (--channel " + channel.name + " needs it in every run" +
                           (channel.task.empty() ? "" : "; the run has " + formats::channels_of(run)) + ")");
      const int d = static_cast<int>(euclidean ? values->cols() : ellipsoids->front().rows());
      if (!dim) {
        dim = d;
        first = demo.path + ": " + run_path(r);
      } else if (d != *dim) {
        throw InvalidInput(where + ": dimension " + std::to_string(d) + ", but " + first + " has " +
                           std::to_string(*dim));
      }
      for (Eigen::Index i = 0; i < run.t.size(); ++i) {
        Eigen::VectorXd p(1 + (euclidean ? d : d * d));
        p(0) = run.t(i);
        if (euclidean) {
          p.tail(d) = values->row(i).transpose();
        } else {
          p.tail(d * d) = (*ellipsoids)[static_cast<std::size_t>(i)].reshaped();
        }
        columns.push_back(std::move(p));
      }
      ++runs;
    }
  }
  const spd::Factor factor = euclidean ? spd::Factor::euclidean(*dim) : spd::Factor::spd(*dim);
  Data data{spd::ProductManifold({spd::Factor::euclidean(1), factor}), {}, runs, 0, 0};
  data.points.resize(columns.front().size(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t i = 0; i < columns.size(); ++i) data.points.col(static_cast<Eigen::Index>(i)) = columns[i];
  data.t_min = data.points.row(0).minCoeff();
  data.t_max = data.points.row(0).maxCoeff();
  return data;
}

// Robot, tip, manipulability type and task rows of the first run (its own attributes over its file's),
// carried into the model so that manip-regress can label the reference profile.
json demo_metadata(const Demo& demo) {
  const formats::Metadata& file = demo.trajectory.meta;
  const formats::Metadata& run = demo.trajectory.runs.front().meta;
  auto pick = [](const std::string& a, const std::string& b) { return a.empty() ? b : a; };
  json meta = json::object();
  if (const auto robot = pick(run.robot, file.robot); !robot.empty()) meta["robot"] = robot;
  if (const auto tip = pick(run.tip, file.tip); !tip.empty()) meta["tip"] = tip;
  if (const auto type = pick(run.manipulability, file.manipulability); !type.empty())
    meta["manipulability"] = type;
  if (const auto& rows = run.task_rows.empty() ? file.task_rows : run.task_rows; !rows.empty())
    meta["task_rows"] = rows;
  return meta;
}

// Removes components without data (prior 0): the model file needs positive priors, and such a component
// contributes nothing to the density.
void drop_empty_components(learning::Gmm& model, std::vector<std::string>& warnings) {
  learning::Gmm kept{model.manifold, {}, {}, {}};
  std::vector<double> priors;
  for (int k = 0; k < model.components(); ++k) {
    if (model.priors(k) > 0.0) {
      priors.push_back(model.priors(k));
      kept.means.push_back(model.means[static_cast<std::size_t>(k)]);
      kept.covariances.push_back(model.covariances[static_cast<std::size_t>(k)]);
    } else {
      warnings.push_back("component " + std::to_string(k) + " received no data and is left out of the file");
    }
  }
  kept.priors = Eigen::Map<const Eigen::VectorXd>(priors.data(), static_cast<Eigen::Index>(priors.size()));
  model = std::move(kept);
}

struct Settings {
  int components = 5;
  std::optional<std::pair<int, int>> range;
  learning::GmmFitOptions options;
  std::string init = "time-bins", baseline;
};

std::pair<int, int> parse_range(const std::string& text) {
  const auto colon = text.find(':');
  std::size_t used_min = 0, used_max = 0;
  int lo = 0, hi = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument(text);
    lo = std::stoi(text.substr(0, colon), &used_min);
    hi = std::stoi(text.substr(colon + 1), &used_max);
  } catch (const std::logic_error&) {
    used_min = 0;
  }
  if (used_min == 0 || used_min != colon || used_max != text.size() - colon - 1 || lo < 1 || hi < lo) {
    throw InvalidInput("--K-range: expected MIN:MAX with 1 <= MIN <= MAX, got '" + text + "'");
  }
  return {lo, hi};
}

// Fits one channel and returns the model file and its entry of the summary.
std::pair<formats::GmmModel, json> fit_channel(const std::vector<Demo>& demos,
                                               const formats::ChannelName& channel, const Settings& s,
                                               const manip::tool::ToolContext& ctx) {
  const Data data = collect(demos, channel);
  const bool cholesky = channel.kind == formats::ChannelName::Kind::Spd && s.baseline == "cholesky";
  const int n = static_cast<int>(data.points.cols());
  const int k_max = s.range ? s.range->second : s.components;
  if (n < k_max) {
    throw InvalidInput(demos.front().path + (demos.size() > 1 ? " and the other demonstrations" : "") + ": " +
                       std::to_string(n) + " points (t, " + channel.name + ") in " +
                       std::to_string(data.runs) + " run(s), fewer than the " + std::to_string(k_max) +
                       " components asked for; need at least one point per component");
  }
  const spd::ProductManifold manifold = cholesky ? learning::cholesky_manifold(data.manifold) : data.manifold;
  const Eigen::MatrixXd points =
      cholesky ? learning::to_cholesky_coordinates(data.manifold, data.points) : data.points;

  json bic_per_k = json::array();
  learning::GmmFitResult fit = [&] {
    if (s.range) {
      learning::GmmSelection selection =
          learning::fit_gmm_bic(manifold, points, s.range->first, s.range->second, s.options);
      for (std::size_t i = 0; i < selection.components.size(); ++i)
        bic_per_k.push_back({{"K", selection.components[i]}, {"bic", selection.bic[i]}});
      return std::move(selection.best);
    }
    learning::GmmFitOptions options = s.options;
    options.components = s.components;
    learning::GmmFitResult result = learning::fit_gmm(manifold, points, options);
    bic_per_k.push_back(
        {{"K", s.components}, {"bic", learning::bic(result.model, result.log_likelihood.back(), n)}});
    return result;
  }();
  const double ll = fit.log_likelihood.back();
  const double bic = learning::bic(fit.model, ll, n);
  std::vector<std::string> warnings = fit.warnings;
  if (!fit.converged) {
    warnings.push_back("EM stopped at --max-iterations " + std::to_string(s.options.max_iterations) +
                       " before the log-likelihood changed by less than --tolerance " +
                       json(s.options.tolerance).dump() + " of its value (or of the number of points)");
  }
  drop_empty_components(fit.model, warnings);

  const std::string output_name = cholesky ? channel.name + "_cholesky" : channel.name;
  std::vector<std::string> demonstrations;
  for (const auto& demo : demos) demonstrations.push_back(demo.path);
  json training = {
      {"tool", ctx.name()},
      {"version", MANIP_VERSION},
      {"command", ctx.command_line()},
      {"method", cholesky ? "cholesky" : "gmm"},
      {"channel", channel.name},
      {"demonstrations", demonstrations},
      {"runs", data.runs},
      {"points", n},
      {"input_range", {{"t", {{"min", {data.t_min}}, {"max", {data.t_max}}}}}},
      {"components", fit.model.components()},
      {"bic", bic_per_k},
      {"init", s.init},
      {"seed", s.options.seed},
      {"regularization", s.options.regularization},
      {"tolerance", s.options.tolerance},
      {"em", s.options.overrelaxation ? "paper+overrelaxed" : "paper"},
      {"mean_iterations", s.options.mean_max_iterations},
      {"max_iterations", s.options.max_iterations},
      {"iterations", fit.iterations},
      {"paper_iterations", fit.paper_iterations},
      {"converged", fit.converged},
      {"warnings", warnings},
      {"metadata", demo_metadata(demos.front())},
  };
  formats::GmmModel file =
      formats::to_model_file(fit.model, {"t", output_name}, {"t"}, {output_name}, training, ll);
  json summary = {{"channel", channel.name},
                  {"method", cholesky ? "cholesky" : "gmm"},
                  {"runs", data.runs},
                  {"points", n},
                  {"K", fit.model.components()},
                  {"log_likelihood", ll},
                  {"iterations", fit.iterations},
                  {"paper_iterations", fit.paper_iterations},
                  {"converged", fit.converged},
                  {"bic", bic},
                  {"bic_per_K", bic_per_k},
                  {"regularization_dominated", fit.regularization_dominated},
                  {"warnings", warnings}};
  return {std::move(file), std::move(summary)};
}

// -o FILE for one channel; for several, FILE without a trailing ".json" is a prefix: PREFIX-x.json, ...,
// a channel's '/' written '-' (PREFIX-tasks-dx-value.json).
std::string output_path(const std::string& output, const std::string& channel, std::size_t channels) {
  if (channels == 1) return output;
  if (output == "-") throw InvalidInput("-o -: several channels write several files; give a file name");
  const std::string prefix = output.ends_with(".json") ? output.substr(0, output.size() - 5) : output;
  std::string suffix = channel;
  std::replace(suffix.begin(), suffix.end(), '/', '-');
  return prefix + "-" + suffix + ".json";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Fits a Gaussian mixture model to demonstrations against time (paper, 'Learning Manipulability "
      "Ellipsoids'): a Euclidean channel (x, tasks/NAME/value) as a Euclidean GMM on (t, x), an SPD "
      "channel (M, tasks/NAME/M) as a GMM on time x SPD manifold. Every run of every file is one "
      "demonstration."};
  std::vector<std::string> inputs;
  std::string output, k_range;
  std::vector<std::string> channels{"M"};
  Settings s;
  app.add_option("demos", inputs,
                 "Trajectory files (HDF5) of demonstrations; every run needs t and the channel")
      ->required()
      ->type_name("FILE");
  app.add_option(
         "-o,--output", output,
         "Model file to write (JSON; '-' for stdout). With two channels, FILE minus a trailing '.json' "
         "is a prefix: FILE-x.json and FILE-M.json")
      ->required()
      ->type_name("FILE");
  app.add_option("--channel", channels,
                 "Channel(s) to model against time, comma-separated, one model file each: x or "
                 "tasks/NAME/value (Euclidean GMM), M or tasks/NAME/M (SPD GMM)")
      ->delimiter(',')
      ->type_name("LIST")
      ->capture_default_str();
  auto* k_option = app.add_option("-K,--components", s.components, "Number of Gaussian components")
                       ->check(manip::tool::positive_number())
                       ->capture_default_str();
  app.add_option("--K-range", k_range,
                 "Fit K = MIN..MAX and keep the lowest BIC (instead of -K); default: not used")
      ->type_name("MIN:MAX")
      ->excludes(k_option);
  app.add_option("--init", s.init,
                 "EM initialisation: equal time bins, or k-means++ on the manifold (seeded)")
      ->check(CLI::IsMember({"time-bins", "kmeans++"}))
      ->capture_default_str();
  app.add_option("--regularization", s.options.regularization,
                 "Added to every covariance diagonal after each M-step (tangent coordinates: s^2, m^2 or the "
                 "squared unit of M)")
      ->check(manip::tool::non_negative_number())
      ->capture_default_str();
  app.add_option("--max-iterations", s.options.max_iterations, "Cap on EM iterations")
      ->check(manip::tool::non_negative_number())
      ->capture_default_str();
  app.add_option("--tolerance", s.options.tolerance,
                 "Stop EM when the log-likelihood changes by at most this fraction of its value (of the "
                 "number of points, if larger)")
      ->check(manip::tool::non_negative_number())
      ->capture_default_str();
  app.add_option("--mean-iterations", s.options.mean_max_iterations,
                 "Gauss-Newton steps of each component's mean per M-step (the paper's EM: exactly this many; "
                 "the authors' example: 10)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  bool plain_em = false;
  app.add_flag(
      "--plain-em", plain_em,
      "Run only the paper's EM as printed (Eq:SPD_GMM), without the default's second phase (from the "
      "paper's EM's result, overrelaxed EM that never lowers the log-likelihood)");
  app.add_option("--seed", s.options.seed, "Seed of the k-means++ initialisation")->capture_default_str();
  app.add_option("--baseline", s.baseline,
                 "Fit the SPD channels (M, tasks/NAME/M) with the Euclidean Cholesky-factor baseline instead "
                 "of the SPD GMM (marked training.method = \"cholesky\", output factor CHANNEL_cholesky, "
                 "e.g. M_cholesky); default: none")
      ->check(CLI::IsMember({"cholesky"}));

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    s.options.overrelaxation = !plain_em;
    for (std::size_t i = 0; i < channels.size(); ++i) {
      if (std::find(channels.begin(), channels.begin() + static_cast<std::ptrdiff_t>(i), channels[i]) !=
          channels.begin() + static_cast<std::ptrdiff_t>(i)) {
        throw InvalidInput("--channel: " + channels[i] + " given twice");
      }
    }
    std::vector<formats::ChannelName> names;
    for (const auto& channel : channels) names.push_back(formats::parse_channel(channel, "--channel"));
    if (!s.baseline.empty() && std::none_of(names.begin(), names.end(), [](const formats::ChannelName& c) {
          return c.kind == formats::ChannelName::Kind::Spd;
        })) {
      throw InvalidInput("--baseline cholesky: models channel M, which --channel does not include");
    }
    if (!k_range.empty()) s.range = parse_range(k_range);
    s.options.init = s.init == "kmeans++" ? learning::GmmInit::KMeansPlusPlus : learning::GmmInit::TimeBins;
    for (const auto& input : inputs) ctx.add_input(input);
    std::vector<manip::tool::OutputFile> outputs;
    for (const auto& channel : channels)
      outputs.push_back(
          ctx.output(output_path(output, channel, channels.size()), manip::tool::OutputKind::Json));

    std::vector<Demo> demos;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      demos.push_back({inputs[i], formats::read_trajectory(inputs[i])});
      ctx.progress("reading", i + 1, inputs.size());
    }
    json models = json::array(), warnings = json::array();
    for (std::size_t c = 0; c < channels.size(); ++c) {
      auto [file, summary] = fit_channel(demos, names[c], s, ctx);
      outputs[c].write(formats::format_model(file));
      summary["output"] = outputs[c].path();
      for (const auto& w : summary["warnings"]) {
        const std::string line = channels[c] + " model: " + w.get<std::string>();
        warnings.push_back(line);
        ctx.warn(line);
      }
      models.push_back(std::move(summary));
      ctx.progress("fitting", c + 1, channels.size());
    }
    for (auto& out : outputs) out.commit();
    json paths = json::array();
    for (const auto& out : outputs) paths.push_back(out.path());
    ctx.summary() = {{"tool", ctx.name()}, {"outputs", paths}, {"models", models}, {"warnings", warnings}};
  });
}

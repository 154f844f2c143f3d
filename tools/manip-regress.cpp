// manip-regress: model file(s) -> reference profile (trajectory file with means and covariances) by GMR.
//   manip-regress model-M.json -o reference.h5 --count 200
//   manip-regress model-x.json model-M.json -o reference.h5 --start 0 --stop 12 --step 0.01
//   manip-regress model-M.json -o reference.h5 --inputs student.h5
//   manip-regress model-tasks-dx-value.json model-tasks-system-M.json -o reference.h5 --step 0.01

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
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
#include "manip/formats/validation.hpp"
#include "manip/learning/cholesky_baseline.hpp"
#include "manip/learning/gmr.hpp"
#include "manip/spd/geometry.hpp"
#include "manip/spd/mandel.hpp"

namespace {

using manip::InvalidInput;
using nlohmann::json;
namespace formats = manip::formats;
namespace learning = manip::learning;
namespace spd = manip::spd;

std::string run_path(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "/runs/%04zu", i);
  return name;
}

// Shortest text that reads back as x.
std::string text_of(double x) { return json(x).dump(); }

// Where a factor's values come from (inputs) or go to (outputs) in a trajectory run: t, or the channel
// the factor names (formats/channel.hpp).
struct Factor {
  std::string name;
  std::optional<formats::ChannelName> channel;  // empty for t
  int dim;                                      // Euclidean dimension or D of D x D matrices
  bool spd() const { return channel && channel->kind == formats::ChannelName::Kind::Spd; }
  int point_size() const { return spd() ? dim * dim : dim; }
  int tangent_size() const { return spd() ? dim * (dim + 1) / 2 : dim; }
};

// The channel a factor name denotes, if any.
std::optional<formats::ChannelName> channel_named(const std::string& name) {
  try {
    return formats::parse_channel(name, name);
  } catch (const InvalidInput&) {
    return std::nullopt;
  }
}

// The demonstrated range of one Euclidean input factor (training.input_range), for extrapolation.
struct Range {
  Eigen::VectorXd min, max;
};

// One model file ready for GMR: its input factors (in factor order, as Gmr takes them) and outputs.
struct Model {
  std::string path;
  formats::GmmModel file;
  std::vector<Factor> inputs, outputs;
  std::vector<std::optional<Range>> ranges;  // per input; empty if the file does not state it
  bool cholesky = false;
  std::unique_ptr<learning::Gmr> gmr;
  std::unique_ptr<learning::CholeskyGmr> cholesky_gmr;
};

Range parse_range(const json& j, const std::string& where, int dim) {
  auto values = [&](const char* key) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_array() || it->size() != static_cast<std::size_t>(dim) ||
        !std::all_of(it->begin(), it->end(), [](const json& v) { return v.is_number(); })) {
      throw InvalidInput(where + "/" + key + ": expected an array of " + std::to_string(dim) + " numbers");
    }
    Eigen::VectorXd v(dim);
    for (int i = 0; i < dim; ++i) v(i) = (*it)[static_cast<std::size_t>(i)].get<double>();
    return v;
  };
  if (!j.is_object()) throw InvalidInput(where + ": expected an object {\"min\": [...], \"max\": [...]}");
  return {values("min"), values("max")};
}

Model load_model(const std::string& path) {
  Model m{path, formats::read_model(path), {}, {}, {}, false, nullptr, nullptr};
  const formats::GmmModel& f = m.file;
  const json& training = f.training;
  if (const auto it = training.find("method"); it != training.end()) {
    if (!it->is_string() || (*it != "gmm" && *it != "cholesky")) {
      throw InvalidInput(path + ": /training/method: expected \"gmm\" or \"cholesky\", got " + it->dump());
    }
    m.cholesky = *it == "cholesky";
  }
  // GMR conditions on the input factors (in factor order) and predicts all others.
  std::vector<int> input_index = formats::factor_indices(f, f.input, path);
  std::sort(input_index.begin(), input_index.end());
  if (input_index.empty()) throw InvalidInput(path + ": /input: expected at least one input factor");
  std::vector<spd::Factor> original = f.factors;  // the Cholesky baseline's factors back on their manifold
  for (std::size_t i = 0; i < f.factors.size(); ++i) {
    const spd::Factor& factor = f.factors[i];
    const std::string& name = f.factor_names[i];
    const bool is_input = std::binary_search(input_index.begin(), input_index.end(), static_cast<int>(i));
    const bool euclidean = factor.kind == spd::Factor::Kind::Euclidean;
    if (!is_input && std::find(f.output.begin(), f.output.end(), name) == f.output.end()) {
      throw InvalidInput(path + ": /output: factor '" + name + "' is neither an input nor an output");
    }
    std::optional<Factor> mapped;
    constexpr std::string_view suffix = "_cholesky";
    const auto channel = channel_named(name);
    const auto factor_of = channel_named(name.substr(0, name.size() - std::min(name.size(), suffix.size())));
    using Kind = formats::ChannelName::Kind;
    if (name == "t" && euclidean && factor.dim == 1 && is_input) mapped = Factor{name, std::nullopt, 1};
    if (channel && channel->kind == Kind::Euclidean && euclidean) mapped = Factor{name, channel, factor.dim};
    if (channel && channel->kind == Kind::Spd && !euclidean && !m.cholesky)
      mapped = Factor{name, channel, factor.dim};
    if (name.ends_with(suffix) && factor_of && factor_of->kind == Kind::Spd && euclidean && m.cholesky &&
        !is_input) {
      const int d = static_cast<int>(std::lround((std::sqrt(8.0 * factor.dim + 1.0) - 1.0) / 2.0));
      if (d * (d + 1) / 2 != factor.dim || d > manip::kMaxSpdDim) {
        throw InvalidInput(path + ": /factors/" + std::to_string(i) + "/dim: " + name +
                           " needs D(D+1)/2 entries for some D <= 6, got " + std::to_string(factor.dim));
      }
      mapped = Factor{factor_of->name, factor_of, d};
      original[i] = spd::Factor::spd(d);
    }
    if (!mapped) {
      throw InvalidInput(
          path + ": /factors/" + std::to_string(i) + ": cannot map factor '" + name + "' (" +
          (euclidean ? "euclidean" : "spd") + ", dim " + std::to_string(factor.dim) + ") to " +
          (is_input ? "an input channel: expected t (dim 1), " : "an output channel: expected ") +
          "x or tasks/NAME/value (euclidean), M or tasks/NAME/M (spd)" +
          (m.cholesky ? ", or CHANNEL_cholesky for the Cholesky baseline" : ""));
    }
    if (!is_input) {
      m.outputs.push_back(*mapped);
      continue;
    }
    m.inputs.push_back(*mapped);
    const auto ranges = training.find("input_range");
    if (ranges == training.end() || !euclidean || !ranges->is_object() || !ranges->contains(name)) {
      m.ranges.emplace_back();
    } else {
      m.ranges.push_back(parse_range((*ranges)[name], path + ": /training/input_range/" + name, factor.dim));
    }
  }
  const learning::Gmm gmm = formats::from_model_file(f, path);
  try {
    if (m.cholesky) {
      m.cholesky_gmr =
          std::make_unique<learning::CholeskyGmr>(spd::ProductManifold(original), gmm, input_index);
    } else {
      m.gmr = std::make_unique<learning::Gmr>(gmm, input_index);
    }
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": " + e.what());
  }
  return m;
}

bool same_inputs(const Model& a, const Model& b) {
  if (a.inputs.size() != b.inputs.size()) return false;
  for (std::size_t i = 0; i < a.inputs.size(); ++i) {
    if (a.inputs[i].name != b.inputs[i].name || a.inputs[i].dim != b.inputs[i].dim) return false;
  }
  return true;
}

std::string names_of(const std::vector<Factor>& factors) {
  std::string text;
  for (const auto& f : factors) text += (text.empty() ? "" : ", ") + f.name;
  return text;
}

// The input points (one column per step) of a run for the model's input factors, in factor order.
Eigen::MatrixXd inputs_of(const formats::Run& run, const Model& model, const std::string& where) {
  int size = 0;
  for (const auto& f : model.inputs) size += f.point_size();
  const Eigen::Index n = run.t.size();
  Eigen::MatrixXd points(size, n);
  int offset = 0;
  for (const auto& f : model.inputs) {
    const std::string channel = where + "/" + f.name;
    const std::string expected = "model " + model.path + " conditions on '" + f.name + "'";
    if (!f.channel) {
      points.row(offset) = run.t.transpose();
    } else if (!f.spd()) {
      const Eigen::MatrixXd* values = formats::euclidean_channel(run, *f.channel);
      if (!values) throw InvalidInput(channel + ": missing channel (" + expected + ")");
      if (values->cols() != f.dim) {
        throw InvalidInput(channel + ": " + std::to_string(values->cols()) + " columns, but " + expected +
                           " of dimension " + std::to_string(f.dim));
      }
      points.middleRows(offset, f.dim) = values->transpose();
    } else {
      const std::vector<manip::SymMatrix>* ellipsoids = formats::spd_channel(run, *f.channel);
      if (!ellipsoids) throw InvalidInput(channel + ": missing channel (" + expected + ")");
      const auto d = std::to_string(ellipsoids->front().rows());
      if (ellipsoids->front().rows() != f.dim) {
        throw InvalidInput(channel + ": " + d + " x " + d + " matrices, but " + expected + " of " +
                           std::to_string(f.dim) + " x " + std::to_string(f.dim));
      }
      for (Eigen::Index i = 0; i < n; ++i)
        points.col(i).segment(offset, f.dim * f.dim) = (*ellipsoids)[static_cast<std::size_t>(i)].reshaped();
    }
    offset += f.point_size();
  }
  return points;
}

// 1 where some Euclidean input lies outside a model's demonstrated range (relative slack 1e-9 of the
// range's width, for grids whose ends are rounded), else 0.
Eigen::VectorXd extrapolated(const Eigen::MatrixXd& points, const Model& model) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(points.cols());
  int offset = 0;
  for (std::size_t i = 0; i < model.inputs.size(); ++i) {
    const Factor& f = model.inputs[i];
    if (const auto& range = model.ranges[i]) {
      for (int c = 0; c < f.dim; ++c) {
        const double lo = range->min(c), hi = range->max(c), slack = 1e-9 * std::max(1.0, hi - lo);
        for (Eigen::Index s = 0; s < points.cols(); ++s) {
          const double v = points(offset + c, s);
          if (v < lo - slack || v > hi + slack) out(s) = 1.0;
        }
      }
    }
    offset += f.point_size();
  }
  return out;
}

// Throws ComputationError (a failed computation, not bad input or output) when the regression at step s
// of `where` gave a mean or covariance the trajectory format cannot hold: not finite, M not SPD, a
// covariance not PSD, as from a model whose ellipsoids are too ill-conditioned for double precision.
void check_prediction(bool ok, const std::string& what, const formats::Run& run, Eigen::Index s,
                      const Model& model, const std::string& where) {
  if (ok) return;
  throw manip::ComputationError("GMR of " + model.path + " at " + where + " step " + std::to_string(s) +
                                " (t = " + text_of(run.t(s)) + " s): the conditional " + what +
                                " is not finite and symmetric positive (semi-)definite; the model's "
                                "ellipsoids may be too ill-conditioned for double precision");
}

// The regressed values of one output channel over the steps.
struct Regressed {
  Eigen::MatrixXd values;                   // Euclidean: N x d
  std::vector<Eigen::MatrixXd> covariance;  // Euclidean: d x d each
  std::vector<manip::SymMatrix> ellipsoids;
  std::vector<manip::MandelMatrix> ellipsoid_covariance;
};

// GMR of every step into the run's output channels (x, x_cov; M, M_cov; a task's value, value_cov or M,
// M_cov), except the Cholesky baseline's covariance, which lives in Cholesky coordinates.
void regress(Model& model, const Eigen::MatrixXd& points, formats::Run& run, Eigen::Index& unconverged,
             const std::string& where, manip::tool::Progress& progress) {
  const Eigen::Index n = points.cols();
  std::vector<Regressed> out(model.outputs.size());
  for (std::size_t o = 0; o < out.size(); ++o)
    if (!model.outputs[o].spd()) out[o].values.resize(n, model.outputs[o].dim);
  for (Eigen::Index s = 0; s < n; ++s) {
    Eigen::VectorXd mean;
    const learning::GmrPrediction* p = nullptr;
    if (model.cholesky) {
      mean = model.cholesky_gmr->regress(points.col(s));
      p = &model.cholesky_gmr->prediction();
    } else {
      p = &model.gmr->regress(points.col(s));
      mean = p->mean;
    }
    if (!p->converged) ++unconverged;
    int point = 0, tangent = 0;
    for (std::size_t o = 0; o < out.size(); ++o) {
      // The baseline's mean is on the original manifold (D x D), its covariance in Cholesky coordinates.
      const Factor& f = model.outputs[o];
      const Eigen::MatrixXd cov = p->covariance.block(tangent, tangent, f.tangent_size(), f.tangent_size());
      const Eigen::MatrixXd symmetric = 0.5 * (cov + cov.transpose());
      if (!f.spd()) {
        out[o].values.row(s) = mean.segment(point, f.dim).transpose();
        out[o].covariance.push_back(symmetric);
        check_prediction(out[o].values.row(s).allFinite() && formats::is_covariance(symmetric), f.name, run,
                         s, model, where);
      } else {
        const Eigen::MatrixXd m = mean.segment(point, f.point_size()).reshaped(f.dim, f.dim);
        if (!model.cholesky) {
          out[o].ellipsoid_covariance.emplace_back(symmetric);
          check_prediction(formats::is_covariance(symmetric), f.name + "_cov", run, s, model, where);
        }
        out[o].ellipsoids.emplace_back(0.5 * (m + m.transpose()));
        check_prediction(spd::is_spd(out[o].ellipsoids.back()), f.name, run, s, model, where);
      }
      point += f.point_size();
      tangent += f.tangent_size();
    }
    progress.advance();
  }
  for (std::size_t o = 0; o < out.size(); ++o) {
    const Factor& f = model.outputs[o];
    if (!f.spd()) {
      formats::set_euclidean_channel(run, *f.channel, std::move(out[o].values), std::move(out[o].covariance));
    } else {
      std::optional<std::vector<manip::MandelMatrix>> cov;
      if (!model.cholesky) cov = std::move(out[o].ellipsoid_covariance);
      formats::set_spd_channel(run, *f.channel, std::move(out[o].ellipsoids), std::move(cov));
    }
  }
}

// Robot, tip, manipulability type and task rows from the first model whose training.metadata has them.
formats::Metadata metadata_of(const std::vector<Model>& models) {
  formats::Metadata meta;
  for (const auto& model : models) {
    const auto it = model.file.training.find("metadata");
    if (it == model.file.training.end() || !it->is_object()) continue;
    const std::string where = model.path + ": /training/metadata/";
    auto text = [&](const char* key, std::string& field) {
      if (!field.empty() || !it->contains(key)) return;
      if (!(*it)[key].is_string()) throw InvalidInput(where + key + ": expected a string");
      field = (*it)[key].get<std::string>();
    };
    text("robot", meta.robot);
    text("tip", meta.tip);
    text("manipulability", meta.manipulability);
    if (meta.task_rows.empty() && it->contains("task_rows")) {
      const json& rows = (*it)["task_rows"];
      if (!rows.is_array() || !std::all_of(rows.begin(), rows.end(), [](const json& r) {
            return r.is_number_integer() && r.get<int>() >= 0 && r.get<int>() <= 5;
          })) {
        throw InvalidInput(where + "task_rows: expected an array of rows in 0..5");
      }
      meta.task_rows = rows.get<std::vector<int>>();
    }
  }
  return meta;
}

struct Grid {
  std::optional<double> start, stop, step;
  std::optional<int> count;
};

// The demonstrated time range over all models (training.input_range.t).
std::optional<std::pair<double, double>> time_range(const std::vector<Model>& models) {
  std::optional<std::pair<double, double>> range;
  for (const auto& model : models) {
    const auto& r = model.ranges.front();
    if (!r) return std::nullopt;
    range = range ? std::pair{std::min(range->first, r->min(0)), std::max(range->second, r->max(0))}
                  : std::pair{r->min(0), r->max(0)};
  }
  return range;
}

// Refuses a grid of more than 10^7 times before anything is allocated, with the size of the reference it
// would make (t, the extrapolated flag and every output with its covariance, as float64).
void check_size(double times, const std::string& option, const std::vector<Model>& models) {
  if (times <= 1e7) return;
  double per_time = 2;
  for (const auto& model : models) {
    for (const auto& f : model.outputs) {
      const double tangent = f.tangent_size();
      per_time += f.point_size() + (f.spd() && model.cholesky ? 0 : tangent * tangent);
    }
  }
  char text[96];
  std::snprintf(text, sizeof text, ": %.15g time steps, more than 10^7 (the reference would hold %.3g GB)",
                times, times * per_time * 8 / 1e9);
  throw InvalidInput(option + text);
}

Eigen::VectorXd time_grid(const Grid& g, const std::vector<Model>& models) {
  const Model& first = models.front();
  if (first.inputs.size() != 1 || first.inputs.front().channel) {
    throw InvalidInput(first.path + ": the model conditions on '" + names_of(first.inputs) +
                       "'; a time grid needs a model with input 't' (use --inputs FILE)");
  }
  const auto range = time_range(models);
  if ((!g.start || !g.stop) && !range) {
    throw InvalidInput(first.path +
                       ": /training/input_range/t: the demonstrated time range is not stated; give "
                       "--start and --stop");
  }
  const double start = g.start ? *g.start : range->first, stop = g.stop ? *g.stop : range->second;
  if (!(stop >= start)) {
    throw InvalidInput("--stop " + text_of(stop) + " is before --start " + text_of(start));
  }
  if (g.step) {
    if (!(*g.step > 0)) throw InvalidInput("--step: expected a positive number of seconds");
    const double steps = std::floor((stop - start) / *g.step + 1e-9);
    check_size(steps + 1, "--step " + text_of(*g.step), models);
    Eigen::VectorXd t(static_cast<Eigen::Index>(steps) + 1);
    for (Eigen::Index i = 0; i < t.size(); ++i) t(i) = start + static_cast<double>(i) * *g.step;
    return t;
  }
  const int count = g.count.value_or(100);
  check_size(count, "--count " + std::to_string(count), models);
  if (count > 1 && stop == start) throw InvalidInput("--count > 1 needs --stop after --start");
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(count, start, stop);
  if (count == 1) t(0) = start;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Regresses a reference profile from model files by Gaussian mixture regression (paper, 'Gaussian "
      "Mixture Regression on SPD manifolds'): for each input step, the conditional mean and covariance of "
      "the channel each model's output names: x (x, x_cov), M (M, M_cov in Mandel coordinates), "
      "tasks/NAME/value (value, value_cov) or tasks/NAME/M (M, M_cov, and value = vec(M)). Two models "
      "(e.g. of x and of M) with the same inputs fill one run. Inputs outside the demonstrated range are "
      "extrapolated and reported."};
  std::vector<std::string> model_paths;
  std::string output, inputs_path;
  Grid grid;
  double start = 0, stop = 0, step = 0;
  int count = 0;
  app.add_option("models", model_paths,
                 "Model files (JSON) from manip-fit; one or two, with distinct outputs")
      ->required()
      ->expected(1, 2)
      ->type_name("FILE");
  app.add_option("-o,--output", output, "Reference trajectory file to write (HDF5)")
      ->required()
      ->type_name("FILE");
  auto* start_option =
      app.add_option("--start", start, "First time of the grid, s; default: demonstrated start")
          ->check(manip::tool::finite_number());
  auto* stop_option = app.add_option("--stop", stop, "Last time of the grid, s; default: demonstrated end")
                          ->check(manip::tool::finite_number());
  auto* step_option = app.add_option("--step", step, "Time step of the grid, s (instead of --count)")
                          ->check(manip::tool::positive_number());
  auto* count_option =
      app.add_option("--count", count, "Number of grid times from start to stop; default: 100")
          ->check(manip::tool::positive_number())
          ->excludes(step_option);
  app.add_option("--inputs", inputs_path,
                 "Trajectory file whose runs give the inputs (t, or the model's x/M channels) instead of a "
                 "time grid; one output run per run")
      ->type_name("FILE")
      ->excludes(start_option)
      ->excludes(stop_option)
      ->excludes(step_option)
      ->excludes(count_option);

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    if (app.count("--start")) grid.start = start;
    if (app.count("--stop")) grid.stop = stop;
    if (app.count("--step")) grid.step = step;
    if (app.count("--count")) grid.count = count;
    for (const auto& path : model_paths) ctx.add_input(path);
    if (!inputs_path.empty()) ctx.add_input(inputs_path);
    auto out = ctx.output(output, manip::tool::OutputKind::Binary);

    std::vector<Model> models;
    for (const auto& path : model_paths) models.push_back(load_model(path));
    if (models.size() == 2) {
      if (!same_inputs(models[0], models[1])) {
        throw InvalidInput(models[1].path + ": inputs (" + names_of(models[1].inputs) +
                           ") differ from those of " + models[0].path + " (" + names_of(models[0].inputs) +
                           ")");
      }
      for (const auto& a : models[0].outputs) {
        for (const auto& b : models[1].outputs) {
          // An SPD task channel also fills its task's value (vec(M)).
          const bool same = a.channel->task.empty() ? a.channel->name == b.channel->name
                                                    : a.channel->task == b.channel->task &&
                                                          (a.spd() || b.spd() || a.name == b.name);
          if (same) {
            throw InvalidInput(models[1].path + ": predicts " + b.name + " as " + models[0].path +
                               " does; two models must predict different channels");
          }
        }
      }
    }

    formats::Trajectory reference;
    reference.meta = metadata_of(models);
    reference.meta.units = "SI";
    reference.meta.command = ctx.command_line();
    std::vector<formats::Run> sources;
    if (inputs_path.empty()) {
      formats::Run run;
      run.t = time_grid(grid, models);
      sources.push_back(std::move(run));
    } else {
      sources = formats::read_trajectory(inputs_path).runs;
    }

    // Extrapolation is checked when every Euclidean input of every model states its demonstrated range.
    bool checked = true;
    for (const auto& model : models) {
      for (std::size_t i = 0; i < model.inputs.size(); ++i)
        checked = checked && (model.ranges[i] || model.inputs[i].spd());
    }
    Eigen::Index steps = 0, extrapolated_steps = 0, unconverged = 0;
    std::size_t queries = 0;
    for (const auto& source : sources) queries += static_cast<std::size_t>(source.t.size()) * models.size();
    manip::tool::Progress progress(ctx, "regressing", queries, "GMR queries");
    for (std::size_t r = 0; r < sources.size(); ++r) {
      const std::string where =
          (inputs_path.empty() ? std::string("grid") : inputs_path + ": " + run_path(r));
      formats::Run run;
      run.t = sources[r].t;
      Eigen::VectorXd outside = Eigen::VectorXd::Zero(run.t.size());
      for (auto& model : models) {
        const Eigen::MatrixXd points = inputs_of(sources[r], model, where);
        outside = outside.cwiseMax(extrapolated(points, model));
        regress(model, points, run, unconverged, where, progress);
      }
      if (checked) run.diagnostics["extrapolated"] = outside;
      steps += run.t.size();
      extrapolated_steps += static_cast<Eigen::Index>(outside.sum());
      reference.runs.push_back(std::move(run));
    }
    formats::write_trajectory(out.file(), reference);
    out.commit();

    json warnings = json::array();
    if (!checked) {
      warnings.push_back(
          "a model file does not state its demonstrated input range (training.input_range); "
          "extrapolation is not checked");
    } else if (extrapolated_steps > 0) {
      warnings.push_back(std::to_string(extrapolated_steps) + " of " + std::to_string(steps) +
                         " steps lie outside the demonstrated input range (extrapolated)");
    }
    if (unconverged > 0) {
      warnings.push_back(std::to_string(unconverged) +
                         " regressions stopped at the iteration cap before the conditional mean converged");
    }
    for (const auto& w : warnings) ctx.warn(w.get<std::string>());
    json channels = json::array();
    for (const auto& model : models) {
      for (const auto& f : model.outputs) channels.push_back(f.name);
    }
    json input_range = nullptr;
    if (!models.front().inputs.front().channel) {
      if (const auto range = time_range(models)) input_range = {{"t", {range->first, range->second}}};
    }
    json input_names = json::array();
    for (const auto& f : models.front().inputs) input_names.push_back(f.name);
    ctx.summary() = {{"tool", ctx.name()},
                     {"output", output},
                     {"models", model_paths},
                     {"inputs", input_names},
                     {"channels", channels},
                     {"runs", reference.runs.size()},
                     {"steps", steps},
                     {"demonstrated_range", input_range},
                     {"extrapolated_steps", checked ? json(extrapolated_steps) : json(nullptr)},
                     {"unconverged_steps", unconverged},
                     {"warnings", warnings}};
  });
}

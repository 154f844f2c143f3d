// End-to-end tests of manip-fit and manip-regress: synthetic demonstrations (2x2 ellipsoids along a
// geodesic, a C-shaped path) -> model files -> reference profile, and every degenerate input refused with
// exit code 2, one line on stderr and no file left behind (or, for identical points, accepted with a
// warning).

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "cli_runner.hpp"
#include "manip/formats/gmm_model.hpp"
#include "manip/formats/model_file.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/spd/geometry.hpp"

namespace {

namespace fs = std::filesystem;
namespace formats = manip::formats;
using nlohmann::json;

using manip::testing::read_text;
using Result = manip::testing::ToolResult;

constexpr int kSteps = 41;
constexpr double kDuration = 2.0;

// The demonstrated mean at time t: the geodesic from A to B, traversed over [0, kDuration].
Eigen::MatrixXd mean_ellipsoid(double t) {
  Eigen::Matrix2d a, b;
  a << 1.0, 0.0, 0.0, 4.0;
  b << 5.0, 1.5, 1.5, 1.0;
  return manip::spd::geodesic(a, b, t / kDuration);
}

// A point of the C-shaped path (a half circle of radius 0.3 m opening to +x) at time t.
Eigen::RowVector2d mean_position(double t) {
  const double angle = std::numbers::pi * (0.5 + t / kDuration);
  return {0.3 * std::cos(angle), 0.3 * std::sin(angle)};
}

// Four demonstrations: the mean ellipsoid scaled by exp(+-0.05), exp(+-0.1) (their Karcher mean is the
// mean ellipsoid) and the C path shifted by +-1, +-2 cm (their mean is the C path).
formats::Trajectory demonstrations() {
  formats::Trajectory demos;
  demos.meta.robot = "planar-2";
  demos.meta.tip = "tip";
  demos.meta.manipulability = "velocity";
  demos.meta.task_rows = {0, 1};
  const double offsets[] = {-0.1, -0.05, 0.05, 0.1};
  for (const double offset : offsets) {
    formats::Run profile;
    profile.t = Eigen::VectorXd::LinSpaced(kSteps, 0.0, kDuration);
    profile.x.emplace(kSteps, 2);
    profile.M.emplace();
    for (int i = 0; i < kSteps; ++i) {
      profile.x->row(i) = mean_position(profile.t(i)) + Eigen::RowVector2d(0.2 * offset, -0.2 * offset);
      profile.M->push_back(std::exp(offset) * mean_ellipsoid(profile.t(i)));
    }
    demos.runs.push_back(std::move(profile));
  }
  return demos;
}

bool is_spd(const Eigen::MatrixXd& m) {
  return m.isApprox(m.transpose(), 1e-12) &&
         Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues()(0) > 0;
}

class FitRegress : public manip::testing::CliTest {
 protected:
  FitRegress() { formats::write_trajectory(work("demos.h5"), demonstrations()); }

  // Runs a tool that must succeed and returns its --summary json.
  json succeed(const std::string& tool, const std::string& args) const {
    const Result r = run(tool, args + " --summary json");
    EXPECT_EQ(r.code, 0) << tool << " " << args << ": " << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    return r.code == 0 ? json::parse(r.out) : json();
  }

  // A failure: exit code 2, exactly the one line "<tool>: <message>" on stderr, nothing on stdout, and no
  // new file.
  void expect_refused(const std::string& tool, const std::string& args, const std::string& message) const {
    EXPECT_EQ(refused(tool, args).err, tool + ": " + message + "\n");
  }
};

TEST_F(FitRegress, DemonstrationsToModelsToReference) {
  const json fit = succeed("manip-fit", "demos.h5 -o model.json --channel x,M -K 6");
  EXPECT_EQ(fit["outputs"], json({"model-x.json", "model-M.json"}));
  ASSERT_EQ(fit["models"].size(), 2u);
  for (const auto& model : fit["models"]) {
    EXPECT_EQ(model["K"], 6);
    EXPECT_EQ(model["runs"], 4);
    EXPECT_EQ(model["points"], 4 * kSteps);
    EXPECT_TRUE(model["log_likelihood"].is_number());
    EXPECT_TRUE(model["bic"].is_number());
    EXPECT_EQ(model["bic_per_K"].size(), 1u);
    // EM either met the tolerance or ran into the iteration cap, which is then a warning.
    // Each phase (the paper's EM, then the overrelaxed one) runs at most --max-iterations.
    const int second = model["iterations"].get<int>() - model["paper_iterations"].get<int>();
    EXPECT_LE(model["paper_iterations"].get<int>(), 200);
    if (model["converged"].get<bool>()) {
      EXPECT_LT(second, 200);
      EXPECT_EQ(model["warnings"], json::array());
    } else {
      EXPECT_EQ(second, 200);
      EXPECT_EQ(model["warnings"],
                json({"EM stopped at --max-iterations 200 before the log-likelihood changed by less than "
                      "--tolerance 1e-08 of its value (or of the number of points)"}));
    }
  }
  EXPECT_EQ(fit["models"][0]["channel"], "x");
  EXPECT_EQ(fit["models"][1]["channel"], "M");

  const formats::GmmModel m = formats::read_model(work("model-M.json"));
  EXPECT_EQ(m.factors,
            (std::vector<manip::spd::Factor>{manip::spd::Factor::euclidean(1), manip::spd::Factor::spd(2)}));
  EXPECT_EQ(m.input, std::vector<std::string>{"t"});
  EXPECT_EQ(m.output, std::vector<std::string>{"M"});
  EXPECT_EQ(m.training["method"], "gmm");
  EXPECT_EQ(m.training["em"], "paper+overrelaxed");
  EXPECT_EQ(m.training["mean_iterations"], 10);
  EXPECT_EQ(m.training["components"], 6);
  EXPECT_EQ(m.training["input_range"]["t"], json({{"min", {0.0}}, {"max", {kDuration}}}));
  EXPECT_NE(m.training["command"].get<std::string>().find("manip-fit demos.h5 -o model.json"),
            std::string::npos);
  EXPECT_EQ(m.log_likelihood, fit["models"][1]["log_likelihood"].get<double>());

  const json regress =
      succeed("manip-regress", "model-x.json model-M.json -o reference.h5 --count " + std::to_string(kSteps));
  EXPECT_EQ(regress["channels"], json({"x", "M"}));
  EXPECT_EQ(regress["steps"], kSteps);
  EXPECT_EQ(regress["extrapolated_steps"], 0);
  EXPECT_EQ(regress["demonstrated_range"]["t"], json({0.0, kDuration}));

  const formats::Trajectory ref = formats::read_trajectory(work("reference.h5"));
  EXPECT_EQ(ref.meta.robot, "planar-2");
  EXPECT_EQ(ref.meta.tip, "tip");
  EXPECT_EQ(ref.meta.manipulability, "velocity");
  EXPECT_EQ(ref.meta.task_rows, (std::vector<int>{0, 1}));
  ASSERT_EQ(ref.runs.size(), 1u);
  const formats::Run& profile = ref.runs[0];
  ASSERT_EQ(profile.t.size(), kSteps);
  ASSERT_TRUE(profile.x && profile.x_cov && profile.M && profile.M_cov);
  EXPECT_EQ(profile.x->cols(), 2);
  EXPECT_EQ(profile.diagnostics.at("extrapolated"), Eigen::VectorXd::Zero(kSteps));
  double worst_m = 0, worst_x = 0;
  for (int i = 0; i < kSteps; ++i) {
    EXPECT_NEAR(profile.t(i), kDuration * i / (kSteps - 1), 1e-12);
    const Eigen::MatrixXd& mi = (*profile.M)[static_cast<std::size_t>(i)];
    EXPECT_TRUE(is_spd(mi)) << i;
    EXPECT_EQ((*profile.M_cov)[static_cast<std::size_t>(i)].rows(), 3);
    EXPECT_EQ((*profile.x_cov)[static_cast<std::size_t>(i)].rows(), 2);
    worst_m = std::max(worst_m, manip::spd::distance(mi, mean_ellipsoid(profile.t(i))));
    worst_x = std::max(worst_x, (profile.x->row(i) - mean_position(profile.t(i))).norm());
  }
  // The ends of the geodesic are ~2.4 apart; the C path has a radius of 0.3 m.
  EXPECT_LT(worst_m, 0.02);
  EXPECT_LT(worst_x, 0.01);
}

TEST_F(FitRegress, ExtrapolationIsAllowedAndStated) {
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 3").code, 0);
  const Result r =
      run("manip-regress", "model.json -o reference.h5 --start -1 --stop 3 --step 0.5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err,
            "manip-regress: warning: 4 of 9 steps lie outside the demonstrated input range (extrapolated)\n");
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["extrapolated_steps"], 4);
  EXPECT_EQ(summary["channels"], json({"M"}));
  const formats::Run profile = formats::read_trajectory(work("reference.h5")).runs.at(0);
  EXPECT_EQ(profile.t, Eigen::VectorXd::LinSpaced(9, -1.0, 3.0));
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(9);
  expected << 1, 1, 0, 0, 0, 0, 0, 1, 1;
  EXPECT_EQ(profile.diagnostics.at("extrapolated"), expected);
  EXPECT_FALSE(profile.x);
  for (const auto& m : *profile.M) EXPECT_TRUE(is_spd(m));

  const Result quiet = run("manip-regress", "model.json -o quiet.h5 --start -1 --stop 3 --quiet");
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.err, "");
}

TEST_F(FitRegress, InputsFromATrajectoryFileGiveOneRunEach) {
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json --channel x -K 3").code, 0);
  const json summary = succeed("manip-regress", "model.json -o reference.h5 --inputs demos.h5");
  EXPECT_EQ(summary["runs"], 4);
  EXPECT_EQ(summary["steps"], 4 * kSteps);
  const formats::Trajectory ref = formats::read_trajectory(work("reference.h5"));
  ASSERT_EQ(ref.runs.size(), 4u);
  EXPECT_EQ(ref.runs[2].t, Eigen::VectorXd::LinSpaced(kSteps, 0.0, kDuration));
  EXPECT_TRUE(ref.runs[2].x && ref.runs[2].x_cov && !ref.runs[2].M);
}

TEST_F(FitRegress, BicChoosesKFromARange) {
  const json fit = succeed("manip-fit", "demos.h5 -o model.json --channel x --K-range 1:5");
  const json& model = fit["models"][0];
  ASSERT_EQ(model["bic_per_K"].size(), 5u);
  int best = 0;
  double lowest = INFINITY;
  for (const auto& entry : model["bic_per_K"]) {
    if (entry["bic"].get<double>() < lowest) {
      lowest = entry["bic"].get<double>();
      best = entry["K"].get<int>();
    }
  }
  EXPECT_EQ(model["K"], best);
  EXPECT_EQ(model["bic"].get<double>(), lowest);
  EXPECT_GT(best, 1) << "a curved path needs more than one Gaussian";
  EXPECT_EQ(formats::read_model(work("model.json")).priors.size(), static_cast<std::size_t>(best));
}

// --plain-em is the paper's EM alone: the default's first phase, which the default continues from, so
// the default ends no lower; --tolerance 0 runs every iteration and is never "converged".
TEST_F(FitRegress, PlainEmIsThePapersEmAndIsRecorded) {
  const json over = succeed("manip-fit", "demos.h5 -o over.json --channel M --regularization 1e-4");
  const json plain =
      succeed("manip-fit", "demos.h5 -o plain.json --channel M --regularization 1e-4 --plain-em");
  const json& o = over["models"][0];
  const json& p = plain["models"][0];
  EXPECT_EQ(p["paper_iterations"], p["iterations"]);
  EXPECT_EQ(o["paper_iterations"], p["iterations"]);  // the same first phase, converged or at the cap
  EXPECT_GT(o["iterations"].get<int>(), o["paper_iterations"].get<int>());
  EXPECT_GE(o["log_likelihood"].get<double>(), p["log_likelihood"].get<double>());
  EXPECT_EQ(formats::read_model(work("plain.json")).training["em"], "paper");
  EXPECT_EQ(formats::read_model(work("over.json")).training["em"], "paper+overrelaxed");
  const json fixed =
      succeed("manip-fit",
              "demos.h5 -o fixed.json --channel M --plain-em --tolerance 0 --max-iterations 30 "
              "--mean-iterations 3");
  EXPECT_EQ(fixed["models"][0]["iterations"], 30);
  EXPECT_EQ(fixed["models"][0]["converged"], false);
  EXPECT_EQ(formats::read_model(work("fixed.json")).training["mean_iterations"], 3);
}

TEST_F(FitRegress, CholeskyBaselineIsMarkedAndRegressesToSpd) {
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 4 --baseline cholesky").code, 0);
  const formats::GmmModel m = formats::read_model(work("model.json"));
  EXPECT_EQ(m.training["method"], "cholesky");
  EXPECT_EQ(m.factor_names, (std::vector<std::string>{"t", "M_cholesky"}));
  EXPECT_EQ(m.factors[1], manip::spd::Factor::euclidean(3));
  const json summary = succeed("manip-regress", "model.json -o reference.h5 --count 21");
  EXPECT_EQ(summary["channels"], json({"M"}));
  const formats::Run profile = formats::read_trajectory(work("reference.h5")).runs.at(0);
  EXPECT_FALSE(profile.M_cov) << "the baseline's covariance is in Cholesky coordinates, not Mandel";
  for (int i = 0; i < 21; ++i) {
    const Eigen::MatrixXd& mi = (*profile.M)[static_cast<std::size_t>(i)];
    EXPECT_TRUE(is_spd(mi));
    EXPECT_LT(manip::spd::distance(mi, mean_ellipsoid(profile.t(i))), 0.3) << i;
  }
}

TEST_F(FitRegress, FewerPointsThanComponentsIsRefused) {
  formats::Trajectory few = demonstrations();
  few.runs.resize(1);
  few.runs[0].t = few.runs[0].t.head(3).eval();
  few.runs[0].x = few.runs[0].x->topRows(3).eval();
  few.runs[0].M->resize(3);
  formats::write_trajectory(work("few.h5"), few);
  expect_refused("manip-fit", "few.h5 -o model.json -K 5",
                 "few.h5: 3 points (t, M) in 1 run(s), fewer than the 5 components asked for; need at least "
                 "one point per component");
  expect_refused("manip-fit", "few.h5 -o model.json --channel x,M --K-range 2:4",
                 "few.h5: 3 points (t, x) in 1 run(s), fewer than the 4 components asked for; need at least "
                 "one point per component");
}

TEST_F(FitRegress, IdenticalPointsAreKeptValidByRegularisationAndSaySo) {
  formats::Trajectory same;
  for (int r = 0; r < 4; ++r) {
    formats::Run profile;
    profile.t = Eigen::VectorXd::Zero(1);
    profile.M.emplace(1, mean_ellipsoid(1.0));
    same.runs.push_back(std::move(profile));
  }
  formats::write_trajectory(work("same.h5"), same);
  const Result r = run("manip-fit", "same.h5 -o model.json -K 2 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("manip-fit: warning: M model: component 0: data spread"), std::string::npos) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_TRUE(summary["models"][0]["regularization_dominated"].get<bool>());
  EXPECT_FALSE(summary["warnings"].empty());
  EXPECT_EQ(formats::read_model(work("model.json")).training["warnings"], summary["models"][0]["warnings"]);

  const json regress = succeed("manip-regress", "model.json -o reference.h5 --count 1 --quiet");
  EXPECT_EQ(regress["extrapolated_steps"], 0);
  const formats::Run profile = formats::read_trajectory(work("reference.h5")).runs.at(0);
  EXPECT_LT(manip::spd::distance(profile.M->at(0), mean_ellipsoid(1.0)), 1e-6);
}

TEST_F(FitRegress, ModelWithWrongFactorDimensionsIsRefused) {
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 2").code, 0);
  json edited = json::parse(read_text(work("model.json")));
  edited["factors"][1]["dim"] = 3;
  edited["tangent_coordinates"] = json(formats::tangent_coordinates(
      {manip::spd::Factor::euclidean(1), manip::spd::Factor::spd(3)}, {"t", "M"}));
  std::ofstream(work("edited.json")) << edited.dump(2);
  expect_refused("manip-regress", "edited.json -o reference.h5",
                 "edited.json: /components/0/mean/M: expected 3 entries, got 2");
}

// A model of M given the position x (factors x in R^2, M in SPD(2)), as a hand-made file.
void write_position_model(const fs::path& path) {
  formats::GmmModel m;
  m.factors = {manip::spd::Factor::euclidean(2), manip::spd::Factor::spd(2)};
  m.factor_names = {"x", "M"};
  m.input = {"x"};
  m.output = {"M"};
  m.priors = {1.0};
  Eigen::VectorXd mean(6);
  mean << 0.1, 0.2, 2.0, 0.5, 0.5, 1.0;
  m.means = {mean};
  m.covariances = {Eigen::MatrixXd::Identity(5, 5)};
  formats::write_model(path, m);
}

TEST_F(FitRegress, InputsThatDoNotMatchTheModelAreRefused) {
  write_position_model(work("position.json"));
  expect_refused("manip-regress", "position.json -o reference.h5",
                 "position.json: the model conditions on 'x'; a time grid needs a model with input 't' (use "
                 "--inputs FILE)");
  formats::Trajectory no_x = demonstrations();
  for (auto& r : no_x.runs) r.x.reset();
  formats::write_trajectory(work("no-x.h5"), no_x);
  expect_refused("manip-regress", "position.json -o reference.h5 --inputs no-x.h5",
                 "no-x.h5: /runs/0000/x: missing channel (model position.json conditions on 'x')");
  formats::Trajectory wide = demonstrations();
  for (auto& r : wide.runs) r.x = Eigen::MatrixXd::Zero(kSteps, 3);
  formats::write_trajectory(work("wide.h5"), wide);
  expect_refused(
      "manip-regress", "position.json -o reference.h5 --inputs wide.h5",
      "wide.h5: /runs/0000/x: 3 columns, but model position.json conditions on 'x' of dimension 2");

  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 2").code, 0);
  expect_refused("manip-regress", "model.json position.json -o reference.h5",
                 "position.json: inputs (x) differ from those of model.json (t)");
  expect_refused("manip-regress", "model.json model.json -o reference.h5",
                 "model.json: predicts M as model.json does; two models must predict different channels");
}

TEST_F(FitRegress, PositionModelRegressesOverInputsFromAFile) {
  write_position_model(work("position.json"));
  const Result r = run("manip-regress", "position.json -o reference.h5 --inputs demos.h5 --summary json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err,
            "manip-regress: warning: a model file does not state its demonstrated input range "
            "(training.input_range); extrapolation is not checked\n");
  EXPECT_EQ(json::parse(r.out)["extrapolated_steps"], nullptr);
  const formats::Run profile = formats::read_trajectory(work("reference.h5")).runs.at(0);
  Eigen::Matrix2d mean;
  mean << 2.0, 0.5, 0.5, 1.0;
  EXPECT_TRUE(profile.M->at(7).isApprox(mean, 1e-12)) << "one component: GMR returns its output mean";
  EXPECT_EQ(profile.diagnostics.count("extrapolated"), 0u);
}

TEST_F(FitRegress, MissingFilesAreRefused) {
  expect_refused("manip-fit", "none.h5 -o model.json", "none.h5: no such file");
  expect_refused("manip-regress", "none.json -o reference.h5", "none.json: no such file");
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 2").code, 0);
  expect_refused("manip-regress", "model.json -o reference.h5 --inputs none.h5", "none.h5: no such file");
}

TEST_F(FitRegress, DemonstrationWithoutTheChannelIsRefused) {
  formats::Trajectory no_m = demonstrations();
  no_m.runs[2].M.reset();
  formats::write_trajectory(work("no-m.h5"), no_m);
  expect_refused("manip-fit", "no-m.h5 -o model.json",
                 "no-m.h5: /runs/0002/M: missing channel (--channel M needs it in every run)");
}

TEST_F(FitRegress, NonSpdDemonstrationIsRefused) {
  // The writer refuses a non-SPD M, so the test breaks one in place with h5py.
  const std::string script =
      "import h5py; f = h5py.File('demos.h5', 'r+'); f['runs/0001/M'][5] = [[1, 2], [2, 1]]";
  ASSERT_EQ(std::system(("cd '" + work().string() + "' && /usr/bin/python3 -c \"" + script + "\"").c_str()),
            0);
  expect_refused("manip-fit", "demos.h5 -o model.json",
                 "demos.h5: /runs/0001/M[5]: not symmetric positive definite");
}

TEST_F(FitRegress, OptionsAreChecked) {
  expect_refused("manip-fit", "demos.h5 -o model.json --K-range 4:2",
                 "--K-range: expected MIN:MAX with 1 <= MIN <= MAX, got '4:2'");
  expect_refused("manip-fit", "demos.h5 -o model.json --channel x --baseline cholesky",
                 "--baseline cholesky: models channel M, which --channel does not include");
  expect_refused("manip-fit", "demos.h5 -o - --channel x,M",
                 "-o -: several channels write several files; give a file name");
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 2").code, 0);
  expect_refused("manip-regress", "model.json -o reference.h5 --start 2 --stop 1",
                 "--stop 1.0 is before --start 2.0");
  // Not a number, or out of range: one short line (CLI11's own check printed its bound with 300 digits
  // and let nan through to "before --start null").
  expect_refused("manip-regress", "model.json -o reference.h5 --start nan --stop 1",
                 "--start: expected a finite number, got 'nan' (see --help)");
  expect_refused("manip-regress", "model.json -o reference.h5 --step -1",
                 "--step: expected a finite number > 0, got '-1' (see --help)");
  expect_refused("manip-fit", "demos.h5 -o m.json -K 0",
                 "--components: expected a finite number > 0, got '0' (see --help)");
  expect_refused("manip-fit", "demos.h5 -o m.json --tolerance nan",
                 "--tolerance: expected a finite number >= 0, got 'nan' (see --help)");
}

// A grid too large to hold is refused before anything is allocated, with the size it would take (it
// grew to 6.6 GB in 10 s): t, the extrapolated flag, M (4) and M_cov (9) per time, float64.
TEST_F(FitRegress, HugeGridsAreRefusedWithTheirSize) {
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 2").code, 0);
  expect_refused(
      "manip-regress", "model.json -o reference.h5 --count 1000000000",
      "--count 1000000000: 1000000000 time steps, more than 10^7 (the reference would hold 120 GB)");
  expect_refused("manip-regress", "model.json -o reference.h5 --step 1e-300",
                 "--step 1e-300: 2e+300 time steps, more than 10^7 (the reference would hold 2.4e+293 GB)");
}

// A model valid as a file whose ellipsoids double precision cannot regress is a failed computation (exit
// 1) named by model, step and time, not an invalid output file.
TEST_F(FitRegress, UnrepresentableRegressionIsAFailedComputation) {
  write("huge.json", R"json({"format": "manip-model", "version": 1,
    "factors": [{"name": "t", "kind": "euclidean", "dim": 1}, {"name": "M", "kind": "spd", "dim": 2}],
    "input": ["t"], "output": ["M"], "tangent_coordinates": ["t(1)", "M(1,1)", "M(2,2)", "sqrt2*M(1,2)"],
    "components": [{"prior": 0.5, "mean": {"t": [0.0], "M": [[1e300, 0.0], [0.0, 1e-300]]},
      "covariance": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
      {"prior": 0.5, "mean": {"t": [1.0], "M": [[1, 0], [0, 1]]},
      "covariance": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}],
    "training": {}, "log_likelihood": 0})json");
  const auto before = files();
  const Result r = run("manip-regress", "huge.json -o reference.h5 --start 0 --stop 1 --count 3 --quiet");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(r.err,
            "manip-regress: GMR of huge.json at grid step 0 (t = 0.0 s): the conditional M_cov is not "
            "finite and symmetric positive (semi-)definite; the model's ellipsoids may be too "
            "ill-conditioned for double precision\n");
  EXPECT_EQ(r.err.find("reference.h5"), std::string::npos) << r.err;
  EXPECT_EQ(files(), before);
}

// Progress only on a terminal (script(1) gives the tool a pseudo-terminal), counted in GMR queries up to
// the total; nothing in a pipe or with --quiet.
TEST_F(FitRegress, ProgressOnATerminalOnly) {
  if (std::system("script --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) is not installed";
  ASSERT_EQ(run("manip-fit", "demos.h5 -o model.json -K 2").code, 0);
  auto on_terminal = [&](const std::string& args) {
    const std::string command = "cd '" + work().string() + "' && script -qec \"" + MANIP_TOOLS_DIR +
                                "manip-regress model.json " + args + "\" /dev/null >tty.txt 2>&1 </dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    const std::string text = read_text(work("tty.txt"));
    fs::remove(work("tty.txt"));
    return text;
  };
  const std::string shown = on_terminal("-o a.h5 --count 20000");
  EXPECT_NE(shown.find("manip-regress: regressing 20000/20000 GMR queries"), std::string::npos) << shown;
  EXPECT_EQ(on_terminal("-o b.h5 --count 20000 --quiet"), "");
  const Result piped = run("manip-regress", "model.json -o c.h5 --count 20000");
  EXPECT_EQ(piped.code, 0);
  EXPECT_EQ(piped.err, "") << "no progress in a pipe";
}

TEST_F(FitRegress, ModelCanGoToStdout) {
  const Result r = run("manip-fit", "demos.h5 -o - -K 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(formats::parse_model(r.out, "stdout").priors.size(), 2u);
  EXPECT_EQ(files(), std::set<std::string>{"demos.h5"});
}

TEST_F(FitRegress, HelpStatesUnitsAndDefaults) {
  const Result fit = run("manip-fit", "--help");
  EXPECT_EQ(fit.code, 0);
  for (const char* text : {"-K,--components INT:POSITIVE=5", "--init TEXT:{time-bins,kmeans++}=time-bins",
                           "--regularization FLOAT:NONNEGATIVE=1e-08", "--max-iterations INT:NONNEGATIVE=200",
                           "--K-range MIN:MAX", "--baseline"}) {
    EXPECT_NE(fit.out.find(text), std::string::npos) << text << "\n" << fit.out;
  }
  const Result regress = run("manip-regress", "--help");
  EXPECT_EQ(regress.code, 0);
  for (const char* text :
       {"--start FLOAT", "First time of the grid, s", "--count", "default: 100", "--inputs FILE"}) {
    EXPECT_NE(regress.out.find(text), std::string::npos) << text << "\n" << regress.out;
  }
}

}  // namespace

#include "manip/formats/gmm_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "manip/error.hpp"
#include "manip/learning/gmr.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;
using test::Scratch;

// Points (t, M) along the geodesic between two 2x2 ellipsoids, with noise, for fit_gmm.
Eigen::MatrixXd geodesic_points(int n) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  Eigen::MatrixXd points(5, n);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    Eigen::Matrix2d m;
    m << 1.0 + 2.0 * t + noise(rng), 0.3 * t, 0.3 * t, 2.0 - t + noise(rng);
    points(0, i) = t;
    points.col(i).tail(4) = m.reshaped();
  }
  return points;
}

learning::Gmm fitted() {
  const spd::ProductManifold manifold({spd::Factor::euclidean(1), spd::Factor::spd(2)});
  learning::GmmFitOptions options;
  options.components = 3;
  return learning::fit_gmm(manifold, geodesic_points(40), options).model;
}

TEST(GmmModel, FileRoundTripKeepsTheMixtureAndItsRegression) {
  const Scratch scratch;
  const learning::Gmm model = fitted();
  const nlohmann::json training = {{"method", "gmm"}, {"components", 3}};
  write_model(scratch / "m.json", to_model_file(model, {"t", "M"}, {"t"}, {"M"}, training, -12.5));
  const GmmModel file = read_model(scratch / "m.json");
  EXPECT_EQ(file.factor_names, (std::vector<std::string>{"t", "M"}));
  EXPECT_EQ(file.input, (std::vector<std::string>{"t"}));
  EXPECT_EQ(file.output, (std::vector<std::string>{"M"}));
  EXPECT_EQ(file.training, training);
  EXPECT_EQ(file.log_likelihood, -12.5);

  const learning::Gmm back = from_model_file(file, "m.json");
  EXPECT_EQ(back.manifold.factors(), model.manifold.factors());
  ASSERT_EQ(back.components(), 3);
  EXPECT_TRUE(back.priors.isApprox(model.priors, 1e-15));
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(back.means[k], model.means[k]);
    EXPECT_EQ(back.covariances[k], model.covariances[k]);
  }
  learning::Gmr a(model, {0}), b(back, factor_indices(file, file.input, "m.json"));
  const Eigen::VectorXd t = Eigen::VectorXd::Constant(1, 0.37);
  EXPECT_TRUE(a.regress(t).mean.isApprox(b.regress(t).mean, 1e-14));
  EXPECT_TRUE(a.prediction().covariance.isApprox(b.prediction().covariance, 1e-12));
}

TEST(GmmModel, HandEditedPriorsAreRenormalised) {
  GmmModel file = to_model_file(fitted(), {"t", "M"}, {"t"}, {"M"}, nlohmann::json::object(), 0.0);
  file.priors = {0.3333334, 0.3333334, 0.3333334};
  const learning::Gmm model = from_model_file(file, "edited.json");
  EXPECT_NEAR(model.priors.sum(), 1.0, 1e-15);
  EXPECT_NEAR(model.priors(0), 1.0 / 3.0, 1e-15);
}

TEST(GmmModel, ZeroPriorCannotBeWritten) {
  learning::Gmm model = fitted();
  model.priors << 0.0, 0.5, 0.5;
  EXPECT_EQ(error_of<InvalidInput>([&] {
              to_model_file(model, {"t", "M"}, {"t"}, {"M"}, nlohmann::json::object(), 0.0);
            }),
            "model: /components/0/prior: expected a positive number");
}

TEST(GmmModel, WrongDimensionsAreRefusedNamingTheSource) {
  GmmModel file = to_model_file(fitted(), {"t", "M"}, {"t"}, {"M"}, nlohmann::json::object(), 0.0);
  file.factors[1] = spd::Factor::spd(3);
  EXPECT_EQ(error_of<InvalidInput>([&] { from_model_file(file, "edited.json"); }),
            "edited.json: /components/0/mean: expected 10 coordinates, got 5");
}

TEST(GmmModel, FactorIndicesFollowTheNames) {
  const GmmModel file = to_model_file(fitted(), {"t", "M"}, {"t"}, {"M"}, nlohmann::json::object(), 0.0);
  EXPECT_EQ(factor_indices(file, {"M", "t"}, "m.json"), (std::vector<int>{1, 0}));
  EXPECT_EQ(error_of<InvalidInput>([&] { factor_indices(file, {"x"}, "m.json"); }),
            "m.json: 'x' is not a factor name");
}

}  // namespace
}  // namespace manip::formats

// Properties of the fit over many data sets, long under the sanitizers (about 90 CPU s there, 1 s in
// Release): built into the Release tree's test_release by scripts/test.sh, not into the sanitizer tree
// (tests/CMakeLists.txt); the code they run is the one the other learning tests run under the sanitizers.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "learning_data.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::learning {
namespace {

using Eigen::MatrixXd;
using spd::Factor;
using spd::ProductManifold;

// From iteration `from` on (the end of the paper's EM phase), the log-likelihood never decreases.
void expect_non_decreasing(const std::vector<double>& ll, std::size_t from = 0) {
  ASSERT_GE(ll.size(), from + 1);
  for (std::size_t i = from + 1; i < ll.size(); ++i) {
    EXPECT_GE(ll[i], ll[i - 1] - 1e-10 * std::abs(ll[i - 1])) << "EM step " << i;
  }
}

// The default EM's second phase (generalised, overrelaxed EM from the paper's EM's result) never lowers
// the log-likelihood; the paper's EM alone can (PaperEm.DefaultEmNeverEndsBelowThePapersEm).
TEST(FitGmm, LogLikelihoodNeverDecreasesAfterThePapersEm) {
  std::mt19937 rng(5);
  const MatrixXd spd_points = testing::sample_mixture(testing::known_mixture(), 150, rng);
  const ProductManifold spd_m({Factor::euclidean(1), Factor::spd(2)});
  const MatrixXd demos = testing::ellipsoid_demos(4, 60, 3, rng);
  std::mt19937 rng_near_singular(5);  // nearly singular covariances: a regularised M-step could lower LL
  const MatrixXd near_singular = testing::ellipsoid_demos(4, 60, 3, rng_near_singular);
  const ProductManifold demo_m({Factor::euclidean(1), Factor::spd(3)});
  MatrixXd euclid = MatrixXd::Random(3, 400);
  euclid.row(2) = euclid.row(0).array().square() + 0.1 * euclid.row(1).array();
  const ProductManifold euclid_m({Factor::euclidean(1), Factor::euclidean(2)});
  GmmFitOptions options;
  options.tolerance = 1e-12;
  options.max_iterations = 2000;  // the paper's EM phase alone needs more than 200 on some of these
  for (int k : {2, 4, 6}) {
    options.components = k;
    for (GmmInit init : {GmmInit::TimeBins, GmmInit::KMeansPlusPlus}) {
      options.init = init;
      for (const auto& [m, x] : {std::pair{&spd_m, &spd_points},
                                 {&demo_m, &demos},
                                 {&demo_m, &near_singular},
                                 {&euclid_m, &euclid}}) {
        const GmmFitResult fit = fit_gmm(*m, *x, options);
        ASSERT_EQ(fit.log_likelihood.size(), static_cast<std::size_t>(fit.iterations) + 1);
        ASSERT_LT(fit.paper_iterations, fit.iterations) << "K " << k;
        expect_non_decreasing(fit.log_likelihood, static_cast<std::size_t>(fit.paper_iterations));
        EXPECT_NEAR(log_likelihood(fit.model, *x), fit.log_likelihood.back(),
                    1e-9 * std::abs(fit.log_likelihood.back()));
      }
    }
  }
}

// Ellipsoids of condition 1e6 to 2e8 at scales 1e-6 to 1e6: the covariance in the Mandel coordinates at an
// ill-conditioned mean is positive definite but not in double precision (the fit threw), and choices made
// on the scatter's Q lowered LL. The fit must give a valid model with a LL non-decreasing after the
// paper's EM.
TEST(FitGmm, FitsHighlyAnisotropicEllipsoidsAtAnyScale) {
  for (int d : {2, 3}) {
    const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
    for (double stretch : {1e6, 1e8}) {
      for (double scale : {1e-6, 1.0, 1e6}) {
        SCOPED_TRACE("d " + std::to_string(d) + ", stretch " + std::to_string(stretch) + ", scale " +
                     std::to_string(scale));
        const MatrixXd x = testing::stretched_demos(d, stretch, scale);
        std::optional<GmmFitResult> fit;
        ASSERT_NO_THROW(fit.emplace(fit_gmm(m, x)));
        EXPECT_NO_THROW(validate(fit->model));
        expect_non_decreasing(fit->log_likelihood, static_cast<std::size_t>(fit->paper_iterations));
        ASSERT_TRUE(std::isfinite(fit->log_likelihood.back()));
        EXPECT_NEAR(log_likelihood(fit->model, x), fit->log_likelihood.back(),
                    1e-9 * std::abs(fit->log_likelihood.back()));
      }
    }
  }
}

}  // namespace
}  // namespace manip::learning

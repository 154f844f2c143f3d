// Learning benchmarks (issue 4): fitting K = 5 on 4 demonstrations x 100 time steps of 2x2 and 3x3
// ellipsoids with time input, and one GMR query of a K = 5 model. Goals: fit < 5 ms, query < 5 us.

#include <benchmark/benchmark.h>

#include <random>

#include "../learning/learning_data.hpp"
#include "manip/learning/gmm.hpp"
#include "manip/learning/gmr.hpp"

namespace {

using manip::learning::fit_gmm;
using manip::learning::GmmFitOptions;
using manip::learning::Gmr;
using manip::spd::Factor;
using manip::spd::ProductManifold;

// Arguments: D, and 1 for the fast settings (LL tolerance 1e-4, one mean step per M-step) or 0 for the
// defaults with LL tolerance 1e-6 (K = 5, time-bin init, regularization 1e-8, up to 20 mean steps per
// M-step to mean_tolerance 1e-10). The em_iterations counter
// reports the EM iterations run; on the 2x2 data EM itself converges slowly (a Euclidean GMM on the same
// points needs about as many iterations), and many mean steps are rejected by the generalised-EM check
// (gmm.cpp).
void BM_FitTimeSpd(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  const bool fast = state.range(1) != 0;
  std::mt19937 rng(1);
  const Eigen::MatrixXd points = manip::testing::ellipsoid_demos(4, 100, d, rng);
  const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
  GmmFitOptions options;
  options.components = 5;
  options.tolerance = fast ? 1e-4 : 1e-6;
  if (fast) options.mean_max_iterations = 1;
  int iterations = 0;
  for (auto _ : state) {
    const auto fit = fit_gmm(m, points, options);
    iterations = fit.iterations;
    benchmark::DoNotOptimize(fit.model.priors.data());
  }
  state.counters["em_iterations"] = iterations;
}
BENCHMARK(BM_FitTimeSpd)->ArgsProduct({{2, 3}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_GmrQueryTimeSpd(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  std::mt19937 rng(1);
  const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
  GmmFitOptions options;
  options.components = 5;
  const auto fit = fit_gmm(m, manip::testing::ellipsoid_demos(4, 100, d, rng), options);
  Gmr gmr(fit.model, {0});
  Eigen::VectorXd t(1);
  int step = 0;
  for (auto _ : state) {
    t(0) = (step++ % 100) / 99.0;
    benchmark::DoNotOptimize(gmr.regress(t).mean.data());
  }
}
BENCHMARK(BM_GmrQueryTimeSpd)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

}  // namespace

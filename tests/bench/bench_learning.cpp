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

// Arguments: D, and the settings:
// 0: the library's defaults (K = 5, time-bin init, regularization 1e-8, each mean iterated to
//    mean_tolerance 1e-10 within at most 20 steps per M-step) with LL tolerance 1e-6;
// 1: those of the authors' MATLAB example of this fit (ManipulabilityLearning.m, 4 x 100 points, K = 5):
//    regularization 1e-4, 10 EM iterations of at most 10 mean steps each.
// The em_iterations counter reports the EM iterations run. On the 2x2 data with regularization 1e-8, plain
// EM creeps along a plateau for about 100 iterations; the default overrelaxed EM takes 28.
void BM_FitTimeSpd(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  std::mt19937 rng(1);
  const Eigen::MatrixXd points = manip::testing::ellipsoid_demos(4, 100, d, rng);
  const ProductManifold m({Factor::euclidean(1), Factor::spd(d)});
  GmmFitOptions options;
  options.components = 5;
  options.tolerance = 1e-6;
  if (state.range(1) == 1) {
    options.regularization = 1e-4;
    options.tolerance = 0.0;
    options.max_iterations = 10;
    options.mean_max_iterations = 10;
  }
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

// Log, Exp, distance and parallel transport on the SPD manifold for D = 2, 3, 6 (issue 2 goals:
// 2x2 Log/Exp under 100 ns, 6x6 under 2 us), and the symmetric eigensolver behind them alone, on the
// whitened matrix that Log decomposes.
#include <benchmark/benchmark.h>

#include <random>

#include "manip/spd/geometry.hpp"
#include "manip/spd/whitening.hpp"
#include "random_spd.hpp"

namespace {

using namespace manip;

struct Points {
  SymMatrix s, x, u;
  explicit Points(int d) {
    std::mt19937 rng(static_cast<unsigned>(d));
    s = testing::random_spd(rng, d, 100.0);
    x = testing::random_spd(rng, d, 100.0);
    u = testing::random_symmetric(rng, d);
  }
};

void BM_Log(benchmark::State& state) {
  const Points p(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(spd::log(p.s, p.x));
}
void BM_Exp(benchmark::State& state) {
  const Points p(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(spd::exp(p.s, p.u));
}
void BM_Distance(benchmark::State& state) {
  const Points p(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(spd::distance(p.s, p.x));
}
void BM_Transport(benchmark::State& state) {
  const Points p(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(spd::transport(p.s, p.x, p.u));
}

template <int N>
void BM_Eigen(benchmark::State& state) {
  const Points p(N);
  const spd::detail::Whitener<N> whitener(p.s, "s");
  const spd::detail::Square<N> y = whitener.whiten(p.x);
  for (auto _ : state) benchmark::DoNotOptimize(spd::detail::eigen<N>(y));
}

BENCHMARK(BM_Eigen<3>);
BENCHMARK(BM_Eigen<6>);
BENCHMARK(BM_Log)->Arg(2)->Arg(3)->Arg(6);
BENCHMARK(BM_Exp)->Arg(2)->Arg(3)->Arg(6);
BENCHMARK(BM_Distance)->Arg(2)->Arg(3)->Arg(6);
BENCHMARK(BM_Transport)->Arg(2)->Arg(3)->Arg(6);

}  // namespace

// Batch throughput of manip-track: 10,000 runs x 100 control steps of the 4-DoF planar arm (links of 4),
// geometric controller in the nullspace of holding the initial tip position (Eq:ManipTrackSecTask), fixed
// target ellipsoid (that of q_d), through the code manip-track runs (tools/common: resolve, simulate_all
// on TBB). "Simulate" reports runs/s for 1 thread and for all cores (wall clock: the batch is parallel);
// "Write" the cost of turning the results into a trajectory file and writing it (HDF5) in format version
// 1 (a group per run), 2 (stacked /batch datasets) and 2 compressed (shuffle + deflate); "EndToEnd" what
// manip-track does for the batch, simulate on all cores and write the file (version 2, compressed or not),
// with the file's size in MB.

#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "common/tool.hpp"
#include "common/track_config.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

constexpr int kRuns = 10000;
constexpr int kSteps = 100;

// The task as manip-track's flags would give it; q0 seeded around a non-singular configuration.
manip::tool::TrackProblem batch_problem() {
  manip::tool::TrackOptions o;
  o.robot = "planar:n=4;length=4";
  o.target_q = "-0.3,1.2,0.5,-0.6";
  o.hold_position = true;
  o.controller = "geometric";
  o.priority = "nullspace";
  o.dt = 0.01;
  o.steps = kSteps;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const double base[4] = {0.4, 0.6, -0.8, 0.9};
  for (int i = 0; i < kRuns; ++i) {
    std::string q;
    for (int j = 0; j < 4; ++j) {
      if (j > 0) q += ',';
      q += std::to_string(base[j] + u(rng));
    }
    o.q0.push_back(q);
  }
  manip::tool::ToolContext ctx("bench_track_batch", "bench_track_batch", true, false);
  return manip::tool::resolve(o, ctx);
}

const manip::tool::TrackProblem& problem() {
  static const manip::tool::TrackProblem p = batch_problem();
  return p;
}

void Simulate(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto results = manip::tool::simulate_all(problem(), threads);
    benchmark::DoNotOptimize(results.data());
  }
  state.counters["runs/s"] = benchmark::Counter(kRuns, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["steps/s"] =
      benchmark::Counter(double(kRuns) * kSteps, benchmark::Counter::kIsIterationInvariantRate);
}
// 1 thread, then 0 = all cores.
BENCHMARK(Simulate)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

std::filesystem::path bench_file() {
  return std::filesystem::temp_directory_path() / ("bench_track_batch-" + std::to_string(::getpid()) + ".h5");
}

// Arguments: format version, compression (0/1).
manip::formats::WriteOptions write_options(const benchmark::State& state) {
  return {static_cast<int>(state.range(0)), state.range(1) != 0};
}

void Write(benchmark::State& state) {
  const auto results = manip::tool::simulate_all(problem(), 0);
  const std::filesystem::path path = bench_file();
  for (auto _ : state) {
    manip::formats::write_trajectory(
        path, manip::tool::to_trajectory(problem(), results, "bench", path.string()), write_options(state));
  }
  state.counters["runs/s"] = benchmark::Counter(kRuns, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
}
BENCHMARK(Write)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

void EndToEnd(benchmark::State& state) {
  problem();  // resolving the 10,000 cases (parsing the flags) is not timed
  const std::filesystem::path path = bench_file();
  for (auto _ : state) {
    const auto results = manip::tool::simulate_all(problem(), 0);
    manip::formats::write_trajectory(
        path, manip::tool::to_trajectory(problem(), results, "bench", path.string()), write_options(state));
  }
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
}
BENCHMARK(EndToEnd)
    ->Args({2, 0})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

}  // namespace

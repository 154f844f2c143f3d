#pragma once
// A peer in the same run (GUIDE section 7): the benchmark NAME<suffix> (e.g. BM_FkJacobian_Panda_Kdl) times
// a peer of NAME. After the run, one line per pair present prints the peer's CPU time over ours, from the
// median aggregate when repetitions were asked for (--benchmark_repetitions=3), else from the single run.
// The console output gets the lines; --benchmark_out files are written as usual, without them.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace manip::bench {

class PeerRatioReporter final : public benchmark::ConsoleReporter {
 public:
  /// Colours only on a terminal (the library's --benchmark_color does not reach a reporter of our own).
  explicit PeerRatioReporter(std::vector<std::string> suffixes)
      : ConsoleReporter(isatty(fileno(stdout)) ? OO_Defaults : OO_Tabular), suffixes_(std::move(suffixes)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const double seconds = run.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      std::string name = run.run_name.function_name;
      if (!run.run_name.args.empty()) name += "/" + run.run_name.args;
      if (run.run_type == Run::RT_Iteration)
        single_[name] = seconds;
      else if (run.aggregate_name == "median")
        median_[name] = seconds;
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::map<std::string, double> cpu = single_;
    for (const auto& [name, seconds] : median_) cpu[name] = seconds;
    for (const auto& [name, peer] : cpu)
      for (const std::string& suffix : suffixes_) {
        if (name.size() <= suffix.size() ||
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
          continue;
        const auto ours = cpu.find(name.substr(0, name.size() - suffix.size()));
        if (ours == cpu.end()) continue;
        char line[256];
        std::snprintf(line, sizeof line, "peer ratio %s / %s: %.2f (%.3g us / %.3g us)\n", name.c_str(),
                      ours->first.c_str(), peer / ours->second, peer * 1e6, ours->second * 1e6);
        GetOutputStream() << line;
      }
    GetOutputStream().flush();
  }

 private:
  std::vector<std::string> suffixes_;
  std::map<std::string, double> single_, median_;
};

/// main() of a benchmark program with peers named NAME<suffix>.
inline int run_with_peer_ratios(int argc, char** argv, std::vector<std::string> suffixes) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  PeerRatioReporter reporter(std::move(suffixes));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace manip::bench

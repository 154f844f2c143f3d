#pragma once
// manip-track --task: the cases of a scenario (lib/manip/control/scenario.hpp) simulated on all cores, and
// their trajectory file (formats/README.md, "Runs of a task stack").

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/tool.hpp"
#include "manip/control/scenario.hpp"
#include "manip/formats/shard.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace manip::tool {

/// Simulates the cases `cases` of the scenario (default: all) on `threads` threads (0: all cores);
/// results in case order, independent of the thread count. The first failing case is rethrown, prefixed
/// "run <i>: " with its index in the scenario.
std::vector<control::StackTrajectory> simulate_cases(const control::Scenario& scenario, int threads,
                                                     const ToolContext& ctx,
                                                     std::optional<formats::CaseRange> cases = {});

/// The scenario with every manipulability task's formulation set to `formulation` (and its gain to the
/// scalar `gain_M` when given) and every position and relative-position task's gain to the scalar
/// `gain_x` when given: one controller of manip-compare --task --controllers. Validated.
control::Scenario with_controller(control::Scenario scenario, control::Formulation formulation,
                                  std::optional<double> gain_M, std::optional<double> gain_x);

/// One run per case: t, q, every task's value (and ellipsoids) under /tasks/<name>, the diagnostics
/// error.<name> per task, joint_speed, step_change, limited; the standard channels x and M hold the first
/// position task's value and the first manipulability task's ellipsoids, and the diagnostics
/// position_error and distance their errors, so that manip-compare and manip-fit read the file as any
/// other.
formats::Trajectory stack_trajectory(const control::Scenario& scenario,
                                     const std::vector<control::StackTrajectory>& results,
                                     const std::string& robot_name, const std::string& command);

/// Per run: initial and final error of every task, maximal joint speed and step change.
nlohmann::json stack_summary(const control::Scenario& scenario, const control::StackTrajectory& result);

}  // namespace manip::tool

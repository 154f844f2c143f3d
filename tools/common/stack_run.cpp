#include "common/stack_run.hpp"

#include "common/track_config.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <exception>

#include "manip/error.hpp"

namespace manip::tool {

std::vector<control::StackTrajectory> simulate_cases(const control::Scenario& scenario, int threads,
                                                     const ToolContext& ctx,
                                                     std::optional<formats::CaseRange> cases) {
  const std::size_t first = cases ? cases->begin : 0;
  const std::size_t count = cases ? cases->size() : scenario.q0.size();
  std::vector<control::StackTrajectory> results(count);
  std::vector<std::exception_ptr> errors(count);
  Progress progress(ctx, "simulating", count, "runs");
  const int parallelism = threads > 0 ? threads : tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(parallelism));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        try {
                          results[i] = scenario.simulate(first + i);
                        } catch (...) {
                          errors[i] = std::current_exception();
                        }
                        progress.advance();
                      }
                    });
  control::rethrow_first(errors, first);
  return results;
}

control::Scenario with_controller(control::Scenario scenario, control::Formulation formulation,
                                  std::optional<double> gain_M, std::optional<double> gain_x) {
  using Kind = control::TaskSpec::Kind;
  const auto set_gain = [](control::TaskSpec& t, double k) {
    t.gain = control::GainSpec{};
    t.gain.scalar = k;
    t.reference.gains.clear();  // a precision gain's per-sample matrices
  };
  for (control::TaskSpec& t : scenario.tasks) {
    if (t.kind == Kind::Manipulability) {
      t.formulation = formulation;
      if (gain_M) set_gain(t, *gain_M);
    }
    if (gain_x && (t.kind == Kind::Position || t.kind == Kind::RelativePosition)) set_gain(t, *gain_x);
  }
  scenario.validate();
  return scenario;
}

formats::Trajectory stack_trajectory(const control::Scenario& scenario,
                                     const std::vector<control::StackTrajectory>& results,
                                     const std::string& robot_name, const std::string& command) {
  using Kind = control::TaskSpec::Kind;
  const Robot& robot = *scenario.robot;
  formats::Trajectory out;
  out.meta.robot = robot_name;
  out.meta.units = "SI";
  out.meta.command = command;
  for (int j = 0; j < robot.num_joints(); ++j)
    out.meta.joint_names.push_back(robot.body(robot.joint_body(j)).joint_name);
  int first_position = -1, first_manipulability = -1;
  for (std::size_t i = 0; i < scenario.tasks.size(); ++i) {
    const Kind kind = scenario.tasks[i].kind;
    if (first_position < 0 && (kind == Kind::Position || kind == Kind::RelativePosition))
      first_position = static_cast<int>(i);
    if (first_manipulability < 0 && kind == Kind::Manipulability) first_manipulability = static_cast<int>(i);
  }
  for (const control::StackTrajectory& r : results) {
    formats::Run run;
    run.t = r.t;
    run.q = r.q.transpose();
    for (std::size_t i = 0; i < scenario.tasks.size(); ++i) {
      const std::string& name = scenario.tasks[i].name;
      formats::TaskChannels& channels = run.tasks[name];
      channels.value = r.value[i].transpose();
      if (!r.M[i].empty()) channels.M.emplace(r.M[i]);
      run.diagnostics["error." + name] = r.error[i];
    }
    if (first_position >= 0) {
      run.x = run.tasks[scenario.tasks[static_cast<std::size_t>(first_position)].name].value;
      run.diagnostics["position_error"] = r.error[static_cast<std::size_t>(first_position)];
    }
    if (first_manipulability >= 0) {
      run.M = r.M[static_cast<std::size_t>(first_manipulability)];
      run.diagnostics["distance"] = r.error[static_cast<std::size_t>(first_manipulability)];
    }
    run.diagnostics["joint_speed"] = r.joint_speed;
    run.diagnostics["step_change"] = r.step_change;
    run.diagnostics["limited"] = r.limited.cast<double>();
    out.runs.push_back(std::move(run));
  }
  return out;
}

nlohmann::json stack_summary(const control::Scenario& scenario, const control::StackTrajectory& r) {
  nlohmann::json tasks = nlohmann::json::object();
  for (std::size_t i = 0; i < scenario.tasks.size(); ++i) {
    const Eigen::VectorXd& e = r.error[i];
    tasks[scenario.tasks[i].name] = {
        {"initial_error", e(0)}, {"final_error", e(e.size() - 1)}, {"max_error", e.maxCoeff()}};
  }
  return {{"tasks", tasks},
          {"max_joint_speed", r.joint_speed.maxCoeff()},
          {"max_step_change", r.step_change.maxCoeff()}};
}

}  // namespace manip::tool

#include "manip/formats/channel.hpp"

#include <utility>

#include "manip/error.hpp"
#include "manip/spd/mandel.hpp"

namespace manip::formats {

ChannelName parse_channel(const std::string& name, const std::string& where) {
  if (name == "x") return {name, ChannelName::Kind::Euclidean, {}};
  if (name == "M") return {name, ChannelName::Kind::Spd, {}};
  constexpr std::string_view prefix = "tasks/";
  const auto last = name.rfind('/');
  if (name.starts_with(prefix) && last != std::string::npos && last > prefix.size()) {
    const std::string task = name.substr(prefix.size(), last - prefix.size());
    const std::string member = name.substr(last + 1);
    if (task.find('/') == std::string::npos && task != "." && task != "..") {
      if (member == "value") return {name, ChannelName::Kind::Euclidean, task};
      if (member == "M") return {name, ChannelName::Kind::Spd, task};
    }
  }
  throw InvalidInput(where + ": unknown channel '" + name +
                     "' (expected x, M, tasks/NAME/value or tasks/NAME/M)");
}

namespace {

const TaskChannels* task_of(const Run& run, const ChannelName& channel) {
  const auto it = run.tasks.find(channel.task);
  return it == run.tasks.end() ? nullptr : &it->second;
}

}  // namespace

const Eigen::MatrixXd* euclidean_channel(const Run& run, const ChannelName& channel) {
  if (channel.kind != ChannelName::Kind::Euclidean) return nullptr;
  if (channel.task.empty()) return run.x ? &*run.x : nullptr;
  const TaskChannels* task = task_of(run, channel);
  return task ? &task->value : nullptr;
}

const std::vector<SymMatrix>* spd_channel(const Run& run, const ChannelName& channel) {
  if (channel.kind != ChannelName::Kind::Spd) return nullptr;
  if (channel.task.empty()) return run.M ? &*run.M : nullptr;
  const TaskChannels* task = task_of(run, channel);
  return task && task->M ? &*task->M : nullptr;
}

const std::vector<MandelMatrix>* spd_covariance(const Run& run, const ChannelName& channel) {
  if (channel.kind != ChannelName::Kind::Spd) return nullptr;
  if (channel.task.empty()) return run.M_cov ? &*run.M_cov : nullptr;
  const TaskChannels* task = task_of(run, channel);
  return task && task->M_cov ? &*task->M_cov : nullptr;
}

void set_euclidean_channel(Run& run, const ChannelName& channel, Eigen::MatrixXd values,
                           std::optional<std::vector<Eigen::MatrixXd>> covariances) {
  if (channel.task.empty()) {
    run.x = std::move(values);
    run.x_cov = std::move(covariances);
    return;
  }
  TaskChannels& task = run.tasks[channel.task];
  task.value = std::move(values);
  task.value_cov = std::move(covariances);
}

void set_spd_channel(Run& run, const ChannelName& channel, std::vector<SymMatrix> ellipsoids,
                     std::optional<std::vector<MandelMatrix>> covariances) {
  if (channel.task.empty()) {
    run.M = std::move(ellipsoids);
    run.M_cov = std::move(covariances);
    return;
  }
  TaskChannels& task = run.tasks[channel.task];
  const Eigen::Index size =
      ellipsoids.empty() ? 0 : mandel::size(static_cast<int>(ellipsoids.front().rows()));
  task.value.resize(static_cast<Eigen::Index>(ellipsoids.size()), size);
  for (std::size_t k = 0; k < ellipsoids.size(); ++k)
    task.value.row(static_cast<Eigen::Index>(k)) = mandel::vec(ellipsoids[k]).transpose();
  task.M = std::move(ellipsoids);
  task.M_cov = std::move(covariances);
}

std::string channels_of(const Run& run) {
  std::string names;
  const auto add = [&](const std::string& name) { names += (names.empty() ? "" : ", ") + name; };
  if (run.x) add("x");
  if (run.M) add("M");
  for (const auto& [name, task] : run.tasks) {
    add("tasks/" + name + "/value");
    if (task.M) add("tasks/" + name + "/M");
  }
  return names.empty() ? "none" : names;
}

}  // namespace manip::formats

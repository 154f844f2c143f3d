#pragma once
// Channels of a trajectory file's run by name (formats/README.md, "Channel names"): the one home of how
// "x", "M", "tasks/dx/value" or "tasks/system/M" maps to a run's data and its covariance. manip-fit models
// a channel against time, manip-regress writes it back, a task file's reference reads it.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "manip/formats/trajectory_file.hpp"

namespace manip::formats {

/// A channel name: x or tasks/NAME/value (Euclidean, N x m), M or tasks/NAME/M (SPD, N x D x D).
struct ChannelName {
  enum class Kind { Euclidean, Spd };
  std::string name;  ///< as written, e.g. "tasks/dx/value"
  Kind kind = Kind::Euclidean;
  std::string task;  ///< NAME of a task's channel; empty for x and M
};

/// Parses `name`; throws InvalidInput "<where>: unknown channel '<name>' (expected x, M, tasks/NAME/value
/// or tasks/NAME/M)", NAME as a task name (letters, digits, '_', '.', '-').
ChannelName parse_channel(const std::string& name, const std::string& where);

/// The rows of a Euclidean channel in `run` (N x m), or nullptr when the run does not hold it.
const Eigen::MatrixXd* euclidean_channel(const Run& run, const ChannelName& channel);
/// The ellipsoids of an SPD channel in `run`, or nullptr when the run does not hold it.
const std::vector<SymMatrix>* spd_channel(const Run& run, const ChannelName& channel);
/// The Mandel covariances of an SPD channel (M_cov, tasks/NAME/M_cov), or nullptr.
const std::vector<MandelMatrix>* spd_covariance(const Run& run, const ChannelName& channel);

/// Stores a Euclidean channel and its covariances (x, x_cov; tasks/NAME/value, value_cov).
void set_euclidean_channel(Run& run, const ChannelName& channel, Eigen::MatrixXd values,
                           std::optional<std::vector<Eigen::MatrixXd>> covariances);
/// Stores an SPD channel and its covariances (M, M_cov; tasks/NAME/M, M_cov). A task's value becomes
/// vec(M) in Mandel coordinates, as the format defines the value of a manipulability task.
void set_spd_channel(Run& run, const ChannelName& channel, std::vector<SymMatrix> ellipsoids,
                     std::optional<std::vector<MandelMatrix>> covariances);

/// The channels `run` holds that parse_channel names ("x, M, tasks/dx/value"), "none" without any; for
/// messages.
std::string channels_of(const Run& run);

}  // namespace manip::formats

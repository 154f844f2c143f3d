#pragma once
// Trajectory files (formats/README.md, "Trajectory file"): one HDF5 layout for demonstrations, reference
// profiles and tracking results (GUIDE section 2). A file holds runs; a run holds the time vector t and any
// of the optional channels below, stored row-major with the time index first (N x ...), as h5py and MATLAB
// read them. Version 1 stores each run as a group /runs/0000, /runs/0001, ...; version 2 stores runs of one
// shape (equal length, the same channels) stacked, /batch/<channel> of shape runs x N x ..., chunked along
// the runs and optionally compressed (deflate and shuffle). Both read into the same Trajectory.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "manip/formats/atomic_file.hpp"
#include "manip/formats/shard.hpp"
#include "manip/spd/types.hpp"

namespace manip::formats {

inline constexpr const char* kTrajectoryFormat = "manip-trajectory";
/// The versions this build reads and writes: 1 (a group per run) and 2 (stacked runs, /batch).
inline constexpr int kTrajectoryVersion = 1;
inline constexpr int kTrajectoryBatchVersion = 2;

/// Attributes of a file or of one run; an empty field is absent from the file. A run's non-empty fields
/// override the file's.
struct Metadata {
  std::string robot;                     ///< robot model (name or URDF path)
  std::string tip;                       ///< tip link whose manipulability is described
  std::string manipulability;            ///< ellipsoid type: "velocity", "force" or "dynamic"
  std::vector<int> task_rows;            ///< rows of the 6-row Jacobian used (0-2 linear, 3-5 angular)
  std::string units;                     ///< unit system, "SI" (README: s, rad or m, m)
  std::string command;                   ///< command line that produced the file or run
  std::vector<std::string> joint_names;  ///< names of the columns of q
  std::string label;                     ///< a run's name for people, e.g. "case 0003"
  std::string settings;                  ///< a run's resolved settings, a JSON object's text
  bool operator==(const Metadata&) const = default;
};

/// The named channels of one task of a stack (manip-track --task): its value over time (N x m: positions,
/// a quaternion w, x, y, z, vec(M) in Mandel coordinates, q_S) and, for a manipulability task, its
/// ellipsoids. The task's error over time is the diagnostic "error.<name>". A reference profile
/// (manip-regress) adds the covariances of the regressed channel.
struct TaskChannels {
  Eigen::MatrixXd value;                                  ///< N x m
  std::optional<std::vector<SymMatrix>> M;                ///< N matrices D x D, SPD
  std::optional<std::vector<Eigen::MatrixXd>> value_cov;  ///< N covariances m x m of value
  std::optional<std::vector<MandelMatrix>> M_cov;         ///< N covariances D~ x D~ of M, Mandel (needs M)
  bool operator==(const TaskChannels&) const = default;
};

/// One time series. Every channel present has N = t.size() entries along its first axis.
struct Run {
  Metadata meta;
  Eigen::VectorXd t;                                   ///< N, seconds, strictly increasing
  std::optional<Eigen::MatrixXd> q;                    ///< N x n joint positions (rad or m)
  std::optional<Eigen::MatrixXd> x;                    ///< N x d task positions (m)
  std::optional<std::vector<SymMatrix>> M;             ///< N matrices D x D, SPD (manipulability)
  std::optional<std::vector<Eigen::MatrixXd>> x_cov;   ///< N covariances d x d of x (needs x)
  std::optional<std::vector<MandelMatrix>> M_cov;      ///< N covariances D~ x D~ of M, Mandel (needs M)
  std::optional<SymMatrix> M_target;                   ///< fixed target ellipsoid D x D, SPD (as M's D)
  std::optional<Eigen::VectorXd> x_target;             ///< fixed target tip position d (as x's d), m
  std::map<std::string, Eigen::VectorXd> diagnostics;  ///< named per-step values, each of length N
  std::map<std::string, TaskChannels> tasks;           ///< per task of a stack, by task name
};

struct Trajectory {
  Metadata meta;
  std::vector<Run> runs;  ///< at least one
  /// Set in a shard file (--shard K/N): runs holds the cases shard_range(shard->cases, shard->shard) of
  /// the batch, named by their case index (/runs/<begin>, ...) instead of from 0000.
  std::optional<ShardInfo> shard;
  /// The format version of the file read (read_trajectory); the writer takes WriteOptions instead.
  int version = kTrajectoryVersion;
};

/// The time step of a uniform time grid t (0 for a single sample); throws FileError "<where>: uneven time
/// steps ..." naming the first step that differs from t[1] - t[0] by more than 1e-9 relative. The tools
/// follow a reference sample by sample at a fixed control period, so an uneven grid is refused, never
/// re-timed (issue 18.3).
double uniform_time_step(const Eigen::VectorXd& t, const std::string& where);

/// The unit of a channel or diagnostic as the `units` attribute of its dataset states it (README), e.g.
/// "s" for t; empty for a diagnostic name the format does not define.
std::string dataset_units(const std::string& name);

/// Throws InvalidInput naming `source`, the dataset and the index of the first violation of the format's
/// rules (README): shapes, finite values, SPD M, symmetric PSD covariances, increasing time.
void validate(const Trajectory& trajectory, const std::string& source);

/// Reads and validates a trajectory file; throws FileError naming file, dataset, index and expectation.
Trajectory read_trajectory(const std::filesystem::path& path);

/// How to write a trajectory file. Version 2 writes the batch layout when batch_layout_fits(), else a
/// version 1 file (its `version` attribute says which); `compress` (version 2 only) applies HDF5's shuffle
/// and deflate filters (level 1) to the stacked datasets, its chunks compressed on all cores.
struct WriteOptions {
  int version = kTrajectoryVersion;
  bool compress = false;
};

/// Whether version 2's batch layout holds these runs: all of equal length with the same channels,
/// diagnostics and tasks of the same shapes, and no run-level task_rows or joint_names.
bool batch_layout_fits(const Trajectory& trajectory);

/// Validates (InvalidInput) and writes `trajectory` into out.temp_path(); the caller commits.
void write_trajectory(const AtomicFile& out, const Trajectory& trajectory, const WriteOptions& options = {});
/// Validates and writes `trajectory` to `path` atomically.
void write_trajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                      const WriteOptions& options = {});

}  // namespace manip::formats

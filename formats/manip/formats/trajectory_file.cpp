#include "manip/formats/trajectory_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "manip/error.hpp"
#include "manip/formats/hdf5_util.hpp"
#include "manip/formats/validation.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::formats {

namespace {

using h5::Handle;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Problem = std::optional<std::string>;

const std::set<std::string> kChannels = {"t",     "q",        "x",        "M",           "x_cov",
                                         "M_cov", "M_target", "x_target", "diagnostics", "tasks"};
const std::set<std::string> kTaskChannels = {"value", "M", "value_cov", "M_cov"};

// The `units` attribute of each dataset the format defines (README), the one home of these strings.
const std::map<std::string, std::string> kUnits = {
    {"t", "s"},
    {"q", "rad or m (revolute or prismatic joint)"},
    {"x", "m"},
    {"x_cov", "m^2"},
    {"M", "of the ellipsoid type in attribute 'manipulability', from the Jacobian in SI units"},
    {"M_cov", "squared units of M, Mandel coordinates"},
    {"M_target", "as M"},
    {"x_target", "m"},
    {"distance", "1 (affine-invariant distance)"},
    {"position_error", "m"},
    {"joint_speed", "rad/s or m/s"},
    {"step_change", "rad or m"},
    {"limited", "1 (flag)"},
    {"step_time", "s"},
    {"extrapolated", "1 (flag)"}};

std::string run_name(std::size_t i) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%04zu", i);
  return buffer;
}

std::string at(std::string_view path, Eigen::Index i) {
  return std::string(path) + "[" + std::to_string(i) + "]";
}

Problem rows_problem(const std::string& path, Eigen::Index rows, Eigen::Index n) {
  if (rows == n) return std::nullopt;
  return path + ": shape mismatch: " + std::to_string(rows) + " time steps, but t has " + std::to_string(n);
}

Problem matrix_rows_problem(const std::string& path, const Eigen::MatrixXd& m, Eigen::Index n) {
  if (auto p = rows_problem(path, m.rows(), n)) return p;
  if (m.cols() < 1) return path + ": expected at least one column";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (!m.row(i).allFinite()) return at(path, i) + ": expected finite values";
  }
  return std::nullopt;
}

// Checks a sequence of N matrices of size `size` x `size` with the predicate `ok` (described by `what`).
template <class Matrix, class Predicate>
Problem matrices_problem(const std::string& path, const std::vector<Matrix>& ms, Eigen::Index n,
                         Eigen::Index size, Predicate ok, const char* what) {
  if (auto p = rows_problem(path, static_cast<Eigen::Index>(ms.size()), n)) return p;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const auto& m = ms[i];
    const auto index = static_cast<Eigen::Index>(i);
    if (m.rows() != size || m.cols() != size) {
      return at(path, index) + ": expected " + std::to_string(size) + " x " + std::to_string(size) +
             ", got " + std::to_string(m.rows()) + " x " + std::to_string(m.cols());
    }
    if (!m.allFinite()) return at(path, index) + ": expected finite values";
    if (!ok(m)) return at(path, index) + ": " + what;
  }
  return std::nullopt;
}

Problem metadata_problem(const std::string& path, const Metadata& meta) {
  std::set<int> rows;
  for (const int r : meta.task_rows) {
    if (r < 0 || r > 5 || !rows.insert(r).second) {
      return path + ": attribute 'task_rows': expected distinct rows in 0..5";
    }
  }
  std::set<std::string> names;
  for (const auto& name : meta.joint_names) {
    if (name.empty() || !names.insert(name).second) {
      return path + ": attribute 'joint_names': expected distinct non-empty names";
    }
  }
  return std::nullopt;
}

Problem run_problem(const std::string& path, const Run& run, const Metadata& file_meta) {
  if (auto p = metadata_problem(path, run.meta)) return p;
  const Eigen::Index n = run.t.size();
  if (n < 1) return path + "/t: expected at least one time step";
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(run.t(i))) return at(path + "/t", i) + ": expected a finite number";
    if (i > 0 && !(run.t(i) > run.t(i - 1))) {
      return at(path + "/t", i) + ": time not strictly increasing (" + number_text(run.t(i - 1)) + " then " +
             number_text(run.t(i)) + ")";
    }
  }
  if (run.q) {
    if (auto p = matrix_rows_problem(path + "/q", *run.q, n)) return p;
    const auto& names = run.meta.joint_names.empty() ? file_meta.joint_names : run.meta.joint_names;
    if (!names.empty() && static_cast<Eigen::Index>(names.size()) != run.q->cols()) {
      return path + "/q: " + std::to_string(run.q->cols()) + " columns, but " + std::to_string(names.size()) +
             " joint_names";
    }
  }
  if (run.x) {
    if (auto p = matrix_rows_problem(path + "/x", *run.x, n)) return p;
  }
  if (run.M) {
    const Eigen::Index dim = run.M->empty() ? 0 : run.M->front().rows();
    if (!run.M->empty() && (dim < 1 || dim > kMaxSpdDim))
      return path + "/M: expected D x D matrices, 1 <= D <= 6";
    auto spd = [](const SymMatrix& m) { return spd::is_spd(m); };
    if (auto p = matrices_problem(path + "/M", *run.M, n, dim, spd, "not symmetric positive definite"))
      return p;
  }
  if (run.M_target) {
    const Eigen::Index dim = run.M_target->rows();
    if (dim < 1 || dim > kMaxSpdDim || run.M_target->cols() != dim)
      return path + "/M_target: expected a D x D matrix, 1 <= D <= 6";
    if (run.M && run.M->front().rows() != dim)
      return path + "/M_target: " + std::to_string(dim) + " x " + std::to_string(dim) + ", but M is " +
             std::to_string(run.M->front().rows()) + " x " + std::to_string(run.M->front().rows());
    if (!run.M_target->allFinite() || !spd::is_spd(*run.M_target))
      return path + "/M_target: not symmetric positive definite";
  }
  if (run.x_target) {
    if (run.x_target->size() < 1) return path + "/x_target: expected at least one coordinate";
    if (run.x && run.x->cols() != run.x_target->size())
      return path + "/x_target: " + std::to_string(run.x_target->size()) + " coordinates, but x has " +
             std::to_string(run.x->cols());
    if (!run.x_target->allFinite()) return path + "/x_target: expected finite values";
  }
  auto covariance = [](const auto& m) { return is_covariance(m); };
  const char* not_covariance = "not a symmetric positive semi-definite covariance";
  if (run.x_cov) {
    if (!run.x) return path + "/x: missing required channel (x_cov needs x)";
    if (auto p =
            matrices_problem(path + "/x_cov", *run.x_cov, n, run.x->cols(), covariance, not_covariance)) {
      return p;
    }
  }
  if (run.M_cov) {
    if (!run.M) return path + "/M: missing required channel (M_cov needs M)";
    const Eigen::Index dim = run.M->front().rows();
    if (auto p = matrices_problem(path + "/M_cov", *run.M_cov, n, dim * (dim + 1) / 2, covariance,
                                  not_covariance)) {
      return p;
    }
  }
  for (const auto& [name, values] : run.diagnostics) {
    const std::string where = path + "/diagnostics/" + name;
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      return where + ": expected a diagnostic name without '/'";
    }
    if (auto p = rows_problem(where, values.size(), n)) return p;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!std::isfinite(values(i))) return at(where, i) + ": expected a finite number";
    }
  }
  for (const auto& [name, task] : run.tasks) {
    const std::string where = path + "/tasks/" + name;
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      return where + ": expected a task name without '/'";
    if (auto p = matrix_rows_problem(where + "/value", task.value, n)) return p;
    if (task.M) {
      const Eigen::Index dim = task.M->empty() ? 0 : task.M->front().rows();
      auto spd = [](const SymMatrix& m) { return spd::is_spd(m); };
      if (auto p = matrices_problem(where + "/M", *task.M, n, dim, spd, "not symmetric positive definite"))
        return p;
    }
    if (task.value_cov) {
      if (auto p = matrices_problem(where + "/value_cov", *task.value_cov, n, task.value.cols(), covariance,
                                    not_covariance))
        return p;
    }
    if (task.M_cov) {
      if (!task.M) return where + "/M: missing required channel (M_cov needs M)";
      const Eigen::Index dim = task.M->front().rows();
      if (auto p = matrices_problem(where + "/M_cov", *task.M_cov, n, dim * (dim + 1) / 2, covariance,
                                    not_covariance))
        return p;
    }
  }
  return std::nullopt;
}

// The case index of the first run: 0, or the first case of a shard file's block.
std::size_t first_run(const Trajectory& trajectory) {
  return trajectory.shard ? shard_range(trajectory.shard->cases, trajectory.shard->shard).begin : 0;
}

Problem shard_problem(const ShardInfo& info, std::size_t runs) {
  const Shard s = info.shard;
  if (s.index < 1 || s.index > s.count || s.count > info.cases)
    return "attribute 'shard': expected [K, N] with 1 <= K <= N <= cases (" + std::to_string(info.cases) +
           "), got [" + std::to_string(s.index) + ", " + std::to_string(s.count) + "]";
  if (info.batch.empty()) return std::string("attribute 'batch': expected the batch's digest");
  const CaseRange range = shard_range(info.cases, s);
  if (range.size() != runs)
    return "/runs: shard " + shard_text(s) + " of " + std::to_string(info.cases) + " cases holds " +
           std::to_string(range.size()) + " runs, got " + std::to_string(runs);
  return std::nullopt;
}

Problem trajectory_problem(const Trajectory& trajectory) {
  if (auto p = metadata_problem("/", trajectory.meta)) return p;
  if (trajectory.runs.empty()) return "/runs: expected at least one run";
  if (trajectory.shard)
    if (auto p = shard_problem(*trajectory.shard, trajectory.runs.size())) return p;
  const std::size_t first = first_run(trajectory);
  for (std::size_t i = 0; i < trajectory.runs.size(); ++i) {
    if (auto p = run_problem("/runs/" + run_name(first + i), trajectory.runs[i], trajectory.meta)) return p;
  }
  return std::nullopt;
}

// ---- writing ----

void check(bool ok, const std::string& file, const std::string& what) {
  if (!ok) throw FileError(file + ": " + what + ": cannot write");
}

void write_metadata(hid_t loc, const Metadata& meta, const std::string& file, const std::string& path) {
  check(h5::write_string(loc, "format", kTrajectoryFormat), file, path);
  check(h5::write_ints(loc, "version", {kTrajectoryVersion}, true), file, path);
  const std::pair<const char*, const std::string*> strings[] = {{"robot", &meta.robot},
                                                                {"tip", &meta.tip},
                                                                {"manipulability", &meta.manipulability},
                                                                {"units", &meta.units},
                                                                {"command", &meta.command}};
  for (const auto& [name, value] : strings) {
    if (!value->empty()) check(h5::write_string(loc, name, *value), file, path);
  }
  if (!meta.task_rows.empty()) {
    const std::vector<std::int64_t> rows(meta.task_rows.begin(), meta.task_rows.end());
    check(h5::write_ints(loc, "task_rows", rows, false), file, path);
  }
  if (!meta.joint_names.empty()) check(h5::write_strings(loc, "joint_names", meta.joint_names), file, path);
}

template <class Matrix>
void write_matrices(hid_t group, const char* name, const std::vector<Matrix>& ms, const std::string& file,
                    const std::string& path) {
  const auto size = static_cast<hsize_t>(ms.front().rows());
  std::vector<double> values;
  values.reserve(ms.size() * size * size);
  for (const auto& m : ms) {
    const RowMatrix row_major = m;
    values.insert(values.end(), row_major.data(), row_major.data() + row_major.size());
  }
  check(h5::write_array(group, name, {ms.size(), size, size}, values.data(), dataset_units(name)), file,
        path + "/" + name);
}

void write_table(hid_t group, const char* name, const Eigen::MatrixXd& m, const std::string& file,
                 const std::string& path) {
  const RowMatrix row_major = m;
  const std::vector<hsize_t> dims = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  check(h5::write_array(group, name, dims, row_major.data(), dataset_units(name)), file, path + "/" + name);
}

void write_run(hid_t runs, std::size_t index, const Run& run, const std::string& file) {
  const std::string path = "/runs/" + run_name(index);
  Handle group(H5Gcreate2(runs, run_name(index).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  check(group.valid(), file, path);
  write_metadata(group.get(), run.meta, file, path);
  const hid_t g = group.get();
  check(h5::write_array(g, "t", {static_cast<hsize_t>(run.t.size())}, run.t.data(), dataset_units("t")), file,
        path + "/t");
  if (run.q) write_table(g, "q", *run.q, file, path);
  if (run.x) write_table(g, "x", *run.x, file, path);
  if (run.M) write_matrices(g, "M", *run.M, file, path);
  if (run.x_cov) write_matrices(g, "x_cov", *run.x_cov, file, path);
  if (run.M_cov) write_matrices(g, "M_cov", *run.M_cov, file, path);
  if (run.M_target) write_table(g, "M_target", *run.M_target, file, path);
  if (run.x_target) {
    check(h5::write_array(g, "x_target", {static_cast<hsize_t>(run.x_target->size())}, run.x_target->data(),
                          dataset_units("x_target")),
          file, path + "/x_target");
  }
  if (!run.tasks.empty()) {
    Handle tasks(H5Gcreate2(g, "tasks", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    check(tasks.valid(), file, path + "/tasks");
    for (const auto& [name, task] : run.tasks) {
      const std::string where = path + "/tasks/" + name;
      Handle group_t(H5Gcreate2(tasks.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      check(group_t.valid(), file, where);
      write_table(group_t.get(), "value", task.value, file, where);
      if (task.M) write_matrices(group_t.get(), "M", *task.M, file, where);
      if (task.value_cov) write_matrices(group_t.get(), "value_cov", *task.value_cov, file, where);
      if (task.M_cov) write_matrices(group_t.get(), "M_cov", *task.M_cov, file, where);
    }
  }
  if (run.diagnostics.empty()) return;
  Handle diagnostics(H5Gcreate2(g, "diagnostics", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  check(diagnostics.valid(), file, path + "/diagnostics");
  for (const auto& [name, values] : run.diagnostics) {
    check(h5::write_array(diagnostics.get(), name, {static_cast<hsize_t>(values.size())}, values.data(),
                          dataset_units(name)),
          file, path + "/diagnostics/" + name);
  }
}

// ---- reading ----

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& expectation) const {
    throw FileError(file_ + ": " + path + ": " + expectation);
  }

  std::string where(const std::string& path) const { return file_ + ": " + path; }

  Handle open_group(hid_t loc, const std::string& name, const std::string& path) const {
    if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) <= 0) fail(path, "missing required group");
    Handle object(H5Oopen(loc, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.valid() || H5Iget_type(object.get()) != H5I_GROUP) fail(path, "expected a group");
    return object;
  }

  std::vector<std::string> members(hid_t group, const std::string& path) const {
    auto names = h5::members(group);
    if (!names) fail(path, "cannot list the members (truncated or corrupt file)");
    return *names;
  }

  Metadata metadata(hid_t loc, const std::string& path, bool required) const {
    const std::string w = where(path);
    const auto format = h5::read_string(loc, "format", w);
    if (required && !format)
      fail(path, std::string("missing attribute 'format' (expected '") + kTrajectoryFormat + "')");
    if (format && *format != kTrajectoryFormat) {
      fail(path,
           "attribute 'format': expected '" + std::string(kTrajectoryFormat) + "', got '" + *format + "'");
    }
    const auto version = h5::read_ints(loc, "version", w);
    if (required && !version) fail(path, "missing attribute 'version'");
    if (version && (version->size() != 1 || version->front() != kTrajectoryVersion)) {
      fail(path, "unsupported format version " + (version->empty() ? "?" : std::to_string(version->front())) +
                     " (this build reads version " + std::to_string(kTrajectoryVersion) + ")");
    }
    Metadata meta;
    const std::pair<const char*, std::string*> strings[] = {{"robot", &meta.robot},
                                                            {"tip", &meta.tip},
                                                            {"manipulability", &meta.manipulability},
                                                            {"units", &meta.units},
                                                            {"command", &meta.command}};
    for (const auto& [name, value] : strings) {
      if (auto s = h5::read_string(loc, name, w)) *value = *s;
    }
    if (auto rows = h5::read_ints(loc, "task_rows", w)) {
      for (const auto r : *rows) {
        if (r < 0 || r > 5) fail(path, "attribute 'task_rows': expected distinct rows in 0..5");
        meta.task_rows.push_back(static_cast<int>(r));
      }
    }
    if (auto names = h5::read_strings(loc, "joint_names", w)) meta.joint_names = *names;
    return meta;
  }

  h5::Array array(hid_t group, const std::string& name, const std::string& path, std::size_t rank,
                  const char* shape) const {
    h5::Array a = h5::read_array(group, name, where(path));
    const std::string units = dataset_units(name);
    if (a.units && !units.empty() && *a.units != units)
      fail(path, "attribute 'units': expected '" + units + "', got '" + *a.units + "'");
    if (a.dims.size() != rank) {
      fail(path, "expected a " + std::to_string(rank) + "-D dataset (" + shape + "), got " +
                     std::to_string(a.dims.size()) + "-D");
    }
    return a;
  }

  Eigen::MatrixXd table(hid_t group, const std::string& name, const std::string& path) const {
    const h5::Array a = array(group, name, path, 2, "N x columns");
    return Eigen::Map<const RowMatrix>(a.values.data(), static_cast<Eigen::Index>(a.dims[0]),
                                       static_cast<Eigen::Index>(a.dims[1]));
  }

  template <class Matrix>
  std::vector<Matrix> matrices(hid_t group, const std::string& name, const std::string& path,
                               Eigen::Index max_size) const {
    const h5::Array a = array(group, name, path, 3, "N x D x D");
    if (a.dims[1] != a.dims[2]) fail(path, "expected square matrices (N x D x D)");
    const auto size = static_cast<Eigen::Index>(a.dims[1]);
    if (size < 1 || size > max_size) fail(path, "expected matrices of size 1 to " + std::to_string(max_size));
    std::vector<Matrix> out;
    for (hsize_t i = 0; i < a.dims[0]; ++i) {
      out.emplace_back(Eigen::Map<const RowMatrix>(a.values.data() + i * a.dims[1] * a.dims[2], size, size));
    }
    return out;
  }

  Run run(hid_t group, const std::string& path) const {
    Run run;
    run.meta = metadata(group, path, false);
    const auto names = members(group, path);
    if (std::find(names.begin(), names.end(), "t") == names.end())
      fail(path + "/t", "missing required channel");
    for (const auto& name : names) {
      if (!kChannels.contains(name)) fail(path + "/" + name, "unknown channel (README lists the channels)");
    }
    const auto has = [&](const char* name) {
      return std::find(names.begin(), names.end(), name) != names.end();
    };
    const h5::Array t = array(group, "t", path + "/t", 1, "N");
    run.t = Eigen::Map<const Eigen::VectorXd>(t.values.data(), static_cast<Eigen::Index>(t.values.size()));
    if (has("q")) run.q = table(group, "q", path + "/q");
    if (has("x")) run.x = table(group, "x", path + "/x");
    if (has("M")) run.M = matrices<SymMatrix>(group, "M", path + "/M", kMaxSpdDim);
    if (has("x_cov")) run.x_cov = matrices<Eigen::MatrixXd>(group, "x_cov", path + "/x_cov", 1 << 12);
    if (has("M_cov")) run.M_cov = matrices<MandelMatrix>(group, "M_cov", path + "/M_cov", kMaxMandelDim);
    if (has("M_target")) {
      const Eigen::MatrixXd m = table(group, "M_target", path + "/M_target");
      if (m.rows() != m.cols() || m.rows() < 1 || m.rows() > kMaxSpdDim)
        fail(path + "/M_target", "expected a D x D matrix, 1 <= D <= 6");
      run.M_target = m;
    }
    if (has("x_target")) {
      const h5::Array a = array(group, "x_target", path + "/x_target", 1, "d");
      run.x_target =
          Eigen::Map<const Eigen::VectorXd>(a.values.data(), static_cast<Eigen::Index>(a.values.size()));
    }
    if (has("diagnostics")) {
      const Handle diagnostics = open_group(group, "diagnostics", path + "/diagnostics");
      for (const auto& name : members(diagnostics.get(), path + "/diagnostics")) {
        const std::string where_d = path + "/diagnostics/" + name;
        const h5::Array d = array(diagnostics.get(), name, where_d, 1, "N");
        run.diagnostics[name] =
            Eigen::Map<const Eigen::VectorXd>(d.values.data(), static_cast<Eigen::Index>(d.values.size()));
      }
    }
    if (has("tasks")) {
      const Handle tasks = open_group(group, "tasks", path + "/tasks");
      for (const auto& name : members(tasks.get(), path + "/tasks")) {
        const std::string where_t = path + "/tasks/" + name;
        const Handle task_group = open_group(tasks.get(), name.c_str(), where_t);
        TaskChannels task;
        const auto channels = members(task_group.get(), where_t);
        for (const auto& member : channels)
          if (!kTaskChannels.contains(member))
            fail(where_t + "/" + member, "unknown task channel (value, M, value_cov, M_cov)");
        const auto has_t = [&](const char* member) {
          return std::find(channels.begin(), channels.end(), member) != channels.end();
        };
        if (!has_t("value")) fail(where_t + "/value", "missing required channel");
        task.value = table(task_group.get(), "value", where_t + "/value");
        if (has_t("M")) task.M = matrices<SymMatrix>(task_group.get(), "M", where_t + "/M", kMaxSpdDim);
        if (has_t("value_cov"))
          task.value_cov =
              matrices<Eigen::MatrixXd>(task_group.get(), "value_cov", where_t + "/value_cov", 1 << 12);
        if (has_t("M_cov"))
          task.M_cov = matrices<MandelMatrix>(task_group.get(), "M_cov", where_t + "/M_cov", kMaxMandelDim);
        run.tasks[name] = std::move(task);
      }
    }
    return run;
  }

  // A shard file's root attributes shard [K, N], cases and batch; none in other files.
  std::optional<ShardInfo> shard(hid_t root) const {
    const auto shard = h5::read_ints(root, "shard", where("/"));
    if (!shard) return std::nullopt;
    const auto cases = h5::read_ints(root, "cases", where("/"));
    const auto batch = h5::read_string(root, "batch", where("/"));
    if (shard->size() != 2 || (*shard)[0] < 1 || (*shard)[1] < (*shard)[0])
      fail("/", "attribute 'shard': expected [K, N] with 1 <= K <= N");
    if (!cases || cases->size() != 1 || cases->front() < (*shard)[1])
      fail("/", "attribute 'cases': expected the batch's case count, at least N (a shard file)");
    if (!batch || batch->empty()) fail("/", "attribute 'batch': expected the batch's digest (a shard file)");
    return ShardInfo{{static_cast<std::size_t>((*shard)[0]), static_cast<std::size_t>((*shard)[1])},
                     static_cast<std::size_t>(cases->front()),
                     *batch};
  }

  // Run group names must be first, first + 1, ... without gaps (first = 0, or a shard's first case, as
  // 0000, 0001, ...); returns them in numeric order.
  std::vector<std::string> run_names(hid_t runs, std::size_t first) const {
    auto names = members(runs, "/runs");
    std::vector<std::string> ordered(names.size());
    for (const auto& name : names) {
      const bool digits = name.size() >= 4 &&
                          std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; });
      const std::size_t index = digits && name.size() < 10 ? std::stoul(name) : first + names.size();
      if (index < first || index >= first + names.size() || run_name(index) != name) {
        fail("/runs/" + name,
             "expected runs named " + run_name(first) + ", " + run_name(first + 1) + ", ... without gaps");
      }
      ordered[index - first] = name;
    }
    return ordered;
  }

 private:
  std::string file_;
};

}  // namespace

double uniform_time_step(const Eigen::VectorXd& t, const std::string& where) {
  if (t.size() < 2) return 0.0;
  const double step = t(1) - t(0);
  for (Eigen::Index k = 1; k + 1 < t.size(); ++k) {
    const double d = t(k + 1) - t(k);
    if (std::abs(d - step) > 1e-9 * std::max(std::abs(step), std::abs(t(k + 1))))
      throw FileError(where + ": uneven time steps (t[" + std::to_string(k + 1) + "] - t[" +
                      std::to_string(k) + "] = " + number_text(d) + " s, t[1] - t[0] = " + number_text(step) +
                      " s); resample it on a uniform grid");
  }
  return step;
}

std::string dataset_units(const std::string& name) {
  const auto it = kUnits.find(name);
  return it == kUnits.end() ? std::string() : it->second;
}

void validate(const Trajectory& trajectory, const std::string& source) {
  if (auto p = trajectory_problem(trajectory)) throw InvalidInput(source + ": " + *p);
}

Trajectory read_trajectory(const std::filesystem::path& path) {
  h5::silence_errors();
  const std::string file = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw FileError(file + ": no such file");
  if (!std::filesystem::is_regular_file(path, error)) throw FileError(file + ": not a regular file");
  if (H5Fis_hdf5(file.c_str()) <= 0) throw FileError(file + ": not an HDF5 file");
  Handle h5file(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!h5file.valid()) throw FileError(file + ": cannot open: truncated or corrupt HDF5 file");
  const Reader reader(file);
  Trajectory trajectory;
  trajectory.meta = reader.metadata(h5file.get(), "/", true);
  for (const auto& name : reader.members(h5file.get(), "/")) {
    if (name != "runs") reader.fail("/" + name, "unknown member (expected only /runs)");
  }
  trajectory.shard = reader.shard(h5file.get());
  const std::size_t first = first_run(trajectory);
  const Handle runs = reader.open_group(h5file.get(), "runs", "/runs");
  for (const auto& name : reader.run_names(runs.get(), first)) {
    const Handle group = reader.open_group(runs.get(), name, "/runs/" + name);
    trajectory.runs.push_back(reader.run(group.get(), "/runs/" + name));
  }
  if (auto p = trajectory_problem(trajectory)) throw FileError(file + ": " + *p);
  return trajectory;
}

void write_trajectory(const AtomicFile& out, const Trajectory& trajectory) {
  const std::string file = out.target().string();
  validate(trajectory, file);
  h5::silence_errors();
  Handle h5file(H5Fcreate(out.temp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  check(h5file.valid(), file, "/");
  write_metadata(h5file.get(), trajectory.meta, file, "/");
  if (const auto& info = trajectory.shard) {
    check(h5::write_ints(
              h5file.get(), "shard",
              {static_cast<std::int64_t>(info->shard.index), static_cast<std::int64_t>(info->shard.count)},
              false),
          file, "/");
    check(h5::write_ints(h5file.get(), "cases", {static_cast<std::int64_t>(info->cases)}, true), file, "/");
    check(h5::write_string(h5file.get(), "batch", info->batch), file, "/");
  }
  Handle runs(H5Gcreate2(h5file.get(), "runs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  check(runs.valid(), file, "/runs");
  const std::size_t first = first_run(trajectory);
  for (std::size_t i = 0; i < trajectory.runs.size(); ++i)
    write_run(runs.get(), first + i, trajectory.runs[i], file);
  runs.reset();
  check(h5file.reset(), file, "/");
}

void write_trajectory(const std::filesystem::path& path, const Trajectory& trajectory) {
  AtomicFile out(path);
  write_trajectory(out, trajectory);
  out.commit();
}

}  // namespace manip::formats

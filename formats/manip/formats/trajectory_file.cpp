#include "manip/formats/trajectory_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <thread>

#include "manip/error.hpp"
#include "manip/formats/hdf5_util.hpp"
#include "manip/formats/validation.hpp"
#include "manip/number_text.hpp"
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

// Calls work(i) for i in [0, n) on all cores.
template <class Work>
void parallel_for(std::size_t n, Work work) {
  const std::size_t threads = std::min<std::size_t>(n, std::max(1u, std::thread::hardware_concurrency()));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) work(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < threads; ++k)
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < n; i = next++) work(i);
    });
  for (auto& thread : pool) thread.join();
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

// A run's path in messages: /runs/0003 in version 1, /batch[0003] (run 0003 of the stacked datasets)
// in version 2.
Problem trajectory_problem(const Trajectory& trajectory, bool batch = false) {
  if (auto p = metadata_problem("/", trajectory.meta)) return p;
  if (trajectory.runs.empty()) return std::string(batch ? "/batch" : "/runs") + ": expected at least one run";
  if (trajectory.shard)
    if (auto p = shard_problem(*trajectory.shard, trajectory.runs.size())) return p;
  const std::size_t first = first_run(trajectory);
  // The runs are checked on all cores; the first run with a problem is reported.
  std::vector<Problem> problems(trajectory.runs.size());
  std::atomic<std::size_t> first_bad{trajectory.runs.size()};
  parallel_for(trajectory.runs.size(), [&](std::size_t i) {
    if (i > first_bad) return;
    const std::string path = batch ? "/batch[" + run_name(first + i) + "]" : "/runs/" + run_name(first + i);
    problems[i] = run_problem(path, trajectory.runs[i], trajectory.meta);
    if (!problems[i]) return;
    for (std::size_t bad = first_bad; i < bad && !first_bad.compare_exchange_weak(bad, i);) {
    }
  });
  if (first_bad < problems.size()) return problems[first_bad];
  return std::nullopt;
}

// ---- writing ----

void check(bool ok, const std::string& file, const std::string& what) {
  if (!ok) throw FileError(file + ": " + what + ": cannot write");
}

void write_metadata(hid_t loc, const Metadata& meta, const std::string& file, const std::string& path,
                    int version = kTrajectoryVersion) {
  check(h5::write_string(loc, "format", kTrajectoryFormat), file, path);
  check(h5::write_ints(loc, "version", {version}, true), file, path);
  const std::pair<const char*, const std::string*> strings[] = {
      {"robot", &meta.robot},      {"tip", &meta.tip},         {"manipulability", &meta.manipulability},
      {"units", &meta.units},      {"command", &meta.command}, {"label", &meta.label},
      {"settings", &meta.settings}};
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

// ---- writing version 2: stacked runs ----

// Uncompressed size of a chunk of a stacked dataset: whole runs, about 1 MiB (at least one run).
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
constexpr int kDeflateLevel = 1;

// HDF5's shuffle filter (H5Z_FILTER_SHUFFLE) on doubles: byte j of element i goes to j * count + i.
void shuffle_bytes(const unsigned char* in, std::size_t count, unsigned char* out) {
  constexpr std::size_t size = sizeof(double);
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t j = 0; j < size; ++j) out[j * count + i] = in[i * size + j];
}

// The size of `n` bytes deflated at level 1 with `strategy`, or n + 1 on failure.
std::size_t deflated_size(const unsigned char* in, std::size_t n, int strategy) {
  z_stream z{};
  std::vector<unsigned char> out(compressBound(static_cast<uLong>(n)));
  if (deflateInit2(&z, kDeflateLevel, Z_DEFLATED, 15, 8, strategy) != Z_OK) return n + 1;
  z.next_in = const_cast<unsigned char*>(in);
  z.avail_in = static_cast<uInt>(n);
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  const bool ok = deflate(&z, Z_FINISH) == Z_STREAM_END;
  const std::size_t size = ok ? z.total_out : n + 1;
  deflateEnd(&z);
  return size;
}

// A zlib stream (what HDF5's deflate filter reads) of a shuffled chunk, one byte plane after the other,
// each coded as a 4 KiB sample of it says pays: at level 1 where string matching gains a tenth over
// Huffman coding alone (sign and exponent bytes, repeated values such as t), Huffman-coded only where that
// gains 2 % (level 1's size there at a third of its time), else stored (low mantissa bytes, noise in
// simulated data). Empty on failure.
std::vector<unsigned char> deflate_planes(const std::vector<unsigned char>& in) {
  const std::size_t count = in.size() / sizeof(double);
  const std::size_t sample = std::min<std::size_t>(count, 4096);
  int strategies[sizeof(double)], levels[sizeof(double)];
  for (std::size_t p = 0; p < sizeof(double); ++p) {
    const unsigned char* plane = in.data() + p * count;
    const std::size_t huffman = deflated_size(plane, sample, Z_HUFFMAN_ONLY);
    const bool match = deflated_size(plane, sample, Z_DEFAULT_STRATEGY) * 10 < huffman * 9;
    strategies[p] = match ? Z_DEFAULT_STRATEGY : Z_HUFFMAN_ONLY;
    levels[p] = match || huffman * 100 < sample * 98 ? kDeflateLevel : 0;
  }
  z_stream z{};
  std::vector<unsigned char> out(compressBound(static_cast<uLong>(in.size())) + 1024);
  if (deflateInit2(&z, levels[0], Z_DEFLATED, 15, 8, strategies[0]) != Z_OK) return {};
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  bool ok = true;
  for (std::size_t p = 0; ok && p < sizeof(double); ++p) {
    if (p > 0 && (strategies[p] != strategies[p - 1] || levels[p] != levels[p - 1]))
      ok = deflateParams(&z, levels[p], strategies[p]) == Z_OK;
    z.next_in = const_cast<unsigned char*>(in.data() + p * count);
    z.avail_in = static_cast<uInt>(p + 1 < sizeof(double) ? count : in.size() - p * count);
    const bool last = p + 1 == sizeof(double);
    ok = ok && deflate(&z, last ? Z_FINISH : Z_NO_FLUSH) == (last ? Z_STREAM_END : Z_OK) && z.avail_in == 0;
  }
  out.resize(ok ? z.total_out : 0);
  deflateEnd(&z);
  return out;
}

class BatchWriter {
 public:
  BatchWriter(const std::vector<Run>& runs, bool compress, std::string file)
      : runs_(runs), compress_(compress), file_(std::move(file)) {}

  // Writes /batch/.../name of shape runs x run_dims; get(run, out) writes one run's row-major values.
  template <class Get>
  void stack(hid_t loc, const std::string& name, const std::string& path, std::vector<hsize_t> run_dims,
             Get get) const {
    std::size_t slice = 1;
    for (const hsize_t d : run_dims) slice *= d;
    const std::size_t runs = runs_.size();
    const std::size_t per_chunk = std::clamp<std::size_t>(kChunkBytes / (slice * sizeof(double)), 1, runs);
    std::vector<hsize_t> dims = {runs}, chunk = {per_chunk};
    dims.insert(dims.end(), run_dims.begin(), run_dims.end());
    chunk.insert(chunk.end(), run_dims.begin(), run_dims.end());
    const int rank = static_cast<int>(dims.size());
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    check(dcpl.valid() && H5Pset_chunk(dcpl.get(), rank, chunk.data()) >= 0, file_, path);
    if (compress_)
      check(H5Pset_shuffle(dcpl.get()) >= 0 && H5Pset_deflate(dcpl.get(), kDeflateLevel) >= 0, file_,
            path + ": deflate and shuffle filters");
    Handle space(H5Screate_simple(rank, dims.data(), nullptr), H5Sclose);
    check(space.valid(), file_, path);
    Handle dataset(
        H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
        H5Dclose);
    check(dataset.valid(), file_, path);
    // Chunks are filled (and compressed) on all cores, then written in order; a partial last chunk is
    // padded with zeros, as HDF5 stores edge chunks whole.
    const std::size_t chunks = (runs + per_chunk - 1) / per_chunk;
    const std::size_t chunk_bytes = per_chunk * slice * sizeof(double);
    std::vector<std::vector<unsigned char>> out(chunks);
    parallel_for(chunks, [&](std::size_t c) {
      std::vector<double> values(per_chunk * slice, 0.0);
      for (std::size_t r = c * per_chunk; r < std::min(runs, (c + 1) * per_chunk); ++r)
        get(runs_[r], values.data() + (r - c * per_chunk) * slice);
      const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
      if (!compress_) {
        out[c].assign(bytes, bytes + chunk_bytes);
        return;
      }
      std::vector<unsigned char> shuffled(chunk_bytes);
      shuffle_bytes(bytes, values.size(), shuffled.data());
      out[c] = deflate_planes(shuffled);  // empty on failure, reported below on this thread
    });
    std::vector<hsize_t> offset(dims.size(), 0);
    for (std::size_t c = 0; c < chunks; ++c) {
      offset[0] = c * per_chunk;
      check(!out[c].empty() && H5Dwrite_chunk(dataset.get(), H5P_DEFAULT, 0, offset.data(), out[c].size(),
                                              out[c].data()) >= 0,
            file_, path);
    }
    const std::string units = dataset_units(name);
    if (!units.empty()) check(h5::write_string(dataset.get(), "units", units), file_, path);
  }

  // A table channel (N x m per run).
  template <class Member>
  void table(hid_t loc, const std::string& name, const std::string& path, Member member) const {
    const Eigen::MatrixXd& first = member(runs_.front());
    stack(loc, name, path, {static_cast<hsize_t>(first.rows()), static_cast<hsize_t>(first.cols())},
          [&](const Run& run, double* out) {
            Eigen::Map<RowMatrix>(out, first.rows(), first.cols()) = member(run);
          });
  }

  // A sequence of N square matrices per run.
  template <class Member>
  void matrices(hid_t loc, const std::string& name, const std::string& path, Member member) const {
    const auto& first = member(runs_.front());
    const auto size = first.front().rows();
    stack(loc, name, path,
          {static_cast<hsize_t>(first.size()), static_cast<hsize_t>(size), static_cast<hsize_t>(size)},
          [&](const Run& run, double* out) {
            const auto& ms = member(run);
            for (std::size_t k = 0; k < ms.size(); ++k)
              Eigen::Map<RowMatrix>(out + k * size * size, size, size) = ms[k];
          });
  }

  // Per-run attributes: a string dataset of one entry per run (empty: absent from that run).
  void strings(hid_t loc, const char* name, const std::string& path,
               const std::string& (*member)(const Run&)) const {
    if (std::all_of(runs_.begin(), runs_.end(), [&](const Run& r) { return member(r).empty(); })) return;
    // Fixed-length (null-padded) so that deflate applies: the strings of a batch differ in few places.
    std::size_t size = 1;
    for (const auto& run : runs_) size = std::max(size, member(run).size());
    std::vector<char> values(size * runs_.size(), '\0');
    for (std::size_t r = 0; r < runs_.size(); ++r) member(runs_[r]).copy(values.data() + r * size, size);
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    check(type.valid() && H5Tset_size(type.get(), size) >= 0 &&
              H5Tset_strpad(type.get(), H5T_STR_NULLPAD) >= 0 && H5Tset_cset(type.get(), H5T_CSET_UTF8) >= 0,
          file_, path);
    const hsize_t dims[] = {runs_.size()};
    const hsize_t chunk[] = {std::clamp<hsize_t>(kChunkBytes / size, 1, runs_.size())};
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    check(dcpl.valid() && H5Pset_chunk(dcpl.get(), 1, chunk) >= 0 &&
              (!compress_ || H5Pset_deflate(dcpl.get(), kDeflateLevel) >= 0),
          file_, path + "/" + name);
    Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    Handle dataset(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                   H5Dclose);
    check(dataset.valid() &&
              H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0,
          file_, path + "/" + name);
  }

 private:
  const std::vector<Run>& runs_;
  bool compress_;
  std::string file_;
};

Handle create_group(hid_t loc, const char* name, const std::string& file, const std::string& path) {
  Handle group(H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  check(group.valid(), file, path);
  return group;
}

// Run attributes of version 2, /batch/run_attributes/NAME (the Metadata strings; a run's task_rows or
// joint_names keep a trajectory in version 1).
const std::pair<const char*, const std::string& (*)(const Run&)> kRunStrings[] = {
    {"robot", [](const Run& r) -> const std::string& { return r.meta.robot; }},
    {"tip", [](const Run& r) -> const std::string& { return r.meta.tip; }},
    {"manipulability", [](const Run& r) -> const std::string& { return r.meta.manipulability; }},
    {"units", [](const Run& r) -> const std::string& { return r.meta.units; }},
    {"command", [](const Run& r) -> const std::string& { return r.meta.command; }},
    {"label", [](const Run& r) -> const std::string& { return r.meta.label; }},
    {"settings", [](const Run& r) -> const std::string& { return r.meta.settings; }}};

void write_batch(hid_t root, const std::vector<Run>& runs, bool compress, const std::string& file) {
  const BatchWriter w(runs, compress, file);
  const Run& a = runs.front();
  const Handle batch = create_group(root, "batch", file, "/batch");
  const hid_t g = batch.get();
  const auto n = static_cast<hsize_t>(a.t.size());
  w.stack(g, "t", "/batch/t", {n},
          [](const Run& r, double* out) { std::copy(r.t.data(), r.t.data() + r.t.size(), out); });
  if (a.q) w.table(g, "q", "/batch/q", [](const Run& r) -> const Eigen::MatrixXd& { return *r.q; });
  if (a.x) w.table(g, "x", "/batch/x", [](const Run& r) -> const Eigen::MatrixXd& { return *r.x; });
  if (a.M)
    w.matrices(
        g, "M", "/batch/M", [](const Run& r) -> const auto& { return *r.M; });
  if (a.x_cov)
    w.matrices(
        g, "x_cov", "/batch/x_cov", [](const Run& r) -> const auto& { return *r.x_cov; });
  if (a.M_cov)
    w.matrices(
        g, "M_cov", "/batch/M_cov", [](const Run& r) -> const auto& { return *r.M_cov; });
  if (a.M_target) {
    const auto d = static_cast<hsize_t>(a.M_target->rows());
    w.stack(g, "M_target", "/batch/M_target", {d, d},
            [d](const Run& r, double* out) { Eigen::Map<RowMatrix>(out, d, d) = *r.M_target; });
  }
  if (a.x_target) {
    w.stack(g, "x_target", "/batch/x_target", {static_cast<hsize_t>(a.x_target->size())},
            [](const Run& r, double* out) { std::copy(r.x_target->begin(), r.x_target->end(), out); });
  }
  if (!a.diagnostics.empty()) {
    const Handle diagnostics = create_group(g, "diagnostics", file, "/batch/diagnostics");
    for (const auto& entry : a.diagnostics) {
      const std::string& name = entry.first;
      w.stack(diagnostics.get(), name, "/batch/diagnostics/" + name, {n}, [&name](const Run& r, double* out) {
        const Eigen::VectorXd& v = r.diagnostics.at(name);
        std::copy(v.data(), v.data() + v.size(), out);
      });
    }
  }
  if (!a.tasks.empty()) {
    const Handle tasks = create_group(g, "tasks", file, "/batch/tasks");
    for (const auto& [name, task] : a.tasks) {
      const std::string where = "/batch/tasks/" + name;
      const Handle group = create_group(tasks.get(), name.c_str(), file, where);
      const std::string& key = name;
      w.table(group.get(), "value", where + "/value",
              [&key](const Run& r) -> const Eigen::MatrixXd& { return r.tasks.at(key).value; });
      if (task.M)
        w.matrices(
            group.get(), "M",
            where + "/M", [&key](const Run& r) -> const auto& { return *r.tasks.at(key).M; });
      if (task.value_cov)
        w.matrices(
            group.get(), "value_cov",
            where + "/value_cov", [&key](const Run& r) -> const auto& { return *r.tasks.at(key).value_cov; });
      if (task.M_cov)
        w.matrices(
            group.get(), "M_cov",
            where + "/M_cov", [&key](const Run& r) -> const auto& { return *r.tasks.at(key).M_cov; });
    }
  }
  if (std::any_of(std::begin(kRunStrings), std::end(kRunStrings), [&](const auto& s) {
        return std::any_of(runs.begin(), runs.end(), [&](const Run& r) { return !s.second(r).empty(); });
      })) {
    const Handle attributes = create_group(g, "run_attributes", file, "/batch/run_attributes");
    for (const auto& [name, member] : kRunStrings)
      w.strings(attributes.get(), name, "/batch/run_attributes", member);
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

  // The channels of a task group (either version): known ones only, `value` among them.
  std::set<std::string> task_channels(hid_t task_group, const std::string& path) const {
    std::set<std::string> channels;
    for (auto& member : members(task_group, path)) {
      if (!kTaskChannels.contains(member))
        fail(path + "/" + member, "unknown task channel (value, M, value_cov, M_cov)");
      channels.insert(std::move(member));
    }
    if (!channels.contains("value")) fail(path + "/value", "missing required channel");
    return channels;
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
    if (version && (version->size() != 1 || (version->front() != kTrajectoryVersion &&
                                             version->front() != kTrajectoryBatchVersion))) {
      fail(path, "unsupported format version " + (version->empty() ? "?" : std::to_string(version->front())) +
                     " (this build reads versions " + std::to_string(kTrajectoryVersion) + " and " +
                     std::to_string(kTrajectoryBatchVersion) + ")");
    }
    Metadata meta;
    const std::pair<const char*, std::string*> strings[] = {
        {"robot", &meta.robot},      {"tip", &meta.tip},         {"manipulability", &meta.manipulability},
        {"units", &meta.units},      {"command", &meta.command}, {"label", &meta.label},
        {"settings", &meta.settings}};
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
        const std::set<std::string> channels = task_channels(task_group.get(), where_t);
        const auto has_t = [&](const char* member) { return channels.contains(member); };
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

  // ---- version 2: /batch ----

  // A stacked dataset of `runs` runs: rank rank_per_run + 1, first axis the runs, then (time-indexed
  // channels, n > 0) the N samples of /batch/t.
  h5::Array stack(hid_t group, const std::string& name, const std::string& path, std::size_t rank_per_run,
                  const std::string& shape, hsize_t runs, hsize_t n) const {
    h5::Array a = array(group, name, path, rank_per_run + 1, ("runs x " + shape).c_str());
    if (a.dims[0] != runs)
      fail(path, "shape mismatch: " + std::to_string(a.dims[0]) + " runs, but /batch/t has " +
                     std::to_string(runs));
    if (n > 0 && a.dims[1] != n)
      fail(path, "shape mismatch: " + std::to_string(a.dims[1]) + " time steps, but /batch/t has " +
                     std::to_string(n));
    return a;
  }

  static std::size_t slice(const h5::Array& a) {
    std::size_t size = 1;
    for (std::size_t k = 1; k < a.dims.size(); ++k) size *= a.dims[k];
    return size;
  }

  // Run i of a stacked (runs x N x m) table.
  static Eigen::MatrixXd table_of(const h5::Array& a, std::size_t i) {
    return Eigen::Map<const RowMatrix>(a.values.data() + i * slice(a), static_cast<Eigen::Index>(a.dims[1]),
                                       static_cast<Eigen::Index>(a.dims[2]));
  }

  // A stacked (runs x N x D x D) channel, checked; matrices_of gives run i.
  h5::Array stacked_matrices(hid_t group, const std::string& name, const std::string& path, hsize_t runs,
                             hsize_t n, hsize_t max_size) const {
    h5::Array a = stack(group, name, path, 3, "N x D x D", runs, n);
    if (a.dims[2] != a.dims[3]) fail(path, "expected square matrices (runs x N x D x D)");
    if (a.dims[2] < 1 || a.dims[2] > max_size)
      fail(path, "expected matrices of size 1 to " + std::to_string(max_size));
    return a;
  }

  template <class Matrix>
  static std::vector<Matrix> matrices_of(const h5::Array& a, std::size_t i) {
    const auto size = static_cast<Eigen::Index>(a.dims[2]);
    const double* p = a.values.data() + i * slice(a);
    std::vector<Matrix> out;
    out.reserve(a.dims[1]);
    for (hsize_t k = 0; k < a.dims[1]; ++k)
      out.emplace_back(Eigen::Map<const RowMatrix>(p + k * size * size, size, size));
    return out;
  }

  // /batch/run_attributes/NAME: one string per run (variable- or fixed-length).
  std::vector<std::string> run_strings(hid_t group, const std::string& name, const std::string& path,
                                       hsize_t runs) const {
    Handle dataset(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dataset.valid()) fail(path, "expected a dataset");
    Handle type(H5Dget_type(dataset.get()), H5Tclose);
    if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING) fail(path, "expected strings, one per run");
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    hsize_t dims[1] = {0};
    if (!space.valid() || H5Sget_simple_extent_ndims(space.get()) != 1 ||
        H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0 || dims[0] != runs)
      fail(path, "expected a 1-D dataset of " + std::to_string(runs) + " strings (one per run, as /batch/t)");
    std::vector<std::string> out;
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
    H5Tset_strpad(memory.get(), H5Tget_strpad(type.get()));
    if (H5Tis_variable_str(type.get()) > 0) {
      H5Tset_size(memory.get(), H5T_VARIABLE);
      std::vector<char*> values(runs, nullptr);
      if (H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
        fail(path, "cannot read the strings (truncated or corrupt file)");
      for (char* v : values) out.emplace_back(v ? v : "");
      H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, values.data());
      return out;
    }
    const std::size_t size = H5Tget_size(type.get());
    H5Tset_size(memory.get(), size);
    std::vector<char> buffer(size * runs + 1, '\0');
    if (H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0)
      fail(path, "cannot read the strings (truncated or corrupt file)");
    const bool spaces = H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD;
    for (hsize_t i = 0; i < runs; ++i) {
      std::string v(buffer.data() + i * size, size);
      v.resize(std::min(v.size(), v.find('\0')));
      if (spaces) v.erase(v.find_last_not_of(' ') + 1);
      out.push_back(v);
    }
    return out;
  }

  // The runs of /batch, all of the length of /batch/t's second axis.
  std::vector<Run> batch(hid_t group) const {
    const std::string path = "/batch";
    const auto names = members(group, path);
    for (const auto& name : names)
      if (!kChannels.contains(name) && name != "run_attributes")
        fail(path + "/" + name, "unknown channel (README lists the channels)");
    const auto has = [&](const char* name) {
      return std::find(names.begin(), names.end(), name) != names.end();
    };
    if (!has("t")) fail(path + "/t", "missing required channel");
    const h5::Array t = array(group, "t", path + "/t", 2, "runs x N");
    const hsize_t runs = t.dims[0], n = t.dims[1];
    if (runs < 1) fail(path + "/t", "expected at least one run");
    std::vector<Run> out(runs);
    for (hsize_t i = 0; i < runs; ++i)
      out[i].t = Eigen::Map<const Eigen::VectorXd>(t.values.data() + i * n, static_cast<Eigen::Index>(n));
    for (const char* name : {"q", "x"}) {
      if (!has(name)) continue;
      const h5::Array a = stack(group, name, path + "/" + name, 2, "N x columns", runs, n);
      for (hsize_t i = 0; i < runs; ++i) (std::string(name) == "q" ? out[i].q : out[i].x) = table_of(a, i);
    }
    if (has("M")) {
      const h5::Array a = stacked_matrices(group, "M", path + "/M", runs, n, kMaxSpdDim);
      for (hsize_t i = 0; i < runs; ++i) out[i].M = matrices_of<SymMatrix>(a, i);
    }
    if (has("x_cov")) {
      const h5::Array a = stacked_matrices(group, "x_cov", path + "/x_cov", runs, n, 1 << 12);
      for (hsize_t i = 0; i < runs; ++i) out[i].x_cov = matrices_of<Eigen::MatrixXd>(a, i);
    }
    if (has("M_cov")) {
      const h5::Array a = stacked_matrices(group, "M_cov", path + "/M_cov", runs, n, kMaxMandelDim);
      for (hsize_t i = 0; i < runs; ++i) out[i].M_cov = matrices_of<MandelMatrix>(a, i);
    }
    if (has("M_target")) {
      const h5::Array a = stack(group, "M_target", path + "/M_target", 2, "D x D", runs, 0);
      if (a.dims[1] != a.dims[2] || a.dims[1] < 1 || a.dims[1] > kMaxSpdDim)
        fail(path + "/M_target", "expected runs x D x D, 1 <= D <= 6");
      for (hsize_t i = 0; i < runs; ++i) out[i].M_target = table_of(a, i);
    }
    if (has("x_target")) {
      const h5::Array a = stack(group, "x_target", path + "/x_target", 1, "d", runs, 0);
      for (hsize_t i = 0; i < runs; ++i)
        out[i].x_target = Eigen::Map<const Eigen::VectorXd>(a.values.data() + i * a.dims[1],
                                                            static_cast<Eigen::Index>(a.dims[1]));
    }
    if (has("diagnostics")) {
      const Handle diagnostics = open_group(group, "diagnostics", path + "/diagnostics");
      for (const auto& name : members(diagnostics.get(), path + "/diagnostics")) {
        const h5::Array d = stack(diagnostics.get(), name, path + "/diagnostics/" + name, 1, "N", runs, n);
        for (hsize_t i = 0; i < runs; ++i)
          out[i].diagnostics[name] =
              Eigen::Map<const Eigen::VectorXd>(d.values.data() + i * n, static_cast<Eigen::Index>(n));
      }
    }
    if (has("tasks")) {
      const Handle tasks = open_group(group, "tasks", path + "/tasks");
      for (const auto& name : members(tasks.get(), path + "/tasks")) {
        const std::string where_t = path + "/tasks/" + name;
        const Handle task_group = open_group(tasks.get(), name, where_t);
        const std::set<std::string> channels = task_channels(task_group.get(), where_t);
        const auto has_t = [&](const char* member) { return channels.contains(member); };
        const h5::Array value = stack(task_group.get(), "value", where_t + "/value", 2, "N x m", runs, n);
        for (hsize_t i = 0; i < runs; ++i) out[i].tasks[name].value = table_of(value, i);
        if (has_t("M")) {
          const h5::Array a = stacked_matrices(task_group.get(), "M", where_t + "/M", runs, n, kMaxSpdDim);
          for (hsize_t i = 0; i < runs; ++i) out[i].tasks[name].M = matrices_of<SymMatrix>(a, i);
        }
        if (has_t("value_cov")) {
          const h5::Array a =
              stacked_matrices(task_group.get(), "value_cov", where_t + "/value_cov", runs, n, 1 << 12);
          for (hsize_t i = 0; i < runs; ++i)
            out[i].tasks[name].value_cov = matrices_of<Eigen::MatrixXd>(a, i);
        }
        if (has_t("M_cov")) {
          const h5::Array a =
              stacked_matrices(task_group.get(), "M_cov", where_t + "/M_cov", runs, n, kMaxMandelDim);
          for (hsize_t i = 0; i < runs; ++i) out[i].tasks[name].M_cov = matrices_of<MandelMatrix>(a, i);
        }
      }
    }
    if (has("run_attributes")) {
      const std::string where_a = path + "/run_attributes";
      const Handle attributes = open_group(group, "run_attributes", where_a);
      const auto present = members(attributes.get(), where_a);
      const std::pair<const char*, std::string Metadata::*> fields[] = {
          {"robot", &Metadata::robot},
          {"tip", &Metadata::tip},
          {"manipulability", &Metadata::manipulability},
          {"units", &Metadata::units},
          {"command", &Metadata::command},
          {"label", &Metadata::label},
          {"settings", &Metadata::settings}};
      for (const auto& name : present) {
        const auto field = std::find_if(std::begin(fields), std::end(fields),
                                        [&](const auto& f) { return name == f.first; });
        if (field == std::end(fields))
          fail(where_a + "/" + name,
               "unknown run attribute (robot, tip, manipulability, units, command, label, settings)");
        const auto values = run_strings(attributes.get(), name, where_a + "/" + name, runs);
        for (hsize_t i = 0; i < runs; ++i) out[i].meta.*(field->second) = values[i];
      }
    }
    return out;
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
  const bool batch = h5::read_ints(h5file.get(), "version", file + ": /")->front() == kTrajectoryBatchVersion;
  const std::string top = batch ? "batch" : "runs";
  for (const auto& name : reader.members(h5file.get(), "/")) {
    if (name != top)
      reader.fail("/" + name, "unknown member (expected only /" + top + " in a version " +
                                  (batch ? "2" : "1") + " file)");
  }
  trajectory.shard = reader.shard(h5file.get());
  if (batch) {
    const Handle group = reader.open_group(h5file.get(), "batch", "/batch");
    trajectory.runs = reader.batch(group.get());
    trajectory.version = kTrajectoryBatchVersion;
    if (auto p = trajectory_problem(trajectory, true)) throw FileError(file + ": " + *p);
    return trajectory;
  }
  const std::size_t first = first_run(trajectory);
  const Handle runs = reader.open_group(h5file.get(), "runs", "/runs");
  for (const auto& name : reader.run_names(runs.get(), first)) {
    const Handle group = reader.open_group(runs.get(), name, "/runs/" + name);
    trajectory.runs.push_back(reader.run(group.get(), "/runs/" + name));
  }
  if (auto p = trajectory_problem(trajectory)) throw FileError(file + ": " + *p);
  return trajectory;
}

bool batch_layout_fits(const Trajectory& trajectory) {
  if (trajectory.runs.empty()) return false;
  const Run& a = trajectory.runs.front();
  const auto same_matrix = [](const auto& x, const auto& y) {
    return x.has_value() == y.has_value() && (!x || (x->rows() == y->rows() && x->cols() == y->cols()));
  };
  const auto same_sequence = [](const auto& x, const auto& y) {
    return x.has_value() == y.has_value() &&
           (!x || (x->size() == y->size() && (x->empty() || x->front().rows() == y->front().rows())));
  };
  return std::all_of(trajectory.runs.begin(), trajectory.runs.end(), [&](const Run& b) {
    if (!b.meta.task_rows.empty() || !b.meta.joint_names.empty() || b.t.size() != a.t.size()) return false;
    if (!same_matrix(a.q, b.q) || !same_matrix(a.x, b.x) || !same_sequence(a.M, b.M) ||
        !same_sequence(a.x_cov, b.x_cov) || !same_sequence(a.M_cov, b.M_cov) ||
        !same_matrix(a.M_target, b.M_target) || !same_matrix(a.x_target, b.x_target))
      return false;
    if (a.diagnostics.size() != b.diagnostics.size() || a.tasks.size() != b.tasks.size()) return false;
    for (const auto& [name, values] : a.diagnostics)
      if (!b.diagnostics.contains(name) || b.diagnostics.at(name).size() != values.size()) return false;
    for (const auto& [name, task] : a.tasks) {
      const auto it = b.tasks.find(name);
      if (it == b.tasks.end()) return false;
      const TaskChannels& other = it->second;
      if (task.value.rows() != other.value.rows() || task.value.cols() != other.value.cols() ||
          !same_sequence(task.M, other.M) || !same_sequence(task.value_cov, other.value_cov) ||
          !same_sequence(task.M_cov, other.M_cov))
        return false;
    }
    return true;
  });
}

void write_trajectory(const AtomicFile& out, const Trajectory& trajectory, const WriteOptions& options) {
  const std::string file = out.target().string();
  if (options.version != kTrajectoryVersion && options.version != kTrajectoryBatchVersion)
    throw InvalidInput(file + ": format version " + std::to_string(options.version) + ": expected 1 or 2");
  validate(trajectory, file);
  const bool batch = options.version == kTrajectoryBatchVersion && batch_layout_fits(trajectory);
  h5::silence_errors();
  Handle h5file(H5Fcreate(out.temp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  check(h5file.valid(), file, "/");
  write_metadata(h5file.get(), trajectory.meta, file, "/",
                 batch ? kTrajectoryBatchVersion : kTrajectoryVersion);
  if (const auto& info = trajectory.shard) {
    check(h5::write_ints(
              h5file.get(), "shard",
              {static_cast<std::int64_t>(info->shard.index), static_cast<std::int64_t>(info->shard.count)},
              false),
          file, "/");
    check(h5::write_ints(h5file.get(), "cases", {static_cast<std::int64_t>(info->cases)}, true), file, "/");
    check(h5::write_string(h5file.get(), "batch", info->batch), file, "/");
  }
  if (batch) {
    write_batch(h5file.get(), trajectory.runs, options.compress, file);
    check(h5file.reset(), file, "/");
    return;
  }
  Handle runs(H5Gcreate2(h5file.get(), "runs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  check(runs.valid(), file, "/runs");
  const std::size_t first = first_run(trajectory);
  for (std::size_t i = 0; i < trajectory.runs.size(); ++i)
    write_run(runs.get(), first + i, trajectory.runs[i], file);
  runs.reset();
  check(h5file.reset(), file, "/");
}

void write_trajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                      const WriteOptions& options) {
  AtomicFile out(path);
  write_trajectory(out, trajectory, options);
  out.commit();
}

}  // namespace manip::formats

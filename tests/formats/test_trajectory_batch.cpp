// Format version 2 (issue 19): runs of one shape stacked in /batch/<channel> (runs x N x ...), chunked along
// the runs, optionally deflate + shuffle. Versions 1 and 2 of the same runs read into identical data, every
// channel, target, diagnostic, task channel and run attribute; shard files and the fallback to version 1;
// /usr/bin/python3 + h5py reads version 2; a malformed version 2 file gets one line naming file, dataset
// and expectation.

#include <gtest/gtest.h>
#include <hdf5.h>

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "manip/error.hpp"
#include "manip/formats/hdf5_util.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;
using test::Scratch;

Eigen::MatrixXd batch_spd(std::mt19937& rng, int dim) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(dim, dim);
  for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = normal(rng);
  return a * a.transpose() + 0.5 * Eigen::MatrixXd::Identity(dim, dim);
}

Eigen::MatrixXd batch_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::uniform_real_distribution<double> uniform(-2, 2);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = uniform(rng);
  return m;
}

// A run with every channel the format has: N steps, 4 joints, 2-D positions, D x D ellipsoids, targets,
// diagnostics, a position task and a manipulability task with covariances, and run attributes.
Run every_channel(std::mt19937& rng, int index, int n, int dim) {
  Run run;
  run.meta.command = "manip-track --q0 " + std::to_string(index) + " -o out.h5";
  run.meta.label = "case " + std::to_string(index);
  run.meta.settings = "{\"q0\": \"" + std::to_string(index) + "\", \"steps\": " + std::to_string(n) + "}";
  if (index == 1) run.meta.tip = "other_tip";
  run.t = Eigen::VectorXd::LinSpaced(n, 0.0, 0.01 * (n - 1)).array() + index;
  run.q = batch_matrix(rng, n, 4);
  run.x = batch_matrix(rng, n, 2);
  run.M.emplace();
  run.x_cov.emplace();
  run.M_cov.emplace();
  for (int i = 0; i < n; ++i) {
    run.M->push_back(batch_spd(rng, dim));
    run.x_cov->push_back(batch_spd(rng, 2));
    run.M_cov->push_back(batch_spd(rng, dim * (dim + 1) / 2));
  }
  run.M_target = batch_spd(rng, dim);
  run.x_target = batch_matrix(rng, 2, 1).col(0);
  for (const char* name : {"distance", "position_error", "joint_speed", "step_time", "error.hold"})
    run.diagnostics[name] = batch_matrix(rng, n, 1).col(0);
  TaskChannels hold;
  hold.value = batch_matrix(rng, n, 3);
  hold.value_cov.emplace();
  for (int i = 0; i < n; ++i) hold.value_cov->push_back(batch_spd(rng, 3));
  run.tasks["hold"] = hold;
  TaskChannels shape;
  shape.value = batch_matrix(rng, n, dim * (dim + 1) / 2);
  shape.M.emplace();
  shape.M_cov.emplace();
  for (int i = 0; i < n; ++i) {
    shape.M->push_back(batch_spd(rng, dim));
    shape.M_cov->push_back(batch_spd(rng, dim * (dim + 1) / 2));
  }
  run.tasks["shape"] = shape;
  return run;
}

Trajectory batch_sample(int dim, int runs = 5, int n = 7) {
  std::mt19937 rng(100 + dim);
  Trajectory tr;
  tr.meta.robot = "planar:n=4;length=4";
  tr.meta.tip = "ee";
  tr.meta.manipulability = "velocity";
  tr.meta.task_rows = {0, 1};
  tr.meta.units = "SI";
  tr.meta.command = "manip-track --q0 ... -o out.h5";
  tr.meta.joint_names = {"j1", "j2", "j3", "j4"};
  for (int r = 0; r < runs; ++r) tr.runs.push_back(every_channel(rng, r, n, dim));
  return tr;
}

template <class A>
void expect_same_sequence(const std::optional<std::vector<A>>& a, const std::optional<std::vector<A>>& b,
                          const char* what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i], (*b)[i]) << "sample " << i;
}

// Every field of every run, exactly (no tolerance: both versions store the same float64 values).
void expect_identical(const Trajectory& a, const Trajectory& b) {
  EXPECT_EQ(a.meta, b.meta);
  EXPECT_EQ(a.shard, b.shard);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    SCOPED_TRACE("run " + std::to_string(r));
    const Run& x = a.runs[r];
    const Run& y = b.runs[r];
    EXPECT_EQ(x.meta, y.meta);
    EXPECT_EQ(x.t, y.t);
    EXPECT_EQ(x.q, y.q);
    EXPECT_EQ(x.x, y.x);
    expect_same_sequence(x.M, y.M, "M");
    expect_same_sequence(x.x_cov, y.x_cov, "x_cov");
    expect_same_sequence(x.M_cov, y.M_cov, "M_cov");
    EXPECT_EQ(x.M_target, y.M_target);
    EXPECT_EQ(x.x_target, y.x_target);
    EXPECT_EQ(x.diagnostics, y.diagnostics);
    EXPECT_EQ(x.tasks, y.tasks);
  }
}

// The root's `version` attribute and whether /batch and /runs exist.
struct Layout {
  std::int64_t version = 0;
  bool batch = false, runs = false;
  int filters = -1;  // of /batch/M
};

Layout layout_of(const std::filesystem::path& path) {
  h5::silence_errors();
  Layout out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  out.version = h5::read_ints(file, "version", path.string())->front();
  out.batch = H5Lexists(file, "batch", H5P_DEFAULT) > 0;
  out.runs = H5Lexists(file, "runs", H5P_DEFAULT) > 0;
  if (out.batch && H5Lexists(file, "/batch/M", H5P_DEFAULT) > 0) {
    const hid_t dataset = H5Dopen2(file, "/batch/M", H5P_DEFAULT);
    const hid_t dcpl = H5Dget_create_plist(dataset);
    out.filters = H5Pget_nfilters(dcpl);
    H5Pclose(dcpl);
    H5Dclose(dataset);
  }
  H5Fclose(file);
  return out;
}

class BatchRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(BatchRoundTrip, Versions1And2AndCompressedReadAlike) {
  const Scratch scratch;
  const Trajectory written = batch_sample(GetParam());
  write_trajectory(scratch / "v1.h5", written, {1, false});
  write_trajectory(scratch / "v2.h5", written, {2, false});
  write_trajectory(scratch / "v2z.h5", written, {2, true});
  const Layout v1 = layout_of(scratch / "v1.h5"), v2 = layout_of(scratch / "v2.h5"),
               v2z = layout_of(scratch / "v2z.h5");
  EXPECT_EQ(v1.version, 1);
  EXPECT_TRUE(v1.runs && !v1.batch);
  EXPECT_EQ(v2.version, 2);
  EXPECT_TRUE(v2.batch && !v2.runs);
  EXPECT_EQ(v2.filters, 0);
  EXPECT_EQ(v2z.filters, 2);  // shuffle, deflate
  const Trajectory r1 = read_trajectory(scratch / "v1.h5");
  const Trajectory r2 = read_trajectory(scratch / "v2.h5");
  const Trajectory r2z = read_trajectory(scratch / "v2z.h5");
  EXPECT_EQ(r1.version, 1);
  EXPECT_EQ(r2.version, 2);
  EXPECT_EQ(r2z.version, 2);
  expect_identical(written, r1);
  expect_identical(r1, r2);
  expect_identical(r1, r2z);
  EXPECT_EQ(scratch.entries(), (std::set<std::string>{"v1.h5", "v2.h5", "v2z.h5"}));
}

INSTANTIATE_TEST_SUITE_P(ManipulabilitySizes, BatchRoundTrip, ::testing::Values(2, 3, 6));

TEST(BatchLayout, ManyRunsSpanSeveralChunksAndCompress) {
  // 3000 runs x 50 steps: t and the diagnostics take several 1 MiB chunks, the last one partial.
  const Scratch scratch;
  Trajectory tr;
  tr.meta.units = "SI";
  for (int r = 0; r < 3000; ++r) {
    formats::Run run;
    run.t = Eigen::VectorXd::LinSpaced(50, 0.0, 0.49);
    run.q = Eigen::MatrixXd::Constant(50, 3, 0.001 * r);
    run.diagnostics["limited"] = Eigen::VectorXd::Zero(50);
    run.diagnostics["joint_speed"] = Eigen::VectorXd::LinSpaced(50, r, r + 1.0);
    tr.runs.push_back(run);
  }
  write_trajectory(scratch / "plain.h5", tr, {2, false});
  write_trajectory(scratch / "packed.h5", tr, {2, true});
  EXPECT_LT(std::filesystem::file_size(scratch / "packed.h5"),
            std::filesystem::file_size(scratch / "plain.h5") / 5);
  expect_identical(tr, read_trajectory(scratch / "plain.h5"));
  expect_identical(tr, read_trajectory(scratch / "packed.h5"));
}

TEST(BatchLayout, ShardFileKeepsItsAttributesAndCaseIndices) {
  const Scratch scratch;
  Trajectory written = batch_sample(2, 3);
  written.shard = ShardInfo{{2, 3}, 9, "0123456789abcdef"};  // cases 3, 4, 5 of 9
  write_trajectory(scratch / "v1.h5", written, {1, false});
  write_trajectory(scratch / "v2.h5", written, {2, true});
  EXPECT_EQ(layout_of(scratch / "v2.h5").version, 2);
  const Trajectory r2 = read_trajectory(scratch / "v2.h5");
  expect_identical(read_trajectory(scratch / "v1.h5"), r2);
  EXPECT_EQ(r2.shard, written.shard);
}

TEST(BatchLayout, RunsOfUnequalShapeAreWrittenAsVersion1) {
  const Scratch scratch;
  Trajectory tr = batch_sample(2, 3);
  EXPECT_TRUE(batch_layout_fits(tr));
  Trajectory one = tr;
  one.runs.resize(1);
  EXPECT_TRUE(batch_layout_fits(one));
  Trajectory uneven = batch_sample(2, 3);
  uneven.runs[2] = batch_sample(2, 3, 9).runs[2];
  EXPECT_FALSE(batch_layout_fits(uneven));
  Trajectory fewer = tr;
  fewer.runs[1].diagnostics.erase("distance");
  EXPECT_FALSE(batch_layout_fits(fewer));
  Trajectory named = tr;
  named.runs[0].meta.joint_names = {"a", "b", "c", "d"};
  EXPECT_FALSE(batch_layout_fits(named));
  write_trajectory(scratch / "uneven.h5", uneven, {2, true});
  EXPECT_EQ(layout_of(scratch / "uneven.h5").version, 1);
  expect_identical(uneven, read_trajectory(scratch / "uneven.h5"));
}

TEST(BatchLayout, UnknownVersionIsRefusedBeforeWriting) {
  const Scratch scratch;
  EXPECT_EQ(error_of<InvalidInput>([&] {
              write_trajectory(scratch / "x.h5", batch_sample(2), {3, false});
            }),
            (scratch / "x.h5").string() + ": format version 3: expected 1 or 2");
  EXPECT_TRUE(scratch.entries().empty());
}

TEST(BatchLayout, PythonReadsStackedDatasetsFiltersAndRunAttributes) {
  const Scratch scratch;
  const Trajectory tr = batch_sample(2, 3, 4);
  write_trajectory(scratch / "v2.h5", tr, {2, true});
  const nlohmann::json dump = nlohmann::json::parse(
      test::output_of(std::string(MANIP_PYTHON) + " " + MANIP_SOURCE_DIR +
                      "/tests/formats/dump_with_h5py.py " + (scratch / "v2.h5").string()));
  EXPECT_EQ(dump["attrs"]["version"], 2);
  const auto& d = dump["batch"]["datasets"];
  EXPECT_EQ(d["t"]["shape"], nlohmann::json({3, 4}));
  EXPECT_EQ(d["M"]["shape"], nlohmann::json({3, 4, 2, 2}));
  EXPECT_EQ(d["M"]["dtype"], "float64");
  EXPECT_EQ(d["M"]["compression"], "gzip");
  EXPECT_EQ(d["M"]["shuffle"], true);
  EXPECT_EQ(d["M"]["chunks"][0], 3);
  EXPECT_EQ(d["M_target"]["shape"], nlohmann::json({3, 2, 2}));
  EXPECT_EQ(d["x_target"]["shape"], nlohmann::json({3, 2}));
  EXPECT_EQ(d["tasks/shape/M_cov"]["shape"], nlohmann::json({3, 4, 3, 3}));
  EXPECT_EQ(d["diagnostics/error.hold"]["shape"], nlohmann::json({3, 4}));
  EXPECT_EQ(d["t"]["units"], "s");
  for (int r = 0; r < 3; ++r) {
    const formats::Run& run = tr.runs[r];
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(d["t"]["values"][r][i].get<double>(), run.t(i));
      EXPECT_EQ(d["q"]["values"][r][i][3].get<double>(), (*run.q)(i, 3));
      EXPECT_EQ(d["M"]["values"][r][i][0][1].get<double>(), (*run.M)[i](0, 1));
      EXPECT_EQ(d["tasks/hold/value"]["values"][r][i][2].get<double>(), run.tasks.at("hold").value(i, 2));
    }
    EXPECT_EQ(d["run_attributes/label"]["values"][r], run.meta.label);
    EXPECT_EQ(d["run_attributes/settings"]["values"][r], run.meta.settings);
    EXPECT_EQ(d["run_attributes/tip"]["values"][r], run.meta.tip);
  }
}

// ---- malformed version 2 files ----

class BadBatch : public ::testing::Test {
 protected:
  std::string read_edited(const std::function<void(hid_t)>& edit) {
    write_trajectory(path_, batch_sample(2, 3, 5), {2, true});
    h5::silence_errors();
    const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(file, 0);
    edit(file);
    H5Fclose(file);
    return error_of<FileError>([&] { read_trajectory(path_); });
  }

  static void replace(hid_t file, const std::string& name, const std::vector<hsize_t>& dims) {
    h5::Array a = h5::read_array(file, name, name);
    std::size_t count = 1;
    for (const hsize_t d : dims) count *= d;
    a.values.resize(count, 1.0);
    ASSERT_GE(H5Ldelete(file, name.c_str(), H5P_DEFAULT), 0);
    ASSERT_TRUE(h5::write_array(file, name, dims, a.values.data()));
  }

  std::string prefix() const { return path_.string() + ": "; }

  Scratch scratch_;
  std::filesystem::path path_ = scratch_ / "batch.h5";
};

TEST_F(BadBatch, MissingTime) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/batch/t", H5P_DEFAULT), 0); }),
            prefix() + "/batch/t: missing required channel");
}

TEST_F(BadBatch, MissingBatchGroup) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/batch", H5P_DEFAULT), 0); }),
            prefix() + "/batch: missing required group");
}

TEST_F(BadBatch, RunsGroupInAVersion2File) {
  EXPECT_EQ(
      read_edited([](hid_t f) { H5Gclose(H5Gcreate2(f, "runs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)); }),
      prefix() + "/runs: unknown member (expected only /batch in a version 2 file)");
}

TEST_F(BadBatch, ChannelWithFewerRuns) {
  EXPECT_EQ(read_edited([](hid_t f) {
              replace(f, "/batch/q", {2, 5, 4});
            }),
            prefix() + "/batch/q: shape mismatch: 2 runs, but /batch/t has 3");
}

TEST_F(BadBatch, DiagnosticWithOtherLength) {
  EXPECT_EQ(read_edited([](hid_t f) {
              replace(f, "/batch/diagnostics/distance", {3, 4});
            }),
            prefix() + "/batch/diagnostics/distance: shape mismatch: 4 time steps, but /batch/t has 5");
}

TEST_F(BadBatch, ChannelOfWrongRank) {
  EXPECT_EQ(read_edited([](hid_t f) {
              replace(f, "/batch/M", {3, 5, 4});
            }),
            prefix() + "/batch/M: expected a 4-D dataset (runs x N x D x D), got 3-D");
}

TEST_F(BadBatch, TaskWithoutValue) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/batch/tasks/hold/value", H5P_DEFAULT), 0); }),
            prefix() + "/batch/tasks/hold/value: missing required channel");
}

TEST_F(BadBatch, TargetOfOtherRunCount) {
  EXPECT_EQ(read_edited([](hid_t f) {
              replace(f, "/batch/M_target", {4, 2, 2});
            }),
            prefix() + "/batch/M_target: shape mismatch: 4 runs, but /batch/t has 3");
}

TEST_F(BadBatch, NotPositiveDefiniteNamesTheRunAndSample) {
  EXPECT_EQ(read_edited([](hid_t f) {
              h5::Array a = h5::read_array(f, "/batch/M", "M");
              const std::size_t at = (1 * 5 + 2) * 4;  // run 1, sample 2
              a.values[at + 0] = 1;
              a.values[at + 1] = 2;
              a.values[at + 2] = 2;
              a.values[at + 3] = 1;
              ASSERT_GE(H5Ldelete(f, "/batch/M", H5P_DEFAULT), 0);
              ASSERT_TRUE(h5::write_array(f, "/batch/M", a.dims, a.values.data()));
            }),
            prefix() + "/batch[0001]/M[2]: not symmetric positive definite");
}

TEST_F(BadBatch, RunAttributeOfOtherLength) {
  EXPECT_EQ(
      read_edited([](hid_t f) {
        ASSERT_GE(H5Ldelete(f, "/batch/run_attributes/label", H5P_DEFAULT), 0);
        const hsize_t dims[] = {2};
        const hid_t type = H5Tcopy(H5T_C_S1);
        H5Tset_size(type, 4);
        const hid_t space = H5Screate_simple(1, dims, nullptr);
        const hid_t d =
            H5Dcreate2(f, "/batch/run_attributes/label", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, "abcdefgh");
        H5Dclose(d);
        H5Sclose(space);
        H5Tclose(type);
      }),
      prefix() +
          "/batch/run_attributes/label: expected a 1-D dataset of 3 strings (one per run, as /batch/t)");
}

TEST_F(BadBatch, UnknownRunAttribute) {
  EXPECT_EQ(
      read_edited([](hid_t f) {
        ASSERT_GE(H5Lmove(f, "/batch/run_attributes/label", f, "/batch/run_attributes/name", H5P_DEFAULT,
                          H5P_DEFAULT),
                  0);
      }),
      prefix() +
          "/batch/run_attributes/name: unknown run attribute (robot, tip, manipulability, units, command, "
          "label, settings)");
}

}  // namespace
}  // namespace manip::formats

#include <gtest/gtest.h>
#include <hdf5.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <random>

#include "manip/error.hpp"
#include "manip/formats/hdf5_util.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;
using test::Scratch;

Eigen::MatrixXd random_spd(std::mt19937& rng, int dim) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(dim, dim);
  for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = normal(rng);
  return a * a.transpose() + 0.5 * Eigen::MatrixXd::Identity(dim, dim);
}

Eigen::MatrixXd random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::uniform_real_distribution<double> uniform(-2, 2);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = uniform(rng);
  return m;
}

// A run with every channel: N steps, 7 joints, 3-D positions, D x D manipulability.
Run full_run(std::mt19937& rng, int n, int dim) {
  formats::Run run;
  run.t = Eigen::VectorXd::LinSpaced(n, 0.0, 0.01 * (n - 1));
  run.q = random_matrix(rng, n, 7);
  run.x = random_matrix(rng, n, 3);
  run.M.emplace();
  run.x_cov.emplace();
  run.M_cov.emplace();
  for (int i = 0; i < n; ++i) {
    run.M->push_back(random_spd(rng, dim));
    run.x_cov->push_back(random_spd(rng, 3));
    run.M_cov->push_back(random_spd(rng, dim * (dim + 1) / 2));
  }
  run.diagnostics["distance"] = random_matrix(rng, n, 1);
  run.diagnostics["position_error"] = random_matrix(rng, n, 1);
  run.diagnostics["joint_speed"] = random_matrix(rng, n, 1);
  return run;
}

Trajectory sample(int dim) {
  std::mt19937 rng(7 + dim);
  Trajectory tr;
  tr.meta = {"panda", "panda_link8", "velocity", {0, 1, 2}, "SI", "manip-track --in ref.h5", {}, {}, {}};
  for (int r = 0; r < 3; ++r) tr.runs.push_back(full_run(rng, 5 + r, dim));
  tr.runs[1].meta.tip = "panda_hand";
  tr.runs[1].meta.command = "manip-track --seed 1";
  return tr;
}

template <class A, class B>
void expect_same(const std::optional<std::vector<A>>& a, const std::optional<std::vector<B>>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (!a) return;
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) EXPECT_EQ(Eigen::MatrixXd((*a)[i]), Eigen::MatrixXd((*b)[i]));
}

void expect_same(const std::optional<Eigen::MatrixXd>& a, const std::optional<Eigen::MatrixXd>& b) {
  ASSERT_EQ(a.has_value(), b.has_value());
  if (a) {
    EXPECT_EQ(*a, *b);
  }
}

void expect_same(const Trajectory& a, const Trajectory& b) {
  EXPECT_EQ(a.meta, b.meta);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    const Run& x = a.runs[r];
    const Run& y = b.runs[r];
    EXPECT_EQ(x.meta, y.meta);
    EXPECT_EQ(x.t, y.t);
    expect_same(x.q, y.q);
    expect_same(x.x, y.x);
    expect_same(x.M, y.M);
    expect_same(x.x_cov, y.x_cov);
    expect_same(x.M_cov, y.M_cov);
    EXPECT_EQ(x.diagnostics, y.diagnostics);
  }
}

class TrajectoryRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(TrajectoryRoundTrip, MultiRunFileWithEveryChannelIsReadBackExactly) {
  const Scratch scratch;
  const Trajectory written = sample(GetParam());
  write_trajectory(scratch / "all.h5", written);
  const Trajectory read = read_trajectory(scratch / "all.h5");
  expect_same(written, read);
  EXPECT_EQ(read.runs[2].M->front().rows(), GetParam());
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"all.h5"});
}

INSTANTIATE_TEST_SUITE_P(ManipulabilitySizes, TrajectoryRoundTrip, ::testing::Values(2, 3, 6));

TEST(Trajectory, ShardFileNamesItsRunsByCaseIndexAndReadsBack) {
  const Scratch scratch;
  Trajectory written = sample(3);
  written.shard = ShardInfo{{2, 3}, 9, "0123456789abcdef"};  // cases 3, 4, 5 of 9
  write_trajectory(scratch / "shard.h5", written);
  const Trajectory read = read_trajectory(scratch / "shard.h5");
  expect_same(written, read);
  EXPECT_EQ(read.shard, written.shard);
  h5::silence_errors();
  const hid_t file = H5Fopen((scratch / "shard.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  for (const char* name : {"/runs/0003", "/runs/0004", "/runs/0005"})
    EXPECT_GT(H5Lexists(file, name, H5P_DEFAULT), 0) << name;
  EXPECT_EQ(H5Lexists(file, "/runs/0000", H5P_DEFAULT), 0);
  H5Fclose(file);
  EXPECT_FALSE(read_trajectory([&] {
                 write_trajectory(scratch / "all.h5", sample(3));
                 return scratch / "all.h5";
               }())
                   .shard);
}

TEST(Trajectory, WriterRefusesAShardWithAnotherRunCount) {
  const Scratch scratch;
  Trajectory written = sample(3);
  written.shard = ShardInfo{{1, 2}, 9, "0123456789abcdef"};  // cases 0..4: five runs, not three
  EXPECT_EQ(error_of<InvalidInput>([&] { write_trajectory(scratch / "shard.h5", written); }),
            (scratch / "shard.h5").string() + ": /runs: shard 1/2 of 9 cases holds 5 runs, got 3");
  EXPECT_TRUE(scratch.entries().empty());
}

TEST(Trajectory, AbsentOptionalChannelsStayAbsent) {
  const Scratch scratch;
  std::mt19937 rng(3);
  Trajectory written;
  formats::Run only_time;
  only_time.t = Eigen::VectorXd::LinSpaced(4, 0.0, 3.0);
  written.runs.push_back(only_time);
  formats::Run joints = only_time;
  joints.q = random_matrix(rng, 4, 2);
  joints.meta.joint_names = {"shoulder", "elbow"};
  written.runs.push_back(joints);
  formats::Run ellipsoids = full_run(rng, 4, 3);
  ellipsoids.q.reset();
  ellipsoids.x.reset();
  ellipsoids.x_cov.reset();
  ellipsoids.diagnostics.clear();
  written.runs.push_back(ellipsoids);
  write_trajectory(scratch / "sparse.h5", written);
  const Trajectory read = read_trajectory(scratch / "sparse.h5");
  expect_same(written, read);
  EXPECT_FALSE(read.runs[0].q || read.runs[0].x || read.runs[0].M || read.runs[0].x_cov ||
               read.runs[0].M_cov);
  EXPECT_TRUE(read.runs[0].diagnostics.empty());
  EXPECT_TRUE(read.meta.robot.empty());
}

TEST(Trajectory, RunsBeyondNineAreReadInNumericOrder) {
  const Scratch scratch;
  Trajectory written;
  for (int r = 0; r < 12; ++r) {
    formats::Run run;
    run.t = Eigen::VectorXd::Constant(1, r);
    written.runs.push_back(run);
  }
  write_trajectory(scratch / "many.h5", written);
  const Trajectory read = read_trajectory(scratch / "many.h5");
  ASSERT_EQ(read.runs.size(), 12u);
  for (int r = 0; r < 12; ++r) EXPECT_EQ(read.runs[static_cast<std::size_t>(r)].t(0), r);
}

TEST(Trajectory, WriteReplacesAnExistingFileAtomically) {
  const Scratch scratch;
  test::write_text(scratch / "out.h5", "old content");
  write_trajectory(scratch / "out.h5", sample(2));
  expect_same(sample(2), read_trajectory(scratch / "out.h5"));
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"out.h5"});
}

// ---- invalid data is refused by the writer, and nothing is written ----

TEST(Trajectory, WriterRefusesInvalidDataAndLeavesNothing) {
  const Scratch scratch;
  Trajectory bad = sample(3);
  (*bad.runs[2].M)[4](0, 0) = -1.0;
  EXPECT_EQ(error_of<InvalidInput>([&] { write_trajectory(scratch / "bad.h5", bad); }),
            (scratch / "bad.h5").string() + ": /runs/0002/M[4]: not symmetric positive definite");
  EXPECT_TRUE(scratch.entries().empty());
}

TEST(Trajectory, WriterRefusesMissingFolder) {
  const Scratch scratch;
  const std::string message =
      error_of<FileError>([&] { write_trajectory(scratch / "no-such-dir" / "out.h5", sample(2)); });
  EXPECT_NE(message.find("cannot create a temporary file"), std::string::npos) << message;
  EXPECT_TRUE(scratch.entries().empty());
}

// Writes attribute `name` as strings of another HDF5 string type than ours: fixed-length `size` bytes
// with padding `pad` (numpy's 'S' dtype: NULLPAD), or variable-length (size 0) ASCII (h5py's bytes).
void write_foreign_strings(hid_t loc, const char* name, const std::vector<std::string>& values,
                           std::size_t size, H5T_str_t pad, bool scalar) {
  if (H5Aexists(loc, name) > 0) {
    ASSERT_GE(H5Adelete(loc, name), 0);
  }
  const hid_t type = H5Tcopy(H5T_C_S1);
  ASSERT_GE(H5Tset_size(type, size == 0 ? H5T_VARIABLE : size), 0);
  ASSERT_GE(H5Tset_strpad(type, pad), 0);
  ASSERT_GE(H5Tset_cset(type, H5T_CSET_ASCII), 0);
  const hsize_t dims[1] = {values.size()};
  const hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, dims, nullptr);
  const hid_t attr = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<char> fixed(values.size() * size, pad == H5T_STR_SPACEPAD ? ' ' : '\0');
  std::vector<const char*> pointers;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (size > 0)
      std::copy(values[i].begin(), values[i].end(), fixed.begin() + static_cast<std::ptrdiff_t>(i * size));
    pointers.push_back(values[i].c_str());
  }
  EXPECT_GE(H5Awrite(attr, type, size == 0 ? static_cast<const void*>(pointers.data()) : fixed.data()), 0);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

TEST(Trajectory, ReadsFixedLengthAndAsciiStringsAsNumpyAndH5pyWriteThem) {
  Scratch scratch;
  const auto path = scratch / "foreign.h5";
  Trajectory tr = sample(2);
  for (auto& run : tr.runs) run.q->conservativeResize(Eigen::NoChange, 2);
  write_trajectory(path, tr);
  h5::silence_errors();
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  // "manip-trajectory" fills its 16 bytes exactly: no terminator (it was read as 'manip-trajector').
  write_foreign_strings(file, "format", {"manip-trajectory"}, 16, H5T_STR_NULLPAD, true);
  write_foreign_strings(file, "robot", {"planar"}, 0, H5T_STR_NULLTERM, true);
  write_foreign_strings(file, "tip", {"ee"}, 8, H5T_STR_NULLTERM, true);
  write_foreign_strings(file, "command", {"make"}, 10, H5T_STR_SPACEPAD, true);
  write_foreign_strings(file, "joint_names", {"shoulder", "j2"}, 8, H5T_STR_NULLPAD, false);
  H5Fclose(file);
  const Trajectory back = read_trajectory(path);
  EXPECT_EQ(back.meta.robot, "planar");
  EXPECT_EQ(back.meta.tip, "ee");
  EXPECT_EQ(back.meta.command, "make");
  EXPECT_EQ(back.meta.joint_names, (std::vector<std::string>{"shoulder", "j2"}));
}

TEST(Trajectory, FixedTargetsAndUnitsPerDataset) {
  Scratch scratch;
  const auto path = scratch / "targets.h5";
  Trajectory tr = sample(2);
  tr.runs[0].M_target = (Eigen::Matrix2d() << 2.0, 0.5, 0.5, 1.0).finished();
  tr.runs[0].x_target = Eigen::Vector3d(0.1, 0.2, 0.3);
  write_trajectory(path, tr);
  const Trajectory back = read_trajectory(path);
  ASSERT_TRUE(back.runs[0].M_target && back.runs[0].x_target);
  EXPECT_EQ(Eigen::MatrixXd(*back.runs[0].M_target), Eigen::MatrixXd(*tr.runs[0].M_target));
  EXPECT_EQ(*back.runs[0].x_target, *tr.runs[0].x_target);
  EXPECT_FALSE(back.runs[1].M_target || back.runs[1].x_target);
  // Every dataset states its unit, as h5py users read it: t in s, x in m, position_error in m.
  h5::silence_errors();
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const std::pair<const char*, const char*> expected[] = {{"/runs/0000/t", "s"},
                                                          {"/runs/0000/x", "m"},
                                                          {"/runs/0000/x_target", "m"},
                                                          {"/runs/0000/diagnostics/position_error", "m"},
                                                          {"/runs/0001/x_cov", "m^2"}};
  for (const auto& [name, units] : expected) {
    const hid_t dataset = H5Dopen2(file, name, H5P_DEFAULT);
    EXPECT_EQ(h5::read_string(dataset, "units", name), std::optional<std::string>(units)) << name;
    H5Dclose(dataset);
  }
  // A unit other than the format's is refused, not misread.
  const hid_t t = H5Dopen2(file, "/runs/0001/t", H5P_DEFAULT);
  ASSERT_TRUE(h5::write_string(t, "units", "ms"));
  H5Dclose(t);
  H5Fclose(file);
  EXPECT_EQ(error_of<FileError>([&] { read_trajectory(path); }),
            path.string() + ": /runs/0001/t: attribute 'units': expected 's', got 'ms'");
  // Targets must fit the run's channels.
  tr.runs[0].M_target = Eigen::Matrix3d::Identity();
  EXPECT_EQ(error_of<InvalidInput>([&] { validate(tr, "f.h5"); }),
            "f.h5: /runs/0000/M_target: 3 x 3, but M is 2 x 2");
  tr.runs[0].M_target = (Eigen::Matrix2d() << 1.0, 2.0, 2.0, 1.0).finished();
  EXPECT_EQ(error_of<InvalidInput>([&] { validate(tr, "f.h5"); }),
            "f.h5: /runs/0000/M_target: not symmetric positive definite");
  tr.runs[0].M_target.reset();
  tr.runs[0].x_target = Eigen::Vector2d(0, 0);
  EXPECT_EQ(error_of<InvalidInput>([&] { validate(tr, "f.h5"); }),
            "f.h5: /runs/0000/x_target: 2 coordinates, but x has 3");
}

// ---- the strict reader: one test per kind of bad input ----

class BadTrajectory : public ::testing::Test {
 protected:
  // Writes a valid file, then applies `edit` to it through the HDF5 C API; returns the reader's message.
  std::string read_edited(const std::function<void(hid_t)>& edit) {
    write_trajectory(path_, sample(3));
    h5::silence_errors();
    const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(file, 0);
    edit(file);
    H5Fclose(file);
    const auto before = scratch_.entries();
    const std::string message = error_of<FileError>([&] { read_trajectory(path_); });
    EXPECT_EQ(scratch_.entries(), before) << "the reader must write nothing";
    return message;
  }

  // Replaces dataset `name` by a float64 array of shape `dims` and values `values`.
  static void replace(hid_t file, const std::string& name, const std::vector<hsize_t>& dims,
                      const std::vector<double>& values) {
    ASSERT_GE(H5Ldelete(file, name.c_str(), H5P_DEFAULT), 0);
    ASSERT_TRUE(h5::write_array(file, name, dims, values.data()));
  }

  // Reads dataset `name`, applies `change` to its row-major values, writes it back.
  static void modify(hid_t file, const std::string& name,
                     const std::function<void(std::vector<double>&)>& change) {
    h5::Array a = h5::read_array(file, name, name);
    change(a.values);
    replace(file, name, a.dims, a.values);
  }

  std::string prefix() const { return path_.string() + ": "; }

  Scratch scratch_;
  std::filesystem::path path_ = scratch_ / "demo.h5";
};

TEST_F(BadTrajectory, MissingFile) {
  EXPECT_EQ(error_of<FileError>([&] { read_trajectory(scratch_ / "absent.h5"); }),
            (scratch_ / "absent.h5").string() + ": no such file");
  EXPECT_TRUE(scratch_.entries().empty());
}

TEST_F(BadTrajectory, NotAnHdf5File) {
  test::write_text(path_, "t,q1\n0,1\n");
  EXPECT_EQ(error_of<FileError>([&] { read_trajectory(path_); }), prefix() + "not an HDF5 file");
}

TEST_F(BadTrajectory, TruncatedFile) {
  write_trajectory(path_, sample(3));
  std::filesystem::resize_file(path_, std::filesystem::file_size(path_) / 2);
  EXPECT_EQ(error_of<FileError>([&] { read_trajectory(path_); }),
            prefix() + "cannot open: truncated or corrupt HDF5 file");
  EXPECT_EQ(scratch_.entries(), std::set<std::string>{"demo.h5"});
}

TEST_F(BadTrajectory, UnknownFormatVersion) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_TRUE(h5::write_ints(f, "version", {3}, true)); }),
            prefix() + "/: unsupported format version 3 (this build reads versions 1 and 2)");
}

TEST_F(BadTrajectory, UnknownFormatVersionOfARun) {
  EXPECT_EQ(read_edited([](hid_t f) {
              const hid_t run = H5Gopen2(f, "/runs/0001", H5P_DEFAULT);
              ASSERT_TRUE(h5::write_ints(run, "version", {0}, true));
              H5Gclose(run);
            }),
            prefix() + "/runs/0001: unsupported format version 0 (this build reads versions 1 and 2)");
}

TEST_F(BadTrajectory, WrongFormatName) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_TRUE(h5::write_string(f, "format", "other")); }),
            prefix() + "/: attribute 'format': expected 'manip-trajectory', got 'other'");
}

TEST_F(BadTrajectory, MissingFormatAttribute) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Adelete(f, "format"), 0); }),
            prefix() + "/: missing attribute 'format' (expected 'manip-trajectory')");
}

TEST_F(BadTrajectory, MissingTime) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/runs/0001/t", H5P_DEFAULT), 0); }),
            prefix() + "/runs/0001/t: missing required channel");
}

TEST_F(BadTrajectory, CovarianceWithoutItsChannel) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/runs/0000/M", H5P_DEFAULT), 0); }),
            prefix() + "/runs/0000/M: missing required channel (M_cov needs M)");
}

TEST_F(BadTrajectory, MissingRuns) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/runs", H5P_DEFAULT), 0); }),
            prefix() + "/runs: missing required group");
}

TEST_F(BadTrajectory, GapInRunNumbers) {
  EXPECT_EQ(read_edited([](hid_t f) { ASSERT_GE(H5Ldelete(f, "/runs/0001", H5P_DEFAULT), 0); }),
            prefix() + "/runs/0002: expected runs named 0000, 0001, ... without gaps");
}

TEST_F(BadTrajectory, ShardAttributesWithRunsNamedFromZero) {
  // Shard 2/3 of 9 cases holds cases 3..5: its runs must be named 0003..0005.
  EXPECT_EQ(read_edited([](hid_t f) {
              ASSERT_TRUE(h5::write_ints(f, "shard", {2, 3}, false));
              ASSERT_TRUE(h5::write_ints(f, "cases", {9}, true));
              ASSERT_TRUE(h5::write_string(f, "batch", "0123456789abcdef"));
            }),
            prefix() + "/runs/0000: expected runs named 0003, 0004, ... without gaps");
}

TEST_F(BadTrajectory, ShardWithoutItsBatch) {
  EXPECT_EQ(read_edited([](hid_t f) {
              ASSERT_TRUE(h5::write_ints(f, "shard", {1, 3}, false));
              ASSERT_TRUE(h5::write_ints(f, "cases", {9}, true));
            }),
            prefix() + "/: attribute 'batch': expected the batch's digest (a shard file)");
}

TEST_F(BadTrajectory, ShardOfMoreShardsThanCases) {
  EXPECT_EQ(read_edited([](hid_t f) {
              ASSERT_TRUE(h5::write_ints(f, "shard", {1, 4}, false));
              ASSERT_TRUE(h5::write_ints(f, "cases", {3}, true));
              ASSERT_TRUE(h5::write_string(f, "batch", "0123456789abcdef"));
            }),
            prefix() + "/: attribute 'cases': expected the batch's case count, at least N (a shard file)");
}

TEST_F(BadTrajectory, UnknownChannel) {
  EXPECT_EQ(read_edited([](hid_t f) {
              ASSERT_TRUE(h5::write_array(f, "/runs/0000/qdot", {5, 7}, std::vector<double>(35).data()));
            }),
            prefix() + "/runs/0000/qdot: unknown channel (README lists the channels)");
}

TEST_F(BadTrajectory, ShapeMismatchBetweenChannels) {
  EXPECT_EQ(read_edited([](hid_t f) {
              replace(f, "/runs/0000/q", {4, 7}, std::vector<double>(28, 0.5));
            }),
            prefix() + "/runs/0000/q: shape mismatch: 4 time steps, but t has 5");
}

TEST_F(BadTrajectory, CovarianceOfTheWrongSize) {
  EXPECT_EQ(read_edited([](hid_t f) {
              replace(f, "/runs/0002/M_cov", {7, 5, 5}, std::vector<double>(175));
            }),
            prefix() + "/runs/0002/M_cov[0]: expected 6 x 6, got 5 x 5");
}

TEST_F(BadTrajectory, WrongRank) {
  EXPECT_EQ(read_edited([](hid_t f) { replace(f, "/runs/0000/x", {15}, std::vector<double>(15)); }),
            prefix() + "/runs/0000/x: expected a 2-D dataset (N x columns), got 1-D");
}

TEST_F(BadTrajectory, IntegerData) {
  EXPECT_EQ(read_edited([](hid_t f) {
              ASSERT_GE(H5Ldelete(f, "/runs/0000/t", H5P_DEFAULT), 0);
              const hsize_t dims[1] = {5};
              const long long values[5] = {0, 1, 2, 3, 4};
              const hid_t space = H5Screate_simple(1, dims, nullptr);
              const hid_t ds =
                  H5Dcreate2(f, "/runs/0000/t", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
              H5Dwrite(ds, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
              H5Dclose(ds);
              H5Sclose(space);
            }),
            prefix() + "/runs/0000/t: expected floating-point numbers");
}

TEST_F(BadTrajectory, NonFiniteManipulability) {
  EXPECT_EQ(read_edited([](hid_t f) { modify(f, "/runs/0001/M", [](auto& v) { v[2 * 9 + 4] = NAN; }); }),
            prefix() + "/runs/0001/M[2]: expected finite values");
}

TEST_F(BadTrajectory, NonFiniteTime) {
  EXPECT_EQ(read_edited([](hid_t f) { modify(f, "/runs/0000/t", [](auto& v) { v[1] = INFINITY; }); }),
            prefix() + "/runs/0000/t[1]: expected a finite number");
}

TEST_F(BadTrajectory, NonFiniteDiagnostic) {
  EXPECT_EQ(
      read_edited([](hid_t f) { modify(f, "/runs/0002/diagnostics/distance", [](auto& v) { v[6] = NAN; }); }),
      prefix() + "/runs/0002/diagnostics/distance[6]: expected a finite number");
}

TEST_F(BadTrajectory, ManipulabilityNotPositiveDefinite) {
  // M[3] of run 1 becomes diag(1, -1, 1).
  EXPECT_EQ(read_edited([](hid_t f) {
              modify(f, "/runs/0001/M", [](auto& v) {
                std::fill(v.begin() + 27, v.begin() + 36, 0.0);
                v[27] = 1;
                v[31] = -1;
                v[35] = 1;
              });
            }),
            prefix() + "/runs/0001/M[3]: not symmetric positive definite");
}

TEST_F(BadTrajectory, ManipulabilityNotSymmetric) {
  EXPECT_EQ(read_edited([](hid_t f) { modify(f, "/runs/0000/M", [](auto& v) { v[1] += 0.5; }); }),
            prefix() + "/runs/0000/M[0]: not symmetric positive definite");
}

TEST_F(BadTrajectory, CovarianceNotPositiveSemiDefinite) {
  EXPECT_EQ(read_edited([](hid_t f) {
              modify(f, "/runs/0000/x_cov", [](auto& v) {
                std::fill(v.begin() + 9, v.begin() + 18, 0.0);
                v[9] = -2;
              });
            }),
            prefix() + "/runs/0000/x_cov[1]: not a symmetric positive semi-definite covariance");
}

TEST_F(BadTrajectory, TimeNotIncreasing) {
  EXPECT_EQ(read_edited([](hid_t f) { modify(f, "/runs/0002/t", [](auto& v) { v[3] = v[2]; }); }),
            prefix() + "/runs/0002/t[3]: time not strictly increasing (0.02 then 0.02)");
}

TEST_F(BadTrajectory, JointNamesDoNotMatchColumns) {
  EXPECT_EQ(read_edited([](hid_t f) {
              ASSERT_TRUE(h5::write_strings(f, "joint_names", {"a", "b"}));
            }),
            prefix() + "/runs/0000/q: 7 columns, but 2 joint_names");
}

}  // namespace
}  // namespace manip::formats

// Channel names of a run (formats/channel.hpp): parsing, the dataset each name reaches, writing a channel
// back with its covariance, and a task's covariances through a file round trip and the reader's checks.
#include <gtest/gtest.h>

#include "manip/error.hpp"
#include "manip/formats/channel.hpp"
#include "manip/spd/mandel.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using test::error_of;
using test::Scratch;

TEST(Channel, NamesParseToTheirKindAndTask) {
  const ChannelName x = parse_channel("x", "--channel");
  EXPECT_EQ(x.kind, ChannelName::Kind::Euclidean);
  EXPECT_TRUE(x.task.empty());
  EXPECT_EQ(parse_channel("M", "--channel").kind, ChannelName::Kind::Spd);
  const ChannelName value = parse_channel("tasks/d.x-1/value", "--channel");
  EXPECT_EQ(value.kind, ChannelName::Kind::Euclidean);
  EXPECT_EQ(value.task, "d.x-1");
  const ChannelName m = parse_channel("tasks/system/M", "--channel");
  EXPECT_EQ(m.kind, ChannelName::Kind::Spd);
  EXPECT_EQ(m.task, "system");
  for (const std::string bad :
       {"q", "tasks/dx", "tasks//value", "tasks/a/b/value", "tasks/dx/M_cov", "tasks/../M", "dx/value", "X"})
    EXPECT_EQ(error_of<InvalidInput>([&] { parse_channel(bad, "here"); }),
              "here: unknown channel '" + bad + "' (expected x, M, tasks/NAME/value or tasks/NAME/M)");
}

// A run of 3 samples with x, M and two tasks: dx (value only) and system (value = vec(M), M).
Run sample_run() {
  Run run;
  run.t = Eigen::Vector3d(0.0, 0.1, 0.2);
  run.x = Eigen::MatrixXd::Random(3, 2);
  run.M = std::vector<SymMatrix>(3, SymMatrix::Identity(2, 2));
  run.tasks["dx"].value = Eigen::MatrixXd::Random(3, 3);
  std::vector<SymMatrix> ellipsoids;
  for (int k = 0; k < 3; ++k) ellipsoids.push_back((k + 2.0) * SymMatrix::Identity(2, 2));
  set_spd_channel(run, parse_channel("tasks/system/M", ""), ellipsoids,
                  std::vector<MandelMatrix>(3, 0.1 * MandelMatrix::Identity(3, 3)));
  return run;
}

TEST(Channel, EachNameReachesItsDatasetAndCovariance) {
  const formats::Run run = sample_run();
  EXPECT_EQ(euclidean_channel(run, parse_channel("x", "")), &*run.x);
  EXPECT_EQ(euclidean_channel(run, parse_channel("tasks/dx/value", "")), &run.tasks.at("dx").value);
  EXPECT_EQ(spd_channel(run, parse_channel("M", "")), &*run.M);
  EXPECT_EQ(spd_channel(run, parse_channel("tasks/system/M", "")), &*run.tasks.at("system").M);
  EXPECT_EQ(spd_covariance(run, parse_channel("tasks/system/M", "")), &*run.tasks.at("system").M_cov);
  EXPECT_EQ(spd_covariance(run, parse_channel("M", "")), nullptr) << "the run has no M_cov";
  EXPECT_EQ(spd_channel(run, parse_channel("tasks/dx/M", "")), nullptr) << "dx has no ellipsoids";
  EXPECT_EQ(euclidean_channel(run, parse_channel("tasks/dy/value", "")), nullptr);
  EXPECT_EQ(euclidean_channel(run, parse_channel("M", "")), nullptr) << "an SPD name is not Euclidean";
  EXPECT_EQ(channels_of(run), "x, M, tasks/dx/value, tasks/system/value, tasks/system/M");
  EXPECT_EQ(channels_of(formats::Run{}), "none");
  for (Eigen::Index k = 0; k < 3; ++k)
    EXPECT_EQ(run.tasks.at("system").value.row(k).transpose(),
              mandel::vec(run.tasks.at("system").M->at(static_cast<std::size_t>(k))))
        << "a manipulability task's value is vec(M)";
}

TEST(Channel, ATasksCovariancesAreWrittenReadBackAndChecked) {
  const Scratch scratch;
  Trajectory written;
  written.runs.push_back(sample_run());
  set_euclidean_channel(written.runs[0], parse_channel("tasks/dx/value", ""),
                        written.runs[0].tasks["dx"].value,
                        std::vector<Eigen::MatrixXd>(3, Eigen::Matrix3d::Identity()));
  write_trajectory(scratch / "reference.h5", written);
  const formats::Run read = read_trajectory(scratch / "reference.h5").runs.at(0);
  EXPECT_EQ(read.tasks, written.runs[0].tasks);

  Trajectory bad = written;
  bad.runs[0].tasks["dx"].value_cov->at(1) = Eigen::Matrix2d::Identity();
  EXPECT_EQ(error_of<InvalidInput>([&] { write_trajectory(scratch / "bad.h5", bad); }),
            (scratch / "bad.h5").string() + ": /runs/0000/tasks/dx/value_cov[1]: expected 3 x 3, got 2 x 2");
  bad = written;
  bad.runs[0].tasks["system"].M.reset();
  EXPECT_EQ(error_of<InvalidInput>([&] { write_trajectory(scratch / "bad.h5", bad); }),
            (scratch / "bad.h5").string() +
                ": /runs/0000/tasks/system/M: missing required channel (M_cov needs M)");
  bad = written;
  bad.runs[0].tasks["system"].M_cov->at(2)(0, 0) = -1.0;
  EXPECT_EQ(error_of<InvalidInput>([&] { write_trajectory(scratch / "bad.h5", bad); }),
            (scratch / "bad.h5").string() +
                ": /runs/0000/tasks/system/M_cov[2]: not a symmetric positive semi-definite covariance");
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"reference.h5"});
}

}  // namespace
}  // namespace manip::formats

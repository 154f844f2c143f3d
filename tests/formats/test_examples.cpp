// The example files of formats/README.md (data/examples/) are valid, hold what the README says, and are
// reproduced by their generator; reference.h5 and model.json come from h5py/json, not from our writers.

#include <gtest/gtest.h>

#include "manip/formats/csv_import.hpp"
#include "manip/formats/model_file.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

const std::filesystem::path kExamples = std::filesystem::path(MANIP_SOURCE_DIR) / "data" / "examples";

TEST(Examples, DemonstrationsAreTheImportedCsvFiles) {
  const Trajectory demos = read_trajectory(kExamples / "demos.h5");
  EXPECT_EQ(demos.meta.robot, "data/robots/planar_3dof.urdf");
  EXPECT_EQ(demos.meta.joint_names, (std::vector<std::string>{"joint1", "joint2", "joint3"}));
  ASSERT_EQ(demos.runs.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r) {
    const formats::Run csv = read_demonstration_csv(kExamples / ("demo" + std::to_string(r + 1) + ".csv"));
    EXPECT_EQ(demos.runs[r].t, csv.t);
    EXPECT_EQ(*demos.runs[r].q, *csv.q);
    EXPECT_EQ(demos.runs[r].t.size(), 11);
  }
}

TEST(Examples, ReferenceProfileHasEveryChannel) {
  const Trajectory ref = read_trajectory(kExamples / "reference.h5");
  EXPECT_EQ(ref.meta.manipulability, "velocity");
  EXPECT_EQ(ref.meta.task_rows, (std::vector<int>{0, 1}));
  ASSERT_EQ(ref.runs.size(), 1u);
  const formats::Run& run = ref.runs[0];
  EXPECT_EQ(run.t.size(), 11);
  EXPECT_EQ(run.x->cols(), 2);
  EXPECT_EQ(run.x_cov->at(10).rows(), 2);
  EXPECT_EQ(run.M->at(0), (Eigen::Matrix2d() << 0.4, 0.0, 0.0, 0.2).finished());
  EXPECT_TRUE(run.M->at(10).isApprox((Eigen::Matrix2d() << 0.6, 0.05, 0.05, 0.3).finished(), 1e-12));
  EXPECT_EQ(run.M_cov->at(0).rows(), 3);
  EXPECT_EQ(run.diagnostics.at("distance")(0), 0.3);
}

TEST(Examples, ModelIsValidAndLaidOutAsOurWriterDoes) {
  const GmmModel model = read_model(kExamples / "model.json");
  EXPECT_EQ(model.factors, (std::vector<spd::Factor>{spd::Factor::euclidean(1), spd::Factor::spd(2)}));
  EXPECT_EQ(model.priors, (std::vector<double>{0.4, 0.6}));
  EXPECT_EQ(model.means[1], (Eigen::Vector<double, 5>(0.75, 0.55, 0.04, 0.04, 0.27)));
  EXPECT_EQ(format_model(model), test::read_text(kExamples / "model.json"));
}

TEST(Examples, GeneratorReproducesTheCommittedFiles) {
  const test::Scratch scratch;
  test::output_of(std::string(MANIP_PYTHON) + " " + (kExamples / "make_examples.py").string() + " " +
                  scratch.dir().string());
  for (const char* name : {"demo1.csv", "demo2.csv", "model.json"}) {
    EXPECT_EQ(test::read_text(scratch / name), test::read_text(kExamples / name)) << name;
  }
  const Trajectory fresh = read_trajectory(scratch / "reference.h5");
  const Trajectory committed = read_trajectory(kExamples / "reference.h5");
  EXPECT_EQ(fresh.meta, committed.meta);
  EXPECT_EQ(fresh.runs[0].t, committed.runs[0].t);
  for (std::size_t i = 0; i < 11; ++i) EXPECT_EQ(fresh.runs[0].M->at(i), committed.runs[0].M->at(i));
}

}  // namespace
}  // namespace manip::formats

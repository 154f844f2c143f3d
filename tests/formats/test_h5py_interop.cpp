// Our HDF5 files are what other tools expect: /usr/bin/python3 + h5py reads the shapes, dtypes, values
// and attributes formats/README.md specifies (N first, row-major, float64, text attributes as str).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "manip/formats/trajectory_file.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using nlohmann::json;

// Checks that `dataset` (from h5py) has shape `dims` and the row-major values of `element(i, j, k)`.
template <class Element>
void expect_dataset(const json& dataset, const std::vector<int>& dims, Element element) {
  ASSERT_TRUE(dataset.is_object());
  EXPECT_EQ(dataset["dtype"], "float64");
  ASSERT_EQ(dataset["shape"], json(dims));
  const json& v = dataset["values"];
  for (int i = 0; i < dims[0]; ++i) {
    if (dims.size() == 1) {
      EXPECT_EQ(v[i].get<double>(), element(i, 0, 0));
      continue;
    }
    for (int j = 0; j < dims[1]; ++j) {
      if (dims.size() == 2) {
        EXPECT_EQ(v[i][j].get<double>(), element(i, j, 0));
        continue;
      }
      for (int k = 0; k < dims[2]; ++k) EXPECT_EQ(v[i][j][k].get<double>(), element(i, j, k));
    }
  }
}

TEST(H5pyInterop, PythonReadsShapesValuesAndAttributes) {
  const test::Scratch scratch;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-1, 1);
  const int n = 6, dim = 3, mandel = 6;
  formats::Run run;
  run.meta.joint_names = {"j1", "j2"};
  run.t = Eigen::VectorXd::LinSpaced(n, 0.0, 0.5);
  run.q = Eigen::MatrixXd(n, 2);
  run.x = Eigen::MatrixXd(n, 3);
  for (Eigen::Index i = 0; i < run.q->size(); ++i) (*run.q)(i) = uniform(rng);
  for (Eigen::Index i = 0; i < run.x->size(); ++i) (*run.x)(i) = uniform(rng);
  run.M.emplace();
  run.M_cov.emplace();
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(dim, dim, [&] { return uniform(rng); });
    run.M->push_back(a * a.transpose() + Eigen::MatrixXd::Identity(dim, dim));
    Eigen::MatrixXd c = Eigen::MatrixXd::NullaryExpr(mandel, mandel, [&] { return uniform(rng); });
    run.M_cov->push_back(c * c.transpose());
  }
  run.diagnostics["distance"] = Eigen::VectorXd::LinSpaced(n, 1.0, 0.0);
  Trajectory tr;
  tr.meta = {"panda", "panda_link8", "velocity", {0, 1, 2}, "SI", "manip-regress model.json", {}, {}, {}};
  tr.runs = {run, run};
  tr.runs[1].t.array() += 1.0;
  write_trajectory(scratch / "out.h5", tr);

  const json dump =
      json::parse(test::output_of(std::string(MANIP_PYTHON) + " " + MANIP_SOURCE_DIR +
                                  "/tests/formats/dump_with_h5py.py " + (scratch / "out.h5").string()));
  EXPECT_EQ(dump["attrs"], json({{"format", "manip-trajectory"},
                                 {"version", 1},
                                 {"robot", "panda"},
                                 {"tip", "panda_link8"},
                                 {"manipulability", "velocity"},
                                 {"task_rows", {0, 1, 2}},
                                 {"units", "SI"},
                                 {"command", "manip-regress model.json"}}));
  ASSERT_EQ(dump["runs"].size(), 2u);
  EXPECT_EQ(dump["runs"]["0001"]["attrs"],
            json({{"format", "manip-trajectory"}, {"version", 1}, {"joint_names", {"j1", "j2"}}}));
  for (const char* name : {"0000", "0001"}) {
    const formats::Run& r = tr.runs[name[3] == '0' ? 0 : 1];
    const json& d = dump["runs"][name]["datasets"];
    EXPECT_EQ(d.size(), 6u);
    expect_dataset(d["t"], {n}, [&](int i, int, int) { return r.t(i); });
    expect_dataset(d["q"], {n, 2}, [&](int i, int j, int) { return (*r.q)(i, j); });
    expect_dataset(d["x"], {n, 3}, [&](int i, int j, int) { return (*r.x)(i, j); });
    expect_dataset(d["M"], {n, dim, dim}, [&](int i, int j, int k) { return (*r.M)[i](j, k); });
    expect_dataset(d["M_cov"], {n, mandel, mandel}, [&](int i, int j, int k) { return (*r.M_cov)[i](j, k); });
    expect_dataset(d["diagnostics/distance"], {n},
                   [&](int i, int, int) { return r.diagnostics.at("distance")(i); });
  }
}

}  // namespace
}  // namespace manip::formats

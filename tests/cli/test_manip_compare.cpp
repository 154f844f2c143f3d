// End-to-end tests of manip-compare on real trajectory files: the table's measures against a reference,
// the three formats, and bad input refused with exit code 2, one line and no output file.

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"
#include "manip/spd/geometry.hpp"

namespace {

using manip::SymMatrix;
namespace formats = manip::formats;

SymMatrix diag(double a, double b) {
  SymMatrix m = SymMatrix::Zero(2, 2);
  m(0, 0) = a;
  m(1, 1) = b;
  return m;
}

// A run of 5 samples whose ellipsoid moves geometrically from diag(4, 1) to diag(1, 1) * 4^(rate*t).
formats::Run result(double rate) {
  formats::Run run;
  run.t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.4);
  run.q = Eigen::MatrixXd::Zero(5, 2);
  run.x = Eigen::MatrixXd::Zero(5, 2);
  run.M.emplace();
  for (int i = 0; i < 5; ++i) {
    run.q->row(i) << 0.1 * i * rate, 0.0;  // largest step 0.1 * rate
    run.x->row(i) << 0.01 * i, 0.0;        // drifts 0.04 m in total
    run.M->push_back(diag(std::pow(4.0, 1.0 - rate * i / 4.0), 1.0));
  }
  return run;
}

void save(const manip::testing::fs::path& path, std::vector<formats::Run> runs) {
  formats::Trajectory t;
  t.meta.units = "SI";
  t.runs = std::move(runs);
  formats::write_trajectory(path, t);
}

class ManipCompare : public manip::testing::CliTest {
 protected:
  ManipCompare() {
    formats::Run ref;
    ref.t = Eigen::VectorXd::Zero(1);
    ref.M.emplace(1, diag(1.0, 1.0));
    save(work() / "ref.h5", {ref});
    save(work() / "fast.h5", {result(1.0)});
    save(work() / "slow.h5", {result(0.5), result(0.25)});
  }
};

TEST_F(ManipCompare, JsonTableHasTheMeasures) {
  const auto r =
      run("manip-compare", "fast=fast.h5 slow=slow.h5 --reference ref.h5 --tolerance 0.5 --format json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto table = nlohmann::json::parse(r.out);
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[0]["run"], "fast");
  EXPECT_EQ(table[1]["run"], "slow#0");
  EXPECT_EQ(table[2]["run"], "slow#1");
  const double d0 = std::log(4.0);  // d(diag(4,1), I)
  EXPECT_NEAR(table[0]["initial_distance"].get<double>(), d0, 1e-12);
  EXPECT_NEAR(table[0]["final_distance"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(table[1]["final_distance"].get<double>(), 0.5 * d0, 1e-12);
  // fast: d_t = d0 (1 - t/4) <= 0.5 first at t = 3 (d0/4 = 0.35); slow#1: d0 (1 - t/16) never.
  EXPECT_EQ(table[0]["steps_to_tolerance"], 3);
  EXPECT_TRUE(table[2]["steps_to_tolerance"].is_null());
  EXPECT_NEAR(table[0]["max_step_change"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(table[1]["max_step_change"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(table[0]["max_position_error"].get<double>(), 0.04, 1e-12);  // drift without a reference x
  EXPECT_TRUE(table[0]["time_per_step"].is_null());
}

TEST_F(ManipCompare, MarkdownAndCsvToFiles) {
  ASSERT_EQ(run("manip-compare", "fast=fast.h5 --reference ref.h5 -o table.md").code, 0);
  const std::string md = manip::testing::read_text(work() / "table.md");
  EXPECT_NE(md.find("| run | steps | initial distance"), std::string::npos) << md;
  EXPECT_NE(md.find("| fast | 4 | 1.386 | 0 |"), std::string::npos) << md;
  const auto csv = run("manip-compare", "fast.h5 --reference ref.h5 --format csv");
  ASSERT_EQ(csv.code, 0) << csv.err;
  EXPECT_EQ(csv.out.substr(0, 16), "run,steps,initia");
  EXPECT_NE(csv.out.find("\nfast.h5,4,1.386,0,"), std::string::npos) << csv.out;
}

TEST_F(ManipCompare, BadInputIsRefusedAndLeavesNothing) {
  formats::Run big;
  big.t = Eigen::VectorXd::Zero(1);
  big.M.emplace(1, SymMatrix::Identity(3, 3));
  save(work() / "ref3.h5", {big});
  const auto before = files();
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {Case{"fast=missing.h5 -o t.md", "missing.h5"},
                        Case{"fast=fast.h5 --reference ref3.h5 -o t.md", "but the reference's are 3x3"},
                        Case{"=fast.h5 -o t.md", "expected LABEL=FILE"},
                        Case{"fast.h5 --reference ref.h5 --reference-run 3 -o t.md", "the file has 1 runs"},
                        Case{"fast.h5 -o fast.h5", "fast.h5"}}) {
    const auto r = run("manip-compare", c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(files(), before) << c.args;
  }
}

}  // namespace

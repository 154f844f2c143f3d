#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "manip/error.hpp"
#include "manip/formats/model_file.hpp"
#include "scratch.hpp"

namespace manip::formats {
namespace {

using nlohmann::json;
using test::error_of;
using test::Scratch;

Eigen::MatrixXd random_spd(std::mt19937& rng, int dim) {
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(dim, dim, [&] { return normal(rng); });
  return a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(dim, dim);
}

// A 3-component GMM on time x R^3 x SPD(D): the data of a manipulability-profile model.
GmmModel sample(int dim) {
  std::mt19937 rng(5 + dim);
  GmmModel m;
  m.factors = {spd::Factor::euclidean(1), spd::Factor::euclidean(3), spd::Factor::spd(dim)};
  m.factor_names = {"t", "x", "M"};
  m.input = {"t"};
  m.output = {"x", "M"};
  m.priors = {0.2, 0.3, 0.5};
  const int point = 1 + 3 + dim * dim, tangent = 1 + 3 + dim * (dim + 1) / 2;
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd mean(point);
    mean.head(4) = Eigen::VectorXd::Random(4);
    mean.tail(dim * dim) = random_spd(rng, dim).reshaped();
    m.means.push_back(mean);
    m.covariances.push_back(random_spd(rng, tangent));
  }
  m.training = {{"components", 3}, {"iterations", 42}, {"tolerance", 1e-6}, {"seed", 1}};
  m.log_likelihood = -123.456789;
  return m;
}

void expect_same(const GmmModel& a, const GmmModel& b) {
  EXPECT_EQ(a.factors, b.factors);
  EXPECT_EQ(a.factor_names, b.factor_names);
  EXPECT_EQ(a.input, b.input);
  EXPECT_EQ(a.output, b.output);
  EXPECT_EQ(a.priors, b.priors);
  EXPECT_EQ(a.means, b.means);
  EXPECT_EQ(a.covariances, b.covariances);
  EXPECT_EQ(a.training, b.training);
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
}

class ModelRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(ModelRoundTrip, FileIsReadBackExactly) {
  const Scratch scratch;
  const GmmModel written = sample(GetParam());
  write_model(scratch / "model.json", written);
  expect_same(written, read_model(scratch / "model.json"));
  EXPECT_EQ(scratch.entries(), std::set<std::string>{"model.json"});
}

INSTANTIATE_TEST_SUITE_P(ManipulabilitySizes, ModelRoundTrip, ::testing::Values(2, 3, 6));

TEST(Model, SpdMeanIsANestedMatrixAndTheMandelOrderIsStated) {
  GmmModel m = sample(2);
  m.means[0].tail(4) << 2.0, 0.5, 0.5, 3.0;
  const json j = json::parse(format_model(m));
  EXPECT_EQ(j["components"][0]["mean"]["M"], json::parse("[[2.0, 0.5], [0.5, 3.0]]"));
  EXPECT_EQ(j["components"][0]["mean"]["x"].size(), 3u);
  EXPECT_EQ(j["tangent_coordinates"],
            json({"t(1)", "x(1)", "x(2)", "x(3)", "M(1,1)", "M(2,2)", "sqrt2*M(1,2)"}));
  EXPECT_EQ(j["components"][1]["covariance"].size(), 7u);
}

TEST(Model, MandelOrderIsDiagonalThenSuperdiagonals) {
  EXPECT_EQ(tangent_coordinates({spd::Factor::spd(3)}, {"M"}),
            (std::vector<std::string>{"M(1,1)", "M(2,2)", "M(3,3)", "sqrt2*M(1,2)", "sqrt2*M(2,3)",
                                      "sqrt2*M(1,3)"}));
  EXPECT_EQ(tangent_coordinates({spd::Factor::spd(6)}, {"M"}).size(), 21u);
  EXPECT_EQ(tangent_coordinates({spd::Factor::spd(6)}, {"M"}).back(), "sqrt2*M(1,6)");
}

TEST(Model, MatrixRowsStayOnOneLine) {
  const std::string text = format_model(sample(2));
  EXPECT_NE(text.find("\"format\": \"manip-model\""), std::string::npos);
  EXPECT_NE(text.find("\"tangent_coordinates\": [\"t(1)\", \"x(1)\""), std::string::npos) << text;
}

TEST(Model, WriterRefusesInvalidModelAndLeavesNothing) {
  const Scratch scratch;
  GmmModel m = sample(3);
  m.priors = {0.5, 0.5, 0.5};
  EXPECT_EQ(error_of<InvalidInput>([&] { write_model(scratch / "m.json", m); }),
            (scratch / "m.json").string() + ": /components: priors sum to 1.5, expected 1");
  m = sample(3);
  m.means[1](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of<InvalidInput>([&] { write_model(scratch / "m.json", m); }),
            (scratch / "m.json").string() + ": /components/1/mean: expected finite values");
  EXPECT_TRUE(scratch.entries().empty());
}

// ---- the strict reader: one test per kind of bad input ----

class BadModel : public ::testing::Test {
 protected:
  // Applies `edit` to the JSON of a valid model, writes it, and returns the reader's message.
  std::string read_edited(const std::function<void(json&)>& edit) {
    json j = json::parse(format_model(sample(2)));
    edit(j);
    return read_text(j.dump(1));
  }

  std::string read_text(const std::string& text) {
    test::write_text(path_, text);
    const std::string message = error_of<FileError>([&] { read_model(path_); });
    EXPECT_EQ(scratch_.entries(), std::set<std::string>{"model.json"}) << "the reader must write nothing";
    return message;
  }

  std::string prefix() const { return path_.string() + ": "; }

  Scratch scratch_;
  std::filesystem::path path_ = scratch_ / "model.json";
};

TEST_F(BadModel, MissingFile) {
  EXPECT_EQ(error_of<FileError>([&] { read_model(scratch_ / "absent.json"); }),
            (scratch_ / "absent.json").string() + ": no such file");
  EXPECT_TRUE(scratch_.entries().empty());
}

TEST_F(BadModel, NotAJsonFile) {
  EXPECT_EQ(read_text("\x89HDF\r\n\x1a\n"),
            prefix() +
                "not valid JSON: parse error at line 1, column 1: syntax error "
                "while parsing value - invalid literal");
}

TEST_F(BadModel, TruncatedFile) {
  const std::string text = format_model(sample(2));
  const std::string message = read_text(text.substr(0, text.size() / 2));
  EXPECT_TRUE(message.starts_with(prefix() + "not valid JSON: parse error at line ")) << message;
  EXPECT_NE(message.find("unexpected end of input"), std::string::npos) << message;
}

TEST_F(BadModel, UnknownFormatVersion) {
  EXPECT_EQ(read_edited([](json& j) { j["version"] = 2; }),
            prefix() + "/version: unsupported format version 2 (this build reads version 1)");
}

TEST_F(BadModel, WrongFormatName) {
  EXPECT_EQ(read_edited([](json& j) { j["format"] = "manip-trajectory"; }),
            prefix() + "/format: expected 'manip-model', got 'manip-trajectory'");
}

TEST_F(BadModel, MissingRequiredField) {
  EXPECT_EQ(read_edited([](json& j) { j["components"][1].erase("covariance"); }),
            prefix() + "/components/1/covariance: missing required field");
  EXPECT_EQ(read_edited([](json& j) { j["components"][2]["mean"].erase("M"); }),
            prefix() + "/components/2/mean/M: missing required field");
}

TEST_F(BadModel, MisspeltField) {
  EXPECT_EQ(read_edited([](json& j) { j["components"][0]["weight"] = 0.2; }),
            prefix() + "/components/0/weight: unknown field");
}

TEST_F(BadModel, ShapeMismatch) {
  EXPECT_EQ(read_edited([](json& j) { j["components"][0]["covariance"].erase(6); }),
            prefix() + "/components/0/covariance: expected 7 entries, got 6");
  EXPECT_EQ(read_edited([](json& j) {
              j["components"][1]["mean"]["M"][1] = {1.0, 2.0, 3.0};
            }),
            prefix() + "/components/1/mean/M/1: expected 2 entries, got 3");
  EXPECT_EQ(read_edited([](json& j) { j["components"][1]["mean"]["x"] = "far"; }),
            prefix() + "/components/1/mean/x: expected an array");
}

TEST_F(BadModel, NonFiniteValue) {
  // JSON has no NaN or infinity; an overflowing literal is the way a non-finite number gets in.
  const std::string text = format_model(sample(2));
  const std::size_t at = text.find("\"prior\": ") + 9;
  const std::string message = read_text(text.substr(0, at) + "1e999" + text.substr(text.find(',', at)));
  EXPECT_TRUE(message.starts_with(prefix() + "not valid JSON: ")) << message;
  EXPECT_NE(message.find("1e999"), std::string::npos) << message;
  EXPECT_EQ(read_edited([](json& j) { j["components"][0]["mean"]["t"][0] = nullptr; }),
            prefix() + "/components/0/mean/t/0: expected a number");
}

TEST_F(BadModel, MeanNotPositiveDefinite) {
  EXPECT_EQ(read_edited([](json& j) { j["components"][1]["mean"]["M"] = json::parse("[[1, 2], [2, 1]]"); }),
            prefix() + "/components/1/mean/M: not symmetric positive definite");
  EXPECT_EQ(read_edited([](json& j) { j["components"][1]["mean"]["M"] = json::parse("[[2, 1], [0, 2]]"); }),
            prefix() + "/components/1/mean/M: not symmetric positive definite");
}

TEST_F(BadModel, CovarianceNotPositiveDefinite) {
  EXPECT_EQ(read_edited([](json& j) {
              for (auto& row : j["components"][2]["covariance"]) row[3] = 0.0;
              for (auto& v : j["components"][2]["covariance"][3]) v = 0.0;
            }),
            prefix() + "/components/2/covariance: not symmetric positive definite");
}

TEST_F(BadModel, PriorsDoNotSumToOne) {
  EXPECT_EQ(read_edited([](json& j) { j["components"][0]["prior"] = 0.7; }),
            prefix() + "/components: priors sum to 1.5, expected 1");
  EXPECT_EQ(read_edited([](json& j) { j["components"][0]["prior"] = -0.2; }),
            prefix() + "/components/0/prior: expected a positive number");
}

TEST_F(BadModel, TangentCoordinatesInAnotherOrder) {
  EXPECT_EQ(read_edited([](json& j) { std::swap(j["tangent_coordinates"][4], j["tangent_coordinates"][6]); }),
            prefix() +
                "/tangent_coordinates: expected [\"t(1)\",\"x(1)\",\"x(2)\",\"x(3)\",\"M(1,1)\",\"M(2,2)\","
                "\"sqrt2*M(1,2)\"] (Mandel order, README)");
}

TEST_F(BadModel, UnknownFactor) {
  EXPECT_EQ(read_edited([](json& j) { j["input"] = {"time"}; }),
            prefix() + "/input/0: 'time' is not a factor name");
  EXPECT_EQ(read_edited([](json& j) { j["factors"][2]["kind"] = "sphere"; }),
            prefix() + "/factors/2/kind: expected 'euclidean' or 'spd', got 'sphere'");
  EXPECT_EQ(read_edited([](json& j) { j["factors"][2]["dim"] = 7; }),
            prefix() + "/factors/2/dim: expected 1 to 6");
}

}  // namespace
}  // namespace manip::formats

#pragma once
// Model files (formats/README.md, "Model file"): a Gaussian mixture on a product manifold of Euclidean and
// SPD factors (Eq:tensorPDFmanifold), as JSON that is readable and editable by hand.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "manip/formats/atomic_file.hpp"
#include "manip/spd/product.hpp"

namespace manip::formats {

inline constexpr const char* kModelFormat = "manip-model";
inline constexpr int kModelVersion = 1;

/// A K-component GMM on the product of `factors`. Points and tangent vectors use the flat layout of
/// spd::ProductManifold: a mean stores an SPD factor's D x D matrix column-major (D*D entries), a
/// covariance is tangent_size x tangent_size in tangent coordinates at its mean, an SPD factor's block in
/// Mandel order (mandel.hpp).
struct GmmModel {
  std::vector<spd::Factor> factors;
  std::vector<std::string> factor_names;               ///< one per factor, distinct (e.g. "t", "x", "M")
  std::vector<std::string> input, output;              ///< factor names GMR conditions on / predicts
  std::vector<double> priors;                          ///< K, positive, summing to 1
  std::vector<Eigen::VectorXd> means;                  ///< K flat points
  std::vector<Eigen::MatrixXd> covariances;            ///< K, symmetric positive definite
  nlohmann::json training = nlohmann::json::object();  ///< training settings (free-form object)
  double log_likelihood = 0;                           ///< of the training data
};

/// Labels of the tangent coordinates in order, e.g. {"t(1)", "M(1,1)", "M(2,2)", "sqrt2*M(1,2)"}, as
/// written to the file's "tangent_coordinates" field.
std::vector<std::string> tangent_coordinates(const std::vector<spd::Factor>& factors,
                                             const std::vector<std::string>& names);

/// Throws InvalidInput naming `source` and the field (JSON pointer) of the first violated rule.
void validate(const GmmModel& model, const std::string& source);

/// Parses and validates model JSON; throws FileError naming `source`, the field and the expectation.
GmmModel parse_model(std::string_view text, const std::string& source);
/// Reads and validates a model file; throws FileError.
GmmModel read_model(const std::filesystem::path& path);

/// Validates (InvalidInput) and formats the model as JSON text, matrices one row per line.
std::string format_model(const GmmModel& model);
/// Validates and writes the model into out.temp_path(); the caller commits.
void write_model(const AtomicFile& out, const GmmModel& model);
/// Validates and writes the model to `path` atomically.
void write_model(const std::filesystem::path& path, const GmmModel& model);

}  // namespace manip::formats

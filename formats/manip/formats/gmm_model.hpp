#pragma once
// Conversion between the learning library's mixture (learning::Gmm) and the model file's GmmModel
// (model_file.hpp). Both use the flat point and tangent layout of spd::ProductManifold, so the conversion
// copies numbers and adds or drops the names the file carries.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "manip/formats/model_file.hpp"
#include "manip/learning/gmm.hpp"

namespace manip::formats {

/// The model file of `model`: one name per factor of model.manifold, the factor names GMR conditions on
/// (input) and predicts (output), the training settings and the training log-likelihood. Throws
/// InvalidInput if the result breaks a model-file rule (validate(GmmModel)), e.g. a zero prior.
GmmModel to_model_file(const learning::Gmm& model, std::vector<std::string> factor_names,
                       std::vector<std::string> input, std::vector<std::string> output,
                       nlohmann::json training, double log_likelihood);

/// The mixture of a model file. The priors are divided by their sum (the file accepts a sum within 1e-6
/// of 1, as hand-edited files have). Throws InvalidInput naming `source` if the file breaks a model-file
/// rule or learning::validate refuses the mixture.
learning::Gmm from_model_file(const GmmModel& file, const std::string& source);

/// Indices into file.factors of the factors called `names`, in the order given; throws InvalidInput
/// naming `source` for a name that is not a factor.
std::vector<int> factor_indices(const GmmModel& file, const std::vector<std::string>& names,
                                const std::string& source);

}  // namespace manip::formats

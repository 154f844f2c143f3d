#include "manip/formats/gmm_model.hpp"

#include <algorithm>
#include <utility>

#include "manip/error.hpp"

namespace manip::formats {

GmmModel to_model_file(const learning::Gmm& model, std::vector<std::string> factor_names,
                       std::vector<std::string> input, std::vector<std::string> output,
                       nlohmann::json training, double log_likelihood) {
  GmmModel file;
  file.factors = model.manifold.factors();
  file.factor_names = std::move(factor_names);
  file.input = std::move(input);
  file.output = std::move(output);
  file.priors.assign(model.priors.data(), model.priors.data() + model.priors.size());
  file.means = model.means;
  file.covariances = model.covariances;
  file.training = std::move(training);
  file.log_likelihood = log_likelihood;
  validate(file, "model");
  return file;
}

learning::Gmm from_model_file(const GmmModel& file, const std::string& source) {
  validate(file, source);
  Eigen::VectorXd priors =
      Eigen::Map<const Eigen::VectorXd>(file.priors.data(), static_cast<Eigen::Index>(file.priors.size()));
  priors /= priors.sum();
  learning::Gmm model{spd::ProductManifold(file.factors), priors, file.means, file.covariances};
  try {
    learning::validate(model);
  } catch (const InvalidInput& e) {
    throw InvalidInput(source + ": " + e.what());
  }
  return model;
}

std::vector<int> factor_indices(const GmmModel& file, const std::vector<std::string>& names,
                                const std::string& source) {
  std::vector<int> indices;
  for (const auto& name : names) {
    const auto it = std::find(file.factor_names.begin(), file.factor_names.end(), name);
    if (it == file.factor_names.end()) throw InvalidInput(source + ": '" + name + "' is not a factor name");
    indices.push_back(static_cast<int>(it - file.factor_names.begin()));
  }
  return indices;
}

}  // namespace manip::formats

#include "manip/formats/model_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "manip/error.hpp"
#include "manip/formats/text_file.hpp"
#include "manip/formats/validation.hpp"
#include "manip/number_text.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::formats {

namespace {

using nlohmann::json;
using nlohmann::ordered_json;  // output keeps the README's field order
using Problem = std::optional<std::string>;

constexpr int kMaxEuclideanDim = 1000;

std::string component_path(std::size_t k) { return "/components/" + std::to_string(k); }

// The D x D matrix of an SPD factor stored column-major at `offset` of a flat point.
Eigen::MatrixXd spd_block(const Eigen::VectorXd& point, int offset, int dim) {
  return Eigen::Map<const Eigen::MatrixXd>(point.data() + offset, dim, dim);
}

Problem names_problem(const std::vector<std::string>& names, const std::set<std::string>& factors,
                      const char* field) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string where = std::string("/") + field + "/" + std::to_string(i);
    if (!factors.contains(names[i])) return where + ": '" + names[i] + "' is not a factor name";
    if (!seen.insert(names[i]).second) return where + ": '" + names[i] + "' listed twice";
  }
  return std::nullopt;
}

Problem factors_problem(const GmmModel& m, int& point_size, int& tangent_size) {
  if (m.factors.empty()) return "/factors: expected at least one factor";
  if (m.factor_names.size() != m.factors.size()) return "/factors: expected one name per factor";
  std::set<std::string> names;
  point_size = tangent_size = 0;
  for (std::size_t i = 0; i < m.factors.size(); ++i) {
    const std::string where = "/factors/" + std::to_string(i);
    const spd::Factor& f = m.factors[i];
    const int max_dim = f.kind == spd::Factor::Kind::Spd ? kMaxSpdDim : kMaxEuclideanDim;
    if (f.dim < 1 || f.dim > max_dim) return where + "/dim: expected 1 to " + std::to_string(max_dim);
    if (m.factor_names[i].empty() || !names.insert(m.factor_names[i]).second) {
      return where + "/name: expected a distinct non-empty name";
    }
    point_size += f.point_size();
    tangent_size += f.tangent_size();
  }
  if (auto p = names_problem(m.input, names, "input")) return p;
  if (auto p = names_problem(m.output, names, "output")) return p;
  for (const auto& name : m.input) {
    if (std::find(m.output.begin(), m.output.end(), name) != m.output.end()) {
      return "/output: '" + name + "' is also an input";
    }
  }
  return std::nullopt;
}

Problem model_problem(const GmmModel& m) {
  int point_size = 0, tangent_size = 0;
  if (auto p = factors_problem(m, point_size, tangent_size)) return p;
  const std::size_t k = m.priors.size();
  if (k == 0) return "/components: expected at least one component";
  if (m.means.size() != k || m.covariances.size() != k) {
    return "/components: expected a prior, a mean and a covariance per component";
  }
  double sum = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const std::string where = component_path(c);
    if (!std::isfinite(m.priors[c]) || m.priors[c] <= 0) return where + "/prior: expected a positive number";
    sum += m.priors[c];
    const Eigen::VectorXd& mean = m.means[c];
    if (mean.size() != point_size) {
      return where + "/mean: expected " + std::to_string(point_size) + " coordinates, got " +
             std::to_string(mean.size());
    }
    if (!mean.allFinite()) return where + "/mean: expected finite values";
    int offset = 0;
    for (std::size_t i = 0; i < m.factors.size(); ++i) {
      const spd::Factor& f = m.factors[i];
      if (f.kind == spd::Factor::Kind::Spd && !spd::is_spd(spd_block(mean, offset, f.dim))) {
        return where + "/mean/" + m.factor_names[i] + ": not symmetric positive definite";
      }
      offset += f.point_size();
    }
    const Eigen::MatrixXd& cov = m.covariances[c];
    if (cov.rows() != tangent_size || cov.cols() != tangent_size) {
      return where + "/covariance: expected " + std::to_string(tangent_size) + " x " +
             std::to_string(tangent_size) + ", got " + std::to_string(cov.rows()) + " x " +
             std::to_string(cov.cols());
    }
    if (!cov.allFinite()) return where + "/covariance: expected finite values";
    if (!is_positive_definite(cov)) return where + "/covariance: not symmetric positive definite";
  }
  if (std::abs(sum - 1.0) > 1e-6) return "/components: priors sum to " + number_text(sum) + ", expected 1";
  if (!std::isfinite(m.log_likelihood)) return "/log_likelihood: expected a finite number";
  if (!m.training.is_object()) return "/training: expected an object";
  return std::nullopt;
}

// ---- parsing: every accessor names the field it reads ----

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& expectation) const {
    throw FileError(source_ + ": " + path + ": " + expectation);
  }

  // Refuses fields other than `allowed`, so a misspelt field is not silently ignored.
  void only(const json& object, const std::string& path, std::initializer_list<const char*> allowed) const {
    if (!object.is_object()) fail(path.empty() ? "/" : path, "expected an object");
    for (const auto& item : object.items()) {
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return item.key() == a; })) {
        fail(path + "/" + item.key(), "unknown field");
      }
    }
  }

  const json& field(const json& object, const std::string& path, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(path + "/" + key, "missing required field");
    return *it;
  }

  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number");
    return v;
  }

  int integer(const json& j, const std::string& path) const {
    if (!j.is_number_integer() || j.get<std::int64_t>() < 0 || j.get<std::int64_t>() > 1000000) {
      fail(path, "expected a non-negative integer");
    }
    return j.get<int>();
  }

  std::string text(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string");
    return j.get<std::string>();
  }

  const json& array(const json& j, const std::string& path, std::optional<std::size_t> size) const {
    if (!j.is_array()) fail(path, "expected an array");
    if (size && j.size() != *size) {
      fail(path, "expected " + std::to_string(*size) + " entries, got " + std::to_string(j.size()));
    }
    return j;
  }

  std::vector<std::string> texts(const json& j, const std::string& path) const {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < array(j, path, std::nullopt).size(); ++i) {
      out.push_back(text(j[i], path + "/" + std::to_string(i)));
    }
    return out;
  }

  Eigen::VectorXd vector(const json& j, const std::string& path, std::size_t n) const {
    array(j, path, n);
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i)
      v(static_cast<Eigen::Index>(i)) = number(j[i], path + "/" + std::to_string(i));
    return v;
  }

  Eigen::MatrixXd matrix(const json& j, const std::string& path, std::size_t n) const {
    array(j, path, n);
    Eigen::MatrixXd m(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    for (std::size_t r = 0; r < n; ++r)
      m.row(static_cast<Eigen::Index>(r)) = vector(j[r], path + "/" + std::to_string(r), n).transpose();
    return m;
  }

  GmmModel model(const json& root) const {
    only(root, "",
         {"format", "version", "factors", "input", "output", "tangent_coordinates", "components", "training",
          "log_likelihood"});
    const std::string format = text(field(root, "", "format"), "/format");
    if (format != kModelFormat)
      fail("/format", "expected '" + std::string(kModelFormat) + "', got '" + format + "'");
    const json& version = field(root, "", "version");
    if (!version.is_number_integer()) fail("/version", "expected an integer format version");
    if (version.get<std::int64_t>() != kModelVersion) {
      fail("/version", "unsupported format version " + version.dump() + " (this build reads version " +
                           std::to_string(kModelVersion) + ")");
    }
    GmmModel m;
    const json& factors = array(field(root, "", "factors"), "/factors", std::nullopt);
    for (std::size_t i = 0; i < factors.size(); ++i) {
      const std::string where = "/factors/" + std::to_string(i);
      only(factors[i], where, {"name", "kind", "dim"});
      m.factor_names.push_back(text(field(factors[i], where, "name"), where + "/name"));
      const std::string kind = text(field(factors[i], where, "kind"), where + "/kind");
      const int dim = integer(field(factors[i], where, "dim"), where + "/dim");
      if (kind == "euclidean") {
        m.factors.push_back(spd::Factor::euclidean(dim));
      } else if (kind == "spd") {
        m.factors.push_back(spd::Factor::spd(dim));
      } else {
        fail(where + "/kind", "expected 'euclidean' or 'spd', got '" + kind + "'");
      }
    }
    m.input = texts(field(root, "", "input"), "/input");
    m.output = texts(field(root, "", "output"), "/output");
    int point_size = 0, tangent_size = 0;
    if (auto p = factors_problem(m, point_size, tangent_size)) throw FileError(source_ + ": " + *p);
    const auto labels = texts(field(root, "", "tangent_coordinates"), "/tangent_coordinates");
    if (labels != tangent_coordinates(m.factors, m.factor_names)) {
      fail("/tangent_coordinates", "expected " + json(tangent_coordinates(m.factors, m.factor_names)).dump() +
                                       " (Mandel order, README)");
    }
    const json& components = array(field(root, "", "components"), "/components", std::nullopt);
    for (std::size_t c = 0; c < components.size(); ++c) {
      const std::string where = component_path(c);
      only(components[c], where, {"prior", "mean", "covariance"});
      m.priors.push_back(number(field(components[c], where, "prior"), where + "/prior"));
      const json& mean = field(components[c], where, "mean");
      if (!mean.is_object()) fail(where + "/mean", "expected an object with one entry per factor");
      for (const auto& item : mean.items()) {
        if (std::find(m.factor_names.begin(), m.factor_names.end(), item.key()) == m.factor_names.end()) {
          fail(where + "/mean/" + item.key(), "unknown field (not a factor name)");
        }
      }
      Eigen::VectorXd point(point_size);
      int offset = 0;
      for (std::size_t i = 0; i < m.factors.size(); ++i) {
        const spd::Factor& f = m.factors[i];
        const std::string at = where + "/mean/" + m.factor_names[i];
        const json& value = field(mean, where + "/mean", m.factor_names[i].c_str());
        const auto dim = static_cast<std::size_t>(f.dim);
        if (f.kind == spd::Factor::Kind::Spd) {
          point.segment(offset, f.point_size()) = matrix(value, at, dim).reshaped();
        } else {
          point.segment(offset, f.dim) = vector(value, at, dim);
        }
        offset += f.point_size();
      }
      m.means.push_back(point);
      m.covariances.push_back(matrix(field(components[c], where, "covariance"), where + "/covariance",
                                     static_cast<std::size_t>(tangent_size)));
    }
    m.training = field(root, "", "training");
    m.log_likelihood = number(field(root, "", "log_likelihood"), "/log_likelihood");
    if (auto p = model_problem(m)) throw FileError(source_ + ": " + *p);
    return m;
  }

 private:
  std::string source_;
};

ordered_json matrix_json(const Eigen::MatrixXd& m) {
  ordered_json rows = ordered_json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    ordered_json row = ordered_json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

ordered_json model_json(const GmmModel& m) {
  ordered_json factors = ordered_json::array();
  for (std::size_t i = 0; i < m.factors.size(); ++i) {
    factors.push_back({{"name", m.factor_names[i]},
                       {"kind", m.factors[i].kind == spd::Factor::Kind::Spd ? "spd" : "euclidean"},
                       {"dim", m.factors[i].dim}});
  }
  ordered_json components = ordered_json::array();
  for (std::size_t c = 0; c < m.priors.size(); ++c) {
    ordered_json mean = ordered_json::object();
    int offset = 0;
    for (std::size_t i = 0; i < m.factors.size(); ++i) {
      const spd::Factor& f = m.factors[i];
      if (f.kind == spd::Factor::Kind::Spd) {
        mean[m.factor_names[i]] = matrix_json(spd_block(m.means[c], offset, f.dim));
      } else {
        mean[m.factor_names[i]] =
            ordered_json(std::vector<double>(m.means[c].data() + offset, m.means[c].data() + offset + f.dim));
      }
      offset += f.point_size();
    }
    components.push_back(
        {{"prior", m.priors[c]}, {"mean", mean}, {"covariance", matrix_json(m.covariances[c])}});
  }
  return {{"format", kModelFormat},
          {"version", kModelVersion},
          {"factors", factors},
          {"input", m.input},
          {"output", m.output},
          {"tangent_coordinates", tangent_coordinates(m.factors, m.factor_names)},
          {"components", components},
          {"training", m.training},
          {"log_likelihood", m.log_likelihood}};
}

bool is_flat(const ordered_json& j) {
  return std::none_of(j.begin(), j.end(),
                      [](const ordered_json& e) { return e.is_structured() && !e.empty(); });
}

// Indented JSON in which arrays of scalars (vectors, matrix rows) stay on one line.
void print(std::ostream& out, const ordered_json& j, int indent) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (j.is_object() && !j.empty()) {
    out << "{\n";
    bool first = true;
    for (const auto& item : j.items()) {
      out << (first ? "" : ",\n") << pad << ordered_json(item.key()).dump() << ": ";
      print(out, item.value(), indent + 2);
      first = false;
    }
    out << "\n" << std::string(static_cast<std::size_t>(indent), ' ') << "}";
  } else if (j.is_array() && !is_flat(j)) {
    out << "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out << (i ? ",\n" : "") << pad;
      print(out, j[i], indent + 2);
    }
    out << "\n" << std::string(static_cast<std::size_t>(indent), ' ') << "]";
  } else if (j.is_array()) {
    out << "[";
    for (std::size_t i = 0; i < j.size(); ++i) out << (i ? ", " : "") << j[i].dump();
    out << "]";
  } else {
    out << j.dump();
  }
}

}  // namespace

std::vector<std::string> tangent_coordinates(const std::vector<spd::Factor>& factors,
                                             const std::vector<std::string>& names) {
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < factors.size() && i < names.size(); ++i) {
    const int d = factors[i].dim;
    const std::string& n = names[i];
    if (factors[i].kind == spd::Factor::Kind::Euclidean) {
      for (int k = 1; k <= d; ++k) labels.push_back(n + "(" + std::to_string(k) + ")");
      continue;
    }
    auto entry = [&](int r, int c) { return n + "(" + std::to_string(r) + "," + std::to_string(c) + ")"; };
    for (int k = 1; k <= d; ++k) labels.push_back(entry(k, k));
    for (int offset = 1; offset < d; ++offset) {
      for (int r = 1; r + offset <= d; ++r) labels.push_back("sqrt2*" + entry(r, r + offset));
    }
  }
  return labels;
}

void validate(const GmmModel& model, const std::string& source) {
  if (auto p = model_problem(model)) throw InvalidInput(source + ": " + *p);
}

GmmModel parse_model(std::string_view text, const std::string& source) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    // Keep "parse error at line L, column C: <what>", dropping the exception id and the raw bytes read.
    std::string message = e.what();
    if (const auto end = message.find("] ");
        message.starts_with("[json.exception") && end != std::string::npos) {
      message.erase(0, end + 2);
    }
    if (const auto read = message.find("; last read: '"); read != std::string::npos) {
      const auto expected = message.find("'; expected ", read);
      message.erase(read, expected == std::string::npos ? std::string::npos : expected + 1 - read);
    }
    throw FileError(source + ": not valid JSON: " + message);
  }
  return Parser(source).model(root);
}

GmmModel read_model(const std::filesystem::path& path) {
  return parse_model(read_text_file(path), path.string());
}

std::string format_model(const GmmModel& model) {
  validate(model, "model");
  std::ostringstream out;
  print(out, model_json(model), 0);
  out << "\n";
  return out.str();
}

void write_model(const AtomicFile& out, const GmmModel& model) {
  validate(model, out.target().string());
  out.write(format_model(model));
}

void write_model(const std::filesystem::path& path, const GmmModel& model) {
  AtomicFile out(path);
  write_model(out, model);
  out.commit();
}

}  // namespace manip::formats

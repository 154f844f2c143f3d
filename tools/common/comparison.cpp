#include "common/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "manip/error.hpp"
#include "manip/number_text.hpp"
#include "manip/spd/geometry.hpp"

namespace manip::tool {

namespace {

/// Where time `time` falls among the reference's sample times: the sample i before it and the fraction s
/// of the way to sample i + 1 (s = 0 at or after the last sample, which the reference holds as manip-track
/// does). Throws InvalidInput naming `where` for a time before the first sample of a reference with
/// several samples.
std::pair<Eigen::Index, double> locate(const Eigen::VectorXd& t, double time, const std::string& where) {
  const Eigen::Index n = t.size();
  if (n == 1 || time >= t(n - 1)) return {n - 1, 0.0};
  if (time < t(0)) {
    throw InvalidInput(where + ": time " + number_text(time) + " s is before the reference's first time " +
                       number_text(t(0)) + " s");
  }
  const auto i = static_cast<Eigen::Index>(std::upper_bound(t.data(), t.data() + n, time) - t.data()) - 1;
  return {i, (time - t(i)) / (t(i + 1) - t(i))};
}

}  // namespace

RunMeasures measure(const formats::Run& run, const formats::Run* reference, double tolerance,
                    const std::string& label) {
  RunMeasures m;
  m.label = label;
  const Eigen::Index n = run.t.size();
  m.steps = static_cast<int>(n - 1);

  Eigen::VectorXd distance;
  if (reference && reference->M && run.M) {
    const auto& ref = *reference->M;
    if (ref.front().rows() != run.M->front().rows()) {
      throw InvalidInput(label + ": ellipsoids are " + std::to_string(run.M->front().rows()) + "x" +
                         std::to_string(run.M->front().rows()) + " but the reference's are " +
                         std::to_string(ref.front().rows()) + "x" + std::to_string(ref.front().rows()));
    }
    distance.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto [i, s] = locate(reference->t, run.t(k), label + ": t[" + std::to_string(k) + "]");
      const auto at = static_cast<std::size_t>(i);
      const SymMatrix target = s == 0.0 ? ref[at] : spd::geodesic(ref[at], ref[at + 1], s);
      distance(k) = spd::distance((*run.M)[static_cast<std::size_t>(k)], target);
    }
  } else if (auto it = run.diagnostics.find("distance"); it != run.diagnostics.end()) {
    distance = it->second;
  } else if (run.M && run.M_target) {
    distance.resize(n);
    for (Eigen::Index k = 0; k < n; ++k)
      distance(k) = spd::distance((*run.M)[static_cast<std::size_t>(k)], *run.M_target);
  }
  if (distance.size() > 0) {
    m.initial_distance = distance(0);
    m.final_distance = distance(n - 1);
    for (Eigen::Index t = 0; t < n; ++t) {
      if (distance(t) <= tolerance) {
        m.steps_to_tolerance = static_cast<int>(t);
        break;
      }
    }
  }

  if (run.q && n > 1) {
    m.max_step_change = (run.q->bottomRows(n - 1) - run.q->topRows(n - 1)).cwiseAbs().maxCoeff();
  }

  Eigen::VectorXd position_error;
  if (reference && reference->x && run.x) {
    const Eigen::MatrixXd& rx = *reference->x;
    if (rx.cols() != run.x->cols()) {
      throw InvalidInput(label + ": positions have " + std::to_string(run.x->cols()) +
                         " coordinates but the reference's have " + std::to_string(rx.cols()));
    }
    position_error.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto [i, s] = locate(reference->t, run.t(k), label + ": t[" + std::to_string(k) + "]");
      const Eigen::RowVectorXd target =
          s == 0.0 ? rx.row(i).eval() : ((1 - s) * rx.row(i) + s * rx.row(i + 1)).eval();
      position_error(k) = (run.x->row(k) - target).norm();
    }
  } else if (auto it = run.diagnostics.find("position_error"); it != run.diagnostics.end()) {
    position_error = it->second;
  } else if (run.x && run.x_target) {
    position_error = (run.x->rowwise() - run.x_target->transpose()).rowwise().norm();
  }
  if (position_error.size() > 0) {
    m.max_position_error = position_error.maxCoeff();
    m.final_position_error = position_error(n - 1);
  }
  if (run.x) m.max_drift = (run.x->rowwise() - run.x->row(0)).rowwise().norm().maxCoeff();
  if (auto it = run.diagnostics.find("step_time"); it != run.diagnostics.end() && n > 1) {
    m.time_per_step = it->second.tail(n - 1).mean();  // sample 0 is the initial state, no step
  }
  return m;
}

namespace {

std::string cell(const std::optional<double>& v, const char* format = "%.4g") {
  if (!v) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, *v);
  return buffer;
}

std::string cell(const std::optional<int>& v) { return v ? std::to_string(*v) : "n/a"; }

std::vector<std::string> cells(const RunMeasures& r) {
  return {r.label,
          std::to_string(r.steps),
          cell(r.initial_distance),
          cell(r.final_distance),
          cell(r.steps_to_tolerance),
          cell(r.max_step_change),
          cell(r.max_position_error),
          cell(r.final_position_error),
          cell(r.max_drift),
          r.time_per_step ? cell(*r.time_per_step * 1e6, "%.3g") : "n/a"};
}

template <class T>
nlohmann::json value(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

namespace {

// Each rankable column and its value in a row (empty: n/a).
const std::vector<std::pair<std::string, std::optional<double> (*)(const RunMeasures&)>>& rank_keys() {
  static const std::vector<std::pair<std::string, std::optional<double> (*)(const RunMeasures&)>> keys = {
      {"initial_distance", [](const RunMeasures& r) { return r.initial_distance; }},
      {"final_distance", [](const RunMeasures& r) { return r.final_distance; }},
      {"steps_to_tolerance",
       [](const RunMeasures& r) {
         return r.steps_to_tolerance ? std::optional<double>(*r.steps_to_tolerance) : std::nullopt;
       }},
      {"max_step_change", [](const RunMeasures& r) { return r.max_step_change; }},
      {"max_position_error", [](const RunMeasures& r) { return r.max_position_error; }},
      {"final_position_error", [](const RunMeasures& r) { return r.final_position_error; }},
      {"max_drift", [](const RunMeasures& r) { return r.max_drift; }},
      {"time_per_step", [](const RunMeasures& r) { return r.time_per_step; }}};
  return keys;
}

}  // namespace

const std::vector<std::string>& rank_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& key : rank_keys()) v.push_back(key.first);
    return v;
  }();
  return names;
}

void rank(std::vector<RunMeasures>& rows, const std::string& column, std::size_t top) {
  const auto& keys = rank_keys();
  const auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return k.first == column; });
  if (it == keys.end()) throw InvalidInput("--sort: unknown column '" + column + "'");
  const auto value = it->second;
  std::stable_sort(rows.begin(), rows.end(), [&](const RunMeasures& a, const RunMeasures& b) {
    const auto x = value(a), y = value(b);
    return x && (!y || *x < *y);
  });
  if (top > 0 && rows.size() > top) rows.resize(top);
}

std::string format_table(const std::vector<RunMeasures>& rows, TableFormat format, double tolerance) {
  char tol[32];
  std::snprintf(tol, sizeof tol, "%g", tolerance);
  const std::vector<std::string> header = {"run",
                                           "steps",
                                           "initial distance",
                                           "final distance",
                                           std::string("steps to d <= ") + tol,
                                           "max step change of q [rad]",
                                           "max position error [m]",
                                           "final position error [m]",
                                           "max drift from x_0 [m]",
                                           "time per step [us]"};
  std::string out;
  if (format == TableFormat::Json) {
    nlohmann::json table = nlohmann::json::array();
    for (const auto& r : rows) {
      table.push_back({{"run", r.label},
                       {"steps", r.steps},
                       {"initial_distance", value(r.initial_distance)},
                       {"final_distance", value(r.final_distance)},
                       {"tolerance", tolerance},
                       {"steps_to_tolerance", value(r.steps_to_tolerance)},
                       {"max_step_change", value(r.max_step_change)},
                       {"max_position_error", value(r.max_position_error)},
                       {"final_position_error", value(r.final_position_error)},
                       {"max_drift", value(r.max_drift)},
                       {"time_per_step", value(r.time_per_step)}});
    }
    return table.dump() + "\n";
  }
  const bool csv = format == TableFormat::Csv;
  auto line = [&](const std::vector<std::string>& items) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (csv) {
        out += (i ? "," : "") + (items[i].find(',') != std::string::npos ? "\"" + items[i] + "\"" : items[i]);
      } else {
        out += "| " + items[i] + " ";
      }
    }
    out += csv ? "\n" : "|\n";
  };
  line(header);
  if (!csv) line(std::vector<std::string>(header.size(), "---"));
  for (const auto& r : rows) line(cells(r));
  return out;
}

}  // namespace manip::tool

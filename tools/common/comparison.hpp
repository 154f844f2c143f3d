#pragma once
// The measures manip-compare tabulates for one tracking run (paper, "Importance of geometry-awareness /
// Tracking", Table TrackingComp): initial and final affine-invariant distance to the reference, steps to
// reach a distance tolerance, the largest single-step change of q ("sudden change"), the position error to
// a position target and the drift from the initial position, and
// the controller's time per step when the run recorded it.

#include <optional>
#include <string>
#include <vector>

#include "manip/formats/trajectory_file.hpp"

namespace manip::tool {

struct RunMeasures {
  std::string label;  ///< the name the user gave the file, with "#run" for multi-run files
  int steps = 0;      ///< control updates N (samples - 1)
  std::optional<double> initial_distance, final_distance;  ///< d(M_0, M_hat_0), d(M_N, M_hat_N)
  std::optional<int> steps_to_tolerance;                   ///< first t with distance <= tolerance
  std::optional<double> max_step_change;                   ///< max_t max_i |q_t,i - q_t-1,i|
  std::optional<double> max_position_error;                ///< max_t position error (n/a without a target)
  std::optional<double> final_position_error;              ///< position error at t = N
  std::optional<double> max_drift;                         ///< max_t |x_t - x_0|
  std::optional<double> time_per_step;                     ///< mean of diagnostics/step_time, s
};

/// Measures of `run`. The distance comes from `reference` when given, compared at equal times: at a run
/// time between two reference samples, the point that fraction of the way along the geodesic between them
/// (spd::geodesic; linear for x); after the reference's last time, its last sample (held, as manip-track
/// holds it); else from the run's diagnostics/distance, else from its fixed target M_target. The position
/// error likewise from the reference's x, else diagnostics/position_error, else x_target; without any,
/// it is n/a (the drift |x_t - x_0| is its own measure). Throws InvalidInput naming `label`
/// when the reference's ellipsoids do not match the run's, or for a run time before the first time of a
/// reference with several samples.
RunMeasures measure(const formats::Run& run, const formats::Run* reference, double tolerance,
                    const std::string& label);

/// The columns rank() sorts by: the JSON keys of format_table's measures.
const std::vector<std::string>& rank_columns();

/// Sorts `rows` by `column` ascending (stable: ties keep their order; n/a last) and keeps the first `top`
/// (0: all), e.g. the postures of a posture search with the smallest final_distance. Throws InvalidInput
/// for a column not in rank_columns().
void rank(std::vector<RunMeasures>& rows, const std::string& column, std::size_t top);

enum class TableFormat { Markdown, Csv, Json };

/// The side-by-side table of `rows` in the chosen format (JSON: an array of objects, null for n/a).
std::string format_table(const std::vector<RunMeasures>& rows, TableFormat format, double tolerance);

}  // namespace manip::tool

#include "manip/formats/csv_import.hpp"

#include "manip/formats/csv_table.hpp"

namespace manip::formats {

namespace {

Run to_run(const CsvTable& table) {
  require_increasing_time(table);
  const auto rows = static_cast<Eigen::Index>(table.rows.size());
  const auto n = static_cast<Eigen::Index>(table.header.size());
  Run run;
  run.t.resize(rows);
  run.q.emplace(rows, n - 1);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Eigen::VectorXd& row = table.rows[static_cast<std::size_t>(i)];
    run.t(i) = row(0);
    run.q->row(i) = row.tail(n - 1).transpose();
  }
  run.meta.joint_names.assign(table.header.begin() + 1, table.header.end());
  return run;
}

}  // namespace

Run parse_demonstration_csv(std::string_view text, const std::string& source) {
  return to_run(parse_csv_table(text, source, time_series_header("joint")));
}

Run read_demonstration_csv(const std::filesystem::path& path) {
  return to_run(read_csv_table(path, time_series_header("joint")));
}

}  // namespace manip::formats

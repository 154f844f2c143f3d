// manip-compare: several tracking results (trajectory files) against one reference -> a side-by-side
// table (Markdown, CSV or JSON) of the paper's tracking measures (Table TrackingComp, Table CompCost).
//   manip-compare geometric=geo.h5 euclidean=eucl.h5 --reference ref.h5 --tolerance 0.1 -o table.md

#include <string>
#include <vector>

#include "common/comparison.hpp"
#include "common/tool.hpp"
#include "manip/error.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

struct Input {
  std::string label, path;
};

Input parse_input(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos) return {arg, arg};
  if (eq == 0 || eq + 1 == arg.size()) {
    throw manip::InvalidInput("input '" + arg + "': expected LABEL=FILE or FILE");
  }
  return {arg.substr(0, eq), arg.substr(eq + 1)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Compares tracking results: for every run of every trajectory file, the initial and final "
      "affine-invariant distance to the reference ellipsoids, the steps until the distance falls to the "
      "tolerance, the largest single-step change of q, the position error (or drift from the initial "
      "position) and the time per control step when recorded; printed as one table."};
  std::vector<std::string> args;
  std::string reference_path, output = "-", format = "markdown";
  int reference_run = 0;
  double tolerance = 0.1;
  app.add_option("results", args, "Tracking results as LABEL=FILE (or FILE, labelled by its path)")
      ->required()
      ->type_name("[LABEL=]FILE");
  app.add_option("--reference", reference_path,
                 "Reference profile (trajectory file with M and/or x); default: the results' own "
                 "diagnostics/distance and diagnostics/position_error")
      ->type_name("FILE");
  app.add_option("--reference-run", reference_run, "Run of the reference file to compare against (default 0)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--tolerance", tolerance,
                 "Distance (affine-invariant, dimensionless) counted as reached (default 0.1)")
      ->check(CLI::PositiveNumber);
  app.add_option("--format", format, "Table format: markdown, csv or json (default markdown)")
      ->check(CLI::IsMember({"markdown", "csv", "json"}));
  app.add_option("-o,--output", output, "Where to write the table; '-' for stdout (default)")
      ->type_name("FILE");

  return manip::tool::run(argc, argv, app, [&](manip::tool::ToolContext& ctx) {
    std::vector<Input> inputs;
    for (const auto& arg : args) {
      inputs.push_back(parse_input(arg));
      ctx.add_input(inputs.back().path);
    }
    if (!reference_path.empty()) ctx.add_input(reference_path);
    auto out = ctx.output(output, manip::tool::OutputKind::Json);

    std::optional<manip::formats::Run> reference;
    if (!reference_path.empty()) {
      auto ref = manip::formats::read_trajectory(reference_path);
      if (static_cast<std::size_t>(reference_run) >= ref.runs.size()) {
        throw manip::InvalidInput(reference_path + ": --reference-run " + std::to_string(reference_run) +
                                  ": the file has " + std::to_string(ref.runs.size()) + " runs");
      }
      reference = std::move(ref.runs[static_cast<std::size_t>(reference_run)]);
    }
    std::vector<manip::tool::RunMeasures> rows;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const auto results = manip::formats::read_trajectory(inputs[i].path);
      for (std::size_t r = 0; r < results.runs.size(); ++r) {
        const std::string label =
            results.runs.size() == 1 ? inputs[i].label : inputs[i].label + "#" + std::to_string(r);
        rows.push_back(manip::tool::measure(results.runs[r], reference ? &*reference : nullptr, tolerance,
                                            inputs[i].path + " (" + label + ")"));
        rows.back().label = label;
      }
      ctx.progress("reading", i + 1, inputs.size());
    }
    const auto table_format = format == "csv"    ? manip::tool::TableFormat::Csv
                              : format == "json" ? manip::tool::TableFormat::Json
                                                 : manip::tool::TableFormat::Markdown;
    out.write(manip::tool::format_table(rows, table_format, tolerance));
    out.commit();
    ctx.summary() = {{"tool", ctx.name()}, {"runs", rows.size()}, {"output", output}};
  });
}

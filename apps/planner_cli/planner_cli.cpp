// planner_cli: G-code (or a point list, or a paper demo) in, joint setpoints out, one record per
// servo tick. See --help for the command line and exit codes.

#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "planner_cli_input.hpp"
#include "planner_cli_report.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/program.hpp"
#include "steadyfeed/io/setpoint_writer.hpp"
#include "steadyfeed/io/threaded_csv_writer.hpp"
#include "steadyfeed/plan/error.hpp"
#include "svg_plot.hpp"

namespace {

using namespace steadyfeed;

// Exit codes.
constexpr int exit_ok = 0;
constexpr int exit_failure = 1;     // output could not be written, or an unexpected error
constexpr int exit_usage = 2;       // command line or configuration
constexpr int exit_input = 3;       // G-code, point list or workspace
constexpr int exit_infeasible = 4;  // --strict and a machine limit would be exceeded

int exit_code(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::usage:
    case ErrorKind::config:
      return exit_usage;
    case ErrorKind::input:
    case ErrorKind::workspace:
      return exit_input;
    case ErrorKind::infeasible:
      return exit_infeasible;
  }
  return exit_failure;
}

const char* const description =
    "Plans constant-speed tool paths (lines joined by Bezier corner blends) from G-code and\n"
    "streams one joint setpoint record per servo tick.\n"
    "\n"
    "INPUT is a G-code file; '-' for G-code on standard input; a point list (.csv, .xyz, .txt:\n"
    "one 'x,y,z' or 'x y z' per line [mm], '#' comments, planned as one extrusion run with e = "
    "0);\n"
    "or a built-in demo of the paper (Giberti et al. 2017) on the configured machine:\n"
    "  demo:paper-circle       section 6.2: a closed 72-gon of radius 20 mm about (0, 0) at\n"
    "                          z = 0, parabola blends with delta 0.45 mm, 5 mm/s;\n"
    "  demo:paper-four-points  Figure 3: (0,0,0) (30,0,0) (30,20,0) (60,20,0) mm, parabola\n"
    "                          delta 1 mm, 100 mm/s^2, 10 mm/s.\n"
    "  Both lie at z = 0, which is inside the default delta's workspace, so no z shift is\n"
    "  applied (use --translate to move them). The demo settings are applied before --set.\n"
    "\n"
    "Output columns: t,s,x,y,z,v,q1,q2,q3,e,e_rate,run (s within the run; q = carriage heights\n"
    "of towers A, B, C for a delta, x, y, z for cartesian; e_rate = de/dt). Every run starts and\n"
    "ends at rest; the first record of each run repeats the previous rest position one period\n"
    "later. Retractions move e at the programmed feed (at most planner.travel_speed) with the\n"
    "tool at rest.\n"
    "\n"
    "Exit codes: 0 done; 1 output write error; 2 usage or configuration error; 3 input error\n"
    "(G-code, points, workspace); 4 infeasible under --strict.";

// The command line as parsed.
struct CliOptions {
  std::string config_file, machine_file, output = "-", format, report_file, plot_file, input;
  std::string plot_layer, plot_time, plot_view;
  std::vector<std::string> overrides;
  std::vector<double> translate;  // X, Y, Z [mm], or empty
  bool progress = false, strict = false, print_config = false;
};

// Declares every option of the command line, bound to the fields of `o`.
void add_options(CLI::App& app, CliOptions& o) {
  app.add_option("--config", o.config_file,
                 "YAML configuration (default: the shipped default.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--machine", o.machine_file,
                 "The machine from its firmware's file: a Klipper printer.cfg, or Marlin M665/M666 "
                 "lines (an M503 dump); applied after --config, before --set")
      ->check(CLI::ExistingFile);
  app.add_flag("--print-config", o.print_config,
               "Write the effective configuration as YAML (with each value's source) to "
               "standard output and exit; INPUT is optional");
  app.add_option("--set", o.overrides, "Override one setting, KEY=VALUE (repeatable)")
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("-o,--output", o.output, "Setpoint output file, '-' for standard output")
      ->capture_default_str();
  app.add_option("--format", o.format, "Setpoint format (default: output.format)")
      ->check(CLI::IsMember({"csv", "bin"}));
  app.add_option("--report", o.report_file, "Write a JSON report to this file");
  app.add_option("--plot", o.plot_file,
                 "Write an SVG plot: the path coloured by speed with dips and limit ticks marked "
                 "(G-code line on hover), speed, joint acceleration and jerk against time, and a "
                 "summary");
  app.add_option("--plot-layer", o.plot_layer,
                 "Plot one layer: N (index from 0, in print order) or z=Z [mm, after --translate]");
  app.add_option("--plot-time", o.plot_time, "Plot the ticks of a time window T0:T1 [s]");
  app.add_option("--plot-view", o.plot_view,
                 "Path panel seen from above (xy), from the front (xz), or a grid of XY panels, "
                 "one per layer (layers: every layer, or an evenly spaced selection of at most "
                 "18 with the last)")
      ->check(CLI::IsMember({"xy", "xz", "layers"}))
      ->default_str("xy");
  app.add_flag("--progress", o.progress, "Progress line on stderr (default when it is a terminal)");
  app.add_flag("--strict", o.strict, "Fail (exit 4) when a machine limit would be exceeded");
  app.add_option("--translate", o.translate, "Add X,Y,Z [mm] to every input point")
      ->expected(3)
      ->delimiter(',');
  app.add_option("INPUT", o.input, "G-code file, '-', point list (.csv/.xyz/.txt) or demo:NAME");
}

// Writes the --report JSON. Throws OutputError.
void write_report(const CliOptions& o, cli::InputKind kind, const cli::BuiltConfig& built,
                  const std::optional<GcodeSummary>& summary, const Machine& machine,
                  const ProgramTotals& totals, const cli::CliSink& sink) {
  cli::ReportInputs inputs;
  inputs.input = o.input;
  inputs.input_kind = cli::input_kind_name(kind);
  inputs.config_file = o.config_file;
  inputs.overrides = o.overrides;
  inputs.output = o.output;
  inputs.format = built.config.output.format == OutputFormat::csv ? "csv" : "bin";
  inputs.strict = o.strict;
  inputs.gcode = summary;
  inputs.machine_file = o.machine_file;
  inputs.sources = built.sources;
  inputs.machine_notes = built.notes;
  cli::write_report(o.report_file, inputs, built.config, machine, totals, sink);
}

// Writes the --plot SVG with the program's totals. Throws OutputError.
void write_plot(const CliOptions& o, cli::PlotCollector& plot, const Machine& machine,
                const ProgramTotals& totals, const cli::CliSink& sink) {
  plot.finish();
  cli::PlotContext ctx;
  ctx.title = "planner_cli: " + o.input;
  ctx.speed_limit = tick_speed_limit(machine);
  ctx.speed_limit_is_tool = machine.kind == Kinematics::cartesian;
  ctx.joint_label = machine.kind == Kinematics::delta ? "towers A/B/C" : "axes X/Y/Z";
  ctx.totals = {
      totals.duration,
      totals.extrusion_length,
      totals.extrusion_length > 0 ? totals.extrusion_at_feed_length / totals.extrusion_length : 0.0,
      totals.runs,
      totals.dips,
      totals.limit_exceeded_ticks,
      sink.max_ripple(),
      sink.max_deviation()};
  cli::write_svg(o.plot_file, plot, ctx);
}

// Plans the input and writes the setpoints, the report and the plot; `out` is the setpoint
// file, for main() to discard on an error. Throws Error, OutputError.
int plan(CliOptions& o, const char* argv0, std::optional<FileOutput>& out) {
  const cli::InputKind kind =
      o.input.empty() ? cli::InputKind::points : cli::classify_input(o.input);
  const bool shipped_config = o.config_file.empty();
  if (shipped_config) o.config_file = find_default_config(argv0);
  const cli::BuiltConfig built = cli::build_config(
      {o.config_file, shipped_config, o.machine_file, o.input, kind, o.overrides, o.format});
  const Config& config = built.config;
  for (const std::string& note : built.notes) fmt::print(stderr, "planner_cli: note: {}\n", note);
  const Machine machine = make_machine(config.machine);
  if (o.print_config) {
    fmt::print("{}", to_yaml(config, built.sources));
    return exit_ok;
  }
  const std::string input_name = kind == cli::InputKind::gcode_stdin ? "<stdin>" : o.input;
  ProgramSettings settings = program_settings(config, input_name);
  settings.strict = o.strict;

  const FileWriteMode mode =
      config.output.direct_io ? FileWriteMode::direct : FileWriteMode::buffered;
  out.emplace(o.output == "-" ? FileOutput::standard_output() : FileOutput(o.output, mode));
  std::optional<ThreadedCsvWriter> csv_writer;
  std::optional<BinaryWriter> bin_writer;
  TickSink* writer;
  if (config.output.format == OutputFormat::csv) {
    writer = &csv_writer.emplace(*out);
  } else {
    writer = &bin_writer.emplace(*out);
  }
  const cli::PlotSelection selection =
      cli::parse_plot_selection(o.plot_layer, o.plot_time, o.plot_view);
  std::optional<cli::PlotCollector> plot;
  if (!o.plot_file.empty()) plot.emplace(selection, tick_acceleration_limit(machine));
  cli::CliSink sink(*writer, plot ? &*plot : nullptr, !o.report_file.empty(), input_name);
  ProgramPlanner planner(settings, machine, sink);

  cli::FeedOptions feed;
  feed.progress = o.progress || ::isatty(STDERR_FILENO) == 1;
  if (o.translate.size() == 3)
    feed.translate = Eigen::Vector3d(o.translate[0], o.translate[1], o.translate[2]);
  feed.machine_lines_end = built.machine_lines_end;
  const std::optional<GcodeSummary> summary = cli::feed_input(o.input, kind, config, planner, feed);
  if (csv_writer) csv_writer->finish();
  out->close();
  sink.print_warning_tail();

  const ProgramTotals& totals = planner.totals();
  if (!o.report_file.empty()) write_report(o, kind, built, summary, machine, totals, sink);
  if (plot) write_plot(o, *plot, machine, totals, sink);
  fmt::print(stderr,
             "planner_cli: {} runs ({} skipped), {} ticks, {:.6g} s, {:.6g} mm, {} warnings, "
             "{} blends shortened to fit their edges, max ripple {:.3g}, max deviation {:.3g} "
             "mm\n",
             totals.runs, totals.skipped_runs, totals.ticks, totals.duration, totals.length,
             totals.warnings, totals.capped_blends, sink.max_ripple(), sink.max_deviation());
  return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{description, "planner_cli"};
  CliOptions options;
  add_options(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "planner_cli: {}\nRun with --help for more information.\n", e.what());
    return exit_usage;
  }
  if (options.input.empty() && !options.print_config) {
    fmt::print(stderr, "planner_cli: INPUT is required\nRun with --help for more information.\n");
    return exit_usage;
  }

  std::optional<FileOutput> out;
  try {
    return plan(options, argv[0], out);
  } catch (const Error& e) {
    if (out) out->discard();
    fmt::print(stderr, "planner_cli: error: {}\n", e.what());
    if (e.kind() == ErrorKind::usage) fmt::print(stderr, "Run with --help for more information.\n");
    return exit_code(e.kind());
  } catch (const OutputError& e) {
    if (out) out->discard();
    fmt::print(stderr, "planner_cli: error: {}\n", e.what());
    return exit_failure;
  } catch (const std::exception& e) {
    if (out) out->discard();
    fmt::print(stderr, "planner_cli: error: {}\n", e.what());
    return exit_failure;
  }
}

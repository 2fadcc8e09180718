#pragma once
// planner_cli's inputs: G-code files or standard input, point lists, and the built-in demos of
// the paper, fed into a ProgramPlanner with an optional progress line.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/io/program.hpp"

namespace steadyfeed::cli {

// What INPUT names.
enum class InputKind {
  gcode_file,        // a G-code file
  gcode_stdin,       // "-": G-code on standard input
  points,            // a .csv, .xyz or .txt point list
  demo_circle,       // demo:paper-circle
  demo_four_points,  // demo:paper-four-points
};

// Classifies INPUT; throws Error(usage) for an unknown "demo:" name.
InputKind classify_input(const std::string& input);
// "gcode", "points" or "demo".
const char* input_kind_name(InputKind kind);

// Settings a demo fixes before any --set (the paper's values); nothing for other inputs.
std::vector<std::string> demo_overrides(InputKind kind);

// The polyline of a demo [mm].
std::vector<Eigen::Vector3d> demo_points(InputKind kind);

// How to feed the planner.
struct FeedOptions {
  bool progress = false;                                // print a progress line on stderr
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();  // added to every input point [mm]
  // M665/M666 from this G-code line on are an error: the machine was fixed from the lines
  // before (read_marlin_delta's start block); 0 for standard input, where none was read [-].
  std::size_t machine_lines_end = static_cast<std::size_t>(-1);
};

// Where the effective configuration comes from, in the order applied.
struct ConfigInputs {
  std::string config_file;      // YAML, or empty for the built-in defaults
  bool shipped_config = false;  // config_file is the shipped default.yaml: sources 'default'
  std::string machine_file;     // --machine: printer.cfg or an M503 dump, may be empty
  std::string input;            // INPUT, for its M665/M666 start block
  InputKind kind = InputKind::gcode_file;  // what INPUT is
  std::vector<std::string> overrides;      // --set, after everything else
  std::string format;                      // --format, empty if not given
};

// The effective configuration with the source of every key.
struct BuiltConfig {
  Config config;
  ConfigSources sources;
  std::vector<std::string> notes;  // machine values read but not modelled
  std::size_t machine_lines_end = static_cast<std::size_t>(-1);  // see FeedOptions
};

// Defaults or YAML, then the --machine file, then M665/M666 before the first move of a G-code
// INPUT, then a demo's settings, --set and --format; validated. Throws Error.
BuiltConfig build_config(const ConfigInputs& inputs);

// Reads INPUT and plans it; returns the reader summary for G-code input. Throws Error.
std::optional<GcodeSummary> feed_input(const std::string& input, InputKind kind,
                                       const Config& config, ProgramPlanner& planner,
                                       const FeedOptions& options);

}  // namespace steadyfeed::cli

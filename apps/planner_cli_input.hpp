#pragma once
// planner_cli's inputs: G-code files or standard input, point lists, and the built-in demos of
// the paper, fed into a ProgramPlanner with an optional progress line.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "steadyfeed/config.hpp"
#include "steadyfeed/gcode.hpp"
#include "steadyfeed/program.hpp"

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
};

// Reads INPUT and plans it; returns the reader summary for G-code input. Throws Error.
std::optional<GcodeSummary> feed_input(const std::string& input, InputKind kind,
                                       const Config& config, ProgramPlanner& planner,
                                       const FeedOptions& options);

}  // namespace steadyfeed::cli

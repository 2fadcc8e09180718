#pragma once
// Configuration of planner_cli and of host programs: plain structs, loaded from YAML and from
// `--set KEY=VALUE` overrides (planning time; may throw steadyfeed::Error(ErrorKind::config)).
// yaml-cpp is a private dependency of steadyfeed::io and does not appear here.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/core/stepper.hpp"

namespace steadyfeed {

// Which kinematics turns a tool position into joint positions.
enum class Kinematics {
  delta,      // linear delta: three vertical carriages, towers A, B, C
  cartesian,  // joints are the x, y, z axes
};

// How the speed along a run is chosen.
enum class SpeedPolicy {
  // Each stretch at its requested feed wherever every machine limit allows it, slower only
  // around what needs it (run_speed_plan.hpp); constant through blends.
  profile,
  fixed,         // one speed per run, the run's lowest requested feed; infeasible runs reported
  max_feasible,  // one speed per run: the highest up to that feed the machine limits allow
};

// Setpoint stream format.
enum class OutputFormat {
  csv,  // text, one line per servo tick
  bin,  // packed little-endian doubles, one record per servo tick
};

// Geometry and limits of the machine.
struct MachineConfig {
  // Kinematics type [-].
  Kinematics kinematics = Kinematics::delta;
  // Centre to carriage arm joint, horizontally, minus the effector joint offset [mm].
  double delta_radius = 105.0;
  // Diagonal rod length, joint to joint [mm].
  double arm_length = 250.0;
  // Angles of towers A, B, C about the centre, counter-clockwise from +x [deg].
  std::array<double, 3> tower_angles = {210.0, 330.0, 90.0};
  // Per-tower correction added to delta_radius, towers A, B, C [mm].
  std::array<double, 3> tower_radius_trim = {0.0, 0.0, 0.0};
  // Per-tower correction added to tower_angles, towers A, B, C [deg].
  std::array<double, 3> tower_angle_trim = {0.0, 0.0, 0.0};
  // Per-tower correction added to arm_length, towers A, B, C [mm].
  std::array<double, 3> arm_length_trim = {0.0, 0.0, 0.0};
  // Per-tower constant added to every joint value q_i, towers A, B, C [mm]: it moves the zero of
  // the joint coordinate only. 0 makes q_i the carriage height Klipper's stepper positions use
  // (z + sqrt(L_i^2 - dx_i^2 - dy_i^2)); not the place for Klipper's position_endstop.
  std::array<double, 3> carriage_offsets = {0.0, 0.0, 0.0};
  // Lowest allowed carriage height [mm].
  double carriage_min = 0.0;
  // Highest allowed carriage height [mm].
  double carriage_max = 550.0;
  // Smallest allowed angle between an arm and the horizontal plane [deg].
  double min_arm_angle = 20.0;
  // Carriage speed limit (delta) [mm/s].
  double max_joint_velocity = 300.0;
  // Carriage acceleration limit (delta) [mm/s^2].
  double max_joint_acceleration = 3000.0;
  // Tool acceleration limit (Cartesian) [mm/s^2].
  double max_acceleration = 3000.0;
  // Tool speed limit (Cartesian) [mm/s].
  double max_speed = 300.0;
  // Radius about the centre that bounds the tool's XY position (delta; Klipper's print_radius
  // as Klipper applies it), narrowed near the top as Klipper does once position_endstop is set;
  // unset: no bound [mm].
  std::optional<double> print_radius;
  // Lowest allowed tool z (delta; Klipper's minimum_z_position); unset: no bound [mm].
  std::optional<double> minimum_z_position;
  // Per tower A, B, C: the nozzle's z at x = y = 0 when that tower's carriage is at its endstop
  // (Klipper's position_endstop; Marlin's M665 H minus the M666 adjustment). Sets the top of the
  // delta workspace and where G28 leaves the tool; unset: no top, G28 goes to the origin [mm].
  std::optional<std::array<double, 3>> position_endstop;
  // Tool position after G28 [mm]; unset: a delta with position_endstop homes to where all
  // carriages are at their endstops, anything else to the origin.
  std::optional<std::array<double, 3>> home_position;
  // Lowest allowed position of axes X, Y, Z (Cartesian; Klipper's position_min); unset: no
  // bound [mm].
  std::optional<std::array<double, 3>> position_min;
  // Highest allowed position of axes X, Y, Z (Cartesian; Klipper's position_max); unset: no
  // bound [mm].
  std::optional<std::array<double, 3>> position_max;
};

// Corner blending. Exactly one of `delta` and `tolerance` holds a value.
struct BlendConfig {
  // Curve type [-].
  BlendShape shape = BlendShape::parabola;
  // Distance from the corner along each edge where the blend starts [mm]; clears `tolerance`.
  std::optional<double> delta;
  // Largest distance between the blend and the corner point [mm]; clears `delta`.
  std::optional<double> tolerance = 0.05;
  // Middle weight of a rational blend, >= 0 [-].
  double weight = 2.0;
};

// Speed of point lists when planner.speed is unset [mm/s].
constexpr double point_list_speed = 40.0;

// Path building and stepping.
struct PlannerConfig {
  // Servo tick period [s].
  double servo_period = 0.001;
  // Speed of extrusion moves [mm/s]. Unset: every G-code move runs at its own F, point lists and
  // demos at point_list_speed. Set: it replaces the F of every extrusion move.
  std::optional<double> speed;
  // Tangential acceleration of the start and stop ramps [mm/s^2].
  double acceleration = 1000.0;
  // Jerk limit of the profile policy's speed changes [mm/s^3], > 0: S-curves, the acceleration
  // ramping at this rate so that it has no step. Unset: constant-acceleration ramps. Not
  // Marlin's "jerk" (a speed change allowed at a corner); Klipper has no jerk limit.
  std::optional<double> max_jerk;
  // Speed of non-extruding moves [mm/s].
  double travel_speed = 150.0;
  // Stepping method [-].
  StepperMode stepper = StepperMode::exact;
  // Cruise speed choice [-].
  SpeedPolicy speed_policy = SpeedPolicy::profile;
  // Speed floor: a corner that needs a lower speed becomes an exact stop [mm/s].
  double min_corner_speed = 1.0;
  // Turn angle at or above which a corner is a reversal (exact stop, no blend) [deg].
  double reversal_angle = 175.0;
  // Turn angle below which consecutive edges count as collinear (no blend) [deg].
  double collinear_angle = 0.01;
  // Consecutive points closer than this are merged [mm].
  double merge_distance = 1e-9;
  // Corner blending.
  BlendConfig blend;
};

// G-code reading.
struct GcodeConfig {
  // Largest chord error when G2/G3 arcs are split into lines [mm].
  double arc_tolerance = 0.002;
  // Skip malformed lines with a warning instead of failing [-].
  bool skip_malformed = false;
};

// Setpoint output.
struct OutputConfig {
  // Stream format [-].
  OutputFormat format = OutputFormat::csv;
  // Write an output file (-o FILE) with O_DIRECT, bypassing the page cache (FileWriteMode) [-].
  bool direct_io = true;
};

// Everything planner_cli can be configured with; the defaults equal config/default.yaml.
struct Config {
  // Machine geometry and limits.
  MachineConfig machine;
  // Planner settings.
  PlannerConfig planner;
  // G-code reader settings.
  GcodeConfig gcode;
  // Output settings.
  OutputConfig output;
};

// Field-by-field equality (exact comparison of doubles).
bool operator==(const MachineConfig& a, const MachineConfig& b);
bool operator==(const BlendConfig& a, const BlendConfig& b);
bool operator==(const PlannerConfig& a, const PlannerConfig& b);
bool operator==(const GcodeConfig& a, const GcodeConfig& b);
bool operator==(const OutputConfig& a, const OutputConfig& b);
bool operator==(const Config& a, const Config& b);
inline bool operator!=(const Config& a, const Config& b) {
  return !(a == b);
}

// The built-in defaults of a linear delta printer; equal to loading config/default.yaml.
Config default_config();

// Reads a YAML configuration file: keys not given keep their defaults. Throws
// Error(ErrorKind::config) naming `path`, line and column of the offending node on a syntax error,
// an unknown or duplicate key (the message lists the valid keys of that section), a value of the
// wrong type, a bad enum value (the message lists the allowed ones), a value out of range, a list
// of the wrong length, or inconsistent settings (see validate_config()). Setting one of
// planner.blend.delta and planner.blend.tolerance clears the other; giving both is an error.
//
//   Config config = load_config_file("config/default.yaml");
Config load_config_file(const std::string& path);

// As load_config_file(), reading YAML text; errors name `display_name` as the file.
//
//   Config config = load_config_string("planner:\n  speed: 30\n", "<inline>");
Config load_config_string(const std::string& yaml, const std::string& display_name);

// Applies one `--set KEY=VALUE` override: KEY is a dotted name from config_keys(), VALUE a YAML
// scalar or flow sequence; a list may also be written without brackets (`1,2,3`). Checks the value
// alone (type, enum, range, length); call validate_config() after the last override for the checks
// that involve several keys. Errors quote the `--set` text.
//
//   apply_override(config, "planner.speed=30");
//   apply_override(config, "machine.tower_angles=[210,330,90]");
void apply_override(Config& config, const std::string& assignment);

// Checks a whole Config, e.g. one built in code or after the last --set: every value as the loader
// does (type, range, finite), then the settings that involve several keys: carriage_min <
// carriage_max, arm_length + trim > delta_radius + trim > 0 for each tower (delta kinematics),
// collinear_angle < reversal_angle, exactly one of blend delta/tolerance. Throws
// Error(ErrorKind::config) without a location.
//
//   apply_override(config, "machine.carriage_max=500");
//   validate_config(config);
void validate_config(const Config& config);

// Every valid dotted key, in the order of config/default.yaml.
std::vector<std::string> config_keys();

// Where each effective setting came from, by dotted key: "default", "FILE.yaml:LINE",
// "--set KEY=VALUE", what a machine file importer says ("printer.cfg:67 [printer]
// delta_radius", "start.gcode:3 M665 R"), or planner_cli's "demo:NAME" and "--format VALUE".
using ConfigSources = std::map<std::string, std::string>;

// Every key from config_keys() with the source "default".
ConfigSources default_sources();

// As load_config_file(); also sets sources[key] to "FILE:LINE" for every key the file gives.
Config load_config_file(const std::string& path, ConfigSources& sources);

// As apply_override(); also sets sources[key] to "--set KEY=VALUE".
void apply_override(Config& config, const std::string& assignment, ConfigSources& sources);

// Sets one key from YAML scalar or flow-sequence text (`null` clears an optional key), checked as
// the loader checks it; errors point at `where` (a machine file's line and option). Records
// `source` for the key.
//
//   apply_setting(config, "machine.delta_radius", "174.75", {"printer.cfg", 67, 0,
//                 "delta_radius"}, "printer.cfg:67 [printer] delta_radius", sources);
void apply_setting(Config& config, const std::string& key, const std::string& value,
                   const SourceLocation& where, const std::string& source, ConfigSources& sources);

// As validate_config(); a conflict between keys points at the one of them applied last: the
// file and line of its source when it came from a file, its source in where().text.
void validate_config(const Config& config, const ConfigSources& sources);

// As to_yaml(), with each setting that does not come from the defaults followed by a comment
// naming its source, so that a user can check the file and keep it.
std::string to_yaml(const Config& config, const ConfigSources& sources);

// Every effective setting as (dotted key, value as YAML text), in the order of config_keys().
// Lists are flow sequences (`[210, 330, 90]`), numbers round-trip exactly, the inactive one of
// planner.blend.delta/tolerance is `null`.
std::vector<std::pair<std::string, std::string>> flatten(const Config& config);

// Every effective setting as a nested YAML document that load_config_string() reads back to an
// equal Config (the inactive one of blend delta/tolerance is left out).
std::string to_yaml(const Config& config);

// Path of the shipped default configuration for a program started as `argv0`: tries the
// directory of /proc/self/exe, then that of argv0 (searched in PATH if it has no '/'). Returns
// the first regular file found, or an empty string (then use default_config()). See
// find_default_config_near() for the places searched.
//
//   std::string path = find_default_config(argv[0]);
//   Config config = path.empty() ? default_config() : load_config_file(path);
std::string find_default_config(const std::string& argv0);

// Looks for the default configuration near one executable, in this order: `config/default.yaml`
// in its directory, `../share/steadyfeed/default.yaml` (install prefix with the executable in
// bin/), then `config/default.yaml` in each of up to six parent directories (build trees such as
// build/release/apps/). Returns the path found (lexically normalised) or an empty string.
std::string find_default_config_near(const std::string& executable_path);

}  // namespace steadyfeed

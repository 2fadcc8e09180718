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

#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/core/motion_profile.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/plan/speed_policy.hpp"

namespace steadyfeed {

// Which kinematics turns a tool position into joint positions.
enum class Kinematics {
  delta,      // linear delta: three vertical carriages, towers A, B, C
  cartesian,  // joints are the x, y, z axes
};

// Setpoint stream format.
enum class OutputFormat {
  csv,  // text, one line per servo tick
  bin,  // packed little-endian doubles, one record per servo tick
};

// The limits of the shipped configuration (config/default.yaml), the defaults of the
// machine.max_* keys. A bare MachineLimits has none (every field infinite): it is what a scan
// checks, and only a configuration knows a printer.
inline MachineLimits default_machine_limits() {
  MachineLimits limits;
  limits.max_joint_velocity = 300.0;       // carriage speed, delta [mm/s]
  limits.max_joint_acceleration = 3000.0;  // carriage acceleration, delta [mm/s^2]
  limits.max_acceleration = 3000.0;        // tool acceleration, Cartesian [mm/s^2]
  limits.max_speed = 300.0;                // tool speed, Cartesian [mm/s]
  return limits;
}

// Geometry and limits of the machine. The delta geometry and the limits are the library's own
// types, so that each setting has one default and one check.
struct MachineConfig {
  // Kinematics type [-].
  Kinematics kinematics = Kinematics::delta;
  // Delta geometry, keys machine.delta_radius to machine.min_arm_angle, machine.print_radius
  // (unset: infinite) and machine.minimum_z_position (unset: -infinite; its min_z). Its max_z,
  // taper_z and home are no keys and stay unbounded here: delta_geometry() derives them from
  // position_endstop and home_position.
  LinearDeltaGeometry delta;
  // Keys machine.max_joint_velocity, max_joint_acceleration (carriages, enforced on a delta),
  // max_acceleration and max_speed (tool, enforced on a Cartesian machine); make_machine()
  // keeps the pair of the kinematics.
  MachineLimits limits = default_machine_limits();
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

// Everything ProgramPlanner needs besides the machine: the `planner` section of the
// configuration (the keys are named per field) and a few settings a host program sets.
struct ProgramSettings {
  // Corner blending, keys planner.blend.*, planner.merge_distance, planner.collinear_angle and
  // planner.reversal_angle; per-vertex overrides are no key.
  PathSettings path;
  // Keys planner.servo_period and planner.acceleration (until an M204). speed is planner.speed
  // when set (speed_overrides_feed), else the speed of point lists and demos.
  MotionSettings motion;
  // Jerk limit of the profile policy's speed changes, key planner.max_jerk [mm/s^3], > 0:
  // S-curves, the acceleration ramping at this rate so that it has no step. Unset:
  // constant-acceleration ramps. Not Marlin's "jerk" (a speed change allowed at a corner);
  // Klipper has no jerk limit.
  std::optional<double> max_jerk;
  // Speed of travel moves before the file sets an F, key planner.travel_speed [mm/s].
  double travel_speed = 150.0;
  // motion.speed replaces the F of every extrusion move: planner.speed is set [-].
  bool speed_overrides_feed = false;
  // Stepping method, key planner.stepper [-].
  StepperMode stepper = StepperMode::exact;
  // Speed along each path, key planner.speed_policy: profile (every limit kept), or one speed
  // per path: fixed (reported when infeasible) or max_feasible [-].
  SpeedPolicy speed_policy = SpeedPolicy::profile;
  // Key planner.min_corner_speed: blends whose own max constant speed is below this become
  // exact stops: the run is split there, the tool comes to rest exactly on the vertex, and the
  // pieces' speeds are chosen without that corner. fixed and max_feasible only; needs
  // feasibility_scan; 0 disables [mm/s].
  double min_corner_speed = 1.0;
  // Input name used in messages and error locations; no key (program_settings() sets it).
  std::string file_name;
  // Throw Error(infeasible) when a tick exceeds a machine limit, instead of a warning; no key
  // (planner_cli --strict) [-].
  bool strict = false;
  // A run starting farther than this from the last position gets a travel before it; no key
  // [mm].
  double gap_distance = 1e-6;
  // Run the joint-limit scan (plan/max_speed.hpp) before stepping each path; no key [-].
  bool feasibility_scan = true;
  // Key planner.window_vertices: the profile policy plans a run longer than this through a
  // window of about this many vertices that moves along the run, so that memory does not grow
  // with the run and setpoints leave while the rest is read; the G-code reader hands runs
  // over in pieces of this size. Windows overlap by the vertices a stop at their end slows, which
  // are planned again: far below the default, each vertex is planned several times (about five
  // at 40). 0 plans every run whole [count], else >= 16.
  std::size_t window_vertices = 1024;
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
  ProgramSettings planner;
  // G-code reader settings, keys gcode.arc_tolerance, gcode.skip_malformed and gcode.m204; the
  // homing fields are no keys: parse_options() derives them from the machine.
  ParseOptions gcode;
  // Output settings.
  OutputConfig output;
};

// Equal in every configuration key (the values flatten() prints, which round-trip doubles
// exactly); fields that are no key (ProgramSettings::file_name, ParseOptions::chunk_size, ...)
// are not compared.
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
// does (type, range, finite), then the settings that involve several keys: for a delta, the
// geometry as geometry_problem() checks it (with the bounds position_endstop gives) and every
// carriage at its endstop within carriage_max; collinear_angle < reversal_angle. Throws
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

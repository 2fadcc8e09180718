#include "steadyfeed/io/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <variant>
#include <vector>

#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/plan/path_builder.hpp"

namespace steadyfeed {
namespace {

namespace fs = std::filesystem;

const std::string kDefaultPath = std::string(STEADYFEED_SOURCE_DIR) + "/config/default.yaml";

// Runs `action`, expects a config Error and returns it.
Error config_error(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::config) << e.what();
    return e;
  }
  ADD_FAILURE() << "no steadyfeed::Error thrown";
  return Error(ErrorKind::usage, "none");
}

Error yaml_error(const std::string& yaml) {
  return config_error([&] { load_config_string(yaml, "test.yaml"); });
}

Error override_error(const std::string& assignment) {
  return config_error([&] {
    Config config = default_config();
    apply_override(config, assignment);
  });
}

// Index of `key` in flatten(config).
std::size_t find_key(const Config& config, const std::string& key) {
  const auto flat = flatten(config);
  for (std::size_t i = 0; i < flat.size(); ++i)
    if (flat[i].first == key) return i;
  ADD_FAILURE() << "no key " << key;
  return 0;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Expects the error to sit at test.yaml:line:column and to mention `key`.
void expect_at(const Error& e, std::size_t line, std::size_t column, const std::string& key) {
  EXPECT_EQ(e.where().file, "test.yaml") << e.what();
  EXPECT_EQ(e.where().line, line) << e.what();
  EXPECT_EQ(e.where().column, column) << e.what();
  EXPECT_TRUE(contains(e.what(), key)) << e.what();
}

// Expects an override error quoting the --set text and naming `key`.
void expect_override(const Error& e, const std::string& assignment, const std::string& key) {
  EXPECT_EQ(e.where().text, "--set " + assignment) << e.what();
  EXPECT_TRUE(contains(e.what(), key)) << e.what();
}

TEST(ConfigDefaults, ShippedFileEqualsDefaultConfig) {
  const Config loaded = load_config_file(kDefaultPath);
  EXPECT_TRUE(loaded == default_config()) << to_yaml(loaded);
  EXPECT_EQ(flatten(loaded), flatten(default_config()));
}

// The default of one key as the library's own structs hold it, so that the shipped file is
// checked against them and not against the loader's reading of itself.
using LibraryDefault = std::variant<double, std::string, std::array<double, 3>>;

// Every key that default.yaml gives a value, with the library default it must show.
std::map<std::string, LibraryDefault> library_defaults() {
  const LinearDeltaGeometry geometry;
  const MachineLimits limits = default_machine_limits();
  const PathSettings path;
  const MotionSettings motion;
  const ProgramSettings program;
  const ParseOptions gcode;
  const OutputConfig output;
  EXPECT_EQ(path.blend.sizing, BlendSizing::tolerance);  // the file gives the tolerance
  EXPECT_EQ(MachineConfig{}.kinematics, Kinematics::delta);
  EXPECT_EQ(program.stepper, StepperMode::exact);
  EXPECT_EQ(program.speed_policy, SpeedPolicy::profile);
  EXPECT_EQ(path.blend.shape, BlendShape::parabola);
  EXPECT_EQ(output.format, OutputFormat::csv);
  EXPECT_EQ(gcode.m204, M204Dialect::marlin);
  return {
      {"machine.kinematics", std::string("delta")},
      {"machine.delta_radius", geometry.delta_radius},
      {"machine.arm_length", geometry.arm_length},
      {"machine.tower_angles", geometry.tower_angle},
      {"machine.tower_radius_trim", geometry.radius_trim},
      {"machine.tower_angle_trim", geometry.angle_trim},
      {"machine.arm_length_trim", geometry.arm_length_trim},
      {"machine.carriage_offsets", geometry.carriage_offset},
      {"machine.carriage_min", geometry.carriage_min},
      {"machine.carriage_max", geometry.carriage_max},
      {"machine.min_arm_angle", geometry.min_arm_angle},
      {"machine.max_joint_velocity", limits.max_joint_velocity},
      {"machine.max_joint_acceleration", limits.max_joint_acceleration},
      {"machine.max_acceleration", limits.max_acceleration},
      {"machine.max_speed", limits.max_speed},
      {"planner.servo_period", motion.servo_period},
      {"planner.acceleration", motion.acceleration},
      {"planner.travel_speed", program.travel_speed},
      {"planner.window_vertices", static_cast<double>(program.window_vertices)},
      {"planner.stepper", std::string("exact")},
      {"planner.speed_policy", std::string("profile")},
      {"planner.min_corner_speed", program.min_corner_speed},
      {"planner.reversal_angle", path.reversal_angle_deg},
      {"planner.collinear_angle", path.collinear_angle_deg},
      {"planner.merge_distance", path.merge_distance},
      {"planner.blend.shape", std::string("parabola")},
      {"planner.blend.tolerance", path.blend.size},
      {"planner.blend.weight", path.blend.weight},
      {"gcode.arc_tolerance", gcode.arc_chord_tolerance},
      {"gcode.skip_malformed", std::string(gcode.skip_malformed ? "true" : "false")},
      {"gcode.m204", std::string("marlin")},
      {"output.format", std::string("csv")},
      {"output.direct_io", std::string(output.direct_io ? "true" : "false")},
  };
}

// The keys default.yaml leaves unset (shown commented out), each unset in the library too.
std::map<std::string, bool> library_unset() {
  const LinearDeltaGeometry geometry;
  const MachineConfig machine;
  const ProgramSettings program;
  constexpr double inf = std::numeric_limits<double>::infinity();
  return {
      {"machine.print_radius", geometry.print_radius == inf},
      {"machine.minimum_z_position", geometry.min_z == -inf},
      {"machine.position_endstop", !machine.position_endstop},
      {"machine.home_position", !machine.home_position},
      {"machine.position_min", !machine.position_min},
      {"machine.position_max", !machine.position_max},
      {"planner.speed", !program.speed_overrides_feed},
      {"planner.max_jerk", !program.max_jerk},
      {"planner.blend.delta", program.path.blend.sizing != BlendSizing::delta},
  };
}

double yaml_number(const YAML::Node& node) {
  double value = 0;
  const std::string& text = node.Scalar();
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  EXPECT_TRUE(result.ec == std::errc() && result.ptr == text.data() + text.size()) << text;
  return value;
}

// Every scalar or list of default.yaml by dotted key, read with yaml-cpp alone.
void collect(const YAML::Node& map, const std::string& section,
             std::map<std::string, YAML::Node>& out) {
  for (const auto& pair : map) {
    const std::string key = (section.empty() ? "" : section + ".") + pair.first.Scalar();
    if (pair.second.IsMap())
      collect(pair.second, key, out);
    else
      out[key] = pair.second;
  }
}

// True if some comment line of `text` shows `name` as a key ("#   print_radius: 95").
bool commented_out(const std::string& text, const std::string& name) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t hash = line.find_first_not_of(' ');
    if (hash == std::string::npos || line[hash] != '#') continue;
    const std::size_t word = line.find_first_not_of(' ', hash + 1);
    if (word != std::string::npos && line.compare(word, name.size() + 1, name + ":") == 0)
      return true;
  }
  return false;
}

TEST(ConfigDefaults, ShippedFileShowsTheLibraryDefaults) {
  std::map<std::string, YAML::Node> file;
  collect(YAML::LoadFile(kDefaultPath), "", file);
  const auto defaults = library_defaults();
  for (const auto& [key, expected] : defaults) {
    const auto found = file.find(key);
    ASSERT_NE(found, file.end()) << key << " is not in default.yaml";
    const YAML::Node& node = found->second;
    if (const double* number = std::get_if<double>(&expected)) {
      EXPECT_EQ(yaml_number(node), *number) << key;
    } else if (const auto* list = std::get_if<std::array<double, 3>>(&expected)) {
      ASSERT_TRUE(node.IsSequence() && node.size() == 3) << key;
      for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(yaml_number(node[i]), (*list)[i]) << key;
    } else {
      EXPECT_EQ(node.Scalar(), std::get<std::string>(expected)) << key;
    }
  }
  // Every key is either given with its default or documented as unset, never both.
  std::ifstream in(kDefaultPath);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& [key, unset] : library_unset()) {
    EXPECT_TRUE(unset) << key << " has a library default, but default.yaml leaves it unset";
    EXPECT_EQ(file.count(key), 0u) << key;
    const std::string name = key.substr(key.rfind('.') + 1);
    EXPECT_TRUE(commented_out(text, name)) << key << " is not documented";
    EXPECT_EQ(defaults.count(key), 0u) << key;
  }
  for (const std::string& key : config_keys())
    EXPECT_EQ(defaults.count(key) + library_unset().count(key), 1u) << key << " has no default";
  EXPECT_EQ(file.size(), defaults.size());  // no key in the file that the table does not check
}

// Text that reads back as exactly `x` (to_chars is the shortest round trip).
std::string exact_text(double x) {
  char buffer[64];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

std::string list_text(const std::array<double, 3>& v) {
  return "[" + exact_text(v[0]) + "," + exact_text(v[1]) + "," + exact_text(v[2]) + "]";
}

// A delta geometry near the edges of what works: short arms, steep minimum angles, towers
// nearly on one line, carriage limits crossed, negative sizes.
LinearDeltaGeometry random_geometry(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto between = [&](double low, double high) { return low + (high - low) * unit(rng); };
  LinearDeltaGeometry g;
  g.delta_radius = between(-20, 300);
  g.arm_length = between(-20, 350);
  g.min_arm_angle = between(-5, 95);
  for (int i = 0; i < 3; ++i) {
    g.radius_trim[i] = unit(rng) < 0.5 ? 0.0 : between(-40, 40);
    g.arm_length_trim[i] = unit(rng) < 0.5 ? 0.0 : between(-40, 40);
    g.carriage_offset[i] = between(-5, 5);
  }
  if (unit(rng) < 0.25) {
    // Towers A and B opposite, C close to B's line: the spread test decides.
    const double spread[] = {0.0, 1e-3, 0.01, 0.1, 1.0};
    g.tower_angle = {0.0, 180.0, 180.0 - spread[rng() % 5]};
  }
  g.carriage_min = between(-100, 300);
  g.carriage_max = between(-100, 700);
  if (unit(rng) < 0.3) g.print_radius = between(-10, 200);
  if (unit(rng) < 0.3) g.min_z = between(-50, 50);
  return g;
}

// Applies a geometry through the configuration keys; false if a key refuses its value alone.
bool apply_geometry(Config& config, const LinearDeltaGeometry& g) {
  const std::vector<std::string> assignments = {
      "machine.delta_radius=" + exact_text(g.delta_radius),
      "machine.arm_length=" + exact_text(g.arm_length),
      "machine.min_arm_angle=" + exact_text(g.min_arm_angle),
      "machine.tower_angles=" + list_text(g.tower_angle),
      "machine.tower_radius_trim=" + list_text(g.radius_trim),
      "machine.tower_angle_trim=" + list_text(g.angle_trim),
      "machine.arm_length_trim=" + list_text(g.arm_length_trim),
      "machine.carriage_offsets=" + list_text(g.carriage_offset),
      "machine.carriage_min=" + exact_text(g.carriage_min),
      "machine.carriage_max=" + exact_text(g.carriage_max),
      "machine.print_radius=" + (std::isinf(g.print_radius) ? "null" : exact_text(g.print_radius)),
      "machine.minimum_z_position=" + (std::isinf(g.min_z) ? "null" : exact_text(g.min_z)),
  };
  try {
    for (const std::string& assignment : assignments) apply_override(config, assignment);
  } catch (const Error&) {
    return false;
  }
  return true;
}

// One rule for a delta's geometry: the configuration refuses exactly the geometries
// geometry_problem() refuses, whether a single key or the whole check says no.
TEST(ConfigGeometry, RefusesExactlyWhatGeometryProblemRefuses) {
  std::mt19937 rng(17);
  int refused = 0, accepted = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const LinearDeltaGeometry g = random_geometry(rng);
    char message[320];
    const bool problem = geometry_problem(g, message, sizeof message);
    Config config = default_config();
    bool config_refuses = !apply_geometry(config, g);
    if (!config_refuses) {
      EXPECT_EQ(config.machine.delta.delta_radius, g.delta_radius);
      try {
        validate_config(config);
      } catch (const Error& e) {
        config_refuses = true;
        EXPECT_TRUE(!problem || contains(e.what(), message)) << e.what() << " vs " << message;
      }
    }
    EXPECT_EQ(config_refuses, problem) << "trial " << trial << ": " << (problem ? message : "");
    ++(problem ? refused : accepted);
  }
  // Both answers occur often, so that the comparison means something.
  EXPECT_GT(refused, 400);
  EXPECT_GT(accepted, 400);
}

TEST(ConfigDefaults, PlausibleLinearDelta) {
  const Config c = default_config();
  EXPECT_EQ(c.machine.kinematics, Kinematics::delta);
  EXPECT_EQ(c.machine.delta.tower_angle, (std::array<double, 3>{210.0, 330.0, 90.0}));
  EXPECT_GT(c.machine.delta.arm_length, c.machine.delta.delta_radius);
  EXPECT_EQ(c.planner.motion.servo_period, 0.001);
  EXPECT_EQ(c.planner.stepper, StepperMode::exact);
  EXPECT_EQ(c.planner.path.reversal_angle_deg, 175.0);
  EXPECT_EQ(c.planner.path.merge_distance, 1e-9);
  EXPECT_EQ(c.planner.path.blend.sizing, BlendSizing::tolerance);
  EXPECT_EQ(c.planner.path.blend.size, 0.05);
  EXPECT_EQ(c.planner.path.blend.weight, 2.0);
  EXPECT_EQ(c.gcode.arc_chord_tolerance, 0.002);
  EXPECT_FALSE(c.gcode.skip_malformed);
  EXPECT_NO_THROW(validate_config(c));
}

TEST(ConfigDefaults, EmptyDocumentGivesDefaults) {
  EXPECT_TRUE(load_config_string("", "empty.yaml") == default_config());
  EXPECT_TRUE(load_config_string("# nothing\nmachine:\n", "empty.yaml") == default_config());
}

// One override per key with a non-default value and a check of the field itself.
struct OverrideCase {
  std::string key;
  std::string value;
  std::function<bool(const Config&)> changed;
};

std::vector<OverrideCase> override_cases() {
  using A = std::array<double, 3>;
  return {
      {"machine.kinematics", "cartesian",
       [](const Config& c) { return c.machine.kinematics == Kinematics::cartesian; }},
      {"machine.delta_radius", "120",
       [](const Config& c) { return c.machine.delta.delta_radius == 120; }},
      {"machine.arm_length", "260.5",
       [](const Config& c) { return c.machine.delta.arm_length == 260.5; }},
      {"machine.tower_angles", "[200,320,80]",
       [](const Config& c) {
         return c.machine.delta.tower_angle == A{200, 320, 80};
       }},
      {"machine.tower_radius_trim", "0.1,-0.2,0.3",
       [](const Config& c) {
         return c.machine.delta.radius_trim == A{0.1, -0.2, 0.3};
       }},
      {"machine.tower_angle_trim", "[0.5, 0, -0.5]",
       [](const Config& c) {
         return c.machine.delta.angle_trim == A{0.5, 0, -0.5};
       }},
      {"machine.arm_length_trim", "1,2,3",
       [](const Config& c) {
         return c.machine.delta.arm_length_trim == A{1, 2, 3};
       }},
      {"machine.carriage_offsets", "[-1, -2, -3]",
       [](const Config& c) {
         return c.machine.delta.carriage_offset == A{-1, -2, -3};
       }},
      {"machine.carriage_min", "-10",
       [](const Config& c) { return c.machine.delta.carriage_min == -10; }},
      {"machine.carriage_max", "600",
       [](const Config& c) { return c.machine.delta.carriage_max == 600; }},
      {"machine.min_arm_angle", "25",
       [](const Config& c) { return c.machine.delta.min_arm_angle == 25; }},
      {"machine.max_joint_velocity", "250",
       [](const Config& c) { return c.machine.limits.max_joint_velocity == 250; }},
      {"machine.max_joint_acceleration", "2500",
       [](const Config& c) { return c.machine.limits.max_joint_acceleration == 2500; }},
      {"machine.max_acceleration", "2000",
       [](const Config& c) { return c.machine.limits.max_acceleration == 2000; }},
      {"machine.max_speed", "200",
       [](const Config& c) { return c.machine.limits.max_speed == 200; }},
      {"machine.print_radius", "95",
       [](const Config& c) { return c.machine.delta.print_radius == 95.0; }},
      {"machine.minimum_z_position", "-1",
       [](const Config& c) { return c.machine.delta.min_z == -1.0; }},
      {"machine.position_endstop", "[300, 301, 302]",
       [](const Config& c) {
         return c.machine.position_endstop == std::array<double, 3>{300, 301, 302};
       }},
      {"machine.home_position", "0, 0, 300",
       [](const Config& c) {
         return c.machine.home_position == std::array<double, 3>{0, 0, 300};
       }},
      {"machine.position_min", "[-1, -2, 0]",
       [](const Config& c) {
         return c.machine.position_min == std::array<double, 3>{-1, -2, 0};
       }},
      {"machine.position_max", "[200, 210, 180]",
       [](const Config& c) {
         return c.machine.position_max == std::array<double, 3>{200, 210, 180};
       }},
      {"planner.servo_period", "0.0005",
       [](const Config& c) { return c.planner.motion.servo_period == 0.0005; }},
      {"planner.speed", "30",
       [](const Config& c) {
         return c.planner.motion.speed == 30 && c.planner.speed_overrides_feed;
       }},
      {"planner.acceleration", "500",
       [](const Config& c) { return c.planner.motion.acceleration == 500; }},
      {"planner.max_jerk", "20000", [](const Config& c) { return c.planner.max_jerk == 20000; }},
      {"planner.window_vertices", "64",
       [](const Config& c) { return c.planner.window_vertices == 64; }},
      {"planner.travel_speed", "120",
       [](const Config& c) { return c.planner.travel_speed == 120; }},
      {"planner.stepper", "taylor",
       [](const Config& c) { return c.planner.stepper == StepperMode::taylor; }},
      {"planner.speed_policy", "max_feasible",
       [](const Config& c) { return c.planner.speed_policy == SpeedPolicy::max_feasible; }},
      {"planner.min_corner_speed", "0",
       [](const Config& c) { return c.planner.min_corner_speed == 0; }},
      {"planner.reversal_angle", "170",
       [](const Config& c) { return c.planner.path.reversal_angle_deg == 170; }},
      {"planner.collinear_angle", "0.1",
       [](const Config& c) { return c.planner.path.collinear_angle_deg == 0.1; }},
      {"planner.merge_distance", "1e-6",
       [](const Config& c) { return c.planner.path.merge_distance == 1e-6; }},
      {"planner.blend.shape", "rational",
       [](const Config& c) { return c.planner.path.blend.shape == BlendShape::rational; }},
      {"planner.blend.delta", "0.5",
       [](const Config& c) {
         return c.planner.path.blend.size == 0.5 &&
                c.planner.path.blend.sizing == BlendSizing::delta;
       }},
      {"planner.blend.tolerance", "0.02",
       [](const Config& c) {
         return c.planner.path.blend.size == 0.02 &&
                c.planner.path.blend.sizing == BlendSizing::tolerance;
       }},
      {"planner.blend.weight", "0.5",
       [](const Config& c) { return c.planner.path.blend.weight == 0.5; }},
      {"gcode.arc_tolerance", "0.01",
       [](const Config& c) { return c.gcode.arc_chord_tolerance == 0.01; }},
      {"gcode.skip_malformed", "true", [](const Config& c) { return c.gcode.skip_malformed; }},
      {"gcode.m204", "klipper",
       [](const Config& c) { return c.gcode.m204 == M204Dialect::klipper; }},
      {"output.format", "bin",
       [](const Config& c) { return c.output.format == OutputFormat::bin; }},
      {"output.direct_io", "false", [](const Config& c) { return !c.output.direct_io; }},
  };
}

TEST(ConfigOverride, CasesCoverEveryKey) {
  std::vector<std::string> covered;
  for (const OverrideCase& c : override_cases()) covered.push_back(c.key);
  EXPECT_EQ(covered, config_keys());
}

TEST(ConfigOverride, EveryKeyChangesItsField) {
  for (const OverrideCase& c : override_cases()) {
    Config config = default_config();
    ASSERT_FALSE(c.changed(config)) << c.key << " already has the test value";
    apply_override(config, c.key + "=" + c.value);
    EXPECT_TRUE(c.changed(config)) << c.key;
    EXPECT_TRUE(config != default_config()) << c.key;
  }
}

TEST(ConfigOverride, EveryKeyAlsoLoadsFromYaml) {
  // The same values as a YAML file, through to_yaml(): reading it back gives the same fields.
  Config all = default_config();
  for (const OverrideCase& c : override_cases()) {
    if (c.key == "planner.blend.delta") continue;  // tolerance is set after it and clears it
    apply_override(all, c.key + "=" + c.value);
  }
  const Config reread = load_config_string(to_yaml(all), "to_yaml");
  EXPECT_TRUE(reread == all) << to_yaml(all);
  for (const OverrideCase& c : override_cases()) {
    if (c.key != "planner.blend.delta") {
      EXPECT_TRUE(c.changed(reread)) << c.key;
    }
  }
}

TEST(ConfigOverride, SpacesAndBracketlessLists) {
  Config config = default_config();
  apply_override(config, " machine.tower_angles = 1, 2, 3 ");
  EXPECT_EQ(config.machine.delta.tower_angle, (std::array<double, 3>{1, 2, 3}));
}

TEST(ConfigOverride, MalformedAssignments) {
  expect_override(override_error("planner.speed"), "planner.speed", "KEY=VALUE");
  expect_override(override_error("planner.speed="), "planner.speed=", "planner.speed");
  expect_override(override_error("planner.speed=[1"), "planner.speed=[1", "planner.speed");
}

TEST(ConfigOverride, FailedOverrideLeavesConfigUnchanged) {
  Config config = default_config();
  EXPECT_THROW(apply_override(config, "machine.tower_angles=[1,2,x]"), Error);
  EXPECT_TRUE(config == default_config());
}

TEST(ConfigFlatten, OrderAndText) {
  const auto flat = flatten(default_config());
  ASSERT_EQ(flat.size(), config_keys().size());
  for (std::size_t i = 0; i < flat.size(); ++i) EXPECT_EQ(flat[i].first, config_keys()[i]);
  const std::map<std::string, std::string> map(flat.begin(), flat.end());
  EXPECT_EQ(map.at("machine.tower_angles"), "[210, 330, 90]");
  EXPECT_EQ(map.at("planner.servo_period"), "0.001");
  EXPECT_EQ(map.at("planner.blend.delta"), "null");
  EXPECT_EQ(map.at("planner.blend.tolerance"), "0.05");
  EXPECT_EQ(map.at("planner.stepper"), "exact");
  EXPECT_EQ(map.at("gcode.skip_malformed"), "false");
}

TEST(ConfigFlatten, KeysAreUniqueAndDotted) {
  const std::vector<std::string> keys = config_keys();
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  for (const std::string& key : keys) EXPECT_TRUE(contains(key, ".")) << key;
}

TEST(ConfigFlatten, ToYamlRoundTripsDefaults) {
  EXPECT_TRUE(load_config_string(to_yaml(default_config()), "to_yaml") == default_config());
}

TEST(ConfigBlend, YamlDeltaClearsTolerance) {
  const Config c = load_config_string("planner:\n  blend:\n    delta: 0.4\n", "test.yaml");
  EXPECT_EQ(c.planner.path.blend.size, 0.4);
  EXPECT_EQ(c.planner.path.blend.sizing, BlendSizing::delta);
}

TEST(ConfigBlend, YamlToleranceClearsDelta) {
  Config base = default_config();
  apply_override(base, "planner.blend.delta=1");
  const Config c = load_config_string("planner:\n  blend:\n    tolerance: 0.03\n", "test.yaml");
  EXPECT_EQ(c.planner.path.blend.size, 0.03);
  EXPECT_EQ(c.planner.path.blend.sizing, BlendSizing::tolerance);
}

TEST(ConfigBlend, YamlBothIsAnError) {
  const Error e = yaml_error("planner:\n  blend:\n    delta: 0.4\n    tolerance: 0.03\n");
  expect_at(e, 4, 16, "planner.blend.delta");
}

TEST(ConfigBlend, OverridesClearEachOther) {
  Config c = default_config();
  apply_override(c, "planner.blend.delta=0.3");
  EXPECT_EQ(c.planner.path.blend.size, 0.3);
  EXPECT_EQ(c.planner.path.blend.sizing, BlendSizing::delta);
  EXPECT_EQ(flatten(c)[find_key(c, "planner.blend.tolerance")].second, "null");
  EXPECT_NO_THROW(validate_config(c));
  apply_override(c, "planner.blend.tolerance=0.07");
  EXPECT_EQ(c.planner.path.blend.size, 0.07);
  EXPECT_EQ(c.planner.path.blend.sizing, BlendSizing::tolerance);
  EXPECT_EQ(flatten(c)[find_key(c, "planner.blend.delta")].second, "null");
  EXPECT_NO_THROW(validate_config(c));
}

// Builds a square corner (turn 90 deg at (10, 0, 0)) with the config's path settings and checks
// from the blend's points alone that it is a G2 blend: its middle lies at the tolerance from the
// vertex, and its curvature at both ends is zero, where any quadratic blend's is
// sin(theta) / (2 delta) = 0.5 / delta.
void expect_g2_corner(const Config& config, double tolerance) {
  const std::vector<Eigen::Vector3d> points{{0, 0, 0}, {10, 0, 0}, {10, 10, 0}};
  const PathSet set = build_paths(points, config.planner.path);
  ASSERT_EQ(set.runs.size(), 1u);
  const Path& path = set.runs[0];
  ASSERT_EQ(path.size(), 3u);
  const Segment<double>& blend = path.segment(1);
  EXPECT_EQ(blend.kind, SegmentKind::g2);
  const Eigen::Vector3d vertex = points[1];
  EXPECT_NEAR((blend.point(0.5) - vertex).norm(), tolerance, 1e-12);
  // Curvature from three points: 4 |(p2 - p1) x (p1 - p0)| / (|p2 - p1| |p1 - p0| |p2 - p0|).
  const auto curvature = [&](double u0, double h) {
    const Eigen::Vector3d a = blend.point(u0), b = blend.point(u0 + h), c = blend.point(u0 + 2 * h);
    return 2 * (b - a).cross(c - b).norm() / ((b - a).norm() * (c - b).norm() * (c - a).norm());
  };
  // Over [0, 2h] the G2 blend's curvature rises from zero to about 5.6 h / delta (docs/math.md:
  // dkappa/ds(0) = 3.5 sin(theta) / delta^2, s = 1.6 delta u), 6e-4 / delta at h = 1e-4.
  const double delta = (blend.p0 - vertex).norm();
  EXPECT_LT(curvature(0.0, 1e-4), 0.01 / delta);
  EXPECT_LT(curvature(1.0 - 2e-4, 1e-4), 0.01 / delta);
}

TEST(ConfigBlend, G2ShapeFromYamlBuildsG2Blends) {
  const Config c =
      load_config_string("planner:\n  blend:\n    shape: g2\n    tolerance: 0.04\n", "test.yaml");
  EXPECT_EQ(c.planner.path.blend.shape, BlendShape::g2);
  EXPECT_EQ(flatten(c)[find_key(c, "planner.blend.shape")].second, "g2");
  EXPECT_NO_THROW(validate_config(c));
  expect_g2_corner(c, 0.04);
  EXPECT_TRUE(load_config_string(to_yaml(c), "to_yaml") == c);
}

TEST(ConfigBlend, G2ShapeFromOverrideBuildsG2Blends) {
  Config c = default_config();
  ASSERT_NE(c.planner.path.blend.shape, BlendShape::g2);
  apply_override(c, "planner.blend.shape=g2");
  apply_override(c, "planner.blend.tolerance=0.03");
  EXPECT_EQ(c.planner.path.blend.shape, BlendShape::g2);
  EXPECT_NO_THROW(validate_config(c));
  expect_g2_corner(c, 0.03);
}

TEST(ConfigBlend, BadShapeNamesTheKeyAndG2) {
  const Error e = yaml_error("planner:\n  blend:\n    shape: G2\n");
  expect_at(e, 3, 12, "planner.blend.shape");
  EXPECT_TRUE(contains(e.message(), "G2")) << e.message();
  EXPECT_TRUE(contains(e.message(), "circular, g2")) << e.message();
  const Error o = override_error("planner.blend.shape=g2blend");
  expect_override(o, "planner.blend.shape=g2blend", "planner.blend.shape");
  EXPECT_TRUE(contains(o.message(), "circular, g2")) << o.message();
}

TEST(ConfigBlend, ValidateChecksHandBuiltSize) {
  Config c = default_config();
  c.planner.path.blend.sizing = BlendSizing::delta;  // set by hand: checked as planner.blend.delta
  c.planner.path.blend.size = -0.3;
  EXPECT_TRUE(contains(config_error([&] { validate_config(c); }).what(), "planner.blend.delta"));
  c.planner.path.blend.size = 0.3;
  EXPECT_NO_THROW(validate_config(c));
}

TEST(ConfigErrors, UnknownKeyListsValidKeysOfSection) {
  const Error e = yaml_error("machine:\n  delta_radius: 100\n  arm_lenght: 250\n");
  expect_at(e, 3, 3, "arm_lenght");
  for (const char* key : {"kinematics", "delta_radius", "arm_length", "tower_angles", "max_speed"})
    EXPECT_TRUE(contains(e.message(), key)) << e.message();
}

TEST(ConfigErrors, UnknownKeyInNestedSection) {
  const Error e = yaml_error("planner:\n  blend:\n    radius: 1\n");
  expect_at(e, 3, 5, "radius");
  for (const char* key : {"shape", "delta", "tolerance", "weight"})
    EXPECT_TRUE(contains(e.message(), key)) << e.message();
}

TEST(ConfigErrors, UnknownSectionListsSections) {
  const Error e = yaml_error("printer:\n  speed: 1\n");
  expect_at(e, 1, 1, "printer");
  for (const char* section : {"machine", "planner", "gcode", "output"})
    EXPECT_TRUE(contains(e.message(), section)) << e.message();
}

TEST(ConfigErrors, UnknownOverrideKeyListsValidKeys) {
  const Error e = override_error("planner.sped=30");
  expect_override(e, "planner.sped=30", "planner.sped");
  EXPECT_TRUE(contains(e.message(), "planner.speed,")) << e.message();
  EXPECT_TRUE(contains(e.message(), "planner.blend.weight")) << e.message();
  const Error top = override_error("speed=30");
  EXPECT_TRUE(contains(top.message(), "machine.delta_radius")) << top.message();
  EXPECT_TRUE(contains(top.message(), "output.format")) << top.message();
  const Error section = override_error("planner.blend=1");
  EXPECT_TRUE(contains(section.message(), "section")) << section.message();
}

TEST(ConfigErrors, DuplicateKey) {
  expect_at(yaml_error("planner:\n  speed: 30\n  speed: 40\n"), 3, 3, "planner.speed");
}

TEST(ConfigErrors, SyntaxErrorLineAndColumn) {
  const Error map_value = yaml_error("planner:\n  speed: 40\n  acceleration: a: b\n");
  EXPECT_EQ(map_value.where().file, "test.yaml");
  EXPECT_EQ(map_value.where().line, 3u) << map_value.what();
  EXPECT_EQ(map_value.where().column, 18u) << map_value.what();  // the second ':'
  const Error bracket = yaml_error("gcode:\n  arc_tolerance: 0.01\nmachine: [1, 2]]\n");
  EXPECT_EQ(bracket.where().line, 3u) << bracket.what();
  EXPECT_EQ(bracket.where().column, 16u) << bracket.what();  // the extra ']'
  EXPECT_TRUE(contains(bracket.what(), "test.yaml:3:16:")) << bracket.what();
}

TEST(ConfigErrors, WrongType) {
  expect_at(yaml_error("planner:\n  speed: fast\n"), 2, 10, "planner.speed");
  expect_at(yaml_error("planner:\n  speed: \"40\"\n"), 2, 10, "planner.speed");
  expect_at(yaml_error("planner:\n  speed: [40]\n"), 2, 10, "planner.speed");
  expect_at(yaml_error("planner:\n  speed:\n"), 2, 3, "planner.speed");
  expect_at(yaml_error("gcode:\n  skip_malformed: maybe\n"), 2, 19, "gcode.skip_malformed");
  expect_at(yaml_error("machine:\n  tower_angles: 90\n"), 2, 17, "machine.tower_angles");
  expect_at(yaml_error("machine:\n  tower_angles: [210, x, 90]\n"), 2, 23,
            "machine.tower_angles[1]");
  expect_at(yaml_error("machine: 5\n"), 1, 10, "machine");
  expect_override(override_error("planner.speed=fast"), "planner.speed=fast", "planner.speed");
  expect_override(override_error("gcode.skip_malformed=2"), "gcode.skip_malformed=2",
                  "gcode.skip_malformed");
}

TEST(ConfigErrors, BadEnumListsAllowedValues) {
  const Error e = yaml_error("planner:\n  stepper: rk4\n");
  expect_at(e, 2, 12, "planner.stepper");
  EXPECT_TRUE(contains(e.message(), "taylor, exact")) << e.message();
  const Error k = override_error("machine.kinematics=scara");
  expect_override(k, "machine.kinematics=scara", "machine.kinematics");
  EXPECT_TRUE(contains(k.message(), "delta, cartesian")) << k.message();
  const Error s = override_error("planner.blend.shape=spline");
  EXPECT_TRUE(contains(s.message(), "parabola, rational, circular")) << s.message();
  EXPECT_TRUE(contains(override_error("output.format=json").message(), "csv, bin"));
  EXPECT_TRUE(contains(override_error("planner.speed_policy=max").message(), "max_feasible"));
}

TEST(ConfigErrors, OutOfRange) {
  expect_at(yaml_error("planner:\n  speed: -1\n"), 2, 10, "planner.speed");
  expect_at(yaml_error("planner:\n  speed: 0\n"), 2, 10, "planner.speed");
  expect_at(yaml_error("planner:\n  servo_period: 0\n"), 2, 17, "planner.servo_period");
  expect_at(yaml_error("planner:\n  acceleration: -5\n"), 2, 17, "planner.acceleration");
  expect_at(yaml_error("planner:\n  blend:\n    weight: -0.5\n"), 3, 13, "planner.blend.weight");
  expect_at(yaml_error("planner:\n  blend:\n    delta: 0\n"), 3, 12, "planner.blend.delta");
  expect_at(yaml_error("machine:\n  max_speed: .nan\n"), 2, 14, "machine.max_speed");
  expect_at(yaml_error("machine:\n  carriage_offsets: [0, .inf, 0]\n"), 2, 25,
            "machine.carriage_offsets[1]");
  expect_override(override_error("planner.speed=-1"), "planner.speed=-1", "planner.speed");
  expect_override(override_error("planner.servo_period=0"), "planner.servo_period=0",
                  "planner.servo_period");
  expect_override(override_error("planner.blend.weight=-1"), "planner.blend.weight=-1",
                  "planner.blend.weight");
  expect_override(override_error("machine.arm_length=inf"), "machine.arm_length=inf",
                  "machine.arm_length");
  expect_override(override_error("machine.arm_length=nan"), "machine.arm_length=nan",
                  "machine.arm_length");
  for (const char* bad : {"8", "15", "100.5", "-16", "1e9", "nan"}) {
    const std::string text = std::string("planner.window_vertices=") + bad;
    expect_override(override_error(text), text, "planner.window_vertices");
  }
  expect_at(yaml_error("planner:\n  window_vertices: 2\n"), 2, 20, "planner.window_vertices");
  Config c = default_config();
  EXPECT_NO_THROW(apply_override(c, "planner.blend.weight=0"));
  EXPECT_NO_THROW(apply_override(c, "planner.window_vertices=0"));
  EXPECT_NO_THROW(apply_override(c, "planner.window_vertices=16"));
}

TEST(ConfigErrors, WrongListLength) {
  const Error e = yaml_error("machine:\n  tower_angles: [210, 330]\n");
  expect_at(e, 2, 17, "machine.tower_angles");
  EXPECT_TRUE(contains(e.message(), "3")) << e.message();
  expect_at(yaml_error("machine:\n  arm_length_trim: [0, 0, 0, 0]\n"), 2, 20,
            "machine.arm_length_trim");
  expect_override(override_error("machine.tower_angle_trim=1,2"), "machine.tower_angle_trim=1,2",
                  "machine.tower_angle_trim");
}

TEST(ConfigErrors, InconsistentSettings) {
  // Delta geometry: geometry_problem()'s message, at the key given last.
  expect_at(yaml_error("machine:\n  carriage_min: 100\n  carriage_max: 50\n"), 3, 17,
            "carriage_min (100 mm) must be below carriage_max (50 mm)");
  expect_at(yaml_error("machine:\n  arm_length: 100\n"), 2, 15, "arm of tower A (100 mm)");
  expect_at(yaml_error("planner:\n  collinear_angle: 176\n"), 2, 20, "planner.collinear_angle");
  Config c = default_config();
  apply_override(c, "machine.carriage_max=-1");  // checked alone: fine
  EXPECT_THROW(validate_config(c), Error);
  Config cartesian = default_config();
  apply_override(cartesian, "machine.kinematics=cartesian");
  apply_override(cartesian, "machine.arm_length=10");
  EXPECT_NO_THROW(validate_config(cartesian));
}

TEST(ConfigErrors, ValidateChecksHandBuiltValues) {
  Config c = default_config();
  c.planner.motion.speed = -3;
  c.planner.speed_overrides_feed = true;  // planner.speed is set
  EXPECT_THROW(validate_config(c), Error);
  c = default_config();
  c.machine.limits.max_speed = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate_config(c), Error);
}

TEST(ConfigErrors, MissingFileNamesIt) {
  const Error e = config_error([] { load_config_file("/nonexistent/steadyfeed.yaml"); });
  EXPECT_EQ(e.where().file, "/nonexistent/steadyfeed.yaml");
}

TEST(ConfigErrors, FileErrorsNameTheFile) {
  const fs::path path = fs::temp_directory_path() /
                        ("steadyfeed_test_config_bad_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(path) << "planner:\n  speed: -2\n";
  const Error e = config_error([&] { load_config_file(path.string()); });
  fs::remove(path);
  EXPECT_EQ(e.where().file, path.string());
  EXPECT_EQ(e.where().line, 2u);
  EXPECT_EQ(e.where().column, 10u);
  EXPECT_TRUE(contains(e.what(), path.string() + ":2:10: planner.speed")) << e.what();
}

// A scratch directory tree, removed afterwards.
class FindDefaultConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("steadyfeed_test_config_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  // Creates an empty file standing for an executable.
  static void touch(const fs::path& path) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << "";
  }
  static void copy_default(const fs::path& to) {
    fs::create_directories(to.parent_path());
    fs::copy_file(kDefaultPath, to, fs::copy_options::overwrite_existing);
  }

  fs::path root_;
};

TEST_F(FindDefaultConfig, FromBuildTree) {
  const fs::path source = root_ / "steadyfeed";
  copy_default(source / "config" / "default.yaml");
  const fs::path exe = source / "build" / "release" / "apps" / "planner_cli";
  touch(exe);
  const std::string found = find_default_config_near(exe.string());
  EXPECT_EQ(found, (source / "config" / "default.yaml").string());
  EXPECT_TRUE(load_config_file(found) == default_config());
  // Deeper build trees too, and a relative argv0 with '.' and '..' in it.
  const fs::path deep = source / "build" / "x" / "y" / "apps" / "planner_cli";
  touch(deep);
  EXPECT_EQ(find_default_config_near(deep.string()), found);
  const fs::path cwd = fs::current_path();
  fs::current_path(source / "build");
  EXPECT_EQ(find_default_config_near("./release/../release/apps/planner_cli"), found);
  fs::current_path(cwd);
}

TEST_F(FindDefaultConfig, NextToExecutable) {
  copy_default(root_ / "app" / "config" / "default.yaml");
  touch(root_ / "app" / "planner_cli");
  EXPECT_EQ(find_default_config_near((root_ / "app" / "planner_cli").string()),
            (root_ / "app" / "config" / "default.yaml").string());
}

TEST_F(FindDefaultConfig, FromInstallPrefix) {
  const fs::path prefix = root_ / "prefix";
  copy_default(prefix / "share" / "steadyfeed" / "default.yaml");
  touch(prefix / "bin" / "planner_cli");
  EXPECT_EQ(find_default_config_near((prefix / "bin" / "planner_cli").string()),
            (prefix / "share" / "steadyfeed" / "default.yaml").string());
}

TEST_F(FindDefaultConfig, EmptyWhenAbsent) {
  const fs::path exe = root_ / "tree" / "build" / "release" / "apps" / "planner_cli";
  touch(exe);
  fs::create_directories(root_ / "tree" / "config");  // a directory, but no file in it
  EXPECT_EQ(find_default_config_near(exe.string()), "");
  EXPECT_EQ(find_default_config_near(""), "");
}

TEST_F(FindDefaultConfig, ThroughProcSelfExe) {
  // This test binary lives in a build tree under the source directory in the usual setup, so
  // find_default_config() finds the shipped file whatever argv0 says.
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path source = fs::canonical(STEADYFEED_SOURCE_DIR);
  const std::string rel = self.lexically_relative(source).string();
  if (rel.empty() || rel.rfind("..", 0) == 0) GTEST_SKIP() << "build tree outside the sources";
  const std::string found = find_default_config((root_ / "nowhere" / "planner_cli").string());
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(fs::canonical(found), fs::canonical(kDefaultPath));
}

}  // namespace
}  // namespace steadyfeed

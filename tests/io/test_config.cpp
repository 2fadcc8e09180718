#include "steadyfeed/io/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include "steadyfeed/plan/error.hpp"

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

TEST(ConfigDefaults, PlausibleLinearDelta) {
  const Config c = default_config();
  EXPECT_EQ(c.machine.kinematics, Kinematics::delta);
  EXPECT_EQ(c.machine.tower_angles, (std::array<double, 3>{210.0, 330.0, 90.0}));
  EXPECT_GT(c.machine.arm_length, c.machine.delta_radius);
  EXPECT_EQ(c.planner.servo_period, 0.001);
  EXPECT_EQ(c.planner.stepper, StepperMode::exact);
  EXPECT_EQ(c.planner.reversal_angle, 175.0);
  EXPECT_EQ(c.planner.merge_distance, 1e-9);
  EXPECT_FALSE(c.planner.blend.delta.has_value());
  EXPECT_EQ(c.planner.blend.tolerance, 0.05);
  EXPECT_EQ(c.planner.blend.weight, 2.0);
  EXPECT_EQ(c.gcode.arc_tolerance, 0.002);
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
       [](const Config& c) { return c.machine.delta_radius == 120; }},
      {"machine.arm_length", "260.5",
       [](const Config& c) { return c.machine.arm_length == 260.5; }},
      {"machine.tower_angles", "[200,320,80]",
       [](const Config& c) {
         return c.machine.tower_angles == A{200, 320, 80};
       }},
      {"machine.tower_radius_trim", "0.1,-0.2,0.3",
       [](const Config& c) {
         return c.machine.tower_radius_trim == A{0.1, -0.2, 0.3};
       }},
      {"machine.tower_angle_trim", "[0.5, 0, -0.5]",
       [](const Config& c) {
         return c.machine.tower_angle_trim == A{0.5, 0, -0.5};
       }},
      {"machine.arm_length_trim", "1,2,3",
       [](const Config& c) {
         return c.machine.arm_length_trim == A{1, 2, 3};
       }},
      {"machine.carriage_offsets", "[-1, -2, -3]",
       [](const Config& c) {
         return c.machine.carriage_offsets == A{-1, -2, -3};
       }},
      {"machine.carriage_min", "-10",
       [](const Config& c) { return c.machine.carriage_min == -10; }},
      {"machine.carriage_max", "600",
       [](const Config& c) { return c.machine.carriage_max == 600; }},
      {"machine.min_arm_angle", "25",
       [](const Config& c) { return c.machine.min_arm_angle == 25; }},
      {"machine.max_joint_velocity", "250",
       [](const Config& c) { return c.machine.max_joint_velocity == 250; }},
      {"machine.max_joint_acceleration", "2500",
       [](const Config& c) { return c.machine.max_joint_acceleration == 2500; }},
      {"machine.max_acceleration", "2000",
       [](const Config& c) { return c.machine.max_acceleration == 2000; }},
      {"machine.max_speed", "200", [](const Config& c) { return c.machine.max_speed == 200; }},
      {"machine.print_radius", "95",
       [](const Config& c) { return c.machine.print_radius == 95.0; }},
      {"machine.minimum_z_position", "-1",
       [](const Config& c) { return c.machine.minimum_z_position == -1.0; }},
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
       [](const Config& c) { return c.planner.servo_period == 0.0005; }},
      {"planner.speed", "30", [](const Config& c) { return c.planner.speed == 30; }},
      {"planner.acceleration", "500",
       [](const Config& c) { return c.planner.acceleration == 500; }},
      {"planner.max_jerk", "20000", [](const Config& c) { return c.planner.max_jerk == 20000; }},
      {"planner.travel_speed", "120",
       [](const Config& c) { return c.planner.travel_speed == 120; }},
      {"planner.stepper", "taylor",
       [](const Config& c) { return c.planner.stepper == StepperMode::taylor; }},
      {"planner.speed_policy", "max_feasible",
       [](const Config& c) { return c.planner.speed_policy == SpeedPolicy::max_feasible; }},
      {"planner.min_corner_speed", "0",
       [](const Config& c) { return c.planner.min_corner_speed == 0; }},
      {"planner.reversal_angle", "170",
       [](const Config& c) { return c.planner.reversal_angle == 170; }},
      {"planner.collinear_angle", "0.1",
       [](const Config& c) { return c.planner.collinear_angle == 0.1; }},
      {"planner.merge_distance", "1e-6",
       [](const Config& c) { return c.planner.merge_distance == 1e-6; }},
      {"planner.blend.shape", "rational",
       [](const Config& c) { return c.planner.blend.shape == BlendShape::rational; }},
      {"planner.blend.delta", "0.5",
       [](const Config& c) {
         return c.planner.blend.delta == 0.5 && !c.planner.blend.tolerance.has_value();
       }},
      {"planner.blend.tolerance", "0.02",
       [](const Config& c) {
         return c.planner.blend.tolerance == 0.02 && !c.planner.blend.delta.has_value();
       }},
      {"planner.blend.weight", "0.5",
       [](const Config& c) { return c.planner.blend.weight == 0.5; }},
      {"gcode.arc_tolerance", "0.01",
       [](const Config& c) { return c.gcode.arc_tolerance == 0.01; }},
      {"gcode.skip_malformed", "true", [](const Config& c) { return c.gcode.skip_malformed; }},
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
  EXPECT_EQ(config.machine.tower_angles, (std::array<double, 3>{1, 2, 3}));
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
  EXPECT_EQ(c.planner.blend.delta, 0.4);
  EXPECT_FALSE(c.planner.blend.tolerance.has_value());
}

TEST(ConfigBlend, YamlToleranceClearsDelta) {
  Config base = default_config();
  apply_override(base, "planner.blend.delta=1");
  const Config c = load_config_string("planner:\n  blend:\n    tolerance: 0.03\n", "test.yaml");
  EXPECT_EQ(c.planner.blend.tolerance, 0.03);
  EXPECT_FALSE(c.planner.blend.delta.has_value());
}

TEST(ConfigBlend, YamlBothIsAnError) {
  const Error e = yaml_error("planner:\n  blend:\n    delta: 0.4\n    tolerance: 0.03\n");
  expect_at(e, 4, 16, "planner.blend.delta");
}

TEST(ConfigBlend, OverridesClearEachOther) {
  Config c = default_config();
  apply_override(c, "planner.blend.delta=0.3");
  EXPECT_EQ(c.planner.blend.delta, 0.3);
  EXPECT_FALSE(c.planner.blend.tolerance.has_value());
  EXPECT_NO_THROW(validate_config(c));
  apply_override(c, "planner.blend.tolerance=0.07");
  EXPECT_EQ(c.planner.blend.tolerance, 0.07);
  EXPECT_FALSE(c.planner.blend.delta.has_value());
  EXPECT_NO_THROW(validate_config(c));
}

TEST(ConfigBlend, ValidateWantsExactlyOne) {
  Config c = default_config();
  c.planner.blend.delta = 0.3;  // both set by hand
  EXPECT_THROW(validate_config(c), Error);
  c.planner.blend.delta.reset();
  c.planner.blend.tolerance.reset();
  EXPECT_THROW(validate_config(c), Error);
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
  Config c = default_config();
  EXPECT_NO_THROW(apply_override(c, "planner.blend.weight=0"));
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
  expect_at(yaml_error("machine:\n  carriage_min: 100\n  carriage_max: 50\n"), 3, 17,
            "machine.carriage_max");
  expect_at(yaml_error("machine:\n  arm_length: 100\n"), 2, 15, "machine.arm_length");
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
  c.planner.speed = -3;
  EXPECT_THROW(validate_config(c), Error);
  c = default_config();
  c.machine.max_speed = std::numeric_limits<double>::quiet_NaN();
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

// Machine configurations from Klipper's printer.cfg and Marlin's M665/M666: values, sources,
// errors with file and line, and the carriage heights against Klipper's and Marlin's own delta
// formulas written out here, independently of the readers.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/machine_import.hpp"
#include "steadyfeed/io/machine_setup.hpp"
#include "steadyfeed/io/program.hpp"

namespace {

using namespace steadyfeed;

const std::string shared_dir = std::string(STEADYFEED_SOURCE_DIR) + "/../shared/machines/klipper/";
const std::string machines_dir = std::string(STEADYFEED_SOURCE_DIR) + "/tests/data/machines/";

struct Loaded {
  Config config;
  ConfigSources sources;
  MachineImport import;
};

Loaded load(const std::string& path) {
  Loaded l{default_config(), default_sources(), {}};
  l.import = read_machine_file(path, l.config.machine);
  apply_import(l.config, l.import, l.sources);
  validate_config(l.config, l.sources);
  return l;
}

// Klipper's stepper position of a linear delta (Kinematics.md, kin_delta.c): towers at
// delta_radius and angle, carriage = z + sqrt(arm^2 - (tower_x - x)^2 - (tower_y - y)^2).
double klipper_carriage(double radius, double angle_deg, double arm, double x, double y, double z) {
  const double a = angle_deg * M_PI / 180.0;
  const double dx = radius * std::cos(a) - x, dy = radius * std::sin(a) - y;
  return z + std::sqrt(arm * arm - dx * dx - dy * dy);
}

// Marlin's (delta.cpp): tower i at (R + radius trim) at 210/330/90 + angle trim, rod L + rod trim.
double marlin_carriage(double radius, double angle_deg, double rod, double x, double y, double z) {
  return klipper_carriage(radius, angle_deg, rod, x, y, z);
}

// Points over the disc of radius r and heights z0..z1: rings of 24 at 5 radii, 4 heights.
std::vector<Eigen::Vector3d> sample_points(double r, double z0, double z1) {
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 4; ++k)
    for (int ring = 0; ring <= 4; ++ring)
      for (int j = 0; j < 24; ++j) {
        const double rr = r * ring / 4.0, a = 2 * M_PI * (j + 0.37 * ring) / 24;
        points.emplace_back(rr * std::cos(a), rr * std::sin(a), z0 + (z1 - z0) * k / 3.0);
      }
  return points;
}

// The error names the file, the line and, in where().text, the option (or the line's text).
void expect_error(const std::string& file, const std::string& text, std::size_t line,
                  const std::string& key) {
  try {
    load(machines_dir + "errors/" + file);
    FAIL() << file << ": no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::config) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().file, machines_dir + "errors/" + file) << e.what();
    EXPECT_EQ(e.where().text, key) << e.what();
  }
}

bool has_note(const MachineImport& m, const std::string& a, const std::string& b = "") {
  for (const std::string& note : m.notes)
    if (note.find(a) != std::string::npos && note.find(b) != std::string::npos) return true;
  return false;
}

TEST(KlipperConfig, ReferenceDeltaExample) {
  const Loaded l = load(shared_dir + "example-delta.cfg");
  const MachineConfig& m = l.config.machine;
  EXPECT_EQ(m.kinematics, Kinematics::delta);
  EXPECT_EQ(m.delta.delta_radius, 174.75);
  EXPECT_EQ(m.delta.arm_length, 333.0);
  EXPECT_EQ(m.delta.arm_length_trim, (std::array<double, 3>{0, 0, 0}));  // b, c inherit a's arm
  EXPECT_EQ(m.delta.tower_angle, (std::array<double, 3>{210, 330, 90}));
  EXPECT_EQ(m.position_endstop, (std::array<double, 3>{297.05, 297.05, 297.05}));
  EXPECT_EQ(m.delta.carriage_offset, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(m.limits.max_joint_velocity, 150.0);       // max_z_velocity
  EXPECT_EQ(m.limits.max_joint_acceleration, 3000.0);  // max_z_accel defaults to max_accel
  EXPECT_EQ(m.limits.max_speed, 300.0);
  EXPECT_EQ(m.delta.min_z, 0.0);
  // Klipper has no minimum arm angle: ours is 0 so that the workspace is not narrower.
  EXPECT_EQ(m.delta.min_arm_angle, 0.0);
  EXPECT_NE(l.sources.at("machine.min_arm_angle").find("Klipper has no minimum arm angle"),
            std::string::npos);
  EXPECT_TRUE(has_note(l.import, "min_arm_angle"));
  // Klipper's max build radius: min(print_radius = delta_radius, arm - radius, the speed ratio
  // bound 12 sqrt(L^2 / 145 - hs^2) + hs - R), hs half a step of 40 / (200 * 16) mm.
  const double hs = 0.5 * 40.0 / 3200.0;
  const double bound = 12 * std::sqrt(333.0 * 333.0 / 145 - hs * hs) + hs - 174.75;
  EXPECT_NEAR(m.delta.print_radius, std::min({174.75, 333.0 - 174.75, bound}), 1e-12);
  EXPECT_EQ(l.sources.at("machine.delta_radius"), shared_dir +
                                                      "example-delta.cfg:70 [printer] "
                                                      "delta_radius");
  EXPECT_NE(l.sources.at("machine.position_endstop").find("inherited from [stepper_a]"),
            std::string::npos);
  // G28 goes to the top: x = y = 0, z = position_endstop, every carriage at its endstop.
  EXPECT_EQ(home_position(m), Eigen::Vector3d(0, 0, 297.05));
  EXPECT_TRUE(homes_all_axes(m));
}

TEST(KlipperConfig, KosselAndCartesianExamples) {
  const Loaded kossel = load(shared_dir + "printer-anycubic-kossel-plus-2017.cfg");
  EXPECT_EQ(kossel.config.machine.delta.delta_radius, 134.4);
  EXPECT_EQ(kossel.config.machine.delta.arm_length, 269.0);
  EXPECT_EQ(kossel.config.machine.limits.max_joint_velocity, 200.0);
  const Loaded cartesian = load(shared_dir + "example-cartesian.cfg");
  EXPECT_EQ(cartesian.config.machine.kinematics, Kinematics::cartesian);
  EXPECT_EQ(cartesian.config.machine.limits.max_speed, 500.0);
  EXPECT_EQ(cartesian.config.machine.limits.max_acceleration, 3000.0);
  EXPECT_EQ(home_position(cartesian.config.machine), Eigen::Vector3d(0, 0, 0.5));
  EXPECT_EQ(cartesian.config.machine.position_min, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(cartesian.config.machine.position_max, (std::array<double, 3>{200, 200, 200}));
  const Machine gantry = make_machine(cartesian.config.machine);
  EXPECT_EQ(gantry.cartesian.workspace({100, 200, 0}).status, KinematicsStatus::ok);
  EXPECT_EQ(gantry.cartesian.workspace({100, 200.1, 0}).status,
            KinematicsStatus::carriage_above_max);
  EXPECT_EQ(gantry.cartesian.workspace({-0.1, 0, 0}).status, KinematicsStatus::carriage_below_min);
  EXPECT_FALSE(homes_all_axes(cartesian.config.machine));
  EXPECT_FALSE(cartesian.import.notes.empty());  // max_z_velocity, position_max: not modelled
}

// The printer runs the file with Klipper's M204, whatever the slicer wrote for: both
// kinematics set it, with the file as its source.
TEST(KlipperConfig, SetsKlippersM204WithItsSource) {
  for (const std::string& file : {shared_dir + "example-cartesian.cfg",
                                  shared_dir + "printer-anycubic-kossel-plus-2017.cfg"}) {
    const Loaded l = load(file);
    EXPECT_EQ(l.config.gcode.m204, M204Dialect::klipper) << file;
    EXPECT_EQ(l.sources.at("gcode.m204"), file + ": Klipper firmware, M204 as Klipper reads it");
    EXPECT_EQ(parse_options(l.config).m204, M204Dialect::klipper);
  }
}

TEST(KlipperConfig, CoreXYIsAnErrorNamingIt) {
  try {
    load(shared_dir + "example-corexy.cfg");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("kinematics 'corexy' is not supported"),
              std::string::npos);
    EXPECT_EQ(e.where().line, 75u);
    EXPECT_EQ(e.where().text, "kinematics");
  }
}

TEST(KlipperConfig, SaveConfigBlockOverridesTheValuesAbove) {
  const Loaded l = load(machines_dir + "calibrated-delta.cfg");
  const MachineConfig& m = l.config.machine;
  EXPECT_EQ(m.delta.delta_radius, 174.429396);
  EXPECT_EQ(m.delta.tower_angle, (std::array<double, 3>{210.321678, 329.898040, 90.0}));
  EXPECT_EQ(m.position_endstop, (std::array<double, 3>{297.646078, 297.295202, 297.162425}));
  EXPECT_EQ(m.delta.arm_length, 333.0);
  EXPECT_NEAR(m.delta.arm_length + m.delta.arm_length_trim[1], 333.512, 1e-12);
  EXPECT_NEAR(m.delta.arm_length + m.delta.arm_length_trim[2], 332.733, 1e-12);
  EXPECT_EQ(l.sources.at("machine.delta_radius"),
            machines_dir + "calibrated-delta.cfg:34 [printer] delta_radius (SAVE_CONFIG)");
  EXPECT_EQ(m.delta.print_radius, 140.0);           // below Klipper's other two bounds here
  EXPECT_FALSE(has_note(l.import, "SAVE_CONFIG"));  // no duplicates: nothing to say
}

// Klipper comments out a saved option that the regular text also gives (configfile.py,
// read_main_config -> _strip_duplicates): the value above the block wins, the rest of the
// block still applies. The note names both lines.
TEST(KlipperConfig, SaveConfigOptionAlsoGivenAboveIsIgnoredAsKlipperDoes) {
  const std::string file = machines_dir + "save-config-duplicate.cfg";
  const Loaded l = load(file);
  const MachineConfig& m = l.config.machine;
  EXPECT_EQ(m.delta.delta_radius, 174.75);
  // A's from above; B's only in the block; C inherits A's as in Klipper.
  EXPECT_EQ(m.position_endstop, (std::array<double, 3>{297.05, 297.295202, 297.05}));
  EXPECT_EQ(m.delta.tower_angle[0], 210.321678);  // not given above: the block's value
  EXPECT_EQ(l.sources.at("machine.delta_radius"), file + ":21 [printer] delta_radius");
  EXPECT_TRUE(has_note(l.import, file + ":27 [printer] delta_radius", file + ":21"));
  EXPECT_TRUE(has_note(l.import, file + ":31 [stepper_a] position_endstop", file + ":6"));
  // [stepper_b] position_endstop is not above the block: the saved value holds for tower B.
  EXPECT_FALSE(has_note(l.import, ":34 [stepper_b] position_endstop"));
}

// Our q for stepper_a, b, c equals Klipper's stepper positions, column for column, at 480
// points of the calibrated machine, each tower with its own angle, arm and endstop.
TEST(KlipperConfig, CarriageHeightsEqualKlippersFormula) {
  const Loaded l = load(machines_dir + "calibrated-delta.cfg");
  const Machine machine = make_machine(l.config.machine);
  const double radius = 174.429396;
  const double angle[3] = {210.321678, 329.898040, 90.0};
  const double arm[3] = {333.0, 333.512, 332.733};
  std::size_t checked = 0;
  for (const Eigen::Vector3d& p : sample_points(130.0, 0.0, 200.0)) {
    Eigen::Vector3d q;
    ASSERT_EQ(machine.delta.inverse(p, q), KinematicsStatus::ok) << p.transpose();
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(q(i), klipper_carriage(radius, angle[i], arm[i], p.x(), p.y(), p.z()), 1e-9)
          << "stepper "
          << "abc"[i] << " at " << p.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 480u);
  // At home every carriage is at its endstop: position_endstop + sqrt(arm^2 - radius^2).
  const Eigen::Vector3d home = home_position(l.config.machine);
  Eigen::Vector3d q;
  machine.delta.inverse(home, q);
  const double endstop[3] = {297.646078, 297.295202, 297.162425};
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(q(i), endstop[i] + std::sqrt(arm[i] * arm[i] - radius * radius), 1e-9);
}

TEST(KlipperConfig, IncludeChainWithGlob) {
  const Loaded l = load(machines_dir + "include/printer.cfg");
  const MachineConfig& m = l.config.machine;
  EXPECT_EQ(m.delta.delta_radius, 150.0);
  EXPECT_EQ(m.limits.max_speed, 250.0);  // parts/20-limits.cfg, sorted after 10-geometry.cfg
  EXPECT_EQ(m.limits.max_acceleration, 2500.0);  // printer.cfg, after its include
  EXPECT_EQ(m.delta.tower_angle[2], 91.5);       // parts/sub/angles.cfg, relative to parts/
  EXPECT_EQ(l.sources.at("machine.max_speed"),
            machines_dir + "include/parts/20-limits.cfg:3 [printer] max_velocity");
}

TEST(KlipperConfig, SyntaxAsKlipperReadsIt) {
  const Loaded l = load(machines_dir + "syntax.cfg");
  const MachineConfig& m = l.config.machine;
  EXPECT_EQ(m.kinematics, Kinematics::delta);    // [Printer] is another section, ignored
  EXPECT_EQ(m.limits.max_speed, 320.0);          // the later max_velocity wins
  EXPECT_EQ(m.limits.max_acceleration, 3000.0);  // Max_Accel: option names in any case
  EXPECT_EQ(m.delta.delta_radius, 140.5);        // continuation line
  EXPECT_EQ(m.delta.min_z, -2.0);
  EXPECT_EQ(m.delta.arm_length, 250.0);
  EXPECT_EQ(m.position_endstop, (std::array<double, 3>{280, 280, 280}));
  EXPECT_EQ(m.delta.tower_angle, (std::array<double, 3>{210, 330.5, 90}));
}

TEST(KlipperConfig, ErrorsNameFileLineAndKey) {
  expect_error("missing-delta-radius.cfg", "[printer] delta_radius: required option is missing", 1,
               "delta_radius");
  expect_error("malformed-arm-length.cfg", "[stepper_a] arm_length needs a finite number", 8,
               "arm_length");
  expect_error("arm-not-above-radius.cfg", "[stepper_a] arm_length must be above 150", 8,
               "arm_length");
  expect_error("corexy.cfg", "kinematics 'corexy' is not supported", 2, "kinematics");
  expect_error("z-velocity-above-max.cfg", "max_z_velocity must be at most 300", 5,
               "max_z_velocity");
  expect_error("min-z-above-endstop.cfg", "minimum_z_position must be at most 300", 5,
               "minimum_z_position");
  expect_error("print-radius-nan.cfg", "print_radius needs a finite number", 5, "print_radius");
  expect_error("no-separator.cfg", "expected 'option: value'", 3, "max_velocity 300");
  expect_error("option-before-section.cfg", "option before any [section]", 1, "kinematics: delta");
  expect_error("missing-include.cfg", "does not exist", 11, "[include missing.cfg]");
  expect_error("recursive.cfg", "recursive include", 11, "[include recursive.cfg]");
  expect_error("save-config-edited.cfg", "does not start with '#*# '", 15, "delta_radius: 160");
  expect_error("save-config-header-edited.cfg", "SAVE_CONFIG header was edited", 12, "");
  // Klipper drops the whole block on a blank line inside it (_find_autosave_data).
  expect_error("save-config-blank-line.cfg", "blank line inside the SAVE_CONFIG block", 15, "");
  expect_error("missing-stepper-b.cfg", "section [stepper_b] is missing", 0, "");
  expect_error("section-case.cfg", "found [Printer], but Klipper's section names are case", 0, "");
  expect_error("cartesian-endstop-above-max.cfg",
               "[stepper_x] position_endstop must be at most 200", 6, "position_endstop");
  expect_error("cartesian-endstop-below-min.cfg",
               "[stepper_y] position_endstop must be at least position_min 5", 10,
               "position_endstop");
  expect_error("cartesian-missing-position-max.cfg",
               "[stepper_z] position_max: required option is missing", 11, "position_max");
  EXPECT_NO_THROW(load(machines_dir + "errors/empty-glob-ok.cfg"));  // a wildcard may match none
}

// Klipper's cartesian.py limits the Z component of a move by max_z_velocity/max_z_accel; our
// Cartesian model bounds the tool only, so a Z limit below the tool's is said to be unenforced.
TEST(KlipperConfig, CartesianZLimitsBelowTheToolsAreReportedUnenforced) {
  const std::string file = machines_dir + "cartesian-slow-z.cfg";
  const Loaded l = load(file);
  EXPECT_EQ(l.config.machine.limits.max_speed, 300.0);
  EXPECT_TRUE(has_note(l.import, file + ":6 [printer] max_z_velocity", "not enforced"));
  EXPECT_TRUE(has_note(l.import, file + ":7 [printer] max_z_accel", "not enforced"));
  const Loaded example = load(shared_dir + "example-cartesian.cfg");
  EXPECT_TRUE(has_note(example.import, "max_z_velocity", "not enforced"));
}

TEST(MarlinDelta, M503Dump) {
  const Loaded l = load(machines_dir + "marlin-m503.txt");
  const MachineConfig& m = l.config.machine;
  EXPECT_EQ(l.import.format, "marlin");
  EXPECT_EQ(l.config.gcode.m204, M204Dialect::marlin);  // Marlin's own letters, left default
  EXPECT_EQ(l.sources.at("gcode.m204"), "default");
  EXPECT_EQ(m.delta.arm_length, 269.0);
  EXPECT_EQ(m.delta.delta_radius, 134.4);
  EXPECT_EQ(m.delta.tower_angle, (std::array<double, 3>{210, 330, 90}));
  EXPECT_EQ(m.delta.angle_trim, (std::array<double, 3>{0.25, -0.31, 0}));
  EXPECT_EQ(m.delta.arm_length_trim, (std::array<double, 3>{0.12, -0.08, 0}));
  // position_endstop = H - adjustment; G28 ends at (0, 0, H).
  EXPECT_EQ(m.position_endstop, (std::array<double, 3>{295.6 + 0.42, 295.6 + 0.18, 295.6}));
  EXPECT_EQ(home_position(m), Eigen::Vector3d(0, 0, 295.6));
  EXPECT_EQ(l.sources.at("machine.arm_length"), machines_dir + "marlin-m503.txt:8 M665 L");
  ASSERT_EQ(l.import.notes.size(), 1u);  // S: segments per second, not used
  // Marlin's carriage heights: towers at R, 210/330/90 + trim, rods L + trim.
  const Machine machine = make_machine(m);
  const double angle[3] = {210.25, 329.69, 90.0};
  const double rod[3] = {269.12, 268.92, 269.0};
  for (const Eigen::Vector3d& p : sample_points(90.0, 0.0, 150.0)) {
    Eigen::Vector3d q;
    ASSERT_EQ(machine.delta.inverse(p, q), KinematicsStatus::ok);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(q(i), marlin_carriage(134.4, angle[i], rod[i], p.x(), p.y(), p.z()), 1e-9);
  }
}

// The configuration a G-code file's start block gives, with the line of its first move.
struct StartBlock {
  Config config = default_config();
  ConfigSources sources = default_sources();
  std::size_t first_move = 0;
};

StartBlock read_start_block(const std::string& text) {
  std::istringstream in(text);
  StartBlock out;
  const MachineImport m =
      read_marlin_delta(in, "start.gcode", MachineConfig{}, true, &out.first_move);
  apply_import(out.config, m, out.sources);
  return out;
}

TEST(MarlinDelta, StartBlockOfAGcodeFileStopsAtTheFirstMove) {
  const StartBlock b = read_start_block("M665 L250 R100 H300\nG28\nG1 Z10 F600\nM665 R120\n");
  EXPECT_EQ(b.first_move, 3u);
  EXPECT_EQ(b.config.machine.delta.delta_radius, 100.0);
  EXPECT_EQ(b.sources.at("machine.delta_radius"), "start.gcode:1 M665 R");
}

// G00 is G0 (leading zeros dropped, one digit kept): the start block ends there, and the M665
// after it is not part of the machine.
TEST(MarlinDelta, G00EndsTheStartBlock) {
  const StartBlock b = read_start_block("M665 L250 R100 H300\nG28\nG00 X10 Z10\nM665 R120\n");
  EXPECT_EQ(b.first_move, 3u);
  EXPECT_EQ(b.config.machine.delta.delta_radius, 100.0);
}

// Marlin 2.1 (motion.cpp, set_axis_is_at_home): a delta with a probe homes to
// z = delta_height - probe.offset.z, so M851 Z moves the home and every position_endstop.
TEST(MarlinDelta, ProbeOffsetM851ZLowersTheHome) {
  std::istringstream in(
      "M665 L250 R100 H300\nM666 X-0.5 Y0 Z0\necho:  M851 X0.00 Y0.00 Z-1.50 ; (mm)\n");
  Config config = default_config();
  ConfigSources sources = default_sources();
  apply_import(config, read_marlin_delta(in, "m503.txt", config.machine, false), sources);
  EXPECT_EQ(config.machine.position_endstop, (std::array<double, 3>{302.0, 301.5, 301.5}));
  EXPECT_EQ(home_position(config.machine), Eigen::Vector3d(0, 0, 301.5));
  EXPECT_NE(sources.at("machine.home_position").find("m503.txt:3 M851 Z"), std::string::npos)
      << sources.at("machine.home_position");
}

// M665 without H keeps Marlin's stored delta height, which the file does not give: said in a note.
TEST(MarlinDelta, M665WithoutHeightIsNoted) {
  std::istringstream in("M665 L250 R100\n");
  const MachineImport m = read_marlin_delta(in, "start.gcode", MachineConfig{}, false);
  EXPECT_TRUE(has_note(m, "start.gcode:1 M665", "without H"));
}

// Each error names the file, the line and the command letter.
TEST(MarlinDelta, Errors) {
  struct Case {
    const char* file;
    const char* text;
    std::size_t line;
    const char* key;
  };
  for (const Case& c :
       {Case{"marlin-positive-m666.txt", "adjustments must be <= 0", 2, "M666 X"},
        Case{"marlin-bad-number.txt", "M665 R: expected a number, got '1,34'", 1, "M665 R"},
        Case{"marlin-m666-without-h.txt", "M666 needs the delta height", 2, "M666 X"}}) {
    try {
      load(machines_dir + "errors/" + c.file);
      FAIL() << c.file;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.text), std::string::npos) << e.what();
      EXPECT_EQ(e.where().line, c.line) << e.what();
      EXPECT_EQ(e.where().file, machines_dir + "errors/" + c.file) << e.what();
      EXPECT_EQ(e.where().text, c.key) << e.what();
    }
  }
}

TEST(MarlinDelta, ConflictNamesTheLineOfTheKey) {
  try {
    load(machines_dir + "errors/marlin-arm-shorter-than-radius.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(e.where().text.find("marlin-arm-shorter-than-radius.txt:1 M665 L"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.where().file, machines_dir + "errors/marlin-arm-shorter-than-radius.txt");
    EXPECT_EQ(e.where().line, 1u);
  }
}

// A conflict caused by --set names the --set and its key.
TEST(MachineConfigYaml, ConflictFromSetNamesTheKey) {
  Loaded l = load(machines_dir + "calibrated-delta.cfg");
  apply_override(l.config, "machine.minimum_z_position=-5", l.sources);
  apply_override(l.config, "machine.position_endstop=[-10,0,0]", l.sources);
  try {
    validate_config(l.config, l.sources);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("machine.position_endstop"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.where().text, "from --set machine.position_endstop=[-10,0,0]") << e.what();
  }
}

TEST(MachineWorkspace, PrintRadiusTaperAndHomeLine) {
  Loaded l = load(machines_dir + "calibrated-delta.cfg");
  apply_override(l.config, "machine.print_radius=95");
  const Machine machine = make_machine(l.config.machine);
  EXPECT_EQ(machine.delta.workspace({94.9, 0, 10}).status, KinematicsStatus::ok);
  EXPECT_EQ(machine.delta.workspace({101, 0, 10}).status, KinematicsStatus::outside_print_radius);
  EXPECT_EQ(machine.delta.workspace({0, 0, -0.1}).status, KinematicsStatus::z_below_min);
  EXPECT_EQ(machine.delta.workspace({0, 0, 297.2}).status, KinematicsStatus::z_above_max);
  // Klipper's taper (delta.py): limit_z = min over towers of the carriage's endstop height
  // position_endstop + sqrt(arm^2 - R^2) less the arm; above it a move's end must be within
  // max_z - z of the axis, max_z the lowest position_endstop. From the file's numbers alone:
  const double radius = 174.429396;
  const double endstop[3] = {297.646078, 297.295202, 297.162425};
  const double arm[3] = {333.0, 333.512, 332.733};
  double limit_z = 1e9;
  for (int i = 0; i < 3; ++i)
    limit_z = std::min(limit_z, endstop[i] + std::sqrt(arm[i] * arm[i] - radius * radius) - arm[i]);
  const double max_z = 297.162425;
  EXPECT_EQ(machine.delta.workspace({94.9, 0, limit_z - 0.01}).status, KinematicsStatus::ok);
  const double z = limit_z + 20, allowed = max_z - z;
  ASSERT_LT(allowed, 95.0);
  EXPECT_EQ(machine.delta.workspace({allowed - 0.01, 0, z}).status, KinematicsStatus::ok);
  EXPECT_EQ(machine.delta.workspace({allowed + 0.01, 0, z}).status,
            KinematicsStatus::outside_print_radius);
  // The home position itself and the vertical below it stay allowed (Klipper's homing moves).
  const Eigen::Vector3d home = home_position(l.config.machine);
  EXPECT_EQ(machine.delta.workspace(home).status, KinematicsStatus::ok);
  EXPECT_EQ(machine.delta.workspace(home - Eigen::Vector3d(0, 0, 1)).status, KinematicsStatus::ok);
}

TEST(MachineConfigYaml, PrintedConfigReadsBackEqual) {
  for (const char* file : {"calibrated-delta.cfg", "marlin-m503.txt", "syntax.cfg"}) {
    const Loaded l = load(machines_dir + file);
    const std::string yaml = to_yaml(l.config, l.sources);
    EXPECT_NE(yaml.find("# from "), std::string::npos);
    EXPECT_EQ(load_config_string(yaml, "printed.yaml"), l.config) << yaml;
  }
}

TEST(MachineConfigYaml, SetOverridesAndIsRecorded) {
  Loaded l = load(machines_dir + "calibrated-delta.cfg");
  apply_override(l.config, "machine.print_radius=95", l.sources);
  apply_override(l.config, "machine.position_endstop=null", l.sources);
  EXPECT_EQ(l.config.machine.delta.print_radius, 95.0);
  EXPECT_FALSE(l.config.machine.position_endstop.has_value());
  EXPECT_EQ(l.sources.at("machine.print_radius"), "--set machine.print_radius=95");
}

}  // namespace

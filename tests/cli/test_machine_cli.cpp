// planner_cli with a firmware's machine file: --machine, --print-config, the M665/M666 start
// block of a G-code file, G28 on a delta, print_radius, and the sources in the report. Setpoints
// are checked row by row against Klipper's delta formula written out here.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixtures.hpp"
#include "steadyfeed/io/config.hpp"

namespace {

namespace fs = std::filesystem;
using Row = std::array<double, 12>;  // t,s,x,y,z,v,q1,q2,q3,e,e_rate,run

const std::string cli = PLANNER_CLI;
const std::string machines = std::string(STEADYFEED_SOURCE_DIR) + "/tests/data/machines/";
const std::string kossel = std::string(STEADYFEED_SOURCE_DIR) +
                           "/../shared/machines/klipper/printer-anycubic-kossel-plus-2017.cfg";

using steadyfeed::test::read_file;
using steadyfeed::test::write_file;
using Result = steadyfeed::test::CliResult;

fs::path scratch() {
  return steadyfeed::test::scratch_dir("steadyfeed_test_machine_cli");
}

// Runs planner_cli with `args` (shell words), capturing standard output and error.
Result run(const std::string& args) {
  return steadyfeed::test::run_cli(cli, args, scratch());
}

std::vector<Row> read_csv(const fs::path& p) {
  const std::string text = read_file(p);
  std::vector<Row> rows;
  std::size_t pos = text.find('\n') + 1;
  while (pos < text.size()) {
    Row row{};
    const char* c = text.data() + pos;
    for (double& value : row) c = std::from_chars(c, text.data() + text.size(), value).ptr + 1;
    rows.push_back(row);
    pos = static_cast<std::size_t>(c - text.data());
  }
  return rows;
}

// Klipper's stepper position: z + sqrt(arm^2 - (tower_x - x)^2 - (tower_y - y)^2).
double carriage(double radius, double angle_deg, double arm, const Row& r) {
  const double a = angle_deg * M_PI / 180.0;
  const double dx = radius * std::cos(a) - r[2], dy = radius * std::sin(a) - r[3];
  return r[4] + std::sqrt(arm * arm - dx * dx - dy * dy);
}

// Every tick of a program on the calibrated delta of calibrated-delta.cfg (its SAVE_CONFIG
// values) equals Klipper's stepper positions in the order stepper_a, b, c.
TEST(MachineCli, SetpointsAreKlippersStepperPositions) {
  const fs::path gcode = scratch() / "square.gcode", csv = scratch() / "square.csv";
  write_file(gcode,
             "G28\nG1 Z20 F6000\nG1 X60 Y-30\nG1 X60 Y60 E2 F1800\nG1 X-60 Y60 E4\n"
             "G1 X-60 Y-60 E6\nG1 X60 Y-30 E8\n");
  const Result r = run("--machine '" + machines + "calibrated-delta.cfg' '" + gcode.string() +
                       "' -o '" + csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = read_csv(csv);
  ASSERT_GT(rows.size(), 300u);
  const double radius = 174.429396;
  const double angle[3] = {210.321678, 329.898040, 90.0};
  const double arm[3] = {333.0, 333.512, 332.733};
  const double endstop[3] = {297.646078, 297.295202, 297.162425};
  for (const Row& row : rows)
    for (int i = 0; i < 3; ++i)
      ASSERT_NEAR(row[6 + i], carriage(radius, angle[i], arm[i], row), 1e-9)
          << "stepper_"
          << "abc"[i] << " at t = " << row[0];
  // G28: the first record has every carriage at its endstop, and the travel starts there.
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(rows[0][6 + i], endstop[i] + std::sqrt(arm[i] * arm[i] - radius * radius), 1e-9);
  EXPECT_GT(rows[0][4], 297.0);
  EXPECT_LT(rows[1][4], rows[0][4]);
}

TEST(MachineCli, HomeOfTheKosselIsTheTopAtTheCentre) {
  const fs::path gcode = scratch() / "home.gcode", csv = scratch() / "home.csv";
  write_file(gcode, "G28\nG1 Z10 F6000\nG1 X20 Y0 E1 F1800\n");
  const Result r =
      run("--machine '" + kossel + "' '" + gcode.string() + "' -o '" + csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = read_csv(csv);
  EXPECT_EQ(rows[0][2], 0.0);
  EXPECT_EQ(rows[0][3], 0.0);
  EXPECT_EQ(rows[0][4], 295.6);
}

TEST(MachineCli, PrintRadiusBoundsXYWithFileAndLine) {
  const fs::path gcode = scratch() / "radius.gcode";
  write_file(gcode, "G28\nG1 Z10 F6000\nG1 X50 Y0\nG1 X50 Y50 E2 F1800\nG1 X101 Y0 E4\n");
  const Result r = run("--machine '" + kossel + "' --set machine.print_radius=95 '" +
                       gcode.string() + "' -o /dev/null");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find(gcode.string() + ":5:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("outside_print_radius"), std::string::npos) << r.err;
}

// print_radius from a printer.cfg line: the move past it fails at its G-code line, and the
// printed configuration names the printer.cfg line.
TEST(MachineCli, PrintRadiusFromAPrinterCfgLine) {
  const fs::path cfg = scratch() / "radius.cfg", gcode = scratch() / "radius-cfg.gcode";
  write_file(cfg,
             "[printer]\nkinematics: delta\nmax_velocity: 300\nmax_accel: 3000\n"
             "delta_radius: 134.4\nprint_radius: 95\n[stepper_a]\nposition_endstop: 295.6\n"
             "arm_length: 269\n[stepper_b]\n[stepper_c]\n");
  write_file(gcode, "G28\nG1 Z10 F6000\nG1 X50 Y0\nG1 X94 Y0 E2 F1800\nG1 X96 Y0 E4\n");
  const Result r = run("--machine '" + cfg.string() + "' '" + gcode.string() + "' -o /dev/null");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find(gcode.string() + ":5:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("outside_print_radius"), std::string::npos) << r.err;
  const Result printed = run("--machine '" + cfg.string() + "' --print-config");
  ASSERT_EQ(printed.code, 0) << printed.err;
  EXPECT_NE(
      printed.out.find("print_radius: 95  # from " + cfg.string() + ":6 [printer] print_radius"),
      std::string::npos)
      << printed.out;
}

// A conflict from --set names the key it sets.
TEST(MachineCli, ConflictFromSetNamesTheKey) {
  const Result r =
      run("--machine '" + kossel +
          "' --set 'machine.position_endstop=[2000,0,0]' demo:paper-circle -o /dev/null");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("machine.position_endstop"), std::string::npos) << r.err;
}

TEST(MachineCli, PrintConfigReadsBackAsTheSameMachine) {
  const fs::path printed = scratch() / "printed.yaml";
  const Result first = run("--machine '" + machines + "calibrated-delta.cfg' --print-config");
  ASSERT_EQ(first.code, 0) << first.err;
  write_file(printed, first.out);
  EXPECT_NE(first.out.find("delta_radius: 174.429396  # from "), std::string::npos) << first.out;
  const steadyfeed::Config config = steadyfeed::load_config_file(printed.string());
  EXPECT_EQ(config.machine.delta.delta_radius, 174.429396);
  const fs::path a = scratch() / "a.csv", b = scratch() / "b.csv";
  ASSERT_EQ(run("--machine '" + machines + "calibrated-delta.cfg' demo:paper-circle -o '" +
                a.string() + "'")
                .code,
            0);
  ASSERT_EQ(
      run("--config '" + printed.string() + "' demo:paper-circle -o '" + b.string() + "'").code, 0);
  EXPECT_EQ(read_file(a), read_file(b));
}

TEST(MachineCli, MarlinStartBlockAndLateM665) {
  const fs::path csv = scratch() / "marlin.csv";
  const Result r = run("'" + machines + "marlin-start.gcode' -o '" + csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = read_csv(csv);
  const double angle[3] = {210.25, 329.69, 90.0}, rod[3] = {269.12, 268.92, 269.0};
  for (const Row& row : rows)
    for (int i = 0; i < 3; ++i)
      ASSERT_NEAR(row[6 + i], carriage(134.4, angle[i], rod[i], row), 1e-9);
  EXPECT_EQ(rows[0][4], 295.6);  // Marlin's G28: (0, 0, H)
  const Result late = run("'" + machines + "errors/marlin-late-m665.gcode' -o /dev/null");
  EXPECT_EQ(late.code, 3);
  EXPECT_NE(late.err.find("marlin-late-m665.gcode:4:"), std::string::npos) << late.err;
  // G00 is a move too: the M665 after it is as late.
  const Result g00 = run("'" + machines + "errors/marlin-late-m665-g00.gcode' -o /dev/null");
  EXPECT_EQ(g00.code, 3);
  EXPECT_NE(g00.err.find("marlin-late-m665-g00.gcode:4:"), std::string::npos) << g00.err;
}

TEST(MachineCli, ReportRecordsWhereEveryValueCameFrom) {
  const fs::path report = scratch() / "report.json";
  const Result r = run("--machine '" + kossel +
                       "' --set machine.print_radius=90 --format csv "
                       "demo:paper-circle -o /dev/null --report '" +
                       report.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read_file(report));
  const nlohmann::json& sources = j.at("sources");
  EXPECT_EQ(sources.at("machine.delta_radius"), kossel + ":92 [printer] delta_radius");
  EXPECT_EQ(sources.at("machine.print_radius"), "--set machine.print_radius=90");
  EXPECT_EQ(sources.at("planner.servo_period"), "default");
  EXPECT_EQ(sources.at("planner.speed"), "demo:paper-circle");  // the demo's own setting
  EXPECT_EQ(sources.at("output.format"), "--format csv");
  EXPECT_EQ(sources.at("gcode.m204"), kossel + ": Klipper firmware, M204 as Klipper reads it");
  EXPECT_EQ(j.at("machine_file"), kossel);
}

// A Klipper printer refuses a slicer's Marlin "M204 P800" and keeps its acceleration: the
// import says so, the line is warned about, and --set gcode.m204=marlin plans the slower 800.
TEST(MachineCli, KlipperMachineReadsM204AsKlipper) {
  const std::string cfg = machines + "cartesian-slow-z.cfg";
  const fs::path gcode = scratch() / "m204.gcode", report = scratch() / "m204.json";
  write_file(gcode, "G28\nM83\nM204 P800\nG1 X10 Y10 F6000\nG1 X150 E5\n");
  const Result printed = run("--machine '" + cfg + "' --print-config");
  ASSERT_EQ(printed.code, 0) << printed.err;
  EXPECT_NE(printed.out.find("m204: klipper  # from " + cfg + ": Klipper firmware"),
            std::string::npos)
      << printed.out;
  EXPECT_NE(printed.out.find("\n  acceleration: 3000  # from " + cfg), std::string::npos)
      << printed.out;
  const auto duration = [&](const std::string& set, const std::string& warned) {
    const Result r = run("--machine '" + cfg + "' " + set + " '" + gcode.string() +
                         "' -o /dev/null --report '" + report.string() + "'");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err.find(gcode.string() + ":3: warning: M204 needs S, or both P and T, in "
                                          "Klipper; ignored") != std::string::npos,
              !warned.empty())
        << r.err;
    return nlohmann::json::parse(read_file(report)).at("totals").at("duration_s").get<double>();
  };
  // The extrusion of 140 mm at 100 mm/s, rest to rest, takes L / v + v / a: at 800 mm/s^2
  // (Marlin's P) 100 / 800 - 100 / 3000 = 0.0917 s longer than at the printer's max_accel of
  // 3000, which the import makes planner.acceleration and Klipper keeps (it ignored the line);
  // the travel runs at 3000 in both.
  const double klipper = duration("", "warned"), marlin = duration("--set gcode.m204=marlin", "");
  EXPECT_NEAR(marlin - klipper, 100.0 / 800 - 100.0 / 3000, 0.002);
}

TEST(MachineCli, CorexyExitsWithAConfigError) {
  const Result r = run("--machine '" + std::string(STEADYFEED_SOURCE_DIR) +
                       "/../shared/machines/klipper/example-corexy.cfg' demo:paper-circle");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("example-corexy.cfg:75:"), std::string::npos) << r.err;
}

}  // namespace

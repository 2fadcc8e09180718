// End-to-end tests of planner_cli: run the built binary, read its output back and check it
// against independent computations (forward kinematics, blend geometry, time and step bounds).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <zlib.h>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixtures.hpp"
#include "png_rows.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/program.hpp"

namespace {

namespace fs = std::filesystem;
using Row = std::array<double, 12>;  // t,s,x,y,z,v,q1,q2,q3,e,e_rate,run
constexpr std::size_t run_column = 11;

const std::string cli = PLANNER_CLI;
const std::string source_dir = STEADYFEED_SOURCE_DIR;

using steadyfeed::test::distinct_png_rows;
using steadyfeed::test::read_file;
using Result = steadyfeed::test::CliResult;

fs::path scratch() {
  return steadyfeed::test::scratch_dir("steadyfeed_test_cli");
}

// Runs planner_cli with `args` (shell words), capturing standard output and error.
Result run(const std::string& args) {
  return steadyfeed::test::run_cli(cli, args, scratch());
}

std::vector<Row> parse_csv(const std::string& text) {
  std::vector<Row> rows;
  std::size_t pos = text.find('\n');
  EXPECT_EQ(text.substr(0, pos), "t,s,x,y,z,v,q1,q2,q3,e,e_rate,run");
  ++pos;
  while (pos < text.size()) {
    Row row{};
    const char* p = text.data() + pos;
    const char* end = text.data() + text.size();
    for (std::size_t c = 0; c < row.size(); ++c) {
      const auto r = std::from_chars(p, end, row[c]);
      EXPECT_EQ(r.ec, std::errc()) << "row " << rows.size();
      p = r.ptr + 1;  // skip ',' or '\n'
    }
    rows.push_back(row);
    pos = static_cast<std::size_t>(p - text.data());
  }
  return rows;
}

std::vector<Row> parse_bin(const std::string& data) {
  std::vector<Row> rows;
  std::uint32_t header = 0;
  std::memcpy(&header, data.data() + 16, 4);
  for (std::size_t at = header; at + sizeof(Row) <= data.size(); at += sizeof(Row)) {
    Row row;
    std::memcpy(row.data(), data.data() + at, sizeof(Row));
    rows.push_back(row);
  }
  return rows;
}

// Stream invariants; `delta` also checks forward kinematics of the joints.
void check_rows(const std::vector<Row>& rows, double ts, double vmax, bool delta) {
  ASSERT_GT(rows.size(), 2u);
  const steadyfeed::Machine machine =
      steadyfeed::make_machine(steadyfeed::default_config().machine);
  double worst_fk = 0, worst_dt = 0;
  std::size_t bad_steps = 0, bad_rest = 0;
  EXPECT_EQ(rows.front()[5], 0.0);
  EXPECT_EQ(rows.back()[5], 0.0);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    for (double v : r) ASSERT_TRUE(std::isfinite(v)) << "row " << k;
    const Eigen::Vector3d p(r[2], r[3], r[4]), q(r[6], r[7], r[8]);
    if (delta) {
      Eigen::Vector3d f;
      machine.delta.forward(q, f);
      worst_fk = std::max(worst_fk, (f - p).norm());
    } else {
      worst_fk = std::max(worst_fk, (q - p).norm());
    }
    if (k == 0) continue;
    const Row& a = rows[k - 1];
    worst_dt = std::max(worst_dt, std::fabs(r[0] - a[0] - ts));
    const Eigen::Vector3d pa(a[2], a[3], a[4]);
    if ((p - pa).norm() > vmax * ts + 1e-9) ++bad_steps;
    if (r[run_column] != a[run_column] && (a[5] != 0.0 || r[5] != 0.0 || r[1] != 0.0)) ++bad_rest;
  }
  EXPECT_LE(worst_fk, 1e-9);
  EXPECT_LE(worst_dt, 1e-9);
  EXPECT_EQ(bad_steps, 0u);
  EXPECT_EQ(bad_rest, 0u);
}

// Smallest distance from p to the polyline through the rows' positions.
double distance_to_output(const std::vector<Row>& rows, const Eigen::Vector3d& p) {
  double best = INFINITY;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const Eigen::Vector3d a(rows[k - 1][2], rows[k - 1][3], rows[k - 1][4]);
    const Eigen::Vector3d b(rows[k][2], rows[k][3], rows[k][4]);
    const Eigen::Vector3d d = b - a;
    const double len2 = d.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + u * d - p).norm());
  }
  return best;
}

TEST(Cli, FourPointsDemo) {
  const fs::path out = scratch() / "four.csv";
  const Result r = run("demo:paper-four-points -o '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = parse_csv(read_file(out));
  check_rows(rows, 1e-3, 10, true);
  EXPECT_EQ(rows.back()[2], 60.0);
  EXPECT_EQ(rows.back()[3], 20.0);
  // Parabola with delta 1 at a right angle: deviation (delta/2) sin(45 deg), MATH section 1.
  const double eps = 0.5 * std::sin(M_PI / 4);
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(30, 0, 0), Eigen::Vector3d(30, 20, 0)}) {
    // The output polyline's chords lie inside the blend by at most the sagitta (v Ts)^2 k / 8.
    const double d = distance_to_output(rows, v), sagitta = 0.01 * 0.01 * std::sqrt(2.0) / 8;
    EXPECT_GE(d, eps - 1e-9);
    EXPECT_LE(d, eps + sagitta + 1e-9);
  }
  // Cruise at exactly 10 mm/s over most of the run, ramps at 100 mm/s^2: 0.1 s each.
  std::size_t cruise = 0;
  for (const Row& row : rows) cruise += row[5] == 10.0;
  EXPECT_GT(cruise, rows.size() * 9 / 10);
}

TEST(Cli, CircleDemoWithReportAndPlot) {
  const fs::path dir = scratch();
  const Result r = run("demo:paper-circle -o '" + (dir / "c.csv").string() + "' --report '" +
                       (dir / "c.json").string() + "' --plot '" + (dir / "c.svg").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = parse_csv(read_file(dir / "c.csv"));
  check_rows(rows, 1e-3, 5, true);
  const double eps = 0.45 / 2 * std::sin(2.5 * M_PI / 180);  // 5 degree turns
  for (int k = 1; k < 72; k += 7) {
    const double a = 2 * M_PI * k / 72;
    EXPECT_NEAR(distance_to_output(rows, {20 * std::cos(a), 20 * std::sin(a), 0}), eps, 1e-6);
  }
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "c.json"));
  EXPECT_EQ(report["settings"]["planner.speed"], "5");
  EXPECT_EQ(report["totals"]["ticks"].get<std::size_t>(), rows.size());
  ASSERT_EQ(report["runs"].size(), 1u);
  const auto& run0 = report["runs"][0];
  EXPECT_EQ(run0["kind"], "extrusion");
  EXPECT_LT(run0["ripple"].get<double>(), 1e-6);
  EXPECT_NEAR(run0["max_deviation_mm"].get<double>(), eps, 1e-12);
  EXPECT_GT(run0["feasibility"]["max_feasible_speed_mm_s"].get<double>(), 5.0);
  EXPECT_TRUE(run0["feasibility"].contains("binding_limit"));
  EXPECT_EQ(run0["peak_joint_acceleration_mm_s2"].size(), 3u);
  EXPECT_TRUE(report["warnings"].is_array());

  // The SVG renders to a picture clearly busier than a blank one of the same size.
  const std::string svg = read_file(dir / "c.svg");
  ASSERT_NE(svg.find("<svg"), std::string::npos);
  std::ofstream(dir / "blank.svg") << "<svg xmlns='http://www.w3.org/2000/svg' width='1000' "
                                      "height='1570'><rect width='100%' height='100%' "
                                      "fill='white'/></svg>\n";
  for (const char* name : {"c", "blank"}) {
    const std::string cmd =
        "rsvg-convert -o '" + (dir / name).string() + ".png' '" + (dir / name).string() + ".svg'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  EXPECT_GT(distinct_png_rows(dir / "c.png"), 200u);
  EXPECT_LE(distinct_png_rows(dir / "blank.png"), 3u);
}

TEST(Cli, BinaryEqualsCsv) {
  const fs::path dir = scratch();
  ASSERT_EQ(run("demo:paper-four-points -o '" + (dir / "f.csv").string() + "'").code, 0);
  ASSERT_EQ(run("demo:paper-four-points --format bin -o '" + (dir / "f.bin").string() + "'").code,
            0);
  const std::vector<Row> csv = parse_csv(read_file(dir / "f.csv"));
  const std::string bin_text = read_file(dir / "f.bin");
  ASSERT_EQ(bin_text.substr(0, 8), "SFDSETPT");
  const std::vector<Row> bin = parse_bin(bin_text);
  ASSERT_EQ(csv.size(), bin.size());
  for (std::size_t k = 0; k < csv.size(); ++k)
    for (std::size_t c = 0; c < 11; ++c) ASSERT_EQ(csv[k][c], bin[k][c]) << k << "," << c;
}

TEST(Cli, SmallGcodeWithRetractionAndTolerance) {
  const fs::path dir = scratch();
  const std::string input = source_dir + "/tests/data/cli/square.gcode";
  const Result r = run("'" + input + "' -o '" + (dir / "s.csv").string() + "' --report '" +
                       (dir / "s.json").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = parse_csv(read_file(dir / "s.csv"));
  check_rows(rows, 1e-3, 150, true);
  // Every corner vertex within the 0.05 mm tolerance of the output path.
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(30, 10, 0.3), Eigen::Vector3d(30, 30, 0.3),
                                   Eigen::Vector3d(10, 30, 0.3), Eigen::Vector3d(-5, -5, 0.3)})
    EXPECT_LE(distance_to_output(rows, v), 0.05 + 0.04 * 0.04 * 10.0 / 8 + 1e-9);  // + sagitta
  // E ends at the program's final E; the retraction is a run of its own with the tool still.
  EXPECT_NEAR(rows.back()[9], 0.8 * 3 + 0.78 - 1 + 1 + 0.6 * 3 + 0.58, 1e-12);
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "s.json"));
  bool retraction = false;
  for (const auto& run : report["runs"]) retraction = retraction || run["kind"] == "retraction";
  EXPECT_TRUE(retraction);
  EXPECT_EQ(report["gcode"]["lines"].get<int>(), 16);
  // Standard input gives the same stream.
  const Result s = run("- -o '" + (dir / "stdin.csv").string() + "' < '" + input + "'");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(read_file(dir / "stdin.csv"), read_file(dir / "s.csv"));
}

// Warnings past the first 20 are counted on stderr, all kept in the report, none lost.
TEST(Cli, ManyWarningsArePrintedInPartAndReportedInFull) {
  const fs::path dir = scratch();
  std::ofstream gcode(dir / "warnings.gcode");
  gcode << "G21\nG90\nM82\nG1 F1200\nG1 X0 Y0 Z0.3\n";
  for (int i = 1; i <= 35; ++i) gcode << "G1 X" << (i % 2 ? 10 : 0) << " E" << i << " (unclosed\n";
  gcode.close();
  const std::string args =
      "'" + (dir / "warnings.gcode").string() + "' -o '" + (dir / "w.csv").string() + "'";
  const Result quiet = run(args);
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  const Result full = run(args + " --report '" + (dir / "w.json").string() + "'");
  ASSERT_EQ(full.code, 0) << full.err;
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "w.json"));
  const std::size_t total = report["warnings"].size();
  EXPECT_EQ(report["totals"]["warnings"].get<std::size_t>(), total);
  EXPECT_GE(total, 35u);
  for (const Result& r : {quiet, full}) {
    std::size_t printed = 0;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);)
      if (line.find(": warning: ") != std::string::npos) ++printed;
    EXPECT_EQ(printed, 20u) << r.err;
    const std::string tail = "... and " + std::to_string(total - 20) + " more warnings";
    EXPECT_NE(r.err.find(tail), std::string::npos) << r.err;
  }
}

// A blend shortened to fit its edges deviates less than asked: counted in the report and the
// summary line, not warned about (slicer files have thousands). A staircase of 0.1 mm steps
// then 5 mm steps, all right angles: at the default tolerance of 0.05 mm a parabola asks
// delta = 2 tol / sin(45 deg) = 0.141 mm, more than half a 0.1 mm edge and less than half a
// 5 mm one, so exactly the corners next to a short edge are capped.
TEST(Cli, ShortenedBlendsAreCountedNotWarned) {
  const fs::path dir = scratch();
  std::ofstream gcode(dir / "stairs.gcode");
  gcode << "G21\nG90\nM83\nG1 X0 Y0 Z0.3 F1200\n";
  const double steps[] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 5, 5, 5, 5, 5, 5};
  double x = 0, y = 0;
  for (std::size_t i = 0; i < std::size(steps); ++i) {
    (i % 2 ? y : x) += steps[i];
    gcode << "G1 X" << x << " Y" << y << " E0.01\n";
  }
  gcode.close();
  const double delta = 2 * 0.05 / std::sin(M_PI / 4);
  std::size_t capped = 0;  // corners between steps i and i + 1
  for (std::size_t i = 0; i + 1 < std::size(steps); ++i)
    if (std::min(steps[i], steps[i + 1]) / 2 < delta) ++capped;
  ASSERT_EQ(capped, 6u);
  const Result r = run("'" + (dir / "stairs.gcode").string() + "' -o '" + (dir / "s.csv").string() +
                       "' --report '" + (dir / "s.json").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find(": warning: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", 6 blends shortened to fit their edges,"), std::string::npos) << r.err;
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "s.json"));
  EXPECT_EQ(report["totals"]["capped_blends"].get<std::size_t>(), capped);
  EXPECT_EQ(report["totals"]["warnings"].get<std::size_t>(), 0u);
  std::size_t per_run = 0;
  for (const auto& run_report : report["runs"])
    per_run += run_report["capped_blends"].get<std::size_t>();
  EXPECT_EQ(per_run, capped);
}

TEST(Cli, PointList) {
  const fs::path dir = scratch();
  const Result r =
      run("'" + source_dir + "/tests/data/cli/triangle.csv' -o '" + (dir / "t.csv").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Row> rows = parse_csv(read_file(dir / "t.csv"));
  check_rows(rows, 1e-3, 40, true);
  EXPECT_EQ(rows.back()[4], 1.0);
}

// Faults a controller's host must never mistake for a complete output: each ends with a message
// and a non-zero exit code, and leaves no setpoint file behind.
TEST(Cli, HostileInputsFailCleanly) {
  const fs::path dir = scratch();
  // A slicer file cut in the middle of a word ("G1 X" with no number).
  const std::string text =
      read_file(fs::path(STEADYFEED_CORPUS_DIR) / "slicer/gcode-preview/benchy.gcode");
  const std::size_t cut = text.find("G1 X", text.size() / 3);
  ASSERT_NE(cut, std::string::npos);
  {
    std::ofstream out(dir / "truncated.gcode", std::ios::binary);
    out << text.substr(0, cut + 4);
  }
  const Result truncated =
      run("'" + (dir / "truncated.gcode").string() + "' -o '" + (dir / "tr.csv").string() + "'");
  EXPECT_EQ(truncated.code, 3) << truncated.err;
  EXPECT_NE(truncated.err.find("truncated.gcode:"), std::string::npos) << truncated.err;
  EXPECT_FALSE(fs::exists(dir / "tr.csv"));
  // Binary garbage.
  {
    std::ofstream out(dir / "garbage.gcode", std::ios::binary);
    std::uint32_t x = 12345;
    for (int i = 0; i < 4096; ++i) {
      x = x * 1664525u + 1013904223u;
      out.put(static_cast<char>(x >> 24));
    }
  }
  const Result garbage =
      run("'" + (dir / "garbage.gcode").string() + "' -o '" + (dir / "g.csv").string() + "'");
  EXPECT_NE(garbage.code, 0);
  EXPECT_NE(garbage.err.find("garbage.gcode"), std::string::npos) << garbage.err;
  EXPECT_FALSE(fs::exists(dir / "g.csv"));
  // Unreadable inputs: a file that does not exist and a directory.
  const Result absent = run("'" + (dir / "absent.gcode").string() + "'");
  EXPECT_NE(absent.code, 0);
  EXPECT_NE(absent.err.find("absent.gcode"), std::string::npos) << absent.err;
  const Result directory = run("'" + dir.string() + "' -o '" + (dir / "d.csv").string() + "'");
  EXPECT_NE(directory.code, 0);
  EXPECT_FALSE(directory.err.empty());
}

TEST(Cli, ExitCodes) {
  const fs::path dir = scratch();
  EXPECT_EQ(run("--no-such-option demo:paper-circle").code, 2);
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("demo:no-such-demo").code, 2);
  const Result key =
      run("--set planner.sped=3 demo:paper-circle -o '" + (dir / "k").string() + "'");
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.err.find("planner.speed"), std::string::npos) << key.err;
  const std::string bad = source_dir + "/tests/data/cli/bad.gcode";
  const Result g = run("'" + bad + "' -o '" + (dir / "bad.csv").string() + "'");
  EXPECT_EQ(g.code, 3);
  EXPECT_NE(g.err.find(bad + ":2:"), std::string::npos) << g.err;
  EXPECT_FALSE(fs::exists(dir / "bad.csv"));
  const Result full = run("demo:paper-circle -o /dev/full");
  EXPECT_NE(full.code, 0);
  EXPECT_NE(full.err.find("/dev/full"), std::string::npos) << full.err;
  const Result missing = run("demo:paper-circle -o '" + (dir / "no/such/dir/x.csv").string() + "'");
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("cannot open output"), std::string::npos) << missing.err;
  const Result strict =
      run("demo:paper-four-points --strict --set machine.max_joint_acceleration=5"
          " --set planner.speed_policy=fixed -o '" +
          (dir / "strict.csv").string() + "'");
  EXPECT_EQ(strict.code, 4) << strict.err;
  EXPECT_FALSE(fs::exists(dir / "strict.csv"));
  // The default profile slows down to what the machine can follow instead.
  const Result slow =
      run("demo:paper-four-points --strict --set machine.max_joint_acceleration=5"
          " -o '" +
          (dir / "slow.csv").string() + "' --report '" + (dir / "slow.json").string() + "'");
  EXPECT_EQ(slow.code, 0) << slow.err;
  const nlohmann::json slow_report = nlohmann::json::parse(read_file(dir / "slow.json"));
  EXPECT_EQ(slow_report["totals"]["limit_exceeded_ticks"].get<int>(), 0);
  const Result outside =
      run("demo:paper-circle --translate 400,0,0 -o '" + (dir / "o.csv").string() + "'");
  EXPECT_EQ(outside.code, 3) << outside.err;
  EXPECT_NE(outside.err.find("outside the workspace"), std::string::npos);
}

// Every slicer file of the corpus, at a 10 ms servo period to keep the test short: on a
// Cartesian machine (these are Cartesian printer files) and one on the delta, moved to the centre.
TEST(Cli, SlicerCorpus) {
  const fs::path dir = scratch();
  std::size_t files = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(std::string(STEADYFEED_CORPUS_DIR) + "/slicer")) {
    if (entry.path().extension() != ".gcode") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const fs::path out = dir / "corpus.csv", report = dir / "corpus.json";
    const Result r = run("'" + entry.path().string() +
                         "' --set machine.kinematics=cartesian "
                         "--set planner.servo_period=0.01 -o '" +
                         out.string() + "' --report '" + report.string() + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    check_rows(parse_csv(read_file(out)), 0.01, 300, false);  // machine.max_speed
    const nlohmann::json j = nlohmann::json::parse(read_file(report));
    // Rounding, not the solver: up to 1.5e-12 here. An unchecked Newton exit in parameter_at()
    // once left 4e-9 on testgeometry.gcode.
    EXPECT_LT(j["totals"]["max_ripple"].get<double>(), 1e-10);
    EXPECT_LE(j["totals"]["max_deviation_mm"].get<double>(), 0.05 + 1e-12);
    EXPECT_GT(j["totals"]["ticks"].get<double>(), 1000);
    // The default plan is one the machine can follow: no tick beyond a limit.
    EXPECT_EQ(j["totals"]["limit_exceeded_ticks"].get<int>(), 0);
  }
  EXPECT_GE(files, 5u);
  const fs::path out = dir / "delta.csv";
  const Result r = run("'" + std::string(STEADYFEED_CORPUS_DIR) +
                       "/slicer/OctoPrint/bp_case.gcode' --translate -64,-58,0 --set "
                       "planner.servo_period=0.01 -o '" +
                       out.string() + "' --report '" + (dir / "delta.json").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  check_rows(parse_csv(read_file(out)), 0.01, 300, true);
  const nlohmann::json j = nlohmann::json::parse(read_file(dir / "delta.json"));
  EXPECT_EQ(j["totals"]["limit_exceeded_ticks"].get<int>(), 0);
}

}  // namespace

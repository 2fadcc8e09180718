// The G-code front end against the shared corpus of real files (read-only). Totals are checked
// against a deliberately naive second reading written here, not against earlier parser output.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "steadyfeed/plan/error.hpp"
#include "steadyfeed/io/gcode.hpp"

namespace steadyfeed {
namespace {

const std::string corpus = STEADYFEED_CORPUS_DIR;

std::string path_of(const std::string& relative) {
  return corpus + "/" + relative;
}

// --- the naive reading ------------------------------------------------------------------

struct NaiveTotals {
  double extruded = 0.0;  // sum of E advance over moves with XYZ motion [mm]
  double final_e = 0.0;   // cumulative E [mm]
  std::size_t vertices = 0;
  std::size_t runs = 0;
};

// Reads whitespace-separated words with std::istringstream and std::stod; knows only what
// slicer output uses: G0-G3 with X Y Z E F I J, G90/G91, M82/M83, G92, G28, ';' comments.
NaiveTotals naive_read(const std::string& file, double chord_tolerance) {
  const double pi = std::acos(-1.0);
  std::ifstream in(file);
  NaiveTotals totals;
  double pos[3] = {0, 0, 0};
  double off[3] = {0, 0, 0};
  double e = 0.0;
  double e_off = 0.0;
  bool absolute = true;
  bool relative_e = false;
  int kind = -1;  // 0 extrusion, 1 travel, 2 retraction, 3 unretraction; -1 no open run
  double flow = 1.0, flow_excess = 0.0;  // M221 S / 100; E it added beyond the file's
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t semicolon = line.find(';');
    if (semicolon != std::string::npos) line.resize(semicolon);
    std::istringstream words(line);
    std::string command;
    if (!(words >> command)) continue;
    for (char& c : command) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    std::map<char, double> p;
    std::string word;
    while (words >> word) {
      const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(word[0])));
      if (word.size() > 1 && (std::isdigit(static_cast<unsigned char>(word[1])) || word[1] == '-' ||
                              word[1] == '+' || word[1] == '.'))
        p[letter] = std::stod(word.substr(1));
    }
    const char* axes = "XYZ";
    if (command == "G90") absolute = true;
    if (command == "G91") absolute = false;
    if (command == "M82") relative_e = false;
    if (command == "M83") relative_e = true;
    if (command == "M221" && p.count('S') && p['S'] > 0) flow = p['S'] / 100;
    if (command == "G92") {
      for (int a = 0; a < 3; ++a)
        if (p.count(axes[a])) off[a] = pos[a] - p[axes[a]];
      if (p.count('E')) e_off = e - p['E'];
    }
    if (command == "G28") {
      kind = -1;
      const bool all = !p.count('X') && !p.count('Y') && !p.count('Z');
      for (int a = 0; a < 3; ++a)
        if (all || line.find(axes[a]) != std::string::npos) pos[a] = off[a] = 0.0;
    }
    const bool linear = command == "G0" || command == "G1";
    const bool arc = command == "G2" || command == "G3";
    if (!linear && !arc) continue;
    if (!p.count('X') && !p.count('Y') && !p.count('Z') && !p.count('E')) continue;
    double target[3];
    for (int a = 0; a < 3; ++a) {
      target[a] = pos[a];
      if (p.count(axes[a])) target[a] = absolute ? p[axes[a]] + off[a] : pos[a] + p[axes[a]];
    }
    double target_e = e;
    if (p.count('E')) target_e = (relative_e || !absolute) ? e + p['E'] : p['E'] + e_off;
    const bool moved = target[0] != pos[0] || target[1] != pos[1] || target[2] != pos[2];
    const double de = target_e - e;
    if (!moved && de == 0.0 && !arc) continue;
    std::size_t pieces = 1;
    if (arc) {
      const double cx = pos[0] + p['I'];
      const double cy = pos[1] + p['J'];
      const double r0 = std::hypot(pos[0] - cx, pos[1] - cy);
      const double r1 = std::hypot(target[0] - cx, target[1] - cy);
      const double r = std::max(r0, r1);
      double sweep =
          std::atan2(target[1] - cy, target[0] - cx) - std::atan2(pos[1] - cy, pos[0] - cx);
      const bool full = std::hypot(target[0] - pos[0], target[1] - pos[1]) <= 1e-9;
      if (command == "G2") {
        if (full)
          sweep = -2 * pi;
        else if (sweep >= 0)
          sweep -= 2 * pi;
      } else {
        if (full)
          sweep = 2 * pi;
        else if (sweep <= 0)
          sweep += 2 * pi;
      }
      double step = pi / 2;
      if (chord_tolerance < r) step = std::min(step, 2 * std::acos(1 - chord_tolerance / r));
      pieces = std::max<std::size_t>(
          1, static_cast<std::size_t>(std::ceil(std::abs(sweep) / step - 1e-12)));
    }
    const bool xyz = moved || arc;
    // E without motion inside an extrusion run is deposited there, without a new run.
    const bool deposit = !xyz && de > 0 && kind == 0;
    const int k = deposit ? 0 : xyz ? (de > 0 ? 0 : 1) : (de > 0 ? 3 : 2);
    if (k != kind) {
      ++totals.runs;
      ++totals.vertices;
      kind = k;
    }
    totals.vertices += pieces;
    if ((xyz || deposit) && de > 0) totals.extruded += de * flow;
    flow_excess += de * (flow - 1.0);
    for (int a = 0; a < 3; ++a) pos[a] = target[a];
    e = target_e;
  }
  totals.final_e = e + flow_excess;
  return totals;
}

// --- slicer files: totals against the naive reading -------------------------------------

class SlicerFile : public ::testing::TestWithParam<const char*> {};

TEST_P(SlicerFile, TotalsAgreeWithNaiveReading) {
  const std::string file = path_of(GetParam());
  ParseOptions options;
  const GcodeProgram program = read_gcode_file(file, options);
  const NaiveTotals naive = naive_read(file, options.arc_chord_tolerance);
  EXPECT_NEAR(program.summary.extruded, naive.extruded, 1e-6);
  EXPECT_NEAR(program.summary.final_e, naive.final_e, 1e-9);
  EXPECT_EQ(program.summary.runs, naive.runs);
  EXPECT_EQ(program.summary.vertices, naive.vertices);
  std::size_t vertices = 0;
  for (const steadyfeed::Run& run : program.runs) vertices += run.vertices.size();
  EXPECT_EQ(vertices, naive.vertices);
  EXPECT_GT(naive.extruded, 100.0);  // the naive reading did see the print
  EXPECT_TRUE(program.summary.warnings.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, SlicerFile,
    ::testing::Values("slicer/gcode-preview/benchy.gcode",
                      "slicer/gcode-preview/svelte-demo/benchy.gcode",
                      "slicer/gcode-preview/puzzle_all.gcode", "slicer/OctoPrint/bp_case.gcode",
                      "slicer/Printrun/testgeometry.gcode", "other/gcode-preview/vase.gcode",
                      "other/pyGCodeDecode/prusa_mini_2.gcode",
                      "other/pyGCodeDecode/iso10circum_1000.gcode",
                      "arcs/gcode-preview/screw.gcode", "arcs/gcode-preview/benchy arcs.gcode"));

TEST(GcodeCorpus, ArcWelderOutputExtrudesLikeItsSource) {
  const auto lines = read_gcode_file(path_of("slicer/gcode-preview/svelte-demo/benchy.gcode"));
  const auto arcs = read_gcode_file(path_of("arcs/gcode-preview/benchy arcs.gcode"));
  EXPECT_NEAR(lines.summary.final_e, arcs.summary.final_e, 1e-6);
  EXPECT_EQ(lines.runs.back().vertices.back().position, arcs.runs.back().vertices.back().position);
}

// --- every corpus file ------------------------------------------------------------------

// The first line that contains a control byte other than tab and CR, 0 if none.
std::size_t first_control_byte_line(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') return number;
  }
  return 0;
}

struct ExpectedFailure {
  std::size_t line;
  const char* words;  // part of the message
};

// Strict-mode failures, each worked out by hand from the file.
std::map<std::string, ExpectedFailure> expected_failures() {
  return {
      // After G28 the arc starts at X0 Y0: radius 50 about (30, 40), but X15 Y20 is 25 away.
      {"arcs/Printrun/arc_test.gcode", {11, "not on the circle"}},
      // Klipper script: from X20 Y20 about (30.5, 30.5), r 14.8; X125 Y32 is 94.5 away.
      {"arcs/klipper/gcode_arcs.test", {9, "not on the circle"}},
      // The file says "checksum failed" on that line.
      {"hostile/gcode-parser/special-fields.gcode", {8, "checksum"}},
      // G20, I-7.5 from X0 Y0: r 7.5 in, end X50 Y50 is about 76 in from the centre.
      {"hostile/gcode-rs/_gcodeLexer_samples.ngc", {23, "not on the circle"}},
      {"hostile/linuxcnc/bad/bad-arc.small.metric.center-format.ngc", {6, "not on the circle"}},
      {"hostile/linuxcnc/bad/no-ijr.ngc", {2, "I, J, K or R"}},
      // From X3.59 Y1.745 to X4.1 Y2.255 is 0.72 in, more than the diameter 0.51 in.
      {"other/gcode-preview/mach3.gcode", {54, "radius too small"}},
  };
}

std::vector<std::string> corpus_files() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(corpus)) {
    if (!entry.is_regular_file() || entry.path().extension() == ".md") continue;
    files.push_back(std::filesystem::relative(entry.path(), corpus).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(GcodeCorpus, EveryFileParsesOrFailsWhereExpected) {
  auto failures = expected_failures();
  const std::string fresa = "hostile/gcode-rs/_cncwebsim_fresa.gcode";
  const std::size_t control_line = first_control_byte_line(path_of(fresa));
  ASSERT_GT(control_line, 0u);
  failures[fresa] = {control_line, "unexpected character"};

  const auto files = corpus_files();
  EXPECT_GE(files.size(), 42u);
  std::size_t failing = 0;
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const auto expected = failures.find(file);
    try {
      const GcodeProgram program = read_gcode_file(path_of(file));
      EXPECT_EQ(expected, failures.end()) << "expected an error";
      EXPECT_EQ(program.summary.skipped_lines, 0u);
    } catch (const Error& error) {
      ASSERT_NE(expected, failures.end()) << error.what();
      ++failing;
      EXPECT_EQ(error.kind(), ErrorKind::input);
      EXPECT_EQ(error.where().line, expected->second.line) << error.what();
      EXPECT_NE(error.message().find(expected->second.words), std::string::npos) << error.what();
      EXPECT_EQ(error.where().file, path_of(file));
      EXPECT_GT(error.where().column, 0u);
    }
    // Lenient mode reads everything and reports the strict failure as a skipped line.
    ParseOptions lenient;
    lenient.skip_malformed = true;
    const GcodeProgram program = read_gcode_file(path_of(file), lenient);
    if (expected != failures.end()) {
      ASSERT_FALSE(program.summary.warnings.empty());
      bool found = false;
      for (const Warning& w : program.summary.warnings)
        found = found || w.line == expected->second.line;
      EXPECT_TRUE(found);
      EXPECT_GT(program.summary.skipped_lines, 0u);
    }
  }
  EXPECT_EQ(failing, failures.size());
}

TEST(GcodeCorpus, LinuxCncGoodTwinIsAccepted) {
  // Same arc as the bad twin with the radius error 0.0099 * sqrt(2) mm, inside the tolerance.
  const auto program =
      read_gcode_file(path_of("hostile/linuxcnc/good/good-arc.small.metric.center-format.ngc"));
  EXPECT_EQ(program.summary.arcs, 1u);
  EXPECT_EQ(program.runs.back().vertices.back().position, Eigen::Vector3d(50, 0, 0));
  // A half circle of radius about 25 mm.
  EXPECT_NEAR(program.runs.back().length(), std::acos(-1.0) * 25.0, 0.1);
}

TEST(GcodeCorpus, NoFeedRateWarnsOrFailsOnRequest) {
  const std::string file = path_of("hostile/linuxcnc/bad/no-feed-rate.ngc");
  const auto program = read_gcode_file(file);
  ASSERT_EQ(program.summary.warnings.size(), 1u);
  EXPECT_EQ(program.summary.warnings[0].line, 2u);
  ParseOptions cnc;
  cnc.require_feed = true;
  try {
    read_gcode_file(file, cnc);
    ADD_FAILURE() << "no error";
  } catch (const Error& error) {
    EXPECT_EQ(error.where().line, 2u);
  }
}

TEST(GcodeCorpus, KlipperScriptStillYieldsMotionWhenLenient) {
  ParseOptions lenient;
  lenient.skip_malformed = true;
  const auto program = read_gcode_file(path_of("arcs/klipper/gcode_arcs.test"), lenient);
  // 18 G2 and 3 G1 lines; three G2 lines are the mismatched ones.
  EXPECT_EQ(program.summary.arcs, 15u);
  EXPECT_EQ(program.summary.skipped_lines, 3u);
  EXPECT_GT(program.summary.events_by_code.at("DICTIONARY"), 0u);
  EXPECT_GT(program.summary.events_by_code.at("#"), 0u);
}

TEST(GcodeCorpus, ChecksummedLinesOfSpecialFields) {
  ParseOptions lenient;
  lenient.skip_malformed = true;
  const auto program =
      read_gcode_file(path_of("hostile/gcode-parser/special-fields.gcode"), lenient);
  // N7 G1 X2.0 Y2.0 in inches is the only executed move; N8 is rejected.
  EXPECT_EQ(program.runs.back().vertices.back().position, Eigen::Vector3d(50.8, 50.8, 0));
  EXPECT_DOUBLE_EQ(program.runs.back().vertices.back().feed, 3000.0 * 25.4 / 60.0);
}

TEST(GcodeCorpus, TinyChunksGiveIdenticalRuns) {
  for (const char* file : {"slicer/gcode-preview/benchy.gcode", "arcs/gcode-preview/screw.gcode",
                           "arcs/gcode-parser/circle-inch.gcode"}) {
    SCOPED_TRACE(file);
    ParseOptions tiny;
    tiny.chunk_size = 7;
    const auto a = read_gcode_file(path_of(file), tiny);
    const auto b = read_gcode_file(path_of(file));
    ASSERT_EQ(a.runs.size(), b.runs.size());
    for (std::size_t r = 0; r < a.runs.size(); ++r) {
      ASSERT_EQ(a.runs[r].kind, b.runs[r].kind);
      ASSERT_EQ(a.runs[r].vertices.size(), b.runs[r].vertices.size());
      for (std::size_t k = 0; k < a.runs[r].vertices.size(); ++k) {
        const RunVertex& va = a.runs[r].vertices[k];
        const RunVertex& vb = b.runs[r].vertices[k];
        ASSERT_TRUE(va.position == vb.position && va.e == vb.e && va.feed == vb.feed &&
                    va.line == vb.line)
            << "run " << r << " vertex " << k;
      }
    }
    ASSERT_EQ(a.events.size(), b.events.size());
    for (std::size_t k = 0; k < a.events.size(); ++k) {
      EXPECT_EQ(a.events[k].text, b.events[k].text);
      EXPECT_EQ(a.events[k].line, b.events[k].line);
    }
  }
}

}  // namespace
}  // namespace steadyfeed

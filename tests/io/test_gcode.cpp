// Unit tests of the G-code front end on small inline programs. Expected values come from the
// program text and geometry, never from an earlier run of the parser.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "gcode_arc.hpp"
#include "gcode_lexer.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {
namespace {

constexpr double pi = 3.14159265358979323846;
// Chords of a polyline with sagitta 0.002 mm on radii of 10 mm and more are shorter than the
// arc by a factor of about 1 - step^2 / 24 with step = 2 acos(1 - 0.002 / r), under 1e-4.
constexpr double chord_shortfall = 1e-4;

GcodeProgram parse(const std::string& text, ParseOptions options = {}) {
  std::istringstream in(text);
  return read_gcode(in, "test.gcode", options);
}

std::vector<RunVertex> moves_of(const GcodeProgram& program) {
  // Every vertex except each run's first, which repeats the previous run's end.
  std::vector<RunVertex> out;
  for (const steadyfeed::Run& run : program.runs)
    for (std::size_t k = 1; k < run.vertices.size(); ++k) out.push_back(run.vertices[k]);
  return out;
}

RunVertex last_vertex(const GcodeProgram& program) {
  EXPECT_FALSE(program.runs.empty());
  return program.runs.back().vertices.back();
}

Error parse_error(const std::string& text, ParseOptions options = {}) {
  try {
    parse(text, options);
  } catch (const Error& error) {
    return error;
  }
  ADD_FAILURE() << "no error for: " << text;
  return Error(ErrorKind::usage, "none");
}

std::string with_checksum(const std::string& line) {
  unsigned sum = 0;
  for (const char c : line) sum ^= static_cast<unsigned char>(c);
  return line + "*" + std::to_string(sum);
}

// --- extruder modes and G92 -------------------------------------------------------------

TEST(GcodeExtruderMode, AbsoluteEWithG90AndM82) {
  const auto p = parse("G90\nM82\nG1 X1 E1 F600\nG1 X2 E3\n");
  EXPECT_DOUBLE_EQ(p.summary.final_e, 3.0);
  EXPECT_DOUBLE_EQ(p.summary.extruded, 3.0);
}

TEST(GcodeExtruderMode, G91MakesERelativeEvenAfterM82) {
  const auto p = parse("M82\nG91\nG1 X1 E1 F600\nG1 X1 E1\n");
  EXPECT_DOUBLE_EQ(p.summary.final_e, 2.0);
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 2.0);
}

TEST(GcodeExtruderMode, M83KeepsERelativeAfterG90) {
  const auto p = parse("M83\nG90\nG1 X1 E1 F600\nG1 X2 E1\n");
  EXPECT_DOUBLE_EQ(p.summary.final_e, 2.0);
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 2.0);
}

TEST(GcodeExtruderMode, SwitchBackToAbsolute) {
  const auto p = parse("M83\nG1 X1 E1 F600\nM82\nG1 X2 E5\n");
  EXPECT_DOUBLE_EQ(p.summary.final_e, 5.0);
}

TEST(GcodeG92, ResetEBetweenRetractionsKeepsMachineECumulative) {
  // Slic3r style: retract, reset, travel, unretract, extrude.
  const auto p = parse("M82\nG1 X1 E2 F600\nG1 E0.5\nG92 E0\nG1 X5\nG1 E1.5\nG1 X6 E2.5\n");
  ASSERT_EQ(p.runs.size(), 5u);
  EXPECT_EQ(p.runs[0].kind, RunKind::extrusion);
  EXPECT_EQ(p.runs[1].kind, RunKind::retraction);
  EXPECT_EQ(p.runs[2].kind, RunKind::travel);
  EXPECT_EQ(p.runs[3].kind, RunKind::unretraction);
  EXPECT_EQ(p.runs[4].kind, RunKind::extrusion);
  EXPECT_DOUBLE_EQ(p.runs[1].vertices.back().e, 0.5);
  EXPECT_DOUBLE_EQ(p.runs[3].vertices.back().e, 2.0);
  EXPECT_DOUBLE_EQ(p.summary.final_e, 3.0);
  EXPECT_DOUBLE_EQ(p.summary.extruded, 3.0);
  EXPECT_DOUBLE_EQ(p.summary.retracted, 1.5);
}

TEST(GcodeG92, SetXyzChangesOffsetWithoutMotion) {
  const auto p = parse("G1 X10 Y10 F600\nG92 X0 Y0\nG1 X5\n");
  const auto moves = moves_of(p);
  ASSERT_EQ(moves.size(), 2u);
  EXPECT_DOUBLE_EQ(moves[1].position.x(), 15.0);
  EXPECT_DOUBLE_EQ(moves[1].position.y(), 10.0);
  EXPECT_EQ(moves[1].line, 3u);
}

TEST(GcodeG92, ZeroOffsetsWithG92Point1) {
  const auto p = parse("G1 X10 F600\nG92 X0\nG92.1\nG1 X5\n");
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 5.0);
}

// --- runs -------------------------------------------------------------------------------

TEST(GcodeRuns, KindsAndVertexCounts) {
  const auto p = parse(
      "M83\nG1 X1 E1 F600\nG1 X2 E1 F1200\nG1 E-1\nG1 Z0.2\nG1 X3 Y1\nG1 X4 E-0.5\n"
      "G1 E1.5\nG1 X5 E1\n");
  ASSERT_EQ(p.runs.size(), 5u);
  EXPECT_EQ(p.runs[0].kind, RunKind::extrusion);
  EXPECT_EQ(p.runs[0].vertices.size(), 3u);  // start + two moves, the feed change does not split
  EXPECT_DOUBLE_EQ(p.runs[0].vertices[1].feed, 10.0);
  EXPECT_DOUBLE_EQ(p.runs[0].vertices[2].feed, 20.0);
  EXPECT_EQ(p.runs[1].kind, RunKind::retraction);
  EXPECT_EQ(p.runs[1].vertices.size(), 2u);
  EXPECT_EQ(p.runs[1].vertices[0].position, p.runs[1].vertices[1].position);
  EXPECT_EQ(p.runs[2].kind, RunKind::travel);  // Z hop, travel, wipe with negative E
  EXPECT_EQ(p.runs[2].vertices.size(), 4u);
  EXPECT_EQ(p.runs[3].kind, RunKind::unretraction);
  EXPECT_EQ(p.runs[4].kind, RunKind::extrusion);
  EXPECT_DOUBLE_EQ(p.runs[0].length(), 2.0);
  EXPECT_DOUBLE_EQ(p.runs[0].extrusion_per_mm(), 1.0);
  // Each run starts where the previous one ended.
  for (std::size_t k = 1; k < p.runs.size(); ++k) {
    EXPECT_EQ(p.runs[k].vertices.front().position, p.runs[k - 1].vertices.back().position);
    EXPECT_EQ(p.runs[k].vertices.front().e, p.runs[k - 1].vertices.back().e);
  }
}

TEST(GcodeRuns, ZeroLengthMovesAreDroppedAndCounted) {
  const auto p = parse("G1 X1 F600\nG1 X1\nG1 X1 Y0\nG1 F300\nG1 X2\n");
  EXPECT_EQ(p.summary.zero_length_moves, 2u);
  EXPECT_EQ(moves_of(p).size(), 2u);
}

TEST(GcodeRuns, G0IsRapidButTreatedLikeG1ForE) {
  const auto p = parse("M83\nG0 X5 E2 F600\nG0 X6\n");
  ASSERT_EQ(p.runs.size(), 2u);
  EXPECT_EQ(p.runs[0].kind, RunKind::extrusion);
  EXPECT_TRUE(p.runs[0].vertices[1].rapid);
  EXPECT_EQ(p.runs[1].kind, RunKind::travel);
}

TEST(GcodeRuns, HomingResetsPositionAndEndsRun) {
  const auto p = parse("G1 X10 Y10 Z5 F600\nG28 X\nG1 Y20\nG28\nG1 X1\n");
  ASSERT_EQ(p.runs.size(), 3u);
  EXPECT_EQ(p.runs[1].vertices.front().position, Eigen::Vector3d(0, 10, 5));
  EXPECT_EQ(p.runs[1].vertices.back().position, Eigen::Vector3d(0, 20, 5));
  EXPECT_EQ(p.runs[2].vertices.front().position, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(p.summary.events_by_code.at("G28"), 2u);
}

TEST(GcodeRuns, ModalMotionLinesWithoutGWord) {
  const auto p = parse("G1 X1 F600\nX2\n  Y3\nG0 X0\nX-1\n");
  const auto moves = moves_of(p);
  ASSERT_EQ(moves.size(), 5u);
  EXPECT_EQ(moves[2].position, Eigen::Vector3d(2, 3, 0));
  EXPECT_FALSE(moves[2].rapid);
  EXPECT_TRUE(moves[4].rapid);
  EXPECT_DOUBLE_EQ(moves[4].position.x(), -1.0);
}

TEST(GcodeRuns, DefaultFeedWarnsOnceOrFailsOnRequest) {
  ParseOptions options;
  options.default_feed = 7.0;
  const auto p = parse("G1 X1\nG1 X2\n", options);
  EXPECT_DOUBLE_EQ(moves_of(p)[0].feed, 7.0);
  ASSERT_EQ(p.summary.warnings.size(), 1u);
  EXPECT_EQ(p.summary.warnings[0].line, 1u);
  options.require_feed = true;
  const Error e = parse_error("G21\ng1x1\n", options);
  EXPECT_EQ(e.where().line, 2u);
}

TEST(GcodeRuns, FeedIsModalInUnitsPerMinute) {
  const auto p = parse("G1 X1 F6000\nG1 X2\nG20\nG1 X1 F60\n");
  const auto moves = moves_of(p);
  EXPECT_DOUBLE_EQ(moves[0].feed, 100.0);
  EXPECT_DOUBLE_EQ(moves[1].feed, 100.0);
  EXPECT_DOUBLE_EQ(moves[2].feed, 25.4);
}

// --- lexical forms ----------------------------------------------------------------------

TEST(GcodeLexical, NoSpacesAndEIsNotAnExponent) {
  const auto p = parse("M83\nG1X10Y5E2F600\n");
  EXPECT_EQ(last_vertex(p).position, Eigen::Vector3d(10, 5, 0));
  EXPECT_DOUBLE_EQ(last_vertex(p).e, 2.0);
}

TEST(GcodeLexical, NumberForms) {
  const auto p = parse("M83\nG1 X.5 Y0. Z+0.5 E.25 F600\nG1 X -5\n\tX\t0.001\n");
  const auto moves = moves_of(p);
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_EQ(moves[0].position, Eigen::Vector3d(0.5, 0, 0.5));
  EXPECT_DOUBLE_EQ(moves[0].e, 0.25);
  EXPECT_DOUBLE_EQ(moves[1].position.x(), -5.0);
  EXPECT_DOUBLE_EQ(moves[2].position.x(), 0.001);
}

TEST(GcodeLexical, SignSpaceIsMalformed) {
  // A sign followed by a space is not a number.
  const Error e = parse_error("G1 X1 F600\nG1 Y - 1\n");
  EXPECT_EQ(e.where().line, 2u);
  EXPECT_EQ(e.where().column, 4u);
}

TEST(GcodeLexical, LowerCaseLeadingZerosAndMultipleGWords) {
  const auto p = parse("g21 g90 g17\ng01 x1 y2 f600\nG00G91X1\n");
  EXPECT_EQ(last_vertex(p).position, Eigen::Vector3d(2, 2, 0));
}

TEST(GcodeLexical, CommentsOfBothKinds) {
  const auto p =
      parse("; full line\n(full line)\nG1 X5 (move) Y3 ; trailing X9\nG1 (a)X1(b)Y1\nG1 X2;Y7\n");
  const auto moves = moves_of(p);
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_EQ(moves[0].position, Eigen::Vector3d(5, 3, 0));
  EXPECT_EQ(moves[1].position, Eigen::Vector3d(1, 1, 0));
  EXPECT_EQ(moves[2].position, Eigen::Vector3d(2, 1, 0));
  EXPECT_EQ(moves[0].line, 3u);
}

TEST(GcodeLexical, UnclosedParenCommentsRestOfLineWithWarning) {
  const auto p = parse("G1 X5 F600 ( open Y9\nG1 X6\n");
  EXPECT_EQ(moves_of(p)[0].position, Eigen::Vector3d(5, 0, 0));
  ASSERT_EQ(p.summary.warnings.size(), 1u);
  EXPECT_EQ(p.summary.warnings[0].line, 1u);
}

TEST(GcodeLexical, CrlfAndLastLineWithoutNewline) {
  const auto p = parse("G1 X1 F600\r\nG1 X2\r\nG1 X3");
  const auto moves = moves_of(p);
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_DOUBLE_EQ(moves[2].position.x(), 3.0);
  EXPECT_EQ(moves[2].line, 3u);
  EXPECT_EQ(p.summary.lines, 3u);
}

TEST(GcodeLexical, LineNumbersIncludingFractional) {
  const auto p = parse("N10 G1 X5 F600\nN4567.789 G1 X6\nN1\n");
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 6.0);
}

TEST(GcodeLexical, ChecksumGoodAndBad) {
  const std::string good = with_checksum("N4 G1 X5 Y5 F600");
  const auto p = parse(good + "\n" + with_checksum("N3 T0") + " ; comment\n");
  EXPECT_EQ(last_vertex(p).position, Eigen::Vector3d(5, 5, 0));
  EXPECT_EQ(p.summary.events_by_code.at("T0"), 1u);
  // Change one digit after computing the checksum.
  std::string bad = with_checksum("N5 G1 X6 Y5");
  bad[7] = '7';
  const Error e = parse_error(good + "\n" + bad + "\n");
  EXPECT_EQ(e.where().line, 2u);
  EXPECT_EQ(e.where().column, bad.find('*') + 1);
}

TEST(GcodeLexical, ProgramMarkersAndBlockDelete) {
  const auto p = parse("%\nG1 X1 F600\n/G1 X2\n%\n");
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 2.0);
}

TEST(GcodeLexical, ConstantExpressions) {
  const auto p = parse("G1 X[1 + 2 * 3] Y[-2 ** 2] Z[sqrt[16] / [1 + 1]] F600\n");
  EXPECT_EQ(last_vertex(p).position, Eigen::Vector3d(7, 4, 2));
  const Error e = parse_error("G1 X[1 + #2] F600\n");
  EXPECT_EQ(e.where().column, 4u);
}

TEST(GcodeLexical, InchesScaleAxesOffsetsAndE) {
  const auto p = parse("G20\nM83\nG1 X1 Y2 E0.1 F60\nG2 X3 Y2 I1 J0\n");
  const auto moves = moves_of(p);
  EXPECT_EQ(moves[0].position, Eigen::Vector3d(25.4, 50.8, 0));
  EXPECT_DOUBLE_EQ(moves[0].e, 2.54);
  EXPECT_DOUBLE_EQ(moves.back().position.x(), 3 * 25.4);
  // A half circle of radius 1 inch.
  EXPECT_NEAR(p.runs.back().length(), pi * 25.4, pi * 25.4 * chord_shortfall);
}

// --- events -----------------------------------------------------------------------------

TEST(GcodeEvents, UnknownCommandsKeptInOrder) {
  const auto p = parse(
      "M104 S200\nT0\nM862.3 P \"COREONE\"\nG29.2\nM84 X Y E\nG1 X1 F600 M62 P1\n"
      "GET_POSITION\nO100 sub\n#<x> = 1\nM117 G1 X99\nS300\n");
  const std::vector<std::string> codes = {"M104",         "T0", "M862.3", "G29.2", "M84", "M62",
                                          "GET_POSITION", "O",  "#",      "M117",  "S"};
  ASSERT_EQ(p.events.size(), codes.size());
  for (std::size_t k = 0; k < codes.size(); ++k) {
    EXPECT_EQ(p.events[k].code, codes[k]);
    EXPECT_EQ(p.events[k].line, k + 1);
  }
  EXPECT_EQ(p.events[0].text, "M104 S200");
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 1.0);  // M117 text is not a move
}

TEST(GcodeEvents, ParametersOfOtherCommandsDoNotMove) {
  const auto p = parse("G1 X1 F600\nG4 P100\nM84 X5\nG10 L2 P0 X-2\nX2\n");
  EXPECT_EQ(moves_of(p).size(), 2u);
}

// --- errors -----------------------------------------------------------------------------

TEST(GcodeErrors, LetterWithoutNumberHasLineColumnAndText) {
  const Error e = parse_error("G1 X10 F600\nG1  Y\n");
  EXPECT_EQ(e.kind(), ErrorKind::input);
  EXPECT_EQ(e.where().file, "test.gcode");
  EXPECT_EQ(e.where().line, 2u);
  EXPECT_EQ(e.where().column, 5u);
  EXPECT_EQ(e.where().text, "Y");
}

TEST(GcodeErrors, MalformedNumber) {
  const Error e = parse_error("G1 X1.2.3 F600\n");
  EXPECT_EQ(e.where().line, 1u);
  EXPECT_EQ(e.where().column, 4u);
  EXPECT_EQ(e.where().text, "X1.2.3");
}

TEST(GcodeErrors, ArcWithoutOffsets) {
  const Error e = parse_error("G1 F600\nG2 X1 Y1\n");
  EXPECT_EQ(e.where().line, 2u);
  EXPECT_EQ(e.where().column, 1u);
}

TEST(GcodeErrors, ArcEndOffCircle) {
  const Error e = parse_error("G1 X10 F600\nG3 X0 Y10.5 I-10\n");
  EXPECT_EQ(e.where().line, 2u);
  EXPECT_EQ(e.where().column, 13u);
}

TEST(GcodeErrors, SkipMalformedCollectsWarnings) {
  ParseOptions options;
  options.skip_malformed = true;
  const auto p = parse("G1 X1 F600\nG1 X?\nG2 X1 Y1\nG1 X3\n", options);
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 3.0);
  EXPECT_EQ(p.summary.skipped_lines, 2u);
  ASSERT_EQ(p.summary.warnings.size(), 2u);
  EXPECT_EQ(p.summary.warnings[0].line, 2u);
  EXPECT_EQ(p.summary.warnings[1].line, 3u);
  EXPECT_EQ(moves_of(p).size(), 2u);
}

TEST(GcodeErrors, SkippedLineLeavesNoModalTrace) {
  ParseOptions options;
  options.skip_malformed = true;
  const auto p = parse("G1 X1 F600\nG91 G1 X?\nG1 X3\n", options);
  EXPECT_DOUBLE_EQ(last_vertex(p).position.x(), 3.0);
}

// --- arcs -------------------------------------------------------------------------------

struct ArcCase {
  const char* program;
  int first, second, normal;  // plane axes
  double cx, cy;              // centre in (first, second)
  double radius;
  double sweep;  // signed [rad]
  Eigen::Vector3d end;
};

void check_arc(const ArcCase& c, double tolerance) {
  ParseOptions options;
  options.arc_chord_tolerance = tolerance;
  SCOPED_TRACE(c.program);
  const auto p = parse(c.program, options);
  const steadyfeed::Run& run = p.runs.back();
  const auto& v = run.vertices;
  // The arc is the last move; find where it begins: the vertex of the line before.
  const std::size_t arc_line = v.back().line;
  std::size_t begin = v.size() - 1;
  while (begin > 0 && v[begin - 1].line == arc_line) --begin;
  --begin;  // the arc's start vertex
  const Eigen::Vector3d start = v[begin].position;
  EXPECT_EQ(v.back().position, c.end);
  double swept = 0.0;
  for (std::size_t k = begin; k < v.size(); ++k) {
    const Eigen::Vector3d& q = v[k].position;
    const double r = std::hypot(q[c.first] - c.cx, q[c.second] - c.cy);
    EXPECT_NEAR(r, c.radius, 1e-9) << "vertex " << k;
    if (k == begin) continue;
    const Eigen::Vector3d& prev = v[k - 1].position;
    const double a0 = std::atan2(prev[c.second] - c.cy, prev[c.first] - c.cx);
    const double a1 = std::atan2(q[c.second] - c.cy, q[c.first] - c.cx);
    double step = a1 - a0;
    if (step > pi) step -= 2 * pi;
    if (step < -pi) step += 2 * pi;
    EXPECT_GT(step * c.sweep, 0.0) << "vertex " << k << " goes the wrong way";
    // Sagitta of the chord.
    EXPECT_LE(c.radius * (1 - std::cos(step / 2)), tolerance + 1e-12);
    swept += step;
    // The normal axis moves in proportion to the angle.
    EXPECT_NEAR(q[c.normal] - start[c.normal],
                (c.end[c.normal] - start[c.normal]) * swept / c.sweep, 1e-9);
  }
  EXPECT_NEAR(swept, c.sweep, 1e-9);
}

TEST(GcodeArcs, AllPlanesBothFormsFullCirclesAndHelices) {
  const ArcCase cases[] = {
      {"G1 X10 Y0 F600\nG3 X0 Y10 I-10 J0\n", 0, 1, 2, 0, 0, 10, pi / 2, {0, 10, 0}},
      {"G1 X10 Y0 F600\nG2 X0 Y-10 I-10\n", 0, 1, 2, 0, 0, 10, -pi / 2, {0, -10, 0}},
      {"G1 X10 Y0 F600\nG2 X0 Y-10 R10\n", 0, 1, 2, 0, 0, 10, -pi / 2, {0, -10, 0}},
      {"G1 X10 Y0 F600\nG2 X0 Y-10 R-10\n", 0, 1, 2, 10, -10, 10, -1.5 * pi, {0, -10, 0}},
      {"G1 X10 Y0 F600\nG3 X0 Y10 R-10\n", 0, 1, 2, 10, 10, 10, 1.5 * pi, {0, 10, 0}},
      // G18: ZX plane, first axis Z, second X; G2 is clockwise seen from +Y.
      {"G18\nG1 X10 Y3 Z0 F600\nG2 X0 Z10 I-10 K0\n", 2, 0, 1, 0, 0, 10, -pi / 2, {0, 3, 10}},
      {"G18\nG1 X10 Y3 Z0 F600\nG2 X0 Z10 R10\n", 2, 0, 1, 0, 0, 10, -pi / 2, {0, 3, 10}},
      {"G19\nG1 X2 Y10 Z0 F600\nG3 Y0 Z10 J-10 K0\n", 1, 2, 0, 0, 0, 10, pi / 2, {2, 0, 10}},
      {"G19\nG1 X2 Y10 Z0 F600\nG3 Y0 Z10 R10\n", 1, 2, 0, 0, 0, 10, pi / 2, {2, 0, 10}},
      // Full circles and helices.
      {"G1 X10 Y0 F600\nG2 X10 Y0 I-10 J0\n", 0, 1, 2, 0, 0, 10, -2 * pi, {10, 0, 0}},
      {"G1 X10 Y0 F600\nG3 I-10\n", 0, 1, 2, 0, 0, 10, 2 * pi, {10, 0, 0}},
      {"G1 X10 Y0 F600\nG3 X10 Y0 Z5 I-10 J0\n", 0, 1, 2, 0, 0, 10, 2 * pi, {10, 0, 5}},
      {"G18\nG1 X10 Z0 F600\nG3 X0 Y4 Z-10 I-10\n", 2, 0, 1, 0, 0, 10, pi / 2, {0, 4, -10}},
      {"G19\nG1 Y10 Z0 F600\nG2 X-3 Y0 Z10 J-10\n", 1, 2, 0, 0, 0, 10, -1.5 * pi, {-3, 0, 10}},
  };
  for (const ArcCase& c : cases) {
    check_arc(c, 0.002);
    check_arc(c, 0.1);
  }
}

TEST(GcodeArcs, ToleranceControlsVertexCount) {
  const char* program = "G1 X10 Y0 F600\nG2 X10 Y0 I-10 J0\n";
  ParseOptions coarse;
  coarse.arc_chord_tolerance = 0.1;
  const std::size_t fine = parse(program).runs.back().vertices.size();
  const std::size_t few = parse(program, coarse).runs.back().vertices.size();
  EXPECT_GT(fine, few);
  // n chords of a full circle with sagitta <= t: n = ceil(2 pi / (2 acos(1 - t / r))).
  EXPECT_EQ(few - 2, static_cast<std::size_t>(std::ceil(pi / std::acos(1 - 0.1 / 10))));
}

// Far from the origin (y = 2.2e33 mm, where an ulp is 2.7e17 mm) chord ends round onto each
// other: two symmetric ones of this circle came out equal (found by fuzz_gcode), a travel
// "move" that does not move. No vertex may repeat the one before it, and the arc still ends
// exactly at its end, with all of its E.
TEST(GcodeArcs, ChordEndsBelowTheResolutionAreLeftOut) {
  ParseOptions fine;
  fine.arc_chord_tolerance = 1e-5;
  const std::string far_y = "2222222222222222222222222222222222";
  const Eigen::Vector3d start(1, std::stod(far_y), 1);
  for (const std::string e : {"", " E1"}) {
    const auto p = parse("M83\nG0 X1 Y" + far_y + " Z1\nG2 I9.25 F1000" + e + "\n", fine);
    ASSERT_FALSE(p.runs.empty()) << e;
    const steadyfeed::Run& run = p.runs.back();
    EXPECT_GT(run.vertices.size(), 1000u) << e;
    for (std::size_t k = 1; k < run.vertices.size(); ++k)
      EXPECT_NE(run.vertices[k].position, run.vertices[k - 1].position) << e << ", vertex " << k;
    EXPECT_EQ(run.vertices.back().position, start) << e;
    if (!e.empty()) {
      EXPECT_DOUBLE_EQ(run.vertices.back().e - run.vertices.front().e, 1.0);
    }
  }
}

TEST(GcodeArcs, ExtrusionFollowsArcLength) {
  const auto p = parse("M83\nG1 X10 Y0 F600\nG3 X-10 Y0 I-10 J0 E5\n");
  const steadyfeed::Run& run = p.runs.back();
  ASSERT_EQ(run.kind, RunKind::extrusion);
  const double total = run.length();
  double along = 0.0;
  for (std::size_t k = 1; k < run.vertices.size(); ++k) {
    along += (run.vertices[k].position - run.vertices[k - 1].position).norm();
    EXPECT_NEAR(run.vertices[k].e - run.vertices[0].e, 5.0 * along / total, 1e-9);
  }
  EXPECT_DOUBLE_EQ(run.vertices.back().e, 5.0);
  EXPECT_NEAR(total, pi * 10, pi * 10 * chord_shortfall);
}

TEST(GcodeArcs, HalfCircleRWithRoundedChord) {
  // reprap_cnc.gcode: "G2 R12.6 Y12.6" from Y-12.6, only one end axis, chord = diameter.
  const auto p = parse("G1 Y-12.6 F600\nG2 R12.6 Y12.6\n");
  EXPECT_EQ(last_vertex(p).position, Eigen::Vector3d(0, 12.6, 0));
  EXPECT_NEAR(p.runs.back().length() - 12.6, pi * 12.6, pi * 12.6 * chord_shortfall);
}

TEST(GcodeArcs, LinuxCncRadiusRule) {
  const double t = gcode::radius_tolerance_mm;
  EXPECT_TRUE(gcode::arc_radii_agree(25.0, 25.0 + 0.99 * t, t));
  EXPECT_FALSE(gcode::arc_radii_agree(25.0, 25.0 + 1.01 * t, t));     // and > 0.1 % of 25 mm
  EXPECT_TRUE(gcode::arc_radii_agree(10000.0, 10000.0 + 50 * t, t));  // < 0.1 %
  EXPECT_FALSE(gcode::arc_radii_agree(100000.0, 100000.0 + 101 * t, t));
}

// --- streaming --------------------------------------------------------------------------

TEST(GcodeStreaming, RunsReachTheSinkBeforeTheEnd) {
  struct Sink : RunSink {
    void on_run(steadyfeed::Run&& run) override { runs.push_back(std::move(run)); }
    std::vector<steadyfeed::Run> runs;
  } sink;
  GcodeReader reader;
  reader.begin("push.gcode", sink);
  const std::string first = "M83\nG1 X1 E1 F600\nG1 X2 E1\nG1 E-1\nG1 X5\n";
  reader.feed(first.data(), first.size());
  EXPECT_EQ(sink.runs.size(), 2u);  // extrusion and retraction complete; travel still open
  const std::string rest = "G1 X6 E1";
  reader.feed(rest.data(), rest.size());
  const GcodeSummary summary = reader.finish();
  EXPECT_EQ(sink.runs.size(), 4u);
  EXPECT_EQ(summary.runs, 4u);
  EXPECT_EQ(summary.lines, 6u);
}

TEST(GcodeStreaming, TinyChunksGiveIdenticalRuns) {
  const std::string program =
      "; header comment that is longer than a chunk\r\nM83\r\nG1 X1.25 Y2 E.5 F1200\r\n"
      "G2 X3 Y2 I1 J0 E1 (arc)\r\nG1 E-.7\nG92 E0\nG1 X-2 Y+4\nG1 E.7\nN12 G1 X0 E1*";
  ParseOptions tiny;
  tiny.chunk_size = 7;
  tiny.skip_malformed = true;
  ParseOptions big;
  big.skip_malformed = true;
  const auto a = parse(program, tiny);
  const auto b = parse(program, big);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    ASSERT_EQ(a.runs[r].vertices.size(), b.runs[r].vertices.size());
    for (std::size_t k = 0; k < a.runs[r].vertices.size(); ++k) {
      EXPECT_EQ(a.runs[r].vertices[k].position, b.runs[r].vertices[k].position);
      EXPECT_EQ(a.runs[r].vertices[k].e, b.runs[r].vertices[k].e);
      EXPECT_EQ(a.runs[r].vertices[k].line, b.runs[r].vertices[k].line);
    }
  }
  EXPECT_EQ(a.summary.warnings.size(), b.summary.warnings.size());
}

TEST(GcodeLexer, ExpressionEvaluator) {
  double v = 0;
  std::size_t used = 0;
  EXPECT_EQ(gcode::evaluate_expression("[25.00 - [0.0101 * sqrt[2]]]", v, used), nullptr);
  EXPECT_DOUBLE_EQ(v, 25.0 - 0.0101 * std::sqrt(2.0));
  EXPECT_EQ(gcode::evaluate_expression("[cos[60] + atan[1]/[1]]", v, used), nullptr);
  EXPECT_NEAR(v, 0.5 + 45.0, 1e-12);
  EXPECT_NE(gcode::evaluate_expression("[1 + ", v, used), nullptr);
  EXPECT_NE(gcode::evaluate_expression("[#1]", v, used), nullptr);
}

// --- feeds, overrides, flow and accelerations ---------------------------------------------

TEST(GcodeFeeds, FeedIsModalAcrossG0AndG1AndGivenOnlyOnceSet) {
  const auto p = parse("G0 X1\nG1 F600 X2\nG0 X3\nG1 X4 E1\nG0 X5 F7200\n");
  const std::vector<RunVertex> m = moves_of(p);
  ASSERT_EQ(m.size(), 5u);
  EXPECT_FALSE(m[0].feed_given);  // before any F: the planner's travel speed applies
  for (int i = 1; i < 4; ++i) {
    EXPECT_TRUE(m[i].feed_given) << i;
    EXPECT_DOUBLE_EQ(m[i].feed, 10.0) << i;  // F600 mm/min stays for G0 and G1 alike
  }
  EXPECT_DOUBLE_EQ(m[4].feed, 120.0);
}

TEST(GcodeFeeds, InchFeedIsScaled) {
  const auto p = parse("G20\nG1 F60 X1\n");
  EXPECT_DOUBLE_EQ(moves_of(p)[0].feed, 25.4);  // 60 in/min = 25.4 mm/s
}

TEST(GcodeFeeds, M220ScalesTheFeedOfTheMovesThatFollow) {
  const auto p = parse("G1 F1200 X1\nM220 S50\nG1 X2\nM220 S150\nG1 X3\nM220 S0\nG1 X4\n");
  const std::vector<RunVertex> m = moves_of(p);
  EXPECT_DOUBLE_EQ(m[0].feed, 20.0);
  EXPECT_DOUBLE_EQ(m[1].feed, 10.0);
  EXPECT_DOUBLE_EQ(m[2].feed, 30.0);
  EXPECT_DOUBLE_EQ(m[3].feed, 30.0);  // S0 is ignored with a warning
  EXPECT_EQ(p.summary.warnings.size(), 1u);
}

TEST(GcodeFeeds, M221ScalesEveryEChange) {
  // Relative E: 1 mm at 100 %, then 2 mm at 90 %, a 1 mm retraction at 90 %.
  const auto p = parse("M83\nG1 F600 X1 E1\nM221 S90\nG1 X2 E2\nG1 E-1\n");
  ASSERT_EQ(p.runs.size(), 2u);
  EXPECT_DOUBLE_EQ(p.runs[0].vertices[1].e, 1.0);
  EXPECT_NEAR(p.runs[0].vertices[2].e, 1.0 + 1.8, 1e-12);
  EXPECT_NEAR(p.runs[1].vertices[1].e, 2.8 - 0.9, 1e-12);
  EXPECT_NEAR(p.summary.extruded, 2.8, 1e-12);
  EXPECT_NEAR(p.summary.retracted, 0.9, 1e-12);
  EXPECT_NEAR(p.summary.final_e, 1.9, 1e-12);
  // Absolute E: M221 applies to the change, not to the position (G92 E0 does not jump).
  const auto q = parse("M82\nM221 S50\nG1 F600 X1 E2\nG92 E0\nG1 X2 E2\n");
  EXPECT_NEAR(q.runs[0].vertices.back().e, 2.0, 1e-12);
}

TEST(GcodeFeeds, M204SetsTheAccelerationOfEachKindOfMove) {
  const auto p = parse(
      "M83\nG1 F600 X1 E1\nM204 P500 T1500 R700\nG1 X2 E1\nG1 X3\nG1 E-1\nM204 S800\n"
      "G1 X4\nG1 X5 E1\n");
  ASSERT_EQ(p.runs.size(), 5u);
  EXPECT_EQ(p.runs[0].vertices[1].acceleration, 0.0);     // before any M204: the planner's
  EXPECT_EQ(p.runs[0].vertices[2].acceleration, 500.0);   // P: extrusion
  EXPECT_EQ(p.runs[1].vertices[1].acceleration, 1500.0);  // T: travel
  EXPECT_EQ(p.runs[2].vertices[1].acceleration, 700.0);   // R: retraction
  EXPECT_EQ(p.runs[3].vertices[1].acceleration, 800.0);   // S: travel too
  EXPECT_EQ(p.runs[4].vertices[1].acceleration, 800.0);   // and extrusion
}

TEST(GcodeFeeds, M204TIsNoToolChangeAndBadValuesChangeNothing) {
  const auto p = parse("M204 P500 T1500\nM204 S0\nM204 T0\nG1 F600 X1\n");
  EXPECT_EQ(p.summary.events_by_code.count("T1500"), 0u);  // not a tool change
  EXPECT_EQ(p.summary.events_by_code.at("M204"), 3u);
  EXPECT_EQ(p.summary.warnings.size(), 2u);        // S0 and T0
  EXPECT_EQ(moves_of(p)[0].acceleration, 1500.0);  // S0 left T's value alone
}

TEST(GcodeFeeds, M204LettersAloneInMarlinSetTheirKindOnly) {
  const auto p = parse("M83\nM204 P800\nG1 F600 X1 E1\nG1 X2\nM204 T1200\nG1 X3\nG1 E-1\n");
  ASSERT_EQ(p.runs.size(), 3u);
  EXPECT_EQ(p.runs[0].vertices[1].acceleration, 800.0);   // P: extrusion
  EXPECT_EQ(p.runs[1].vertices[1].acceleration, 0.0);     // travel untouched by P
  EXPECT_EQ(p.runs[1].vertices[2].acceleration, 1200.0);  // T: travel
  EXPECT_EQ(p.runs[2].vertices[1].acceleration, 0.0);     // no R yet
  EXPECT_TRUE(p.summary.warnings.empty());
  EXPECT_EQ(ParseOptions{}.m204, M204Dialect::marlin);  // the default
}

ParseOptions klipper_m204() {
  ParseOptions options;
  options.m204 = M204Dialect::klipper;
  return options;
}

TEST(GcodeFeeds, M204InKlipperSetsEveryMoveFromSOrTheLowerOfPAndT) {
  const auto p = parse(
      "M83\nG1 F600 X1 E1\nM204 P500 T1500 R700\nG1 X2 E1\nG1 X3\nG1 E-1\n"
      "M204 S800 P300 T300\nG1 X4\nG1 X5 E1\nM204 P200\nM204 T100\nM204 R50\nG1 X6\n"
      "G1 E-1\n",
      klipper_m204());
  ASSERT_EQ(p.runs.size(), 7u);
  EXPECT_EQ(p.runs[0].vertices[1].acceleration, 0.0);    // before any M204: the planner's
  EXPECT_EQ(p.runs[0].vertices[2].acceleration, 500.0);  // min(500, 1500); R not read
  EXPECT_EQ(p.runs[1].vertices[1].acceleration, 500.0);  // travel alike
  EXPECT_EQ(p.runs[2].vertices[1].acceleration, 500.0);  // and retraction, not R's 700
  EXPECT_EQ(p.runs[3].vertices[1].acceleration, 800.0);  // S wins over P and T
  EXPECT_EQ(p.runs[4].vertices[1].acceleration, 800.0);
  EXPECT_EQ(p.runs[5].vertices[1].acceleration, 800.0);  // P alone, T alone, R: refused
  EXPECT_EQ(p.runs[6].vertices[1].acceleration, 800.0);
  ASSERT_EQ(p.summary.warnings.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(p.summary.warnings[k].line, 10 + k);
    EXPECT_EQ(p.summary.warnings[k].message, "M204 needs S, or both P and T, in Klipper; ignored");
  }
}

TEST(GcodeFeeds, M204InKlipperRefusesABadValueAndTheWholeLine) {
  const auto p = parse("M204 S800\nM204 S0 P500 T500\nM204 P0 T500\nM204 P500 T0\nG1 F600 X1\n",
                       klipper_m204());
  EXPECT_EQ(p.summary.events_by_code.at("M204"), 4u);
  EXPECT_EQ(p.summary.events_by_code.count("T500"), 0u);  // not a tool change
  ASSERT_EQ(p.summary.warnings.size(), 3u);
  EXPECT_EQ(p.summary.warnings[0].message, "ignored S of M204: not a positive number");
  EXPECT_EQ(p.summary.warnings[1].message, "ignored P of M204: not a positive number");
  EXPECT_EQ(p.summary.warnings[2].message, "ignored T of M204: not a positive number");
  EXPECT_EQ(moves_of(p)[0].acceleration, 800.0);  // S0 did not fall back to P and T
  // Inches scale the acceleration: min(10, 20) in/s^2.
  const auto inches = parse("G20\nM204 P20 T10\nG1 F600 X1\n", klipper_m204());
  EXPECT_DOUBLE_EQ(moves_of(inches)[0].acceleration, 254.0);
}

TEST(GcodeFeeds, EWithoutMotionInsideAPerimeterIsDepositedThere) {
  // PrusaSlicer writes these inside perimeters; before, the perimeter stopped for an
  // unretraction and started again.
  const auto p = parse("M83\nG1 F1200 X1 E0.1\nG1 E0.05\nG1 X2 E0.1\nG1 E-0.5\nG1 E0.5\n");
  ASSERT_EQ(p.runs.size(), 3u);
  const steadyfeed::Run& perimeter = p.runs[0];
  EXPECT_EQ(perimeter.kind, RunKind::extrusion);
  ASSERT_EQ(perimeter.vertices.size(), 4u);  // start, X1, the deposit at X1, X2
  EXPECT_EQ(perimeter.vertices[2].position, perimeter.vertices[1].position);
  EXPECT_NEAR(perimeter.vertices[2].e - perimeter.vertices[1].e, 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(perimeter.vertices[2].feed, 20.0);
  EXPECT_NEAR(p.summary.extruded, 0.25, 1e-12);
  // After a retraction (no open extrusion run) E alone is an unretraction, as before.
  EXPECT_EQ(p.runs[1].kind, RunKind::retraction);
  EXPECT_EQ(p.runs[2].kind, RunKind::unretraction);
}

}  // namespace
}  // namespace steadyfeed

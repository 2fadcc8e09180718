// ProgramPlanner and the setpoint writers, checked against independent computations.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "steadyfeed/io/program.hpp"
#include "steadyfeed/io/setpoint_writer.hpp"

namespace {

using namespace steadyfeed;

struct Collect final : TickSink {
  std::vector<TickRecord> ticks;
  std::vector<RunStats> runs;
  std::vector<Warning> warnings;
  void on_tick(const TickRecord& r) override { ticks.push_back(r); }
  void on_run(const RunStats& s) override { runs.push_back(s); }
  void on_warning(const Warning& w) override { warnings.push_back(w); }
};

Run make_run(RunKind kind, const std::vector<Eigen::Vector3d>& pts, double e0, double per_mm,
             std::size_t first_line) {
  Run run;
  run.kind = kind;
  double e = e0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) e += per_mm * (pts[i] - pts[i - 1]).norm();
    RunVertex v;
    v.position = pts[i];
    v.e = e;
    v.line = first_line + i;
    v.feed = 30;
    run.vertices.push_back(v);
  }
  return run;
}

ProgramSettings settings_for(double speed) {
  ProgramSettings s = program_settings(default_config(), "test.gcode");
  s.motion = {speed, 200.0, 1e-3};
  s.speed_overrides_feed = true;  // as --set planner.speed does
  s.path.blend = {BlendShape::parabola, BlendSizing::delta, 1.0, 1.0};
  return s;
}

// Invariants every stream must satisfy: constant time step, bounded steps, rest at run ends.
void check_stream(const std::vector<TickRecord>& ticks, double ts, double vmax) {
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.front().speed, 0.0);
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    const TickRecord &a = ticks[k - 1], &b = ticks[k];
    EXPECT_NEAR(b.t - a.t, ts, 1e-9) << k;
    EXPECT_LE((b.position - a.position).norm(), vmax * ts + 1e-9) << k;
    if (b.run != a.run) {
      EXPECT_EQ(a.speed, 0.0) << "run must end at rest, tick " << k;
      EXPECT_EQ(b.speed, 0.0) << "run must start at rest, tick " << k;
      EXPECT_EQ(b.s, 0.0);
      EXPECT_EQ(b.position, a.position);
    }
  }
  EXPECT_EQ(ticks.back().speed, 0.0);
}

// A machine keeps the limits its kinematics enforces and no others: a delta's carriages (its
// tool limits are only recorded, as Klipper's), a Cartesian tool's speed and acceleration.
TEST(ProgramMachine, KeepsTheLimitsOfItsKinematics) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Config config = default_config();
  config.machine.limits.max_joint_velocity = 111;
  config.machine.limits.max_joint_acceleration = 2222;
  config.machine.limits.max_speed = 333;
  config.machine.limits.max_acceleration = 4444;
  const Machine delta = make_machine(config.machine);
  EXPECT_EQ(delta.limits.max_joint_velocity, 111);
  EXPECT_EQ(delta.limits.max_joint_acceleration, 2222);
  EXPECT_EQ(delta.limits.max_speed, inf);
  EXPECT_EQ(delta.limits.max_acceleration, inf);
  EXPECT_EQ(tick_speed_limit(delta), 111);
  EXPECT_EQ(tick_acceleration_limit(delta), 2222);
  config.machine.kinematics = Kinematics::cartesian;
  const Machine cartesian = make_machine(config.machine);
  EXPECT_EQ(cartesian.limits.max_joint_velocity, inf);
  EXPECT_EQ(cartesian.limits.max_joint_acceleration, inf);
  EXPECT_EQ(cartesian.limits.max_speed, 333);
  EXPECT_EQ(cartesian.limits.max_acceleration, 4444);
  EXPECT_EQ(tick_speed_limit(cartesian), 333);
  EXPECT_EQ(tick_acceleration_limit(cartesian), 4444);
}

// The planner section of a configuration is the settings object itself: nothing is lost or
// renamed between the file and the planner.
TEST(ProgramMachine, SettingsAreTheConfiguredOnes) {
  Config config = default_config();
  apply_override(config, "planner.speed=33");
  apply_override(config, "planner.blend.delta=0.7");
  apply_override(config, "planner.reversal_angle=170");
  const ProgramSettings s = program_settings(config, "x.gcode");
  EXPECT_EQ(s.file_name, "x.gcode");
  EXPECT_TRUE(s.speed_overrides_feed);
  EXPECT_EQ(s.motion.speed, 33);
  EXPECT_EQ(s.path.blend.sizing, BlendSizing::delta);
  EXPECT_EQ(s.path.blend.size, 0.7);
  EXPECT_EQ(s.path.reversal_angle_deg, 170);
  apply_override(config, "planner.speed=null");
  EXPECT_FALSE(program_settings(config, "x.gcode").speed_overrides_feed);
  EXPECT_EQ(program_settings(config, "x.gcode").motion.speed, MotionSettings{}.speed);
  EXPECT_EQ(parse_options(config).arc_chord_tolerance, ParseOptions{}.arc_chord_tolerance);
}

TEST(Program, ExtruderFollowsArcLengthAndEndsOnLastE) {
  Collect sink;
  ProgramPlanner planner(settings_for(20), make_machine(default_config().machine), sink);
  const double per_mm = 0.05;
  planner.on_run(make_run(RunKind::extrusion, {{0, 0, 0}, {30, 0, 0}, {30, 20, 0}, {60, 20, 0}},
                          2.0, per_mm, 10));
  ASSERT_EQ(sink.runs.size(), 1u);
  check_stream(sink.ticks, 1e-3, 20);
  EXPECT_DOUBLE_EQ(sink.ticks.front().e, 2.0);
  EXPECT_DOUBLE_EQ(sink.ticks.back().e, 2.0 + per_mm * 80);
  // On straight parts, e advances by per_mm per mm of path, also on the ramps.
  const double blend_start = 30 - 1.0;  // first blend entry at s = 29
  for (std::size_t k = 1; k < sink.ticks.size(); ++k) {
    const TickRecord &a = sink.ticks[k - 1], &b = sink.ticks[k];
    EXPECT_GE(b.e, a.e);
    if (b.s < blend_start) {
      EXPECT_NEAR(b.e - a.e, per_mm * (b.s - a.s), 1e-12) << k;
    }
  }
}

TEST(Program, JointsAreInverseKinematicsOfPositions) {
  Collect sink;
  const Machine machine = make_machine(default_config().machine);
  ProgramPlanner planner(settings_for(20), machine, sink);
  planner.on_run(make_run(RunKind::extrusion, {{0, 0, 5}, {20, 10, 5}, {-10, 30, 6}}, 0, 0.1, 1));
  for (const TickRecord& r : sink.ticks) {
    Eigen::Vector3d p;
    ASSERT_EQ(machine.delta.forward(r.joints, p), KinematicsStatus::ok);
    EXPECT_LE((p - r.position).norm(), 1e-9);
  }
}

TEST(Program, GapBetweenRunsGetsATravelAndTimeStaysContinuous) {
  Collect sink;
  ProgramPlanner planner(settings_for(20), make_machine(default_config().machine), sink);
  planner.on_run(make_run(RunKind::extrusion, {{0, 0, 0}, {10, 0, 0}}, 0, 0.1, 1));
  planner.on_run(make_run(RunKind::extrusion, {{0, 0, 0}, {0, 10, 0}}, 1, 0.1, 5));  // G28-like
  ASSERT_EQ(sink.runs.size(), 3u);
  EXPECT_TRUE(sink.runs[1].inserted);
  EXPECT_EQ(sink.runs[1].kind, RunKind::travel);
  ASSERT_FALSE(sink.warnings.empty());
  EXPECT_EQ(sink.warnings.front().line, 5u);
  check_stream(sink.ticks, 1e-3, 150);
  // Every record carries its run's kind.
  for (const TickRecord& r : sink.ticks)
    EXPECT_EQ(r.kind, r.run == 1 ? RunKind::travel : RunKind::extrusion) << r.run;
}

TEST(Program, RetractionMovesOnlyTheExtruder) {
  Collect sink;
  ProgramPlanner planner(settings_for(20), make_machine(default_config().machine), sink);
  steadyfeed::Run r;
  r.kind = RunKind::retraction;
  r.vertices.resize(2);
  r.vertices[0].e = 5;
  r.vertices[1].e = 4;
  r.vertices[1].feed = 30;
  r.vertices[1].line = 7;
  planner.on_run(std::move(r));
  ASSERT_EQ(sink.runs.size(), 1u);
  EXPECT_DOUBLE_EQ(sink.ticks.front().e, 5.0);
  EXPECT_DOUBLE_EQ(sink.ticks.back().e, 4.0);
  for (std::size_t k = 1; k < sink.ticks.size(); ++k) {
    EXPECT_EQ(sink.ticks[k].position, sink.ticks[0].position);
    EXPECT_LE(sink.ticks[k - 1].e - sink.ticks[k].e, 30 * 1e-3 + 1e-12);  // feed bound
    EXPECT_LE(sink.ticks[k].e, sink.ticks[k - 1].e);
  }
}

TEST(Program, DegenerateRunIsSkippedWithAWarning) {
  Collect sink;
  ProgramPlanner planner(settings_for(20), make_machine(default_config().machine), sink);
  planner.on_run(make_run(RunKind::travel, {{1, 1, 1}, {1, 1, 1}}, 0, 0, 3));
  EXPECT_EQ(planner.totals().skipped_runs, 1u);
  EXPECT_TRUE(sink.ticks.empty());
  ASSERT_EQ(sink.warnings.size(), 1u);
  EXPECT_NE(sink.warnings[0].message.find("skipped"), std::string::npos);
}

TEST(Program, PointOutsideWorkspaceNamesTheLine) {
  Collect sink;
  ProgramPlanner planner(settings_for(20), make_machine(default_config().machine), sink);
  try {
    planner.on_run(make_run(RunKind::extrusion, {{0, 0, 0}, {10, 0, 0}, {400, 0, 0}}, 0, 0.1, 40));
    FAIL() << "expected a workspace error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::workspace);
    EXPECT_EQ(e.where().line, 42u);
    EXPECT_EQ(e.where().file, "test.gcode");
  }
}

TEST(Program, RippleIsMeasuredAndTiny) {
  Collect sink;
  ProgramPlanner planner(settings_for(10), make_machine(default_config().machine), sink);
  std::vector<ListedPoint> pts;
  for (int k = 0; k <= 72; ++k)
    pts.push_back(
        {Eigen::Vector3d(20 * std::cos(2 * M_PI * k / 72), 20 * std::sin(2 * M_PI * k / 72), 0),
         static_cast<std::size_t>(k + 1)});
  planner.plan_points(pts);
  ASSERT_EQ(sink.runs.size(), 1u);
  EXPECT_GT(sink.runs[0].cruise_ticks, 1000u);
  EXPECT_LT(sink.runs[0].ripple, 1e-6);
  EXPECT_TRUE(sink.runs[0].scanned);
  EXPECT_GT(sink.runs[0].max_feasible_speed, 10.0);
  // Independent ripple: chord lengths between ticks over cruise, corrected for nothing; blends
  // are long compared with v Ts so chord and arc agree to 1e-6 relative.
  double worst = 0;
  for (std::size_t k = 1; k < sink.ticks.size(); ++k) {
    if (sink.ticks[k - 1].speed != 10.0 || sink.ticks[k].speed != 10.0) continue;
    const double ds = (sink.ticks[k].position - sink.ticks[k - 1].position).norm();
    worst = std::max(worst, std::fabs(ds / (10 * 1e-3) - 1));
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(Program, StrictInfeasibleThrows) {
  Collect sink;
  Config config = default_config();
  config.machine.limits.max_joint_acceleration = 10;
  ProgramSettings s = settings_for(40);
  s.strict = true;
  s.speed_policy = SpeedPolicy::fixed;  // --strict is for the constant-speed policies
  ProgramPlanner planner(s, make_machine(config.machine), sink);
  try {
    planner.on_run(make_run(RunKind::extrusion, {{0, 0, 0}, {30, 0, 0}, {30, 20, 0}}, 0, 0.1, 1));
    FAIL() << "expected infeasible";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::infeasible);
  }
}

// Largest curvature of the parabolic blend of size delta at vertex v between unit directions
// d_in and d_out, by dense sampling of the quadratic Bezier (V - delta d_in, V, V + delta d_out).
double parabola_peak_curvature(const Eigen::Vector3d& v, const Eigen::Vector3d& d_in,
                               const Eigen::Vector3d& d_out, double delta) {
  const Eigen::Vector3d p0 = v - delta * d_in, p1 = v, p2 = v + delta * d_out;
  const Eigen::Vector3d second = 2 * (p0 - 2 * p1 + p2);
  double peak = 0;
  for (int k = 0; k <= 20000; ++k) {
    const double u = k / 20000.0;
    const Eigen::Vector3d first = 2 * (1 - u) * (p1 - p0) + 2 * u * (p2 - p1);
    peak = std::max(peak, first.cross(second).norm() / std::pow(first.norm(), 3));
  }
  return peak;
}

// A Cartesian machine with a low tool acceleration limit and a polyline with a 90 degree corner
// (vertex 1), a 170 degree corner (vertex 2) and an 80 degree corner (vertex 3).
struct SharpCornerCase {
  static constexpr double max_acceleration = 50;  // [mm/s^2]
  std::vector<Eigen::Vector3d> pts;
  Machine machine;
  ProgramSettings settings;
  SharpCornerCase() {
    const double turn = 170 * M_PI / 180;
    const Eigen::Vector3d p2(30, 20, 0);
    const Eigen::Vector3d d_out(-std::sin(turn), std::cos(turn), 0);  // (0, 1) turned by 170 deg
    const Eigen::Vector3d p3 = p2 + 20 * d_out;
    pts = {{0, 0, 0}, {30, 0, 0}, p2, p3, p3 + Eigen::Vector3d(-20, 0, 0)};
    Config config = default_config();
    config.machine.kinematics = Kinematics::cartesian;
    config.machine.limits.max_acceleration = max_acceleration;
    config.machine.limits.max_speed = 300;
    machine = make_machine(config.machine);
    settings = settings_for(20);
    settings.motion.acceleration = 20;  // ramps below the tool limit
    settings.speed_policy = SpeedPolicy::max_feasible;
  }
  // Own max constant speed of the blend at vertex j: v^2 kappa_peak = max_acceleration.
  double corner_speed(std::size_t j) const {
    const Eigen::Vector3d d_in = (pts[j] - pts[j - 1]).normalized();
    const Eigen::Vector3d d_out = (pts[j + 1] - pts[j]).normalized();
    return std::sqrt(max_acceleration / parabola_peak_curvature(pts[j], d_in, d_out, 1.0));
  }
};

double closest_distance(const std::vector<TickRecord>& ticks, const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const TickRecord& r : ticks) d = std::min(d, (r.position - p).norm());
  return d;
}

TEST(Program, CornerTooSlowForAnyUsefulSpeedBecomesAnExactStop) {
  const SharpCornerCase c;
  const double slow = c.corner_speed(2);
  ASSERT_LT(slow, c.settings.min_corner_speed);  // the 170 degree corner is below the floor
  ASSERT_GT(c.corner_speed(1), 5.0);             // the others are not
  ASSERT_GT(c.corner_speed(3), 5.0);
  Collect sink;
  ProgramPlanner planner(c.settings, c.machine, sink);
  const double per_mm = 0.04;
  const steadyfeed::Run run = make_run(RunKind::extrusion, c.pts, 1.0, per_mm, 20);
  planner.on_run(steadyfeed::Run(run));
  ASSERT_EQ(sink.runs.size(), 1u);
  const RunStats& stats = sink.runs[0];
  check_stream(sink.ticks, 1e-3, 20);
  EXPECT_EQ(stats.slow_corners, 1u);
  EXPECT_EQ(stats.stops, 1u);
  EXPECT_EQ(stats.paths, 2u);
  EXPECT_EQ(stats.blended, 2u);
  EXPECT_EQ(stats.limit_exceeded_ticks, 0u);
  EXPECT_TRUE(stats.feasible);

  // A tick at rest exactly on the vertex, inside the stream, with the vertex's E.
  std::size_t at_rest = 0;
  for (std::size_t k = 1; k + 1 < sink.ticks.size(); ++k) {
    const TickRecord& r = sink.ticks[k];
    if (r.speed == 0 && (r.position - c.pts[2]).norm() <= 1e-9) {
      ++at_rest;
      EXPECT_NEAR(r.e, run.vertices[2].e, 1e-12);
    }
  }
  EXPECT_GE(at_rest, 1u);
  EXPECT_LE(closest_distance(sink.ticks, c.pts[2]), 1e-9);  // no deviation at the stop
  EXPECT_GT(closest_distance(sink.ticks, c.pts[1]), 0.1);   // the other corners stay blended
  EXPECT_GT(closest_distance(sink.ticks, c.pts[3]), 0.1);

  // The run's speed is no longer held down by the slow corner; the 90 and 80 degree corners
  // bound it now.
  EXPECT_GT(stats.speed_used, 5 * slow);
  EXPECT_GT(stats.speed_used, c.settings.min_corner_speed);
  EXPECT_LE(stats.speed_used, std::min(c.corner_speed(1), c.corner_speed(3)) * (1 + 1e-6));
  EXPECT_GT(stats.peak_speed, 5 * slow);

  // e follows polyline arc length across the split and ends on the last vertex's E; s counts on.
  EXPECT_DOUBLE_EQ(sink.ticks.front().e, 1.0);
  EXPECT_NEAR(sink.ticks.back().e, run.vertices.back().e, 1e-12);
  for (std::size_t k = 1; k < sink.ticks.size(); ++k) {
    EXPECT_GE(sink.ticks[k].e, sink.ticks[k - 1].e) << k;
    EXPECT_GE(sink.ticks[k].s, sink.ticks[k - 1].s) << k;
  }

  // The stop is reported with its G-code line and position.
  bool reported = false;
  for (const Warning& w : sink.warnings) {
    if (w.line == run.vertices[2].line && w.message.find("exact stop") != std::string::npos &&
        w.message.find("(30, 20, 0)") != std::string::npos)
      reported = true;
  }
  EXPECT_TRUE(reported);
}

TEST(Program, CornerFloorOfZeroInsertsNoStop) {
  SharpCornerCase c;
  c.settings.min_corner_speed = 0;
  const double slow = c.corner_speed(2);
  Collect sink;
  ProgramPlanner planner(c.settings, c.machine, sink);
  planner.on_run(make_run(RunKind::extrusion, c.pts, 0.0, 0.04, 20));
  ASSERT_EQ(sink.runs.size(), 1u);
  const RunStats& stats = sink.runs[0];
  check_stream(sink.ticks, 1e-3, 20);
  EXPECT_EQ(stats.slow_corners, 0u);
  EXPECT_EQ(stats.stops, 0u);
  EXPECT_EQ(stats.paths, 1u);
  EXPECT_EQ(stats.blended, 3u);
  // The sharp corner is blended: the path passes it at the blend's deviation, never at rest.
  const double theta = 170 * M_PI / 180;
  EXPECT_NEAR(closest_distance(sink.ticks, c.pts[2]), std::sin(theta / 2) / 2, 1e-3);
  for (std::size_t k = 1; k + 1 < sink.ticks.size(); ++k) EXPECT_GT(sink.ticks[k].speed, 0.0) << k;
  // The whole run is held down to the slow corner's speed.
  EXPECT_LE(stats.speed_used, slow * (1 + 1e-6));
}

// A G-code file whose first layer runs at F720 (12 mm/s) and the second at F3600 (60 mm/s),
// on a Cartesian machine: each layer at its own feed, never above it; the e_rate column is
// de/dt, checked against central differences of the e column.
TEST(Program, FirstLayerSlowerThanTheRest) {
  Config config = default_config();
  config.machine.kinematics = Kinematics::cartesian;
  ProgramSettings settings = program_settings(config, "layers.gcode");
  Collect sink;
  ProgramPlanner planner(settings, make_machine(config.machine), sink);
  std::istringstream in(
      "M83\nG0 X0 Y0 Z0.2 F6000\nG1 X40 Y0 E1.6 F720\nG1 X40 Y40 E1.6\nG1 X0 Y40 E1.6\n"
      "G0 X0 Y0 Z0.4\nG1 X40 Y0 E1.6 F3600\nG1 X40 Y40 E1.6\nG1 X0 Y40 E1.6\n");
  GcodeReader reader(parse_options(config));
  reader.read(in, "layers.gcode", planner);
  double first = 0, second = 0;
  for (const TickRecord& r : sink.ticks) {
    if (r.kind != RunKind::extrusion) continue;
    (r.position.z() < 0.3 ? first : second) =
        std::max(r.position.z() < 0.3 ? first : second, r.speed);
  }
  EXPECT_NEAR(first, 12.0, 1e-9);
  EXPECT_NEAR(second, 60.0, 1e-9);
  for (const RunStats& run : sink.runs) {
    if (run.kind != RunKind::extrusion) continue;
    EXPECT_GT(run.at_feed_length, 0.8 * run.length);
    EXPECT_EQ(run.limit_exceeded_ticks, 0u);
  }
  // 0.04 mm of E per mm of path on the lines: de/dt = 0.04 v there.
  std::size_t checked = 0;
  for (std::size_t k = 1; k + 1 < sink.ticks.size(); ++k) {
    const TickRecord &a = sink.ticks[k - 1], &b = sink.ticks[k], &c = sink.ticks[k + 1];
    if (a.run != c.run || a.speed != b.speed || b.speed != c.speed || b.speed == 0) continue;
    if (b.kind != RunKind::extrusion) continue;
    const double de_dt = (c.e - a.e) / (2 * settings.motion.servo_period);
    if (std::fabs(de_dt - 0.04 * b.speed) > 1e-9) continue;  // on a blend e follows the chord
    EXPECT_NEAR(b.e_rate, de_dt, 1e-9 * b.speed) << k;
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
}

TEST(SetpointWriter, CsvRowsReadBackExactly) {
  TickRecord r;
  r.t = 0.1 + 0.2;
  r.s = 1.0 / 3.0;
  r.position = {M_PI, -1e-300, 123456.789};
  r.speed = 5e-5;
  r.joints = {226.88102609076856, std::nextafter(1.0, 2.0), -0.0};
  r.e = 2.5;
  r.e_rate = -1.0 / 7.0;
  r.run = 12345678901ull;
  char row[max_csv_row];
  const std::size_t n = format_csv_row(r, row);
  ASSERT_EQ(row[n - 1], '\n');
  const double expected[11] = {
      r.t,     r.s,          r.position.x(), r.position.y(), r.position.z(),
      r.speed, r.joints.x(), r.joints.y(),   r.joints.z(),   r.e,
      r.e_rate};
  const char* p = row;
  for (double want : expected) {
    char* end = nullptr;
    const double got = std::strtod(p, &end);
    EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0)
        << std::string(p, static_cast<std::size_t>(end - p));
    ASSERT_EQ(*end, ',');
    p = end + 1;
  }
  EXPECT_EQ(std::strtoull(p, nullptr, 10), r.run);
}

TEST(SetpointWriter, BinaryHeaderLayout) {
  const std::string h = binary_header();
  ASSERT_EQ(h.size() % 8, 0u);
  EXPECT_EQ(h.substr(0, 8), "SFDSETPT");
  auto le32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(h[at + i])) << (8 * i);
    return v;
  };
  EXPECT_EQ(le32(8), 1u);
  EXPECT_EQ(le32(12), 12u);
  EXPECT_EQ(le32(16), h.size());
  EXPECT_EQ(h.substr(20, 34), std::string("t\0s\0x\0y\0z\0v\0q1\0q2\0q3\0e\0e_rate\0run\0", 34));
}

TEST(SetpointWriter, FullDiskIsAnError) {
  FileOutput out("/dev/full");
  std::string big(1 << 20, 'x');
  EXPECT_THROW(
      {
        out.write(big.data(), big.size());
        out.close();
      },
      OutputError);
}

TEST(SetpointWriter, MissingDirectoryIsAnError) {
  EXPECT_THROW(FileOutput("/nonexistent-dir-steadyfeed/x.csv"), OutputError);
}

}  // namespace

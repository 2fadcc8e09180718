// Long runs planned through a moving window (ProgramSettings::window_vertices) against the same
// runs planned whole, window_vertices = 0: the same setpoints tick by tick and the same run
// statistics, on a vase-mode helix, on near-reversals inside windows and on slicer files; and
// the G-code reader's pieces of a long run, which join to the run read whole.
#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <vector>

#include "helix.hpp"
#include "steadyfeed/io/gcode.hpp"
#include "steadyfeed/io/point_list.hpp"
#include "steadyfeed/io/program.hpp"
#include "steadyfeed/plan/error.hpp"

namespace {

using namespace steadyfeed;

// What a tick must reproduce.
struct Tick {
  double t, s, speed, e;
  Eigen::Vector3d position, joints;
  std::uint64_t run;
};

struct Keep final : TickSink {
  std::vector<Tick> ticks;
  std::vector<RunStats> runs;
  std::size_t warnings = 0;
  void on_tick(const TickRecord& r) override {
    ticks.push_back({r.t, r.s, r.speed, r.e, r.position, r.joints, r.run});
  }
  void on_run(const RunStats& s) override { runs.push_back(s); }
  void on_warning(const Warning&) override { ++warnings; }
};

// Moves every run by `offset` on its way to `next`, as planner_cli --translate does.
struct Translate final : RunSink {
  RunSink* next;
  Eigen::Vector3d offset;
  Translate(RunSink& n, Eigen::Vector3d o) : next(&n), offset(std::move(o)) {}
  void on_run(Run&& run) override {
    for (RunVertex& v : run.vertices) v.position += offset;
    next->on_run(std::move(run));
  }
  void on_warning(const Warning& w) override { next->on_warning(w); }
};

std::vector<ListedPoint> helix(std::size_t n) {
  std::vector<ListedPoint> points;
  for (std::size_t i = 0; i < n; ++i) points.push_back(test::helix_point(i));
  return points;
}

Keep plan_points(const Config& config, std::size_t window, const std::vector<ListedPoint>& pts) {
  ProgramSettings settings = program_settings(config, "helix.xyz");
  settings.window_vertices = window;
  Keep keep;
  ProgramPlanner planner(settings, make_machine(config.machine), keep);
  planner.plan_points(pts);
  return keep;
}

// The first `lines` lines of a corpus file, planned with `window` (reader pieces included).
Keep plan_gcode(const Config& config, std::size_t window, const std::string& text,
                const Eigen::Vector3d& offset) {
  Config c = config;
  c.planner.window_vertices = window;
  Keep keep;
  ProgramPlanner planner(program_settings(c, "part.gcode"), make_machine(c.machine), keep);
  Translate moved(planner, offset);
  GcodeReader reader(parse_options(c));
  std::istringstream in(text);
  reader.read(in, "part.gcode", moved);
  return keep;
}

std::string corpus_head(const std::string& name, std::size_t lines) {
  std::ifstream in(std::string(STEADYFEED_CORPUS_DIR) + "/" + name);
  EXPECT_TRUE(in) << name;
  std::string text, line;
  for (std::size_t i = 0; i < lines && std::getline(in, line); ++i) text += line + "\n";
  return text;
}

// Largest difference of a tick field over the whole stream, and where.
struct Worst {
  double diff = 0;
  std::size_t tick = 0;
  void add(double d, std::size_t k) {
    if (!(d <= diff)) diff = d, tick = k;  // a NaN is the worst
  }
};

// Setpoints within `tol` [mm] of the whole run's, but in at most `loose_runs` runs, which stay
// within 1e-5 mm: where a ramp breaks a limit, run_speed_plan.hpp lowers that stretch's
// acceleration over rounds of planning and checking, and the value it settles on depends on the
// profile of the round that found the break, which a window sees differently.
void expect_same_stream(const Keep& whole, const Keep& windowed, double tol,
                        std::size_t loose_runs = 0) {
  ASSERT_EQ(whole.ticks.size(), windowed.ticks.size());
  Worst position, joints, s, e, speed;
  std::size_t loose = 0;
  double run_worst = 0;
  for (std::size_t k = 0; k < whole.ticks.size(); ++k) {
    const Tick &a = whole.ticks[k], &b = windowed.ticks[k];
    ASSERT_EQ(a.t, b.t) << k;
    ASSERT_EQ(a.run, b.run) << k;
    const double d =
        std::max((a.position - b.position).norm(), (a.joints - b.joints).cwiseAbs().maxCoeff());
    run_worst = std::max(run_worst, d);
    if (k + 1 == whole.ticks.size() || whole.ticks[k + 1].run != a.run) {
      if (run_worst > tol) ++loose;
      run_worst = 0;
    }
    position.add((a.position - b.position).norm(), k);
    joints.add((a.joints - b.joints).cwiseAbs().maxCoeff(), k);
    s.add(std::fabs(a.s - b.s) / std::max(1.0, std::fabs(a.s)), k);
    e.add(std::fabs(a.e - b.e) / std::max(1.0, std::fabs(a.e)), k);
    speed.add(std::fabs(a.speed - b.speed), k);
  }
  EXPECT_LE(loose, loose_runs);
  const double bound = loose_runs > 0 ? 1e-5 : tol;
  EXPECT_LE(position.diff, bound) << "tick " << position.tick;
  EXPECT_LE(joints.diff, bound) << "tick " << joints.tick;
  EXPECT_LE(s.diff, loose_runs > 0 ? bound : 1e-12) << "tick " << s.tick;
  EXPECT_LE(e.diff, loose_runs > 0 ? bound : 1e-12) << "tick " << e.tick;
  EXPECT_LE(speed.diff, 1e3 * bound) << "tick " << speed.tick;
}

// The same statistics; `tol` [mm/s, mm/s^2] for the joint peaks, which loose runs move.
void expect_same_runs(const Keep& whole, const Keep& windowed, double tol = 1e-9) {
  ASSERT_EQ(whole.runs.size(), windowed.runs.size());
  EXPECT_EQ(whole.warnings, windowed.warnings);
  for (std::size_t i = 0; i < whole.runs.size(); ++i) {
    const RunStats &a = whole.runs[i], &b = windowed.runs[i];
    SCOPED_TRACE("run " + std::to_string(i));
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(a.paths, b.paths);
    EXPECT_EQ(a.ticks, b.ticks);
    EXPECT_EQ(a.blended, b.blended);
    EXPECT_EQ(a.capped, b.capped);
    EXPECT_EQ(a.stops, b.stops);
    EXPECT_EQ(a.cruise_ticks, b.cruise_ticks);
    EXPECT_EQ(a.limit_exceeded_ticks, b.limit_exceeded_ticks);
    EXPECT_EQ(a.dips.size(), b.dips.size());
    EXPECT_EQ(a.dip_count, b.dip_count);
    EXPECT_EQ(a.first_line, b.first_line);
    EXPECT_EQ(a.last_line, b.last_line);
    EXPECT_EQ(a.max_deviation, b.max_deviation);
    EXPECT_NEAR(a.ripple, b.ripple, 1e-9);
    EXPECT_NEAR(a.length, b.length, 1e-9 * std::max(1.0, a.length));
    EXPECT_NEAR(a.polyline_length, b.polyline_length, 1e-12 * std::max(1.0, a.length));
    EXPECT_NEAR(a.at_feed_length, b.at_feed_length, tol * std::max(1.0, a.length));
    EXPECT_EQ(a.speed, b.speed);
    EXPECT_EQ(a.speed_used, b.speed_used);
    EXPECT_EQ(a.max_feasible_speed, b.max_feasible_speed);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.peak_joint_velocity[j], b.peak_joint_velocity[j], tol);
      EXPECT_NEAR(a.peak_joint_acceleration[j], b.peak_joint_acceleration[j], 1e3 * tol);
    }
  }
}

// `pts` planned with each of `windows` against the whole run.
void expect_windows_match(const Config& config, const std::vector<ListedPoint>& pts,
                          std::initializer_list<std::size_t> windows) {
  const Keep whole = plan_points(config, 0, pts);
  ASSERT_EQ(whole.runs.size(), 1u);
  for (const std::size_t window : windows) {
    SCOPED_TRACE("window " + std::to_string(window));
    const Keep windowed = plan_points(config, window, pts);
    expect_same_stream(whole, windowed, 1e-9);
    expect_same_runs(whole, windowed);
  }
}

TEST(ProgramWindow, HelixEqualsTheWholeRunOnADelta) {
  Config config = default_config();
  config.planner.motion.speed = 40;
  config.planner.speed_overrides_feed = true;
  expect_windows_match(config, helix(3000), {16, 100, 1024});
}

TEST(ProgramWindow, HelixEqualsTheWholeRunOnACartesianMachine) {
  Config config = default_config();
  config.machine.kinematics = Kinematics::cartesian;
  config.planner.motion.speed = 200;
  config.planner.speed_overrides_feed = true;
  expect_windows_match(config, helix(2000), {64});
}

// Near-reversals split a run into paths from rest to rest; windows begin at those stops.
TEST(ProgramWindow, ReversalsInsideWindowsEqualTheWholeRun) {
  Config config = default_config();
  config.planner.motion.speed = 60;
  config.planner.speed_overrides_feed = true;
  std::vector<ListedPoint> pts;  // legs of 30 vertices, each back along the last
  for (std::size_t leg = 0, line = 1; leg < 20; ++leg) {
    for (std::size_t i = leg == 0 ? 0 : 1; i < 30; ++i) {
      const double x = leg % 2 == 0 ? static_cast<double>(i) : 29.0 - static_cast<double>(i);
      const double y = 0.5 * std::sin(0.4 * x) + 0.01 * static_cast<double>(leg * 30 + i);
      pts.push_back({{x - 15, y, 1.0}, line++});
    }
  }
  ASSERT_GT(plan_points(config, 0, pts).runs[0].stops, 5u);
  expect_windows_match(config, pts, {16, 40, 128});
}

// Points that build no path: a long stretch of one repeated point inside a run (merged, as
// in the whole run), and a long run of nothing but one point (skipped with the whole run's
// warning; a point list of it is an error).
TEST(ProgramWindow, RepeatedPointsAsInTheWholeRun) {
  Config config = default_config();
  config.planner.motion.speed = 40;
  config.planner.speed_overrides_feed = true;
  std::vector<ListedPoint> pts = helix(300);
  for (std::size_t i = 0; i < 700; ++i) pts.push_back({pts.back().position, pts.size() + 1});
  for (std::size_t i = 300; i < 600; ++i)
    pts.push_back({test::helix_point(i).position, pts.size() + 1});
  expect_windows_match(config, pts, {16, 64});

  const std::vector<ListedPoint> same(3000, ListedPoint{{1, 2, 3}, 1});
  for (const std::size_t window : {0, 64}) {
    ProgramSettings settings = program_settings(config, "same.xyz");
    settings.window_vertices = window;
    Keep keep;
    ProgramPlanner planner(settings, make_machine(config.machine), keep);
    EXPECT_THROW(
        {
          for (std::size_t from = 0; from < same.size(); from += 500)
            planner.plan_points({same.begin() + from, same.begin() + from + 500},
                                from + 500 < same.size());
        },
        Error);
    EXPECT_EQ(planner.totals().skipped_runs, 1u);
    EXPECT_EQ(planner.totals().runs, 0u);
    EXPECT_EQ(keep.warnings, 1u);
  }
}

// Slicer output: thousands of short runs, tight corners and feeds of their own; windows of 16
// vertices hand over inside nearly every perimeter.
TEST(ProgramWindow, SlicerFilesEqualTheWholeRun) {
  struct Case {
    const char* file;
    std::size_t lines;
    Eigen::Vector3d offset;
  };
#if defined(__SANITIZE_ADDRESS__)
  constexpr std::size_t scale = 4;  // a quarter under the sanitizers, whose run is timed
#else
  constexpr std::size_t scale = 1;
#endif
  const Case cases[] = {
      {"slicer/gcode-preview/benchy.gcode", 30000 / scale, {-90, -90, 0}},
      {"slicer/OctoPrint/bp_case.gcode", 20000 / scale, {-64, -59, 0}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string text = corpus_head(c.file, c.lines);
    const Keep whole = plan_gcode(default_config(), 0, text, c.offset);
    ASSERT_GT(whole.runs.size(), 1000u / scale);
    const Keep windowed = plan_gcode(default_config(), 16, text, c.offset);
    // One run in a thousand may settle on another lowered acceleration (expect_same_stream).
    expect_same_stream(whole, windowed, 1e-9, whole.runs.size() / 1000);
    expect_same_runs(whole, windowed, 1e-3);
    std::uint64_t over = 0;
    for (const RunStats& r : windowed.runs) over += r.limit_exceeded_ticks;
    EXPECT_EQ(over, 0u);
  }
}

// Setpoints leave while the run is still coming in: the reader's pieces are planned as they
// arrive, and the first ticks are out long before the last piece.
TEST(ProgramWindow, SetpointsLeaveBeforeTheRunEnds) {
  Config config = default_config();
  config.planner.motion.speed = 40;
  config.planner.speed_overrides_feed = true;
  ProgramSettings settings = program_settings(config, "helix.xyz");
  settings.window_vertices = 64;
  Keep keep;
  ProgramPlanner planner(settings, make_machine(config.machine), keep);
  const std::vector<ListedPoint> pts = helix(2000);
  std::size_t ticks_before_last_piece = 0;
  for (std::size_t from = 0; from + 1 < pts.size(); from += 63) {
    steadyfeed::Run piece;
    piece.kind = RunKind::extrusion;
    for (std::size_t i = from; i < std::min(from + 64, pts.size()); ++i) {
      RunVertex v;
      v.position = pts[i].position;
      v.line = pts[i].line;
      v.feed = 40;
      v.feed_given = true;
      piece.vertices.push_back(v);
    }
    piece.continues = from + 64 < pts.size();
    if (!piece.continues) ticks_before_last_piece = keep.ticks.size();
    planner.on_run(std::move(piece));
  }
  ASSERT_EQ(keep.runs.size(), 1u);
  EXPECT_EQ(keep.runs[0].vertices, pts.size());
  EXPECT_GT(ticks_before_last_piece, keep.ticks.size() * 9 / 10);
  const Keep whole = plan_points(config, 0, pts);
  expect_same_stream(whole, keep, 1e-9);
}

// Counts ticks and samples the heap in use every 1000 ticks (glibc's mallinfo2) [bytes].
struct HeapSampler final : TickSink {
  std::uint64_t ticks = 0;
  std::size_t peak = 0;
  void on_tick(const TickRecord&) override {
    if (ticks++ % 1000 != 0) return;
    const struct mallinfo2 m = mallinfo2();
    peak = std::max(peak, m.uordblks + m.hblkhd);
  }
};

// The heap a helix of n vertices holds while its setpoints stream, pushed in pieces of 256
// points generated as they go, so that nothing but the planner holds the run [bytes].
std::size_t streaming_heap(std::size_t n, std::size_t window) {
  HeapSampler sink;
  ProgramPlanner planner(test::helix_settings(window), make_machine(default_config().machine),
                         sink);
  test::push_helix(planner, n, 256);
  return sink.peak;
}

TEST(ProgramWindow, MemoryDoesNotGrowWithTheRun) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the sanitizer's allocator keeps freed blocks in quarantine";
#endif
  const std::size_t whole_short = streaming_heap(2000, 0), whole_long = streaming_heap(8000, 0);
  if (whole_long == 0) GTEST_SKIP() << "mallinfo2 sees no heap (a sanitizer's allocator)";
  // The measure sees a run held whole: four times the vertices, about four times the heap.
  EXPECT_GT(whole_long, 3 * whole_short);
  const std::size_t short_run = streaming_heap(2000, 256), long_run = streaming_heap(8000, 256);
  EXPECT_LT(long_run, short_run * 12 / 10 + 100000);
  EXPECT_LT(long_run, whole_long / 2);
}

// A meander on a Cartesian machine whose vertex i turns by 40 + 8 (i mod 13) degrees, alternately
// left and right, 8 mm apart: every corner is a dip of its own (the tool reaches the feed on
// each edge), and on an isotropic tool limit its depth grows with the turn alone.
std::vector<ListedPoint> meander(std::size_t corners) {
  std::vector<ListedPoint> points;
  Eigen::Vector3d p(0, 0, 0);
  double heading = 0;
  for (std::size_t i = 0; i <= corners + 1; ++i) {
    points.push_back({p, i + 1});
    if (i > 0) {
      const double turn = (40.0 + 8.0 * static_cast<double>(i % 13)) * M_PI / 180;
      heading += i % 2 ? turn : -turn;
    }
    p += 8 * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
  }
  return points;
}

// A run keeps a bounded record of its dips: the RunStats::max_dips deepest, in path order, while
// dip_count counts every one; the same whole and through a window, whose pieces prune the
// record as it grows.
TEST(ProgramWindow, DipsAreABoundedRecordOfTheDeepest) {
  Config config = default_config();
  config.machine.kinematics = Kinematics::cartesian;
  config.planner.motion.speed = 100;
  config.planner.motion.servo_period = 4e-3;
  constexpr std::size_t corners = 13 * 200;  // 200 corners of each turn
  const std::vector<ListedPoint> pts = meander(corners);
  const Keep whole = plan_points(config, 0, pts), windowed = plan_points(config, 64, pts);
  for (const Keep* k : {&whole, &windowed}) {
    ASSERT_EQ(k->runs.size(), 1u);
    const RunStats& r = k->runs[0];
    EXPECT_EQ(r.dip_count, corners);
    ASSERT_EQ(r.dips.size(), RunStats::max_dips);
    // The 1000 deepest are the 200 corners of each of the five sharpest turns (i mod 13 >= 8).
    for (std::size_t j = 0; j < r.dips.size(); ++j) {
      const std::size_t vertex = r.dips[j].line - 1;
      EXPECT_GE(vertex % 13, 8u) << "dip " << j << " at line " << r.dips[j].line;
      if (j > 0) {
        EXPECT_GT(r.dips[j].line, r.dips[j - 1].line);
      }
    }
    EXPECT_EQ(r.limit_exceeded_ticks, 0u);
  }
  for (std::size_t j = 0; j < RunStats::max_dips; ++j)
    EXPECT_EQ(whole.runs[0].dips[j].line, windowed.runs[0].dips[j].line) << j;
}

// The reader's pieces of a run join to the run read whole.
TEST(GcodePieces, JoinToTheWholeRun) {
  const std::string text = corpus_head("slicer/gcode-preview/benchy.gcode", 30000);
  const auto read = [&](std::size_t chunk) {
    ParseOptions options;
    options.run_chunk_vertices = chunk;
    std::istringstream in(text);
    return read_gcode(in, "benchy.gcode", options);
  };
  const GcodeProgram whole = read(0), pieces = read(7);
  std::vector<steadyfeed::Run> joined;
  bool open = false;
  for (const steadyfeed::Run& piece : pieces.runs) {
    if (open) {
      ASSERT_EQ(joined.back().kind, piece.kind);
      ASSERT_EQ(joined.back().vertices.back().position, piece.vertices.front().position);
      ASSERT_EQ(joined.back().vertices.back().line, piece.vertices.front().line);
      joined.back().vertices.insert(joined.back().vertices.end(), piece.vertices.begin() + 1,
                                    piece.vertices.end());
    } else {
      joined.push_back(piece);
    }
    EXPECT_LE(piece.vertices.size(), 7u);
    open = piece.continues;
  }
  EXPECT_FALSE(open);
  ASSERT_EQ(joined.size(), whole.runs.size());
  EXPECT_GT(pieces.runs.size(), 2 * whole.runs.size());
  for (std::size_t i = 0; i < joined.size(); ++i) {
    const std::vector<RunVertex>&a = whole.runs[i].vertices, &b = joined[i].vertices;
    ASSERT_EQ(a.size(), b.size()) << i;
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].position, b[k].position);
      EXPECT_EQ(a[k].e, b[k].e);
      EXPECT_EQ(a[k].feed, b[k].feed);
      EXPECT_EQ(a[k].line, b[k].line);
    }
  }
  EXPECT_EQ(whole.summary.runs, pieces.summary.runs);
  EXPECT_EQ(whole.summary.vertices, pieces.summary.vertices);
}

// A point list read in pieces gives the points read whole, in pieces of the size asked for.
TEST(PointListPieces, JoinToTheWholeList) {
  std::string text = "# a helix\n\n";
  for (std::size_t i = 0; i < 20; ++i)
    text += std::to_string(i) + ", " + std::to_string(0.5 * i) + "\t+1e-1  # point\n";
  std::istringstream whole_in(text), pieces_in(text);
  const std::vector<ListedPoint> whole = read_point_list(whole_in, "list.xyz");
  ASSERT_EQ(whole.size(), 20u);
  std::vector<ListedPoint> joined;
  std::vector<bool> more;
  read_point_list(pieces_in, "list.xyz", 6, [&](std::vector<ListedPoint>& points, bool m) {
    EXPECT_LE(points.size(), 6u);
    joined.insert(joined.end(), points.begin(), points.end());
    more.push_back(m);
  });
  EXPECT_EQ(more, (std::vector<bool>{true, true, true, false}));
  ASSERT_EQ(joined.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(joined[i].position, whole[i].position);
    EXPECT_EQ(joined[i].line, whole[i].line);
  }
  EXPECT_EQ(whole[0].line, 3u);
  EXPECT_EQ(whole[19].position, Eigen::Vector3d(19, 9.5, 0.1));
}

// A bad line stops the reading there, after the pieces before it.
TEST(PointListPieces, BadLineNamesItsLine) {
  std::istringstream in("0 0 0\n1 0 0\n2 0 0\n3 0 0\n4 x 0\n5 0 0\n");
  std::size_t handed = 0;
  try {
    read_point_list(in, "list.xyz", 2,
                    [&](std::vector<ListedPoint>& p, bool) { handed += p.size(); });
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.where().line, 5u);
    EXPECT_EQ(e.where().column, 3u);
  }
  EXPECT_EQ(handed, 2u);  // the first piece; the second (points 3 and 4) was still open
}

}  // namespace

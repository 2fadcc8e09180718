// The degenerate-geometry battery and a seeded random sweep: every case is built and stepped in
// both modes, and every setpoint is checked for the invariants a controller relies on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>

#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
using Eigen::Vector3d;

// Steps every run of `set` and checks: finite setpoints, speed never above cruise (1e-9
// relative), start and end exactly at the run's ends at rest, time advancing by one period.
void expect_steps_cleanly(const PathSet& set, const MotionSettings& m) {
  for (const Path& run : set.runs) {
    for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
      Stepper stepper(run, m, mode);
      Setpoint sp;
      std::int64_t k = 0;
      bool first = true;
      while (!stepper.done()) {
        ASSERT_FALSE(is_error(stepper.step(sp)));
        ASSERT_TRUE(sp.position.allFinite() && sp.velocity.allFinite() &&
                    sp.acceleration.allFinite() && std::isfinite(sp.s));
        ASSERT_LE(sp.speed, m.speed * (1 + 1e-9));
        ASSERT_EQ(sp.tick, k++);
        if (first) {
          ASSERT_EQ(sp.position, run.start_point());
          first = false;
        }
      }
      EXPECT_EQ(sp.position, run.end_point());
      EXPECT_EQ(sp.speed, 0.0);
    }
  }
}

PathSettings blend(BlendShape shape, BlendSizing sizing, double size, double weight = 2.0) {
  PathSettings s;
  s.blend = {shape, sizing, size, weight};
  return s;
}

const MotionSettings motion{20.0, 500.0, 1e-3};

TEST(Degenerate, DuplicatePointsAreMerged) {
  const PathSet set = build_paths({{0, 0, 0}, {0, 0, 0}, {5, 0, 0}, {5, 0, 0}, {5, 5, 0}},
                                  blend(BlendShape::parabola, BlendSizing::delta, 1));
  EXPECT_EQ(set.diagnostics.merged_points, 2u);
  EXPECT_EQ(set.diagnostics.blended, 1u);
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, TwoPointPathIsOneLine) {
  const PathSet set = build_paths({{1, 2, 3}, {4, 6, 3}}, PathSettings{});
  ASSERT_EQ(set.runs.size(), 1u);
  ASSERT_EQ(set.runs[0].size(), 1u);
  EXPECT_DOUBLE_EQ(set.runs[0].length(), 5.0);
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, LongCollinearRunStaysStraight) {
  std::vector<Vector3d> pts;
  for (int k = 0; k <= 1000; ++k) pts.emplace_back(0.1 * k, 0.05 * k, 0);
  const PathSet set = build_paths(pts, PathSettings{});
  EXPECT_EQ(set.diagnostics.blended, 0u);
  EXPECT_NEAR(set.runs[0].length(), std::sqrt(0.01 + 0.0025) * 1000, 1e-9);
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, NearReversalsBecomeStops) {
  const PathSet set =
      build_paths({{0, 0, 0}, {10, 0, 0}, {0, 0.1, 0}, {10, 0.2, 0}}, PathSettings{});
  EXPECT_EQ(set.diagnostics.stops, 2u);
  EXPECT_EQ(set.runs.size(), 3u);
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, NanometreEdges) {
  std::vector<Vector3d> pts{{0, 0, 0}};
  for (int k = 1; k <= 50; ++k)
    pts.emplace_back(pts.back() + Vector3d(1e-9 * (k % 2 + 1.5), 1e-9 * (k % 3), 0));
  pts.emplace_back(5, 0, 0);
  const PathSet set = build_paths(pts, blend(BlendShape::parabola, BlendSizing::tolerance, 0.01));
  for (const Path& run : set.runs) EXPECT_TRUE(std::isfinite(run.length()));
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, MegametreCoordinates) {
  const Vector3d o(1e6, -1e6, 1e6);
  const PathSet set =
      build_paths({o, o + Vector3d(30, 0, 0), o + Vector3d(30, 20, 0), o + Vector3d(60, 20, 0)},
                  blend(BlendShape::parabola, BlendSizing::delta, 1));
  EXPECT_EQ(set.diagnostics.blended, 2u);
  // The blend still honours its deviation at this magnitude (rounding ~1e-10 mm).
  EXPECT_NEAR(set.diagnostics.max_deviation, 0.5 * std::sin(M_PI / 4), 1e-9);
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, DeltaLargerThanEveryEdgeIsCapped) {
  const PathSet set = build_paths({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}},
                                  blend(BlendShape::parabola, BlendSizing::delta, 100));
  EXPECT_EQ(set.diagnostics.capped, 2u);
  for (const CornerReport& c : set.runs[0].corners()) EXPECT_DOUBLE_EQ(c.delta, 0.5);
  expect_steps_cleanly(set, motion);
}

TEST(Degenerate, RationalWeightZeroAndHuge) {
  for (double w : {0.0, 1e6}) {
    const PathSet set = build_paths({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}},
                                    blend(BlendShape::rational, BlendSizing::delta, 1, w));
    const CornerReport& c = set.runs[0].corners()[0];
    // Deviation delta sin(theta/2) / (1 + w): the chord for w = 0, nearly the corner for 1e6.
    EXPECT_NEAR(c.deviation, std::sin(M_PI / 4) / (1 + w), 1e-12);
    // Between the chord (sqrt 2) and the two half-edges (2).
    EXPECT_GE(set.runs[0].segment(1).length, std::sqrt(2.0) - 1e-12);
    EXPECT_LE(set.runs[0].segment(1).length, 2.0 + 1e-12);
    expect_steps_cleanly(set, motion);
  }
  // 1e12 is beyond what can be followed or measured: a clean configuration error.
  try {
    build_paths({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}},
                blend(BlendShape::rational, BlendSizing::delta, 1, 1e12));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::config);
    EXPECT_NE(std::string(e.what()).find("weight"), std::string::npos);
  }
}

TEST(Degenerate, NonPositiveSettingsAreRejected) {
  const PathSet set = build_paths(test::four_points(), PathSettings{});
  for (double bad : {0.0, -1.0}) {
    EXPECT_EQ(Stepper(set.runs[0], {bad, 100, 1e-3}).status(), TickStatus::invalid_speed);
    EXPECT_EQ(Stepper(set.runs[0], {10, bad, 1e-3}).status(), TickStatus::invalid_acceleration);
    EXPECT_EQ(Stepper(set.runs[0], {10, 100, bad}).status(), TickStatus::invalid_servo_period);
    EXPECT_THROW(
        build_paths(test::four_points(), blend(BlendShape::parabola, BlendSizing::delta, bad)),
        Error);
  }
}

// Random cases per sweep; STEADYFEED_LONG_TESTS multiplies it for long runs.
int sweep_count(int base) {
  const char* env = std::getenv("STEADYFEED_LONG_TESTS");
  return env != nullptr ? base * std::max(1, std::atoi(env)) : base;
}

// What build_paths() must do with an input, decided from the input alone by its documented
// contract: the settings first (blend size > 0 and finite, a rational weight in [0, 1e6],
// merge_distance >= 0 and finite: Error(config)), then the points in order (finite, within
// max_coordinate: Error(input) naming the point), then at least two points left after merging
// each one closer than merge_distance to the last one kept (Error(input)).
struct Outcome {
  bool accepted = true;
  ErrorKind kind = ErrorKind::input;
  std::string names;  // text the error message must contain
};

Outcome expected_outcome(const std::vector<Vector3d>& pts, const PathSettings& s) {
  const auto reject = [](ErrorKind kind, std::string names) {
    return Outcome{false, kind, std::move(names)};
  };
  if (!(std::isfinite(s.blend.size) && s.blend.size > 0))
    return reject(ErrorKind::config, "blend size");
  if (s.blend.shape == BlendShape::rational && !(s.blend.weight >= 0 && s.blend.weight <= 1e6))
    return reject(ErrorKind::config, "weight");
  if (!(std::isfinite(s.merge_distance) && s.merge_distance >= 0))
    return reject(ErrorKind::config, "merge_distance");
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(pts[i](c)) || std::fabs(pts[i](c)) > max_coordinate)
        return reject(ErrorKind::input, "point " + std::to_string(i) + " ");
  std::size_t distinct = 0;
  Vector3d kept;
  for (const Vector3d& p : pts) {
    if (distinct > 0 && (p - kept).norm() <= s.merge_distance) continue;
    kept = p;
    ++distinct;
  }
  if (distinct < 2) return reject(ErrorKind::input, "two distinct points");
  return {};
}

// The ways a sweep case is varied: made invalid, or changed in a way that must be accepted.
enum class Fault {
  one_distinct_point,  // every point a copy of the first, or within merge_distance of it
  non_finite,          // a NaN or infinite coordinate
  beyond_coordinate,   // a coordinate beyond max_coordinate
  bad_size,            // blend size zero, negative, NaN or infinite
  bad_weight,          // rational weight below 0, above 1e6 or NaN
  ignored_weight,      // the same weight on a parabola or circle: ignored, so accepted
  bad_merge_distance,  // negative or NaN
  coarse_merge,        // merge_distance 5 to 80 mm: points merge, sometimes all but one
};
constexpr int fault_count = 8;

// Builds one case and checks it against expected_outcome(): a rejected case must throw that
// ErrorKind with a message naming the problem, an accepted one must build, keep a tolerance
// blend within its tolerance and, when `step`, step cleanly. Returns the set (empty if rejected).
PathSet check_case(const std::vector<Vector3d>& pts, const PathSettings& settings,
                   const MotionSettings& m, bool step, int& accepted, int& rejected) {
  const Outcome expected = expected_outcome(pts, settings);
  if (!expected.accepted) {
    ++rejected;
    try {
      build_paths(pts, settings);
      ADD_FAILURE() << "accepted an input that must be rejected (" << expected.names << ")";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), expected.kind) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected.names), std::string::npos) << e.what();
    }
    return {};
  }
  ++accepted;
  PathSet set;
  try {
    set = build_paths(pts, settings);
  } catch (const Error& e) {
    ADD_FAILURE() << "rejected a valid input: " << e.what();
    return {};
  }
  if (settings.blend.sizing == BlendSizing::tolerance) {
    for (const Path& run : set.runs)
      for (const CornerReport& c : run.corners())
        EXPECT_LE(c.deviation, settings.blend.size + 1e-9);
  }
  if (step) expect_steps_cleanly(set, m);
  return set;
}

// Seeded random polylines and settings, each built and stepped, and beside each a variant with
// one fault (in turn over the kinds above, details from a second generator, so that the cases
// themselves are the same as without variants). build_paths() must do what expected_outcome()
// decides for every one of them.
TEST(Degenerate, RandomSweep) {
  const int count = sweep_count(60);
  std::mt19937 rng(2026), fault_rng(17);
  std::uniform_real_distribution<double> coord(-50, 50), unit(0, 1);
  const auto pick = [&](std::initializer_list<double> values) {
    return *(values.begin() + static_cast<std::size_t>(unit(fault_rng) * values.size()));
  };
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < count; ++trial) {
    std::vector<Vector3d> pts;
    const int n = 2 + static_cast<int>(unit(rng) * 40);
    for (int k = 0; k < n; ++k) {
      if (k > 0 && unit(rng) < 0.1) pts.push_back(pts.back());  // duplicates
      pts.emplace_back(coord(rng), coord(rng), unit(rng) < 0.5 ? 0.0 : coord(rng));
    }
    const auto shape = static_cast<BlendShape>(trial % 3);
    const auto sizing = unit(rng) < 0.5 ? BlendSizing::delta : BlendSizing::tolerance;
    const double size = std::pow(10.0, -3 + 3 * unit(rng));
    const PathSettings settings = blend(shape, sizing, size, 0.2 + 5 * unit(rng));
    const MotionSettings m{1 + 100 * unit(rng), 50 + 5000 * unit(rng), 1e-3};
    SCOPED_TRACE("trial " + std::to_string(trial));
    const PathSet base = check_case(pts, settings, m, true, accepted, rejected);

    const auto fault = static_cast<Fault>(trial % fault_count);
    SCOPED_TRACE("fault " + std::to_string(static_cast<int>(fault)));
    std::vector<Vector3d> bad_pts = pts;
    PathSettings bad = settings;
    const std::size_t victim = static_cast<std::size_t>(unit(fault_rng) * pts.size());
    const int axis = static_cast<int>(unit(fault_rng) * 3);
    switch (fault) {
      case Fault::one_distinct_point:
        for (Vector3d& p : bad_pts) p = pts.front();
        bad_pts.back() += Vector3d(0.5 * bad.merge_distance, 0, 0);
        break;
      case Fault::non_finite:
        bad_pts[victim](axis) = pick({nan, inf, -inf});
        break;
      case Fault::beyond_coordinate:
        bad_pts[victim](axis) = pick({1, -1}) * 2 * max_coordinate;
        break;
      case Fault::bad_size:
        bad.blend.size = pick({0.0, -size, nan, inf});
        break;
      case Fault::bad_weight:
        bad.blend.shape = BlendShape::rational;
        bad.blend.weight = pick({-1.0, 2e6, nan});
        break;
      case Fault::ignored_weight:
        if (bad.blend.shape == BlendShape::rational) bad.blend.shape = BlendShape::parabola;
        bad.blend.weight = pick({-1.0, 2e6, nan});
        break;
      case Fault::bad_merge_distance:
        bad.merge_distance = pick({-1e-9, -1.0, nan});
        break;
      case Fault::coarse_merge:
        bad.merge_distance = 5 + 75 * unit(fault_rng);
        break;
    }
    // A weight on a non-rational blend changes nothing: the same runs as a parabola or circle
    // with its usual weight, so it is compared rather than stepped again.
    const bool same_as_base = fault == Fault::ignored_weight && shape != BlendShape::rational;
    const PathSet variant = check_case(bad_pts, bad, m, !same_as_base, accepted, rejected);
    if (same_as_base) {
      ASSERT_EQ(variant.runs.size(), base.runs.size());
      for (std::size_t r = 0; r < base.runs.size(); ++r) {
        EXPECT_EQ(variant.runs[r].size(), base.runs[r].size());
        EXPECT_EQ(variant.runs[r].length(), base.runs[r].length());
      }
    }
  }
  // Both outcomes occur at the default count: a generator change that lost one would make the
  // sweep vacuous for it.
  EXPECT_GE(accepted, count);
  EXPECT_GE(rejected, count / 2);
  std::printf("RandomSweep: %d cases accepted, %d rejected\n", accepted, rejected);
}

}  // namespace

// The degenerate-geometry battery and a seeded random sweep: every case is built and stepped in
// both modes, and every setpoint is checked for the invariants a controller relies on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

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
        stepper.step(sp);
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
    EXPECT_THROW(Stepper(set.runs[0], {bad, 100, 1e-3}, StepperMode::exact), Error);
    EXPECT_THROW(Stepper(set.runs[0], {10, bad, 1e-3}, StepperMode::exact), Error);
    EXPECT_THROW(Stepper(set.runs[0], {10, 100, bad}, StepperMode::exact), Error);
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

// Seeded random polylines and settings.
TEST(Degenerate, RandomSweep) {
  const int count = sweep_count(60);
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> coord(-50, 50), unit(0, 1);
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
    PathSettings settings = blend(shape, sizing, size, 0.2 + 5 * unit(rng));
    PathSet set;
    try {
      set = build_paths(pts, settings);
    } catch (const Error&) {
      continue;  // fewer than two distinct points: a clean rejection is the expected outcome
    }
    if (sizing == BlendSizing::tolerance) {
      for (const Path& run : set.runs)
        for (const CornerReport& c : run.corners()) ASSERT_LE(c.deviation, size + 1e-9);
    }
    const MotionSettings m{1 + 100 * unit(rng), 50 + 5000 * unit(rng), 1e-3};
    expect_steps_cleanly(set, m);
  }
}

}  // namespace

// The speed choice of a run (speed_choice.hpp): the policies, the slow corners it makes stops, and
// the blends it leaves out, against the full scan.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/plan/binding_samples.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/speed_choice.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

// The fixed policy keeps the asked speed and reports it infeasible; max_feasible stops at the
// corner below the floor and cruises at the next corner's closed-form speed (corner_speeds()
// is checked against the closed form in test_max_speed.cpp); a slow asked speed is kept.
TEST(SpeedChoice, PoliciesLeaveTheSlowCornerOut) {
  const Path path = fx::parabola_path(fx::three_corners(), 0.5);
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, inf};
  std::vector<double> sorted;
  for (const CornerSpeed& c : corner_speeds(path, gantry, lim)) sorted.push_back(c.max.speed);
  ASSERT_EQ(sorted.size(), 3u);
  std::sort(sorted.begin(), sorted.end());
  const double floor = 0.5 * (sorted[0] + sorted[1]);
  const auto stops = slow_corners(path, gantry, lim, floor);

  const SpeedChoice fixed = choose_speed(path, gantry, lim, 1e4, 0.0, SpeedPolicy::fixed, floor);
  EXPECT_EQ(fixed.speed, 1e4);
  EXPECT_FALSE(fixed.feasible);
  EXPECT_EQ(fixed.stop_vertices, stops);
  const SpeedChoice best =
      choose_speed(path, gantry, lim, 1e4, 0.0, SpeedPolicy::max_feasible, floor);
  EXPECT_TRUE(best.lowered);
  EXPECT_TRUE(best.feasible);
  EXPECT_NEAR(best.speed, sorted[1], 1e-9 * sorted[1]);
  const SpeedChoice slow = choose_speed(path, gantry, lim, 1.0, 0.0, SpeedPolicy::max_feasible, 0);
  EXPECT_FALSE(slow.lowered);
  EXPECT_EQ(slow.speed, 1.0);
  EXPECT_THROW(choose_speed(path, gantry, lim, 0.0, 0.0, SpeedPolicy::fixed, 0.0), Error);
}

// With ramps, choose_speed() skips the corner speeds when the whole path's bound already
// reaches the floor; its stops and its speed must still equal slow_corners() and
// max_constant_speed() computed in full, for floors below, among and above the corners' speeds.
TEST(SpeedChoice, WithRampsMatchesTheFullComputation) {
  // A gentle corner 12 mm from the start, which the ramp-up passes below the corner's own speed;
  // a ramp acceleration close to the limit leaves the blend little for its curvature there. A
  // sharper corner (30 degrees) far from both ends, which no ramp reaches.
  const double a = 20 * M_PI / 180, b = 50 * M_PI / 180;
  const Eigen::Vector3d v1(12, 0, 0), v2 = v1 + 40 * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  const std::vector<Eigen::Vector3d> pts = {
      {0, 0, 0}, v1, v2, v2 + 40 * Eigen::Vector3d(std::cos(b), std::sin(b), 0)};
  const Path path = fx::parabola_path(pts, 5.0);
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, inf};
  constexpr double ramp = 990;  // [mm/s^2]
  std::vector<double> corners;
  for (const CornerSpeed& c : corner_speeds(path, gantry, lim)) corners.push_back(c.max.speed);
  ASSERT_EQ(corners.size(), 2u);
  std::sort(corners.begin(), corners.end());
  const double whole = max_constant_speed(path, gantry, lim, ramp).speed;
  ASSERT_LT(whole, corners[0]);  // the ramp binds below every corner's own speed
  for (const double floor : {0.0, 0.5 * whole, whole, 0.5 * (whole + corners[0]),
                             0.5 * (corners[0] + corners[1]), 2 * corners[1]}) {
    const SpeedChoice c =
        choose_speed(path, gantry, lim, 1e4, ramp, SpeedPolicy::max_feasible, floor);
    EXPECT_EQ(c.stop_vertices, slow_corners(path, gantry, lim, floor)) << floor;
    if (c.stop_vertices.empty()) {
      EXPECT_EQ(c.max.speed, whole) << floor;
    }
  }
}

// choose_speed() leaves out the blends of a Cartesian machine that cannot bind; its result must
// still be exactly max_constant_speed()'s over every sample (speed, limit, joint and place), on
// random walks with gentle and sharp corners, with and without ramps, for limits that bind at
// corners, on ramps or on the axes.
TEST(SpeedChoice, PrunedEqualsTheFullScan) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> edge(0.3, 12.0), gentle(2.0, 30.0), sharp(60.0, 150.0),
      pick(0.0, 1.0);
  const Cartesian gantry;
  const std::vector<MachineLimits> limits = {
      {inf, inf, 1000, inf}, {300, 3000, 2000, 400}, {50, 800, inf, inf}, {inf, inf, 5e4, 120}};
  std::size_t pruned = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const std::vector<Eigen::Vector3d> pts = fx::random_walk(
        rng, 60, edge, [&](std::mt19937& r) { return pick(r) < 0.1 ? sharp(r) : gentle(r); });
    const Path path = fx::parabola_path(pts, 0.5);
    const MachineLimits& lim = limits[static_cast<std::size_t>(trial) % limits.size()];
    for (const double ramp : {0.0, 300.0, 1900.0}) {
      if (ramp > lim.max_acceleration) continue;
      const MaxSpeedResult full = max_constant_speed(path, gantry, lim, ramp);
      const SpeedChoice c =
          choose_speed(path, gantry, lim, 1e4, ramp, SpeedPolicy::max_feasible, 0.0);
      EXPECT_EQ(c.max.speed, full.speed) << trial << " " << ramp;
      EXPECT_EQ(c.max.binding, full.binding) << trial << " " << ramp;
      EXPECT_EQ(c.max.joint, full.joint) << trial << " " << ramp;
      EXPECT_EQ(c.max.where.segment, full.where.segment) << trial << " " << ramp;
      EXPECT_EQ(c.max.where.u, full.where.u) << trial << " " << ramp;
      EXPECT_EQ(c.max.where.s, full.where.s) << trial << " " << ramp;
      const ScanSettings scan;
      pruned += path_samples(path, gantry).size() -
                detail::bound_samples(path, gantry, scan, lim, ramp).size();
    }
  }
  EXPECT_GT(pruned, 0u) << "no blend was ever left out: the test would not see a wrong floor";
}

// A blend may leave a Cartesian machine's travel between its sampled ends and middle when its
// vertex lies outside: here x reaches 10.045 mm at u = 0.75 against a limit of 10 mm while
// u = 0, 1/2, 1 are inside. choose_speed() must then sample that blend and report the
// workspace error as the full scan does, even though a sharper corner binds elsewhere.
TEST(SpeedChoice, PrunedStillSeesABlendLeavingTheTravel) {
  const double turn = 110 * M_PI / 180;
  const Eigen::Vector3d v1(10.3, 0, 0);
  const Eigen::Vector3d v2 = v1 + 5 * Eigen::Vector3d(std::cos(turn), std::sin(turn), 0);
  const Eigen::Vector3d v3 = v2 + Eigen::Vector3d(0, 8, 0), v4 = v3 + Eigen::Vector3d(1, -6, 0);
  const Path path = fx::parabola_path({{0, 0, 0}, v1, v2, v3, v4}, 1.0);
  const Cartesian gantry(Eigen::Vector3d::Constant(-100), Eigen::Vector3d(10, 100, 100));
  const MachineLimits lim{inf, inf, 1000, inf};
  ASSERT_EQ(path.segment(1).kind, SegmentKind::parabola);
  EXPECT_LE(path.segment(1).point(0.5).x(), 10.0);
  EXPECT_GT(path.segment(1).point(0.75).x(), 10.0);
  const auto kind_of = [](const auto& call) {
    try {
      call();
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::usage;  // no error at all
  };
  EXPECT_EQ(kind_of([&] { max_constant_speed(path, gantry, lim, 0.0); }), ErrorKind::workspace);
  EXPECT_EQ(kind_of([&] { choose_speed(path, gantry, lim, 10.0, 0.0, SpeedPolicy::fixed, 0.0); }),
            ErrorKind::workspace);
}

}  // namespace

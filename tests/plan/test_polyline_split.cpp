// Splitting a polyline at stop vertices (polyline_split.hpp).

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/polyline_split.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

// Runs split at a stop share that vertex, lose no other, and each rebuilt run keeps every corner
// above the floor that made the stop.
TEST(PolylineSplit, RunsShareTheStopVertexAndKeepTheRest) {
  const std::vector<Eigen::Vector3d> pts = fx::three_corners();
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, inf};
  const Path path = fx::parabola_path(pts, 0.5);
  std::vector<double> speeds;
  for (const CornerSpeed& c : corner_speeds(path, gantry, lim)) speeds.push_back(c.max.speed);
  const double floor = *std::min_element(speeds.begin(), speeds.end()) * 1.001;
  const std::vector<std::size_t> stops = slow_corners(path, gantry, lim, floor);
  ASSERT_EQ(stops.size(), 1u);

  const auto runs = split_at_vertices(pts, stops);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].back(), pts[stops[0]]);
  EXPECT_EQ(runs[1].front(), pts[stops[0]]);
  EXPECT_EQ(runs[0].size() + runs[1].size(), pts.size() + 1);
  for (std::size_t k = 0; k < runs[0].size(); ++k) EXPECT_EQ(runs[0][k], pts[k]);
  for (std::size_t k = 0; k < runs[1].size(); ++k) EXPECT_EQ(runs[1][k], pts[stops[0] + k]);
  for (const auto& run : runs) {
    EXPECT_TRUE(slow_corners(fx::parabola_path(run, 0.5), gantry, lim, floor).empty());
  }
  // The ends of a polyline are stops already: splitting there is a caller's error.
  EXPECT_THROW(split_at_vertices(pts, {0}), Error);
  EXPECT_THROW(split_at_vertices(pts, {pts.size() - 1}), Error);
}

}  // namespace

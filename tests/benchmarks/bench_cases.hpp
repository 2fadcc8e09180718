#pragma once
// The paths every benchmark runs on, shared so that our figures and KDL's use the same cases.

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "stepper_fixtures.hpp"

namespace steadyfeed::bench {

// A planar random walk of `count` vertices, edges 1 to 2 mm, every turn 10 to 90 degrees left
// or right, so that neither we nor KDL split or reject a corner at delta (radius) 0.4 mm.
inline std::vector<Eigen::Vector3d> random_polyline(std::size_t count) {
  std::mt19937_64 rng(20240608);
  std::uniform_real_distribution<double> edge(1.0, 2.0), turn(10.0, 90.0), side(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(count);
  Eigen::Vector3d p(0, 0, 0);
  double heading = 0;
  for (std::size_t k = 0; k < count; ++k) {
    pts.push_back(p);
    const double len = edge(rng);
    p += len * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    heading += (side(rng) < 0.5 ? -1 : 1) * turn(rng) * M_PI / 180;
  }
  return pts;
}

// Vertices of the random polyline of the construction benchmarks.
inline constexpr std::size_t random_vertices = 100000;

// The benchmark cases: 0 four-point, 1 72-gon, 2 spiral, 3 random polyline.
inline std::vector<Eigen::Vector3d> case_points(int which) {
  switch (which) {
    case 0:
      return test::four_points();
    case 1:
      return test::polygon_circle(72, 20);
    case 2:
      return test::spiral(2000, 0.1);
    default:
      return random_polyline(random_vertices);
  }
}

// The fixed delta of each case [mm] (the spiral's is capped to half-edges).
inline constexpr double case_delta[4] = {1.0, 0.45, 0.45, 0.4};
// The case names benchmarks carry, so that scripts can pair ours with KDL's.
inline const char* const case_names[4] = {"four", "circle", "spiral", "random100k"};

}  // namespace steadyfeed::bench

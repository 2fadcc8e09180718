#pragma once
// Paths and limits shared by the tests of the feasibility units (path samples, limit scan,
// speed bounds, speed choice).

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "stepper_fixtures.hpp"

namespace steadyfeed::test {

// No limit on a quantity.
inline constexpr double unlimited = std::numeric_limits<double>::infinity();
// The same, by the short name the tests use [-].
inline constexpr double inf = unlimited;

// The paper's circle: a 72-gon of radius 20 mm with parabolic blends of delta 0.45 mm.
inline Path circle() {
  return parabola_path(polygon_circle(72, 20.0), 0.45);
}

// Three corners of different sharpness, on 10 mm edges.
inline std::vector<Eigen::Vector3d> three_corners() {
  return {{0, 0, 0}, {10, 0, 0}, {20, 1, 0}, {10, 4, 0}, {20, 6, 0}};
}

// A planar walk at z = 0.3 mm of `count` points: each edge drawn from `edge` [mm], each turn
// `turn(rng)` [deg] to the left or right with equal odds.
template <typename Edge, typename Turn>
std::vector<Eigen::Vector3d> random_walk(std::mt19937& rng, int count, Edge& edge, Turn turn) {
  std::uniform_real_distribution<double> pick(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  Eigen::Vector3d p(0, 0, 0.3);
  double heading = 0;
  for (int k = 0; k < count; ++k) {
    pts.push_back(p);
    p += edge(rng) * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    heading += (pick(rng) < 0.5 ? -1 : 1) * turn(rng) * M_PI / 180;
  }
  return pts;
}

}  // namespace steadyfeed::test

#pragma once
// Paths and limits shared by the tests of the feasibility units (path samples, limit scan,
// speed bounds, speed choice).

#include <limits>
#include <vector>

#include "stepper_fixtures.hpp"

namespace steadyfeed::test {

// No limit on a quantity.
constexpr double unlimited = std::numeric_limits<double>::infinity();

// The paper's circle: a 72-gon of radius 20 mm with parabolic blends of delta 0.45 mm.
inline Path circle() {
  return parabola_path(polygon_circle(72, 20.0), 0.45);
}

// Three corners of different sharpness, on 10 mm edges.
inline std::vector<Eigen::Vector3d> three_corners() {
  return {{0, 0, 0}, {10, 0, 0}, {20, 1, 0}, {10, 4, 0}, {20, 6, 0}};
}

}  // namespace steadyfeed::test

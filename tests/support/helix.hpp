#pragma once
// Issue 19's vase-mode spiral, shared by the window tests and benchmarks: radius 30 mm, 200
// vertices a turn, rising 0.02 mm a turn from z = 0.2 mm.

#include <cmath>
#include <cstddef>
#include <vector>

#include "steadyfeed/io/config.hpp"
#include "steadyfeed/io/point_list.hpp"
#include "steadyfeed/io/program.hpp"

namespace steadyfeed::test {

// Vertex i of the spiral, on point-list line i + 1.
inline ListedPoint helix_point(std::size_t i) {
  const double a = 2 * M_PI * static_cast<double>(i) / 200;
  return {{30 * std::cos(a), 30 * std::sin(a), 0.2 + 0.02 * static_cast<double>(i) / 200}, i + 1};
}

// The default configuration at 40 mm/s (as --set planner.speed=40) with `window` vertices.
inline ProgramSettings helix_settings(std::size_t window) {
  Config config = default_config();
  config.planner.motion.speed = 40;
  config.planner.speed_overrides_feed = true;
  ProgramSettings settings = program_settings(config, "helix.xyz");
  settings.window_vertices = window;
  return settings;
}

// Pushes an n-vertex spiral into `planner` in pieces of `piece` points, generated as they go,
// so that nothing but the planner holds the run.
inline void push_helix(ProgramPlanner& planner, std::size_t n, std::size_t piece) {
  std::vector<ListedPoint> points;
  for (std::size_t i = 0; i < n; ++i) {
    points.push_back(helix_point(i));
    if (points.size() == piece || i + 1 == n) {
      planner.plan_points(points, i + 1 < n);
      points.clear();
    }
  }
}

}  // namespace steadyfeed::test

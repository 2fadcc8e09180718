#pragma once
// Splitting a polyline at inner vertices, so that each run built from it stops exactly there
// (the slow corners of max_speed.hpp). Planning time: allocates and throws steadyfeed::Error.

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

// Splits a polyline [mm] at the given inner vertex indices into runs that each end at one of
// them and start again from it, so that build_paths() of each run stops exactly there. Throws
// Error(input) for an index that is not an inner vertex.
//
//   split_at_vertices({a, b, c, d}, {1})  ->  {{a, b}, {b, c, d}}
inline std::vector<std::vector<Eigen::Vector3d>> split_at_vertices(
    const std::vector<Eigen::Vector3d>& points, std::vector<std::size_t> vertices) {
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::vector<std::vector<Eigen::Vector3d>> runs;
  std::size_t from = 0;
  for (std::size_t v : vertices) {
    if (v == 0 || v + 1 >= points.size())
      throw Error(ErrorKind::input, "cannot stop at vertex " + std::to_string(v) +
                                        ": it is not an inner vertex of the " +
                                        std::to_string(points.size()) + " points");
    runs.emplace_back(points.begin() + static_cast<std::ptrdiff_t>(from),
                      points.begin() + static_cast<std::ptrdiff_t>(v) + 1);
    from = v;
  }
  runs.emplace_back(points.begin() + static_cast<std::ptrdiff_t>(from), points.end());
  return runs;
}

}  // namespace steadyfeed

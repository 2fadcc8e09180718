#pragma once
// Turning a polyline into smoothed paths: straight lines joined at every inner vertex by a corner
// blend whose size follows a fixed delta or a guaranteed tolerance (paper sections 4-5).
// Planning time: allocates and throws steadyfeed::Error on bad input.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "steadyfeed/core/path.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

// The shape of a corner blend.
enum class BlendShape : std::uint8_t {
  parabola,  // quadratic Bezier, the paper's default
  rational,  // rational quadratic with a chosen middle weight (large hugs the corner)
  circular,  // rational quadratic with weight cos(theta/2): an exact circular arc
  g2,        // quartic with zero curvature at both ends (G2Blend): no acceleration step
};

// How the blend size is given.
enum class BlendSizing : std::uint8_t {
  delta,      // distance from the vertex to where the blend starts and ends [mm]
  tolerance,  // largest allowed distance between the path and the vertex [mm]
};

// Blend settings for a vertex, or for all vertices: keys planner.blend.* of the configuration,
// whose defaults these are (a 0.05 mm tolerance; planner.blend.delta sets sizing delta).
struct BlendSettings {
  BlendShape shape = BlendShape::parabola;      // blend geometry
  BlendSizing sizing = BlendSizing::tolerance;  // meaning of `size`
  double size = 0.05;                           // delta or tolerance [mm], > 0
  double weight = 2.0;  // middle weight for BlendShape::rational, 0..max_blend_weight [-]
};

// A per-vertex exception to the global blend settings (the paper's "different accuracies at
// different points").
struct BlendOverride {
  std::size_t vertex = 0;  // index in the caller's point list
  BlendSettings blend;     // settings for that vertex
};

// Largest accepted rational blend weight [-]. Beyond it the blend lies within 1e-6 of the sharp
// corner, which no constant-speed motion can follow, and its speed is concentrated in parameter
// intervals narrower than the arc-length table can resolve (found by fuzz_path).
inline constexpr double max_blend_weight = 1e6;

// Largest accepted coordinate magnitude [mm] (1000 km): keeps every length finite.
inline constexpr double max_coordinate = 1e9;

// Everything build_paths() needs besides the points; the defaults are those of the
// configuration's planner keys (config/default.yaml).
struct PathSettings {
  BlendSettings blend;                   // global blend settings
  std::vector<BlendOverride> overrides;  // per-vertex settings
  double merge_distance = 1e-9;          // consecutive points closer than this are merged [mm]
  double collinear_angle_deg = 0.01;     // turning angles below this get no blend [deg]
  // Turning angles strictly above this are reversals: exact stops that split the path [deg].
  double reversal_angle_deg = 175.0;
};

// What build_paths() did besides the segments.
struct PathDiagnostics {
  std::size_t input_points = 0;   // points given
  std::size_t merged_points = 0;  // points dropped as duplicates of their predecessor
  std::size_t blended = 0;        // vertices replaced by a blend
  std::size_t collinear = 0;      // vertices left sharp because they are (nearly) straight
  std::size_t stops = 0;          // near-reversals turned into exact stops
  std::size_t capped = 0;         // blends made smaller by the edge cap
  double max_deviation = 0;       // largest vertex-to-path distance over all blends [mm]
  double max_curvature = 0;       // largest blend curvature [1/mm]
};

// The runs of a polyline (split at near-reversals) and what was done to build them.
struct PathSet {
  std::vector<Path> runs;       // paths from rest to rest, in order
  PathDiagnostics diagnostics;  // counts and extremes
};

namespace detail {

// Deviation from the vertex of a symmetric rational quadratic with middle weight w (w = 1 is the
// parabola): |R(1/2) - P1| = delta sin(theta/2) / (1 + w).
inline double blend_deviation(double delta, double theta, double w) {
  return delta * std::sin(theta / 2) / (1 + w);
}

// Middle weight of a blend shape at turning angle theta.
inline double blend_weight(const BlendSettings& b, double theta) {
  switch (b.shape) {
    case BlendShape::parabola:
    case BlendShape::g2:  // no weight: 1 in its corner report
      return 1.0;
    case BlendShape::circular:
      return std::cos(theta / 2);
    case BlendShape::rational:
    default:
      return b.weight;
  }
}

// Largest curvature of a blend: closed forms for parabola, arc and G2 blend, dense sampling
// otherwise.
inline double blend_peak_curvature(const Segment<double>& seg, double delta, double theta,
                                   BlendShape shape) {
  if (shape == BlendShape::g2) return g2_peak_curvature(delta, theta);
  if (shape != BlendShape::rational) {
    // tan(theta / 2) / cos(theta / 2) as sin / cos^2: one sincos call instead of tan and cos.
    const double sin_half = std::sin(theta / 2), cos_half = std::cos(theta / 2);
    return shape == BlendShape::parabola ? sin_half / (delta * cos_half * cos_half)
                                         : sin_half / (cos_half * delta);
  }
  double peak = 0;
  constexpr int samples = 512;
  for (int k = 0; k <= samples; ++k) {
    const auto j = seg.jet(static_cast<double>(k) / samples);
    const double speed = j.first.norm();
    if (speed > 0) peak = std::max(peak, j.first.cross(j.second).norm() / (speed * speed * speed));
  }
  return peak;
}

inline void check_blend_settings(const BlendSettings& b, const std::string& where) {
  if (!(std::isfinite(b.size) && b.size > 0))
    throw Error(ErrorKind::config, where + ": blend size must be a positive number of mm, got " +
                                       std::to_string(b.size));
  if (b.shape == BlendShape::rational && !(b.weight >= 0 && b.weight <= max_blend_weight))
    throw Error(ErrorKind::config, where + ": rational blend weight must be in [0, 1e6], got " +
                                       std::to_string(b.weight));
}

}  // namespace detail

// The one rule for the corner angles: 0 <= collinear_angle < reversal_angle <= 180 degrees (a
// corner cannot be both too straight to blend and a reversal).
inline bool angles_valid(const PathSettings& settings) noexcept {
  return settings.collinear_angle_deg >= 0 &&
         settings.collinear_angle_deg < settings.reversal_angle_deg &&
         settings.reversal_angle_deg <= 180;
}

// Builds the smoothed runs of a polyline [mm]. The blend size at vertex j is
// delta_j = min(delta_requested_j, |edge_in|/2, |edge_out|/2), where the request is the fixed
// delta, or for a tolerance eps the delta whose deviation is exactly eps:
// delta = eps (1 + w) / sin(theta/2) (w = 1 parabola, cos(theta/2) circle, else the weight),
// or for the G2 blend delta = 8 eps / ((1 + 4 g2_inner) sin(theta/2)) (g2_delta_for_tolerance).
// Throws Error(input) for fewer than two distinct points or a coordinate that is not finite or
// beyond max_coordinate (naming the
// point index), Error(config) for bad settings.
//
//   PathSettings settings;
//   settings.blend.size = 1.0;  // delta [mm]
//   PathSet set = build_paths({{0, 0, 0}, {30, 0, 0}, {30, 20, 0}, {60, 20, 0}}, settings);
//   const Path& path = set.runs.front();
inline PathSet build_paths(const std::vector<Eigen::Vector3d>& points,
                           const PathSettings& settings) {
  detail::check_blend_settings(settings.blend, "blend settings");
  if (!(settings.merge_distance >= 0) || !std::isfinite(settings.merge_distance))
    throw Error(ErrorKind::config, "merge_distance must be >= 0");
  if (!angles_valid(settings))
    throw Error(ErrorKind::config,
                "angles must satisfy 0 <= collinear_angle < reversal_angle <= 180 degrees");

  PathSet out;
  out.diagnostics.input_points = points.size();

  // Distinct points, remembering where each came from.
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::size_t> origin;
  pts.reserve(points.size());
  origin.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite())
      throw Error(ErrorKind::input, "point " + std::to_string(i) + " has a non-finite coordinate");
    // Far larger coordinates would overflow edge lengths (norm() of 1e175 is inf) and put NaN
    // into blends; no machine has them.
    if (points[i].cwiseAbs().maxCoeff() > max_coordinate)
      throw Error(ErrorKind::input, "point " + std::to_string(i) + " has a coordinate beyond " +
                                        std::to_string(max_coordinate) + " mm");
    if (!pts.empty() && (points[i] - pts.back()).norm() <= settings.merge_distance) {
      ++out.diagnostics.merged_points;
      continue;
    }
    pts.push_back(points[i]);
    origin.push_back(i);
  }
  if (pts.size() < 2)
    throw Error(ErrorKind::input, "a path needs at least two distinct points, got " +
                                      std::to_string(pts.size()) + " of " +
                                      std::to_string(points.size()));

  // Per-vertex settings by original index.
  std::vector<const BlendSettings*> blend_of(points.size(), &settings.blend);
  for (const BlendOverride& o : settings.overrides) {
    if (o.vertex >= points.size())
      throw Error(ErrorKind::config, "blend override names vertex " + std::to_string(o.vertex) +
                                         " but there are " + std::to_string(points.size()));
    detail::check_blend_settings(o.blend, "blend override for vertex " + std::to_string(o.vertex));
    blend_of[o.vertex] = &o.blend;
  }

  const double deg = M_PI / 180.0;
  const double collinear = settings.collinear_angle_deg * deg;
  const double reversal = settings.reversal_angle_deg * deg;

  // Turning angles first, so that each run's size is known before it is built: one allocation
  // per array of a run instead of a doubling series of copies (a third of the building time on
  // a 100 000-point path). atan2 of cross and dot keeps small and near-pi angles accurate,
  // unlike acos.
  std::vector<double> turning(pts.size(), 0.0);
  for (std::size_t j = 1; j + 1 < pts.size(); ++j) {
    const Eigen::Vector3d d_in = (pts[j] - pts[j - 1]).normalized();
    const Eigen::Vector3d d_out = (pts[j + 1] - pts[j]).normalized();
    turning[j] = std::atan2(d_in.cross(d_out).norm(), d_in.dot(d_out));
  }
  // Room in `path` for the run that starts at vertex `from` and ends at the next stop.
  const auto reserve_run = [&](Path& path, std::size_t from) {
    std::size_t parabolas = 0, rationals = 0, g2 = 0, j = from + 1;
    for (; j + 1 < pts.size() && !(turning[j] > reversal); ++j) {
      if (turning[j] < collinear) continue;
      const BlendShape shape = blend_of[origin[j]]->shape;
      ++(shape == BlendShape::parabola ? parabolas : rationals);
      if (shape == BlendShape::g2) ++g2;
    }
    const std::size_t edges = j - from;  // the run's vertices are from..j
    path.reserve(2 * edges + 1, parabolas, rationals, edges, g2);
  };

  Path run;
  reserve_run(run, 0);
  Eigen::Vector3d cursor = pts.front();                             // where the next segment starts
  Eigen::Vector3d last_direction = (pts[1] - pts[0]).normalized();  // of the edge being walked
  // Lines start exactly where the previous segment ended and carry their edge's direction.
  // Only an exactly empty line is dropped: blends that meet at an edge's midpoint leave at
  // most a rounding-length line, which keeps the path free of gaps.
  auto add_line = [&](const Eigen::Vector3d& to, const Eigen::Vector3d& dir) {
    if (to == cursor) return;
    run.append(Segment<double>::line(cursor, to, dir));
    cursor = to;
  };
  auto finish_run = [&](std::size_t next_from) {
    if (!run.empty()) out.runs.push_back(std::move(run));
    run = Path();
    if (next_from + 1 < pts.size()) reserve_run(run, next_from);
  };

  for (std::size_t j = 1; j + 1 < pts.size(); ++j) {
    const Eigen::Vector3d edge_in = pts[j] - pts[j - 1], edge_out = pts[j + 1] - pts[j];
    const double len_in = edge_in.norm(), len_out = edge_out.norm();
    const Eigen::Vector3d d_in = edge_in / len_in, d_out = edge_out / len_out;
    last_direction = d_out;
    const double theta = turning[j];
    CornerReport report;
    report.vertex = origin[j];
    report.turning_angle = theta;
    if (theta < collinear) {
      report.kind = CornerKind::collinear;
      ++out.diagnostics.collinear;
      add_line(pts[j], d_in);
      run.add_corner(report);
      continue;
    }
    if (theta > reversal) {
      report.kind = CornerKind::stop;
      ++out.diagnostics.stops;
      add_line(pts[j], d_in);
      run.add_corner(report);
      finish_run(j);
      cursor = pts[j];
      continue;
    }
    const BlendSettings& blend = *blend_of[origin[j]];
    const double w = detail::blend_weight(blend, theta);
    report.weight = w;
    const bool g2 = blend.shape == BlendShape::g2;
    report.delta_requested = blend.sizing == BlendSizing::delta ? blend.size
                             : g2 ? g2_delta_for_tolerance(blend.size, theta)
                                  : blend.size * (1 + w) / std::sin(theta / 2);
    report.delta = std::min({report.delta_requested, len_in / 2, len_out / 2});
    report.capped = report.delta < report.delta_requested;
    if (report.capped) ++out.diagnostics.capped;
    report.deviation =
        g2 ? g2_deviation(report.delta, theta) : detail::blend_deviation(report.delta, theta, w);

    const SegmentKind kind = blend.shape == BlendShape::parabola ? SegmentKind::parabola
                             : g2                                ? SegmentKind::g2
                                                                 : SegmentKind::rational;
    Segment<double> seg =
        Segment<double>::blend(kind, pts[j], -report.delta * d_in, report.delta * d_out, w);
    add_line(seg.p0, d_in);
    report.peak_curvature = detail::blend_peak_curvature(seg, report.delta, theta, blend.shape);
    seg.corner = run.add_corner(report);
    run.append(seg);
    cursor = seg.p2;
    ++out.diagnostics.blended;
    out.diagnostics.max_deviation = std::max(out.diagnostics.max_deviation, report.deviation);
    out.diagnostics.max_curvature = std::max(out.diagnostics.max_curvature, report.peak_curvature);
  }
  add_line(pts.back(), last_direction);
  finish_run(pts.size());
  return out;
}

}  // namespace steadyfeed

#pragma once
// Private to the program planner (program.cpp, program_window.cpp): the map from a path to its
// run's polyline, the planned paths, the profile policy's stretches and the wording shared by
// messages. Planning time: allocates.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "steadyfeed/io/program.hpp"
#include "steadyfeed/plan/error.hpp"

namespace steadyfeed {

namespace program_detail {

// A position for messages: "(x, y, z) mm", six significant digits.
inline std::string point_text(const Eigen::Vector3d& p) {
  char text[128];
  std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g) mm", p.x(), p.y(), p.z());
  return text;
}

// "<what> (x, y, z) mm is outside the workspace: <status> at <joint> (<sentence>)": the one
// wording of a workspace error, for a path point, a smoothed-path setpoint or an E-only move.
template <typename K>
std::string outside_text(const char* what, const Eigen::Vector3d& p, const WorkspaceCheck& check) {
  std::string text = std::string(what) + " " + point_text(p) +
                     " is outside the workspace: " + to_string(check.status);
  if (check.joint >= 0) text += std::string(" at ") + K::joint_name(check.joint);
  return text + " (" + describe(check.status) + ")";
}

// Throws Error(workspace) naming the vertex's line in `file` when the machine cannot reach it.
template <typename K>
void require_reachable(const K& kinematics, const RunVertex& v, const std::string& file) {
  const WorkspaceCheck check = kinematics.workspace(v.position);
  if (check.status != KinematicsStatus::ok)
    throw Error(ErrorKind::workspace, outside_text<K>("point", v.position, check),
                SourceLocation{file, v.line, 0, ""});
}

}  // namespace program_detail

// Smoothed arc length -> polyline arc length -> extruder position, with forward cursors.
struct ProgramPlanner::PathMap {
  std::vector<double> knot_s, knot_l;           // piecewise linear map of path s to polyline length
  const std::vector<double>* poly_l = nullptr;  // polyline length at each run vertex [mm]
  const std::vector<double>* poly_e = nullptr;  // E at each run vertex [mm]
  std::size_t first_edge = 0;                   // edge holding the path's start [-]
  std::size_t knot = 0, vertex = 0;             // cursors, only ever moved forward by lookups

  // Back to the path's start, for a second pass along it.
  void rewind() {
    knot = 0;
    vertex = first_edge;
  }

  // Polyline arc length at path arc length s [mm]; moves the knot cursor forward.
  double polyline_at(double s) {
    while (knot + 2 < knot_s.size() && s > knot_s[knot + 1]) ++knot;
    const double s0 = knot_s[knot], s1 = knot_s[knot + 1];
    const double l0 = knot_l[knot], l1 = knot_l[knot + 1];
    if (!(s1 > s0)) return l1;
    const double f = std::clamp((s - s0) / (s1 - s0), 0.0, 1.0);
    return f >= 1.0 ? l1 : l0 + (l1 - l0) * f;
  }

  // Index i of the polyline edge (vertex i to i + 1) holding polyline length l.
  // Moves the edge cursor forward.
  std::size_t edge_at(double l) {
    const std::vector<double>& L = *poly_l;
    while (vertex + 2 < L.size() && l > L[vertex + 1]) ++vertex;
    return vertex;
  }

  // d(polyline length) / d(path arc length) on the knot interval polyline_at() used last [-].
  double slope() const {
    const double ds = knot_s[knot + 1] - knot_s[knot];
    return ds > 0 ? (knot_l[knot + 1] - knot_l[knot]) / ds : 0.0;
  }

  // Extruder advance per polyline length on edge i [mm/mm].
  double e_slope(std::size_t i) const {
    const double span = (*poly_l)[i + 1] - (*poly_l)[i];
    return span > 0 ? ((*poly_e)[i + 1] - (*poly_e)[i]) / span : 0.0;
  }

  // Extruder position at polyline length l [mm] on edge i = edge_at(l).
  double e_at(double l, std::size_t i) const {
    const std::vector<double>& L = *poly_l;
    const std::vector<double>& E = *poly_e;
    const double span = L[i + 1] - L[i];
    if (!(span > 0)) return E[i + 1];
    const double f = std::clamp((l - L[i]) / span, 0.0, 1.0);
    return f >= 1.0 ? E[i + 1] : E[i] + (E[i + 1] - E[i]) * f;
  }
};

// One rest-to-rest path of a run and where it lies on the run's polyline.
struct ProgramPlanner::PlannedPath {
  Path path;
  std::size_t offset = 0;  // run vertex of the piece's first point: CornerReport::vertex + offset
  std::size_t first = 0;   // run vertex where the path starts
  std::size_t last = 0;    // run vertex where it ends
  SpeedChoice choice;      // speed choice of the feasibility scan
};

// A run's polyline: its points, the polyline length and E at each [mm].
struct ProgramPlanner::RunPolyline {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> length;
  std::vector<double> e;
};

namespace program_detail {

// Stretches of a path for the profile policy: every blend is one, with the lower feed and
// acceleration of its two moves; a line is split at the polyline vertices it passes (corners
// too straight to blend), each part with the feed of its own move.
struct PathStretches {
  std::vector<SpeedStretch> stretches;
  std::vector<double> begin;        // [mm]
  std::vector<std::size_t> vertex;  // run vertex whose move (or corner) the stretch belongs to
  std::vector<bool> blend;          // the stretch is a blend, not (part of) a line
};

// `feed(v)` and `acceleration(v)` are the requested ones of the move ending at run vertex v
// [mm/s, mm/s^2]; `jerk` the S-curve jerk, 0 for trapezoids [mm/s^3]. `offset` is the run vertex
// of the path's first point.
template <typename Map, typename Feed, typename Acceleration>
PathStretches path_stretches(const Path& path, std::size_t offset, Map& map, const Feed& feed,
                             const Acceleration& acceleration, double jerk) {
  PathStretches out;
  const auto push = [&](double begin, double length, double f, double a, std::size_t vertex,
                        bool blend = false) {
    out.stretches.push_back({std::max(length, 0.0), f, a, jerk});
    out.begin.push_back(begin);
    out.vertex.push_back(vertex);
    out.blend.push_back(blend);
  };
  const std::vector<double>& L = *map.poly_l;
  for (const Segment<double>& seg : path.segments()) {
    if (seg.kind != SegmentKind::line && seg.corner >= 0) {
      const std::size_t v = offset + path.corners()[static_cast<std::size_t>(seg.corner)].vertex;
      push(seg.start, seg.length, std::min(feed(v), feed(v + 1)),
           std::min(acceleration(v), acceleration(v + 1)), v, true);
      continue;
    }
    double s = seg.start, l = map.polyline_at(seg.start);
    std::size_t e = map.edge_at(l);
    const double end = seg.start + seg.length;
    for (;;) {
      const double s_next = s + (L[e + 1] - l);
      if (!(e + 2 < L.size() && s_next < end - 1e-9)) break;
      // A line that starts on a vertex maps there to within rounding, on either side: no
      // stretch of no length before it, whose existence would depend on that rounding.
      if (s_next - s > 1e-9) push(s, s_next - s, feed(e + 1), acceleration(e + 1), e + 1);
      s = s_next;
      l = L[++e];
    }
    push(s, end - s, feed(e + 1), acceleration(e + 1), e + 1);
  }
  return out;
}

// G-code line of the move (or corner) a stretch belongs to.
inline std::size_t stretch_line(const PathStretches& stretches, std::size_t j, const Run& run) {
  return run.vertices[std::min(stretches.vertex[j], run.vertices.size() - 1)].line;
}

// Stretches [first, end) of a plan: the part of a window's plan that is streamed.
struct StretchRange {
  std::size_t first = 0;                                      // [-]
  std::size_t end = std::numeric_limits<std::size_t>::max();  // clamped to the stretch count [-]
};

// The lowest constant speed the limits allow on a stretch of `range`, as the constant-speed
// policies report their binding corner.
inline void record_lowest_binding(const RunSpeedPlan& plan, const PathStretches& stretches,
                                  const Run& run, RunStats& stats, StretchRange range = {}) {
  for (std::size_t j = range.first; j < std::min(range.end, plan.stretches.size()); ++j) {
    const StretchBinding& b = plan.bindings[j];
    if (!std::isfinite(b.speed) || (stats.scanned && !(b.speed < stats.max_feasible_speed)))
      continue;
    stats.scanned = true;
    stats.max_feasible_speed = b.speed;
    stats.binding_limit = to_string(b.limit);
    stats.binding_joint = b.joint;
    stats.binding_line = stretch_line(stretches, j, run);
    stats.binding_position = b.position;
  }
}

// Keeps the `keep` deepest of `dips` (1 - speed / requested; ties by path order) in path order,
// and the last one too when `keep_last` (a dip a later window may still deepen).
inline void keep_deepest_dips(std::vector<SpeedDip>& dips, std::size_t keep, bool keep_last) {
  if (dips.size() <= keep) return;
  const auto depth = [&dips](std::size_t i) {
    return dips[i].requested > 0 ? 1 - dips[i].speed / dips[i].requested : 0.0;
  };
  std::vector<std::size_t> deepest(dips.size() - (keep_last ? 1 : 0));
  std::iota(deepest.begin(), deepest.end(), std::size_t{0});
  // Stable: of equally deep dips the earlier ones come first.
  std::stable_sort(deepest.begin(), deepest.end(),
                   [&](std::size_t x, std::size_t y) { return depth(x) > depth(y); });
  std::vector<bool> kept(dips.size(), false);
  kept.back() = keep_last;
  for (std::size_t k = 0; k < keep; ++k) kept[deepest[k]] = true;
  std::size_t out = 0;
  for (std::size_t i = 0; i < dips.size(); ++i)
    if (kept[i]) dips[out++] = std::move(dips[i]);
  dips.resize(out);
}

// One dip per run of consecutive stretches of `range` capped below their feed by a limit, at its
// lowest. `capped_before` says whether the stretch before the range was capped (a window's
// range continues the previous window's) and is left saying whether its last one is.
inline void record_dips(const RunSpeedPlan& plan, const PathStretches& stretches, const Run& run,
                        RunStats& stats, StretchRange range, bool& capped_before) {
  const auto capped = [&](std::size_t j) {
    return plan.bindings[j].bound && plan.stretches[j].cap < plan.requested[j] * (1 - 1e-9);
  };
  for (std::size_t j = range.first; j < std::min(range.end, plan.stretches.size()); ++j) {
    const bool continues = capped_before && !stats.dips.empty();
    capped_before = capped(j);
    if (!capped_before) continue;
    if (continues && stats.dips.back().speed <= plan.stretches[j].cap) continue;
    const StretchBinding& b = plan.bindings[j];
    SpeedDip dip;
    dip.line = stretch_line(stretches, j, run);
    dip.speed = plan.stretches[j].cap;
    dip.requested = plan.requested[j];
    dip.limit = to_string(b.limit);
    dip.joint = b.joint;
    dip.position = b.position;
    if (continues) {
      stats.dips.back() = dip;
      continue;
    }
    stats.dips.push_back(dip);
    ++stats.dip_count;
    if (stats.dips.size() > 2 * RunStats::max_dips)
      keep_deepest_dips(stats.dips, RunStats::max_dips, true);
  }
}

}  // namespace program_detail

}  // namespace steadyfeed

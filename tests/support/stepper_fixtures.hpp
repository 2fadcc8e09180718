#pragma once
// Paths shared by the stepper tests, the examples and the benchmarks' checks, and an
// independent measurement of the distance travelled between two setpoints.

#include <cmath>
#include <vector>

#include "reference.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/path_builder.hpp"

namespace steadyfeed::test {

// The paper's Figure 3 case as fixed for the whole project.
inline std::vector<Eigen::Vector3d> four_points() {
  return {{0, 0, 0}, {30, 0, 0}, {30, 20, 0}, {60, 20, 0}};
}

// A closed regular polygon of `sides` sides on a circle of `radius` [mm].
inline std::vector<Eigen::Vector3d> polygon_circle(int sides, double radius) {
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k <= sides; ++k) {
    const double a = 2 * M_PI * k / sides;
    pts.emplace_back(radius * std::cos(a), radius * std::sin(a), 0);
  }
  return pts;
}

// An Archimedean spiral r = r0 + b phi with `count` points `spacing` apart along the curve.
inline std::vector<Eigen::Vector3d> spiral(int count, double spacing, double r0 = 5.0,
                                           double b = 0.5) {
  std::vector<Eigen::Vector3d> pts;
  double phi = 0;
  for (int k = 0; k < count; ++k) {
    const double r = r0 + b * phi;
    pts.emplace_back(r * std::cos(phi), r * std::sin(phi), 0);
    phi += spacing / std::sqrt(r * r + b * b);
  }
  return pts;
}

// A zigzag whose every inner corner turns by `turn_deg` degrees, edges `edge` mm long.
inline std::vector<Eigen::Vector3d> zigzag(int corners, double turn_deg, double edge) {
  std::vector<Eigen::Vector3d> pts{{0, 0, 0}};
  double heading = 0;
  const double turn = turn_deg * M_PI / 180;
  for (int k = 0; k <= corners; ++k) {
    pts.push_back(pts.back() + edge * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0));
    heading += (k % 2 == 0 ? 1 : -1) * turn;
  }
  return pts;
}

// Builds the single run of a polyline with a fixed parabola delta [mm].
inline Path parabola_path(const std::vector<Eigen::Vector3d>& pts, double delta) {
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, delta, 1.0};
  PathSet set = build_paths(pts, settings);
  return std::move(set.runs.at(0));
}

// The control points of G2 segment `seg` in path coordinates, as documented, in long double:
// p0, p1 + 0.6 (p0 - p1), p1, p1 + 0.6 (p2 - p1), p2.
inline RefPolygon g2_quartic(const Segment<double>& seg) {
  RefPolygon q(5, RefPoint(3));
  for (int d = 0; d < 3; ++d) {
    const long double v = seg.p1(d), e0 = seg.p0(d) - v, e2 = seg.p2(d) - v;
    q[0][d] = v + e0;
    q[1][d] = v + 0.6L * e0;
    q[2][d] = v;
    q[3][d] = v + 0.6L * e2;
    q[4][d] = v + e2;
  }
  return q;
}

// Arc length of segment `seg` between parameters a < b, measured without the library's
// arc-length code: exact for lines, long-double adaptive quadrature of the explicit speed
// otherwise.
inline long double segment_distance(const Segment<double>& seg, long double a, long double b) {
  if (b <= a) return 0;
  if (seg.kind == SegmentKind::line) {
    long double len2 = 0;
    for (int d = 0; d < 3; ++d) {
      const long double x = static_cast<long double>(seg.p2(d)) - seg.p0(d);
      len2 += x * x;
    }
    return (b - a) * std::sqrt(len2);
  }
  if (seg.kind == SegmentKind::g2) {
    const RefPolygon quartic = g2_quartic(seg);
    return integrate_speed([&](long double t) { return bezier_speed(quartic, t); }, a, b);
  }
  RefPolygon poly(3, RefPoint(3));
  for (int d = 0; d < 3; ++d) {
    poly[0][d] = seg.p0(d);
    poly[1][d] = seg.p1(d);
    poly[2][d] = seg.p2(d);
  }
  if (seg.kind == SegmentKind::parabola)
    return integrate_speed([&](long double t) { return bezier_speed(poly, t); }, a, b);
  const std::vector<long double> w{1, seg.weight, 1};
  return integrate_speed([&](long double t) { return rational_speed(poly, w, t); }, a, b);
}

// Distance along `path` from setpoint a to setpoint b (a before b), measured independently.
inline long double travelled(const Path& path, const Setpoint& a, const Setpoint& b) {
  if (a.segment == b.segment) return segment_distance(path.segment(a.segment), a.u, b.u);
  long double d = segment_distance(path.segment(a.segment), a.u, 1);
  for (std::size_t i = a.segment + 1; i < b.segment; ++i)
    d += segment_distance(path.segment(i), 0, 1);
  return d + segment_distance(path.segment(b.segment), 0, b.u);
}

// Every setpoint of a run.
inline std::vector<Setpoint> run_all(const Path& path, const MotionSettings& m, StepperMode mode) {
  Stepper stepper(path, m, mode);
  std::vector<Setpoint> out;
  out.reserve(static_cast<std::size_t>(stepper.setpoint_count()));
  Setpoint sp;
  for (TickStatus status = TickStatus::working; status == TickStatus::working;) {
    status = stepper.step(sp);
    if (is_error(status)) break;
    out.push_back(sp);
  }
  return out;
}

// Speed ripple max |ds_k / (v_c Ts) - 1| over ticks whose both ends are in cruise, with ds_k
// measured independently of the stepper (MATH section 7).
inline double ripple(const Path& path, const std::vector<Setpoint>& sps, const MotionSettings& m,
                     const TrapezoidProfile<double>& profile) {
  double worst = 0;
  const double step = m.speed * m.servo_period;
  for (std::size_t k = 0; k + 1 < sps.size(); ++k) {
    if (sps[k].t < profile.cruise_begin() || sps[k + 1].t > profile.cruise_end()) continue;
    const long double ds = travelled(path, sps[k], sps[k + 1]);
    worst = std::max(worst, static_cast<double>(std::fabs(ds / step - 1)));
  }
  return worst;
}

}  // namespace steadyfeed::test

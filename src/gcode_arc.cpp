#include "gcode_arc.hpp"

#include <algorithm>
#include <cmath>

namespace steadyfeed::gcode {

namespace {

constexpr double two_pi = 6.283185307179586;
constexpr double half_pi = 1.5707963267948966;
// In-plane distance below which an end point counts as the start point [mm].
constexpr double same_point_tolerance = 1e-9;
// LinuxCNC's relative radius tolerance (0.1 %).
constexpr double relative_radius_tolerance = 0.001;

Eigen::Vector2d in_plane(const Eigen::Vector3d& p, const ArcPlane& plane) {
  return {p[plane.first], p[plane.second]};
}

}  // namespace

bool arc_radii_agree(double start_radius, double end_radius, double tolerance) {
  const double error = std::abs(end_radius - start_radius);
  if (error > 100.0 * tolerance) return false;
  const double larger = std::max(start_radius, end_radius);
  return !(error > tolerance && error > relative_radius_tolerance * larger);
}

bool arc_centre_from_radius(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double radius,
                            bool clockwise, double tolerance, Eigen::Vector2d& centre) {
  const Eigen::Vector2d chord = q - p;
  const double d = chord.norm();
  if (d <= same_point_tolerance || radius == 0.0) return false;
  const double half = 0.5 * d;
  const double r = std::abs(radius);
  if (half > r + tolerance) return false;
  // Rounding in the program makes half circles come out a hair too long; treat as exact.
  const double h = half >= r ? 0.0 : std::sqrt(r * r - half * half);
  const Eigen::Vector2d left(-chord.y() / d, chord.x() / d);
  // The short counter-clockwise arc has its centre left of the chord; each of clockwise and
  // negative R moves it to the other side.
  const double side = (clockwise ? -1.0 : 1.0) * (radius > 0.0 ? 1.0 : -1.0);
  centre = p + 0.5 * chord + side * h * left;
  return true;
}

double arc_sweep(const ArcGeometry& arc) {
  const Eigen::Vector2d s = in_plane(arc.start, arc.plane) - arc.centre;
  const Eigen::Vector2d e = in_plane(arc.end, arc.plane) - arc.centre;
  const bool full = (in_plane(arc.end, arc.plane) - in_plane(arc.start, arc.plane)).norm() <=
                    same_point_tolerance;
  if (full) return arc.clockwise ? -two_pi : two_pi;
  double sweep = std::atan2(e.y(), e.x()) - std::atan2(s.y(), s.x());
  if (arc.clockwise) {
    if (sweep >= 0.0) sweep -= two_pi;
  } else {
    if (sweep <= 0.0) sweep += two_pi;
  }
  return sweep;
}

bool tessellate_arc(const ArcGeometry& arc, double chord_tolerance, std::size_t max_chords,
                    std::vector<Eigen::Vector3d>& out) {
  const Eigen::Vector2d s = in_plane(arc.start, arc.plane) - arc.centre;
  const Eigen::Vector2d e = in_plane(arc.end, arc.plane) - arc.centre;
  const double r0 = s.norm();
  const double r1 = e.norm();
  const double r = std::max(r0, r1);
  const double sweep = arc_sweep(arc);
  // Sagitta r (1 - cos(step / 2)) <= tolerance.
  double step = half_pi;
  if (chord_tolerance < r) step = std::min(step, 2.0 * std::acos(1.0 - chord_tolerance / r));
  const double needed = std::ceil(std::abs(sweep) / step - 1e-12);
  if (!(needed <= static_cast<double>(max_chords))) return false;
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(needed));
  const double a0 = std::atan2(s.y(), s.x());
  const int first = arc.plane.first;
  const int second = arc.plane.second;
  const int normal = arc.plane.normal;
  out.reserve(out.size() + n);
  const std::size_t before = out.size();
  // A chord end equal in double to the point before it (an arc far from the origin, whose
  // chords are below the coordinates' resolution there) is left out: a move must move.
  const auto same_as_last = [&](const Eigen::Vector3d& p) {
    return out.size() > before ? out.back() == p : p == arc.start;
  };
  for (std::size_t k = 1; k < n; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(n);
    const double angle = a0 + sweep * f;
    const double radius = r0 + (r1 - r0) * f;
    Eigen::Vector3d p;
    p[first] = arc.centre.x() + radius * std::cos(angle);
    p[second] = arc.centre.y() + radius * std::sin(angle);
    p[normal] = arc.start[normal] + (arc.end[normal] - arc.start[normal]) * f;
    if (!same_as_last(p)) out.push_back(p);
  }
  if (out.size() > before && out.back() == arc.end) out.pop_back();  // the end is kept exact
  out.push_back(arc.end);
  return true;
}

}  // namespace steadyfeed::gcode

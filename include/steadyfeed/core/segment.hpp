#pragma once
// One piece of a smoothed path: a straight line or a parabolic, rational or G2 blend, stored by
// value in a small tagged struct so that a path is one contiguous array walked without virtual
// dispatch.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "steadyfeed/core/arc_length.hpp"
#include "steadyfeed/core/bezier.hpp"
#include "steadyfeed/core/g2_blend.hpp"
#include "steadyfeed/core/rational_bezier.hpp"

namespace steadyfeed {

// What geometry a segment holds.
enum class SegmentKind : std::uint8_t {
  line,      // straight from p0 to p2 (p1 is the midpoint, unused)
  parabola,  // quadratic Bezier p0, p1, p2 (the paper's blend)
  rational,  // rational quadratic p0, p1, p2 with weights 1, weight, 1
  g2,        // quartic p0, p1 + g2_inner e0, p1, p1 + g2_inner e2, p2 (G2Blend): no curvature
             // step at either end
};

// A segment's position and derivatives with respect to its own parameter u in [0, 1].
template <typename Scalar>
struct SegmentJet {
  Eigen::Matrix<Scalar, 3, 1> point;   // position [mm]
  Eigen::Matrix<Scalar, 3, 1> first;   // d point / du [mm]
  Eigen::Matrix<Scalar, 3, 1> second;  // d2 point / du2 [mm]
};

// A segment of a path. Plain data plus noexcept evaluation; built by the path builder.
// Blends are evaluated in coordinates local to their vertex p1, as the Bezier curve `local` with
// control points e0 = p0 - p1, 0, e2 = p2 - p1, kept ready so that a tick builds nothing:
// derivatives then come from exact offsets rather than differences of large coordinates, so
// the tangent at a joint is the edge direction to rounding of the offset, whatever the
// coordinates' magnitude. Lines carry their edge's unit direction for the same reason.
template <typename Scalar = double>
struct Segment {
  using Vector = Eigen::Matrix<Scalar, 3, 1>;

  SegmentKind kind = SegmentKind::line;  // geometry type
  std::uint8_t g2_pieces = 0;            // G2: fitted pieces of u(s) per half; set by append()
  std::int32_t inverse = -1;             // index of a fitted u(s), -1 for none; set by append()
  Vector p0 = Vector::Zero();            // start point [mm]
  Vector p1 = Vector::Zero();            // blends: the polyline vertex; lines: unused [mm]
  Vector p2 = Vector::Zero();            // end point [mm]
  QuadraticBezier<3, Scalar> local;      // blends: control points p0 - p1, 0, p2 - p1 [mm]
  Vector direction = Vector::Zero();     // lines: unit direction [-]
  Scalar weight = 1;                     // middle weight of a rational blend [-]
  Scalar length = 0;                     // arc length of the whole segment [mm]
  Scalar start = 0;                      // arc length of the path at this segment's start [mm]
  std::int32_t corner = -1;              // index of the corner record for blends, -1 for lines
  std::int32_t table = -1;               // index of the blend's arc-length data, -1 for lines

  // A line from a to b with unit direction `dir` (the edge's, or (b - a) normalised) [mm].
  static Segment line(const Vector& a, const Vector& b, const Vector& dir) noexcept {
    Segment s;
    s.kind = SegmentKind::line;
    s.p0 = a;
    s.p2 = b;
    s.p1 = (a + b) / Scalar(2);
    s.direction = dir;
    return s;
  }

  // A blend at `vertex` from vertex + e0 to vertex + e2, parabolic, rational with weight w, or
  // G2 (w unused).
  static Segment blend(SegmentKind kind, const Vector& vertex, const Vector& e0, const Vector& e2,
                       Scalar w) noexcept {
    Segment s;
    s.kind = kind;
    s.p1 = vertex;
    s.local = QuadraticBezier<3, Scalar>(e0, Vector::Zero().eval(), e2);
    s.p0 = vertex + e0;
    s.p2 = vertex + e2;
    s.weight = w;
    return s;
  }

  // Position and derivatives at u; u = 0 and u = 1 give p0 and p2 exactly.
  SegmentJet<Scalar> jet(Scalar u) const noexcept {
    switch (kind) {
      case SegmentKind::line:
        return {(Scalar(1) - u) * p0 + u * p2, length * direction, Vector::Zero()};
      case SegmentKind::parabola: {
        const auto j = local.jet(u);
        return {p1 + j.point, j.first, j.second};
      }
      case SegmentKind::g2: {
        const auto j = local_g2().jet(u);
        return {p1 + j.point, j.first, j.second};
      }
      case SegmentKind::rational:
      default: {
        const auto j = local_rational().jet(u);
        return {p1 + j.point, j.first, j.second};
      }
    }
  }

  // Third derivative d3 point / du3 at u [mm], from `j` = jet(u): zero on lines and parabolas;
  // a rational blend's numerator and denominator W(u) = (1 - u)^2 + 2 weight u (1 - u) + u^2
  // are quadratics, so there b''' = -3 (W' b'' + W'' b') / W; a G2 blend's from its weights.
  Vector third_derivative(Scalar u, const SegmentJet<Scalar>& j) const noexcept {
    if (kind == SegmentKind::g2) return local_g2().third_derivative(u);
    if (kind != SegmentKind::rational) return Vector::Zero();
    const Scalar v = Scalar(1) - u;
    const Scalar w = v * v + Scalar(2) * weight * u * v + u * u;
    const Scalar w1 = Scalar(2) * (Scalar(1) - weight) * (Scalar(2) * u - Scalar(1));
    const Scalar w2 = Scalar(4) * (Scalar(1) - weight);
    return Scalar(-3) * (w1 * j.second + w2 * j.first) / w;
  }

  // Position at u [mm].
  Vector point(Scalar u) const noexcept { return jet(u).point; }

  // The blend's start relative to its vertex, p0 - p1 [mm].
  Vector e0() const noexcept { return local.control_point(0); }
  // The blend's end relative to its vertex, p2 - p1 [mm].
  Vector e2() const noexcept { return local.control_point(2); }
  // The parabolic blend relative to its vertex: control points e0, 0, e2.
  const QuadraticBezier<3, Scalar>& local_parabola() const noexcept { return local; }
  // The rational blend relative to its vertex, weights 1, weight, 1.
  RationalQuadratic<3, Scalar> local_rational() const noexcept {
    typename RationalQuadratic<3, Scalar>::ControlPoints p;
    p = local.control_points();
    return RationalQuadratic<3, Scalar>(p, Eigen::Matrix<Scalar, 3, 1>(1, weight, 1));
  }
  // The G2 blend relative to its vertex, legs e0 and e2.
  G2Blend<3, Scalar> local_g2() const noexcept {
    return G2Blend<3, Scalar>(local.control_point(0), local.control_point(2));
  }
  // The parabolic blend in path coordinates (for reporting and tests).
  QuadraticBezier<3, Scalar> as_parabola() const noexcept {
    return QuadraticBezier<3, Scalar>(p0, p1, p2);
  }
};

}  // namespace steadyfeed

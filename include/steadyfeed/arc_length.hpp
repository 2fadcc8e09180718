#pragma once
// Arc length s(u) = integral_0^u |b'(t)| dt of segments: exact for lines, closed form for
// parabolas where that is well conditioned, fixed-node Gauss-Legendre otherwise. Every function
// here is noexcept, allocation-free, costs a fixed amount of work and never returns NaN for
// finite control points.

#include <array>
#include <cmath>

#include "steadyfeed/arc_length_table.hpp"
#include "steadyfeed/bezier.hpp"
#include "steadyfeed/gauss_legendre.hpp"
#include "steadyfeed/rational_bezier.hpp"

namespace steadyfeed {

// Arc length of a curve from `u0` to `u1` by the N-point Gauss-Legendre rule [mm]. Works for
// any curve type with speed(u); accurate when |b'| is smooth on [u0, u1].
template <int N = 16, typename Curve>
typename Curve::scalar_type arc_length_gauss(const Curve& curve, typename Curve::scalar_type u0,
                                             typename Curve::scalar_type u1) noexcept {
  using Scalar = typename Curve::scalar_type;
  return gauss_legendre<N, Scalar>([&](Scalar u) { return curve.speed(u); }, u0, u1);
}

// Length of a straight line from u = 0 to u [mm]: exact.
template <int Dim, typename Scalar>
Scalar arc_length(const Bezier<1, Dim, Scalar>& line, Scalar u) noexcept {
  return u * (line.control_point(1) - line.control_point(0)).norm();
}

// Length of a quadratic Bezier from u = 0 to u [mm].
// |b'(u)| = 2 |A + u B| with A = P1 - P0, B = P0 - 2 P1 + P2, the square root of a quadratic
// whose complex roots sit at u0 +- i sqrt(m / a) (u0 the parameter of least speed, m that least
// squared half-speed). When those roots are within 1 of [0, 1] the integrand is too sharp for a
// fixed rule and the closed form (asinh) is used, which is well conditioned exactly there
// (|u0| <= 2); further away the 16-point rule converges to machine precision and avoids the
// closed form's cancellation for nearly straight blends.
template <int Dim, typename Scalar>
Scalar arc_length(const Bezier<2, Dim, Scalar>& curve, Scalar u) noexcept {
  using Vector = typename Bezier<2, Dim, Scalar>::Vector;
  const Vector a_vec = curve.control_point(1) - curve.control_point(0);
  const Vector b_vec = curve.control_point(0) - Scalar(2) * curve.control_point(1) +
                       curve.control_point(2);
  const Scalar a = b_vec.squaredNorm();
  const Scalar c = a_vec.squaredNorm();
  if (a > Scalar(0) && a > c * Scalar(1e-4)) {
    const Scalar u_min = -a_vec.dot(b_vec) / a;  // parameter of least speed
    const Scalar m = (a_vec + u_min * b_vec).squaredNorm();
    const Scalar outside = u_min < Scalar(0) ? -u_min : (u_min > Scalar(1) ? u_min - Scalar(1) : 0);
    if (outside * outside + m / a < Scalar(1)) {
      const Scalar sqrt_a = std::sqrt(a);
      const Scalar sqrt_m = std::sqrt(m);
      // 2 * antiderivative of sqrt(a t^2 + m) at t = u - u_min.
      auto primitive = [&](Scalar t, Scalar half_speed) {
        Scalar r = t * half_speed;
        if (sqrt_m > Scalar(0)) r += (m / sqrt_a) * std::asinh(t * sqrt_a / sqrt_m);
        return r;
      };
      const Scalar at_u = primitive(u - u_min, (a_vec + u * b_vec).norm());
      const Scalar at_0 = primitive(-u_min, a_vec.norm());
      return at_u - at_0;
    }
  }
  return arc_length_gauss<16>(curve, Scalar(0), u);
}

// Arc length from u = 0 to u of a rational curve [mm], through an adaptive panel table built
// for this call (bounded work; see ArcLengthTable). Paths keep the table instead of rebuilding.
template <int Degree, int Dim, typename Scalar>
Scalar arc_length(const RationalBezier<Degree, Dim, Scalar>& curve, Scalar u) noexcept {
  const ArcLengthTable<Scalar> table(curve);
  return table.at(curve, u);
}

// Total length of any segment [mm].
template <typename Curve>
typename Curve::scalar_type total_length(const Curve& curve) noexcept {
  return arc_length(curve, typename Curve::scalar_type(1));
}

}  // namespace steadyfeed

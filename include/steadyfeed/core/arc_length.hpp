#pragma once
// Arc length s(u) = integral_0^u |b'(t)| dt of segments: exact for lines, closed form for
// parabolas where that is well conditioned, fixed-node Gauss-Legendre otherwise. Every function
// here is noexcept, allocation-free, costs a fixed amount of work and never returns NaN for
// finite control points.

#include <array>
#include <cmath>

#include "steadyfeed/core/arc_length_table.hpp"
#include "steadyfeed/core/bezier.hpp"
#include "steadyfeed/core/gauss_legendre.hpp"
#include "steadyfeed/core/rational_bezier.hpp"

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

// Arc length s(u) of one quadratic Bezier, with the constants of its closed form computed once
// so that each evaluation is cheap (the per-tick exact stepper calls it). |b'(u)| = 2 |A + u B|
// with A = P1 - P0, B = P0 - 2 P1 + P2 is the square root of a quadratic whose complex roots sit
// at u0 +- i sqrt(m / a) (u0 the parameter of least speed, m that least squared half-speed); d is
// their distance from [0, 1]. When d < 1 the integrand is too sharp for a fixed rule and the
// closed form (asinh) is used, which is well conditioned exactly there (|u0| <= 2). Farther away
// an n-point Gauss-Legendre rule converges like rho^(-2n) with rho about 4d, and the closed form
// would lose digits to cancellation (nearly straight blends): 16 points for d < 4, 8 for d < 40,
// 4 beyond, each below 1e-17 relative; a blend flatter than that is almost a line.
template <int Dim = 3, typename Scalar = double>
class QuadraticArcLength {
 public:
  using Curve = Bezier<2, Dim, Scalar>;
  using Vector = typename Curve::Vector;

  // A zero-length curve.
  QuadraticArcLength() noexcept = default;

  // Precomputes the constants for `curve`.
  explicit QuadraticArcLength(const Curve& curve) noexcept
      : a_vec_(curve.control_point(1) - curve.control_point(0)),
        b_vec_(curve.control_point(0) - Scalar(2) * curve.control_point(1) +
               curve.control_point(2)) {
    const Scalar a = b_vec_.squaredNorm();
    const Scalar c = a_vec_.squaredNorm();
    // With a <= 1e-4 c the roots are at least ~100 away (Cauchy-Schwarz): fewest nodes.
    if (!(a > Scalar(0) && a > c * Scalar(1e-4))) return;
    u_min_ = -a_vec_.dot(b_vec_) / a;
    m_ = (a_vec_ + u_min_ * b_vec_).squaredNorm();
    const Scalar outside =
        u_min_ < Scalar(0) ? -u_min_ : (u_min_ > Scalar(1) ? u_min_ - Scalar(1) : Scalar(0));
    const Scalar d2 = outside * outside + m_ / a;
    rule_ = d2 < Scalar(1) ? Rule::closed
                           : (d2 < Scalar(16) ? Rule::gauss16
                                              : (d2 < Scalar(1600) ? Rule::gauss8 : Rule::gauss4));
    if (rule_ != Rule::closed) return;
    sqrt_a_ = std::sqrt(a);
    sqrt_m_ = std::sqrt(m_);
    at_zero_ = primitive(-u_min_, a_vec_.norm());
  }

  // Arc length from 0 to u [mm].
  Scalar operator()(Scalar u) const noexcept {
    const auto speed = [this](Scalar t) { return this->speed(t); };
    switch (rule_) {
      case Rule::closed:
        return primitive(u - u_min_, (a_vec_ + u * b_vec_).norm()) - at_zero_;
      case Rule::gauss16:
        return gauss_legendre<16, Scalar>(speed, Scalar(0), u);
      case Rule::gauss8:
        return gauss_legendre<8, Scalar>(speed, Scalar(0), u);
      case Rule::gauss4:
      default:
        return gauss_legendre<4, Scalar>(speed, Scalar(0), u);
    }
  }

  // Arc lengths at u = j / n for j = 0..n into out[0..n] [mm], n >= 1: operator()'s values to
  // rounding in one sweep. With at least exact_panels() panels a 4-point rule per panel is exact
  // to rounding and the panels are summed; otherwise each point is evaluated. out[n] is
  // operator()(1) exactly.
  void at_grid(int n, Scalar* out) const noexcept {
    out[0] = 0;
    const int panels = exact_panels();
    if (panels == 0 || n < panels) {
      for (int j = 1; j <= n; ++j)
        out[j] = (*this)(static_cast<Scalar>(j) / static_cast<Scalar>(n));
      return;
    }
    const auto speed = [this](Scalar t) { return this->speed(t); };
    Scalar sum = 0;
    for (int j = 1; j < n; ++j) {
      sum += gauss_legendre<4, Scalar>(speed, static_cast<Scalar>(j - 1) / static_cast<Scalar>(n),
                                       static_cast<Scalar>(j) / static_cast<Scalar>(n));
      out[j] = sum;
    }
    out[n] = (*this)(Scalar(1));
  }

  // Arc length from u0 to u1 [mm], 0 <= u0 <= u1 <= 1, into `out` by one 4-point rule where
  // that is exact to rounding: u1 - u0 is no wider than a panel of exact_panels(). False
  // otherwise, `out` untouched: then operator()(u1) - operator()(u0) is the way. No dearer than
  // either evaluation (cheaper on the 8- and 16-point rules), and free of their cancellation.
  bool short_step(Scalar u0, Scalar u1, Scalar& out) const noexcept {
    const int panels = exact_panels();
    if (panels == 0 || !(u1 - u0 <= Scalar(1) / static_cast<Scalar>(panels))) return false;
    const auto speed = [this](Scalar t) { return this->speed(t); };
    out = gauss_legendre<4, Scalar>(speed, u0, u1);
    return true;
  }

  // Parametric speed |b'(u)| [mm], cheaper than a full evaluation of the curve.
  Scalar speed(Scalar u) const noexcept { return Scalar(2) * (a_vec_ + u * b_vec_).norm(); }

 private:
  // How s(u) is evaluated, chosen from the distance of the speed's complex roots.
  enum class Rule : unsigned char { closed, gauss16, gauss8, gauss4 };

  // Fewest panels of width 1/n on which one 4-point rule is exact to rounding [count]; 0 for the
  // closed form. The speed's roots lie d parameter units away, d >= 1 for the 16-point rule and
  // d >= 4 for the 8- and 4-point ones, and a 4-point rule on a panel of width 1/n errs by about
  // (1 / (4 n d))^8: below 1e-17 from 32 panels and from 16 respectively.
  int exact_panels() const noexcept {
    switch (rule_) {
      case Rule::closed:
        return 0;
      case Rule::gauss16:
        return 32;
      default:
        return 16;
    }
  }

  // 2 * antiderivative of sqrt(a t^2 + m) at t = u - u_min, given half_speed = sqrt(a t^2 + m).
  Scalar primitive(Scalar t, Scalar half_speed) const noexcept {
    Scalar r = t * half_speed;
    if (sqrt_m_ > Scalar(0)) r += (m_ / sqrt_a_) * std::asinh(t * sqrt_a_ / sqrt_m_);
    return r;
  }

  Vector a_vec_ = Vector::Zero();  // P1 - P0 [mm]
  Vector b_vec_ = Vector::Zero();  // P0 - 2 P1 + P2 [mm]
  Scalar u_min_ = 0;               // parameter of least speed [-]
  Scalar m_ = 0;                   // least squared half-speed [mm^2]
  Scalar sqrt_a_ = 0;              // |B| [mm]
  Scalar sqrt_m_ = 0;              // sqrt(m) [mm]
  Scalar at_zero_ = 0;             // primitive at u = 0 [mm]
  Rule rule_ = Rule::gauss4;       // evaluation method
};

// Length of a quadratic Bezier from u = 0 to u [mm] (see QuadraticArcLength).
template <int Dim, typename Scalar>
Scalar arc_length(const Bezier<2, Dim, Scalar>& curve, Scalar u) noexcept {
  return QuadraticArcLength<Dim, Scalar>(curve)(u);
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

#pragma once
// The curvature-continuous (G2) corner blend: a symmetric quartic Bezier whose first three and
// last three control points lie on the two lines (docs/math.md, "G2 corner blends"). Its
// curvature is zero where it meets the lines, so a constant-speed tool's acceleration rises from
// zero instead of jumping in one servo tick.

#include <Eigen/Core>
#include <cmath>

#include "steadyfeed/core/bezier.hpp"

namespace steadyfeed {

// Where the second and fourth control points sit, as a fraction of the blend size delta from
// the vertex [-]: P1 = V + g2_inner e0, P3 = V + g2_inner e2. 0.6 keeps the curvature peak at
// u = 1/2 for every turning angle (up to about 0.65 it does) while it spreads the curvature over
// less of the lines than 1/2 does (docs/math.md gives the trade-off).
inline constexpr double g2_inner = 0.6;

// The quartic blend about its vertex, b(u) = g(u) e0 + g(1 - u) e2 with
// g(t) = (1 - t)^3 (1 + c t), c = 4 g2_inner - 1: the Bernstein form of the control points
// e0, g2_inner e0, 0, g2_inner e2, e2 gathered per leg. Every member is noexcept and
// allocation-free; the scalar weights make a tick's jet a dozen multiply-adds, where de
// Casteljau on five points would take thirty vector lerps.
//
//   G2Blend<3, double> blend(-delta * d_in, delta * d_out);
//   Eigen::Vector3d p = vertex + blend.point(0.5);
template <int Dim = 3, typename Scalar = double>
class G2Blend {
 public:
  using Vector = Eigen::Matrix<Scalar, Dim, 1>;  // a point relative to the vertex [mm]

  // Both legs zero.
  G2Blend() noexcept : e0_(Vector::Zero()), e2_(Vector::Zero()) {}
  // From the entry and exit points relative to the vertex, e0 = p0 - V, e2 = p2 - V [mm].
  G2Blend(const Vector& e0, const Vector& e2) noexcept : e0_(e0), e2_(e2) {}

  // The same curve as a quartic Bezier about the vertex (for tests and reporting).
  Bezier<4, Dim, Scalar> as_bezier() const noexcept {
    const Scalar a = Scalar(g2_inner);
    return Bezier<4, Dim, Scalar>(e0_, (a * e0_).eval(), Vector::Zero().eval(), (a * e2_).eval(),
                                  e2_);
  }

  // Position and derivatives at u.
  struct Jet {
    Vector point;   // b(u) [mm]
    Vector first;   // db/du [mm]
    Vector second;  // d2b/du2 [mm]
  };

  // Position and both derivatives at u: b = g(u) e0 + g(v) e2, b' = g'(u) e0 - g'(v) e2,
  // b'' = g''(u) e0 + g''(v) e2 with v = 1 - u. The factored weights give u = 0 and 1 the ends
  // exactly (g(1) = 0 with no cancellation).
  Jet jet(Scalar u) const noexcept {
    // Both legs' weights side by side, lane 0 at t = u and lane 1 at t = 1 - u: the operations
    // of weights(), lane by lane (the same results), in two-lane instructions.
    using Pair = Eigen::Array<Scalar, 2, 1>;
    const Scalar c = Scalar(4 * g2_inner - 1);
    const Pair t(u, Scalar(1) - u);
    const Pair w = Scalar(1) - t, ct = c * t;
    const Pair w2 = w * w;
    const Pair g = w2 * w * (Scalar(1) + ct), g1 = w2 * ((c - Scalar(3)) - Scalar(4) * ct),
               g2 = Scalar(6) * w * ((Scalar(1) - c) + Scalar(2) * ct);
    return {g[0] * e0_ + g[1] * e2_, g1[0] * e0_ - g1[1] * e2_, g2[0] * e0_ + g2[1] * e2_};
  }

  // Position b(u) [mm].
  Vector point(Scalar u) const noexcept { return jet(u).point; }
  // First derivative db/du [mm].
  Vector derivative(Scalar u) const noexcept { return jet(u).first; }
  // Parametric speed |db/du| [mm].
  Scalar speed(Scalar u) const noexcept {
    return (weights(u).g1 * e0_ - weights(Scalar(1) - u).g1 * e2_).norm();
  }
  // Third derivative d3b/du3 [mm]: g'''(u) e0 - g'''(1 - u) e2, g''' = 6 (3c - 1 - 4c t).
  Vector third_derivative(Scalar u) const noexcept {
    const Scalar c = Scalar(4 * g2_inner - 1);
    const auto g3 = [c](Scalar t) { return Scalar(6) * (Scalar(3) * c - 1 - Scalar(4) * c * t); };
    return g3(u) * e0_ - g3(Scalar(1) - u) * e2_;
  }

  // Entry point relative to the vertex [mm].
  const Vector& e0() const noexcept { return e0_; }
  // Exit point relative to the vertex [mm].
  const Vector& e2() const noexcept { return e2_; }

 private:
  // g(t) = w^3 (1 + c t), g' = w^2 (c - 3 - 4 c t), g'' = 6 w (1 - c + 2 c t), w = 1 - t.
  struct Weights {
    Scalar g, g1, g2;
  };
  static Weights weights(Scalar t) noexcept {
    const Scalar c = Scalar(4 * g2_inner - 1);
    const Scalar w = Scalar(1) - t, ct = c * t;
    const Scalar w2 = w * w;
    return {w2 * w * (Scalar(1) + ct), w2 * (c - Scalar(3) - Scalar(4) * ct),
            Scalar(6) * w * (Scalar(1) - c + Scalar(2) * ct)};
  }

  Vector e0_;
  Vector e2_;
};

// Closed forms of the symmetric G2 blend of size delta [mm] at turning angle theta [rad]
// (docs/math.md): deviation from the vertex, at u = 1/2, (1 + 4 a) delta sin(theta/2) / 8 [mm];
inline double g2_deviation(double delta, double theta) noexcept {
  return (1 + 4 * g2_inner) * delta * std::sin(theta / 2) / 8;
}
// the delta whose deviation is exactly `tolerance` [mm];
inline double g2_delta_for_tolerance(double tolerance, double theta) noexcept {
  return 8 * tolerance / ((1 + 4 * g2_inner) * std::sin(theta / 2));
}
// and the peak curvature, at u = 1/2, 6 sin(theta/2) / ((1 + 2a)^2 delta cos^2(theta/2)) [1/mm].
inline double g2_peak_curvature(double delta, double theta) noexcept {
  const double s = std::sin(theta / 2), c = std::cos(theta / 2);
  return 6 * s / ((1 + 2 * g2_inner) * (1 + 2 * g2_inner) * delta * c * c);
}

}  // namespace steadyfeed

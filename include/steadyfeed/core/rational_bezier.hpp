#pragma once
// Rational Bezier curves (paper section 5): weights trade corner accuracy against smoothness.

#include <Eigen/Core>

#include "steadyfeed/core/bezier.hpp"

namespace steadyfeed {

// R(u) = sum B_i w_i P_i / sum B_i w_i, u in [0, 1]. Weights must be >= 0 with w_0, w_Degree > 0
// so that the denominator is positive on [0, 1]; the path builder checks this before building
// one. With all weights 1 it is the polynomial curve; the quadratic with middle weight
// cos(theta/2) on a symmetric corner is an exact circular arc.
//
//   RationalBezier<2> arc({p_entry, vertex, p_exit}, {1.0, std::cos(theta / 2), 1.0});
template <int Degree, int Dim = 3, typename Scalar = double>
class RationalBezier {
 public:
  static constexpr int degree = Degree;                          // polynomial degree
  static constexpr int dimension = Dim;                          // number of coordinates
  using scalar_type = Scalar;                                    // coordinate type
  using Vector = Eigen::Matrix<Scalar, Dim, 1>;                  // a point [mm]
  using ControlPoints = Eigen::Matrix<Scalar, Dim, Degree + 1>;  // one point per column [mm]
  using Weights = Eigen::Matrix<Scalar, Degree + 1, 1>;          // one weight per point [-]

  // All points at the origin, unit weights.
  RationalBezier() noexcept : RationalBezier(ControlPoints::Zero(), Weights::Ones()) {}
  // From control points [mm] and weights [-].
  RationalBezier(const ControlPoints& points, const Weights& weights) noexcept
      : points_(points), weights_(weights), homogeneous_(lift(points, weights)) {}

  // The control points [mm].
  const ControlPoints& control_points() const noexcept { return points_; }
  // The weights [-].
  const Weights& weights() const noexcept { return weights_; }

  // Position R(u) [mm].
  Vector point(Scalar u) const noexcept {
    const auto h = homogeneous_.point(u);
    return h.template head<Dim>() / h(Dim);
  }

  // First derivative dR/du, by the quotient rule R' = (N' - R D') / D.
  Vector derivative(Scalar u) const noexcept { return jet(u).first; }

  // Second derivative d2R/du2: R'' = (N'' - 2 R' D' - R D'') / D.
  Vector second_derivative(Scalar u) const noexcept { return jet(u).second; }

  // Parametric speed |dR/du| [mm per unit u].
  Scalar speed(Scalar u) const noexcept { return derivative(u).norm(); }

  // Position and both derivatives at once.
  struct Jet {
    Vector point;   // R(u) [mm]
    Vector first;   // dR/du
    Vector second;  // d2R/du2
  };
  // Position and both derivatives at u, sharing the homogeneous evaluation.
  Jet jet(Scalar u) const noexcept {
    const auto h = homogeneous_.point(u);
    const auto h1 = homogeneous_.derivative(u);
    const auto h2 = homogeneous_.second_derivative(u);
    const Scalar d = h(Dim), d1 = h1(Dim), d2 = h2(Dim);
    Jet j;
    j.point = h.template head<Dim>() / d;
    j.first = (h1.template head<Dim>() - j.point * d1) / d;
    j.second = (h2.template head<Dim>() - Scalar(2) * j.first * d1 - j.point * d2) / d;
    return j;
  }

 private:
  using Homogeneous = Bezier<Degree, Dim + 1, Scalar>;
  static typename Homogeneous::ControlPoints lift(const ControlPoints& points,
                                                  const Weights& weights) noexcept {
    typename Homogeneous::ControlPoints h;
    for (int i = 0; i <= Degree; ++i) {
      h.col(i).template head<Dim>() = weights(i) * points.col(i);
      h(Dim, i) = weights(i);
    }
    return h;
  }

  ControlPoints points_;
  Weights weights_;
  Homogeneous homogeneous_;  // (w_i P_i, w_i): numerator and denominator
};

// A rational quadratic corner blend: entry point, vertex, exit point with weights (1, w, 1).
template <int Dim = 3, typename Scalar = double>
using RationalQuadratic = RationalBezier<2, Dim, Scalar>;

}  // namespace steadyfeed

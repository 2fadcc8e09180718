#pragma once
// Polynomial Bezier curves of fixed degree and dimension (paper eq. 6-8).

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace steadyfeed {

namespace detail {

// De Casteljau evaluation of the Bezier curve with the columns of `points` as control points.
// Stable for u in [0, 1]; allocation-free because all sizes are compile-time.
template <typename Scalar, int Dim, int Count>
Eigen::Matrix<Scalar, Dim, 1> de_casteljau(const Eigen::Matrix<Scalar, Dim, Count>& points,
                                           Scalar u) noexcept {
  Eigen::Matrix<Scalar, Dim, Count> work = points;
  for (int level = Count - 1; level > 0; --level) {
    for (int i = 0; i < level; ++i) {
      work.col(i) = (Scalar(1) - u) * work.col(i) + u * work.col(i + 1);
    }
  }
  return work.col(0);
}

// Forward differences of the control points: the control points of the hodograph, unscaled.
template <typename Scalar, int Dim, int Count>
Eigen::Matrix<Scalar, Dim, Count - 1> differences(
    const Eigen::Matrix<Scalar, Dim, Count>& points) noexcept {
  Eigen::Matrix<Scalar, Dim, Count - 1> d;
  for (int i = 0; i + 1 < Count; ++i) d.col(i) = points.col(i + 1) - points.col(i);
  return d;
}

}  // namespace detail

// A Bezier curve b(u), u in [0, 1], of degree `Degree` in `Dim` dimensions. Degree 1 is a straight
// line, degree 2 the paper's parabolic corner blend. Every member is noexcept and allocation-free.
//
//   Bezier<2> blend({p_entry, vertex, p_exit});
//   Eigen::Vector3d p = blend.point(0.5), d = blend.derivative(0.5);
template <int Degree, int Dim = 3, typename Scalar = double>
class Bezier {
  static_assert(Degree >= 1, "a Bezier curve needs at least two control points");
  static_assert(Dim >= 1, "dimension must be positive");

 public:
  static constexpr int degree = Degree;                          // polynomial degree
  static constexpr int dimension = Dim;                          // number of coordinates
  using scalar_type = Scalar;                                    // coordinate type
  using Vector = Eigen::Matrix<Scalar, Dim, 1>;                  // a point [mm]
  using ControlPoints = Eigen::Matrix<Scalar, Dim, Degree + 1>;  // one control point per column

  // All control points at the origin.
  Bezier() noexcept : points_(ControlPoints::Zero()) {}
  // From control points given as columns [mm].
  explicit Bezier(const ControlPoints& points) noexcept : points_(points) {}
  // From control points given one by one [mm]; the count must be Degree + 1.
  template <typename... Points, typename = std::enable_if_t<sizeof...(Points) == Degree + 1>>
  Bezier(const Points&... points) noexcept {  // NOLINT(google-explicit-constructor)
    int i = 0;
    ((points_.col(i++) = points), ...);
  }

  // The control points, one per column [mm].
  const ControlPoints& control_points() const noexcept { return points_; }
  // Control point i [mm].
  Vector control_point(int i) const noexcept { return points_.col(i); }

  // Position b(u) [mm].
  Vector point(Scalar u) const noexcept { return detail::de_casteljau(points_, u); }

  // First derivative db/du [mm per unit u] (eq. 7).
  Vector derivative(Scalar u) const noexcept {
    return Scalar(Degree) * detail::de_casteljau(detail::differences(points_), u);
  }

  // Second derivative d2b/du2 [mm per unit u squared]; zero for a line.
  Vector second_derivative(Scalar u) const noexcept {
    if constexpr (Degree == 1) {
      (void)u;
      return Vector::Zero();
    } else {
      return Scalar(Degree * (Degree - 1)) *
             detail::de_casteljau(detail::differences(detail::differences(points_)), u);
    }
  }

  // Parametric speed |db/du| [mm per unit u].
  Scalar speed(Scalar u) const noexcept { return derivative(u).norm(); }

  // The point and both derivatives at once, sharing the work.
  struct Jet {
    Vector point;   // b(u) [mm]
    Vector first;   // db/du
    Vector second;  // d2b/du2
  };
  // Position and both derivatives at u. The quadratic (every blend, every tick) is written out
  // in Bernstein form, sharing the basis values; other degrees use de Casteljau.
  Jet jet(Scalar u) const noexcept {
    if constexpr (Degree == 2) {
      const Scalar v = Scalar(1) - u;
      const Vector d0 = points_.col(1) - points_.col(0), d1 = points_.col(2) - points_.col(1);
      return {(v * v) * points_.col(0) + (Scalar(2) * u * v) * points_.col(1) +
                  (u * u) * points_.col(2),
              Scalar(2) * (v * d0 + u * d1), Scalar(2) * (d1 - d0)};
    } else {
      return {point(u), derivative(u), second_derivative(u)};
    }
  }

 private:
  ControlPoints points_;
};

// A straight segment from p0 to p1 [mm].
template <int Dim = 3, typename Scalar = double>
using Line = Bezier<1, Dim, Scalar>;

// The paper's parabolic blend: control points entry point, vertex, exit point [mm].
template <int Dim = 3, typename Scalar = double>
using QuadraticBezier = Bezier<2, Dim, Scalar>;

// Whether a corner blend's legs (vertex to entry, vertex to exit), of squared lengths in2 and
// out2 [mm^2], are equal to a few roundings of a unit vector, as the path builder makes them:
// then the blend is symmetric about u = 1/2 (its speed at u and 1 - u differs by at most 4 eps
// relative). The fitted inverses rely on that and the threshold must stay this tight
// (ArcLengthInverseFitter::equal_legs()); the blend samples take the curvature peak at 1/2 on it.
inline bool equal_leg_lengths(double in2, double out2) noexcept {
  return std::fabs(in2 - out2) <= 8 * std::numeric_limits<double>::epsilon() * in2;
}

}  // namespace steadyfeed

// Rational Bezier segments: reduction to the polynomial case, the exact circle, and derivatives
// against finite differences of an explicit rational sum.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "reference.hpp"
#include "steadyfeed/core/rational_bezier.hpp"
#include "steadyfeed/core/segment.hpp"

namespace {

using steadyfeed::Bezier;
using steadyfeed::RationalBezier;
namespace ref = steadyfeed::test;

template <int D, int N, typename S>
void check_unit_weights_equal_polynomial() {
  std::mt19937 rng(11 + D * 10 + N);
  std::uniform_real_distribution<double> coord(-20, 20);
  typename Bezier<D, N, S>::ControlPoints p;
  for (int j = 0; j <= D; ++j)
    for (int i = 0; i < N; ++i) p(i, j) = static_cast<S>(coord(rng));
  const Bezier<D, N, S> poly(p);
  const RationalBezier<D, N, S> rat(p, RationalBezier<D, N, S>::Weights::Ones());
  const double tol = std::is_same_v<S, float> ? 1e-4 : 1e-12;
  for (double u : {0.0, 0.2, 0.5, 0.9, 1.0}) {
    const S uu = static_cast<S>(u);
    EXPECT_LT((rat.point(uu) - poly.point(uu)).norm(), tol * 20);
    EXPECT_LT((rat.derivative(uu) - poly.derivative(uu)).norm(), tol * 100);
    EXPECT_LT((rat.second_derivative(uu) - poly.second_derivative(uu)).norm(), tol * 400);
  }
}

TEST(RationalBezier, UnitWeightsEqualPolynomial) {
  check_unit_weights_equal_polynomial<1, 3, double>();
  check_unit_weights_equal_polynomial<2, 2, double>();
  check_unit_weights_equal_polynomial<2, 3, double>();
  check_unit_weights_equal_polynomial<3, 3, double>();
  check_unit_weights_equal_polynomial<5, 2, double>();
  check_unit_weights_equal_polynomial<2, 3, float>();
  check_unit_weights_equal_polynomial<4, 3, float>();
}

TEST(RationalBezier, SymmetricCornerWithCosineWeightIsACircle) {
  // MATH 2: weight cos(theta/2) gives an arc of radius delta / tan(theta/2), tangent to both
  // edges at the blend's ends; its centre lies on the bisector.
  const double delta = 0.7;
  for (double theta_deg : {5.0, 30.0, 90.0, 120.0, 170.0}) {
    const double theta = theta_deg * M_PI / 180.0;
    const Eigen::Vector3d v(1, -2, 3), din(1, 0, 0), dout(std::cos(theta), std::sin(theta), 0);
    typename RationalBezier<2>::ControlPoints p;
    p << v - delta * din, v, v + delta * dout;
    const RationalBezier<2> arc(p, Eigen::Vector3d(1, std::cos(theta / 2), 1));
    const double radius = delta / std::tan(theta / 2);
    const Eigen::Vector3d normal_in(0, 1, 0);  // towards the inside of a left turn
    const Eigen::Vector3d centre = p.col(0) + radius * normal_in;
    for (int k = 0; k <= 100; ++k) {
      const double u = k / 100.0;
      EXPECT_NEAR((arc.point(u) - centre).norm() / radius, 1.0, 1e-12) << theta_deg << " " << u;
      // Curvature |r' x r''| / |r'|^3 equals 1 / radius everywhere on the arc.
      const auto j = arc.jet(u);
      const double curvature = j.first.cross(j.second).norm() / std::pow(j.first.norm(), 3);
      EXPECT_NEAR(curvature * radius, 1.0, 1e-9) << theta_deg << " " << u;
    }
    // Deviation from the vertex is delta tan(theta/4).
    EXPECT_NEAR((arc.point(0.5) - v).norm(), delta * std::tan(theta / 4), 1e-12);
  }
}

TEST(RationalBezier, DerivativesMatchFiniteDifferencesOfExplicitSum) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coord(-10, 10), weight(0.2, 4.0);
  for (int trial = 0; trial < 100; ++trial) {
    typename RationalBezier<3>::ControlPoints p;
    typename RationalBezier<3>::Weights w;
    for (int j = 0; j < 4; ++j) {
      for (int i = 0; i < 3; ++i) p(i, j) = coord(rng);
      w(j) = weight(rng);
    }
    const RationalBezier<3> c(p, w);
    const auto poly = ref::to_ref(p);
    const std::vector<long double> wl(w.data(), w.data() + 4);
    const long double h = 1e-6L;
    for (double u : {0.03, 0.3, 0.5, 0.71, 0.97}) {
      const auto pm = ref::rational_point(poly, wl, u - h), p0 = ref::rational_point(poly, wl, u),
                 pp = ref::rational_point(poly, wl, u + h);
      const auto j = c.jet(u);
      for (int d = 0; d < 3; ++d) {
        const double fd1 = static_cast<double>((pp[d] - pm[d]) / (2 * h));
        const double fd2 = static_cast<double>((pp[d] - 2 * p0[d] + pm[d]) / (h * h));
        EXPECT_NEAR(j.point(d), static_cast<double>(p0[d]), 1e-12 * (1 + std::fabs(j.point(d))));
        EXPECT_NEAR(j.first(d), fd1, 1e-6 * (1 + std::fabs(fd1)));
        EXPECT_NEAR(j.second(d), fd2, 1e-3 * (1 + std::fabs(fd2)));
      }
    }
  }
}

TEST(RationalBezier, ZeroMiddleWeightIsTheChord) {
  // With w = 0 the quadratic degenerates to the straight chord from P0 to P2.
  typename RationalBezier<2>::ControlPoints p;
  p << Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(2, 0, 0);
  const RationalBezier<2> c(p, Eigen::Vector3d(1, 0, 1));
  for (double u : {0.0, 0.3, 0.5, 1.0}) EXPECT_NEAR(c.point(u).y(), 0.0, 1e-15);
}

// Segment::third_derivative() (used by the Newton bound in BasicPath::parameter_at) against third
// differences of the explicit long-double rational sum, for weights from 0.2 to 8.
TEST(RationalBezier, SegmentThirdDerivativeMatchesDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-3, 3);
  for (const double w : {0.2, 0.5, 0.7071, 1.0, 2.0, 8.0}) {
    const Eigen::Vector3d vertex(coord(rng), coord(rng), coord(rng));
    const Eigen::Vector3d e0(coord(rng), coord(rng), coord(rng));
    const Eigen::Vector3d e2(coord(rng), coord(rng), coord(rng));
    const auto seg =
        steadyfeed::Segment<double>::blend(steadyfeed::SegmentKind::rational, vertex, e0, e2, w);
    typename RationalBezier<2>::ControlPoints cp;
    cp << Eigen::Vector3d(vertex + e0), vertex, Eigen::Vector3d(vertex + e2);
    const auto poly = ref::to_ref(cp);
    const std::vector<long double> wl{1.0L, w, 1.0L};
    const long double h = 1e-4L;
    for (const double u : {0.0, 0.2, 0.5, 0.77, 1.0}) {
      std::array<std::array<long double, 3>, 4> at{};
      for (int k = 0; k < 4; ++k) {
        const auto p = ref::rational_point(poly, wl, u + (k - 1.5L) * h);
        for (int d = 0; d < 3; ++d)
          at[static_cast<std::size_t>(k)][static_cast<std::size_t>(d)] = p[d];
      }
      const Eigen::Vector3d third = seg.third_derivative(u, seg.jet(u));
      for (int d = 0; d < 3; ++d) {
        const auto c = [&](int k) {
          return at[static_cast<std::size_t>(k)][static_cast<std::size_t>(d)];
        };
        const double fd3 = static_cast<double>((c(3) - 3 * c(2) + 3 * c(1) - c(0)) / (h * h * h));
        EXPECT_NEAR(third(d), fd3, 1e-4 * (1 + std::fabs(fd3))) << "weight " << w << ", u " << u;
      }
    }
  }
}

}  // namespace

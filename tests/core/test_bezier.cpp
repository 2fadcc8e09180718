// Polynomial Bezier segments: evaluation against explicit Bernstein sums, derivatives against
// central finite differences, for degrees 1-5, dimensions 2 and 3, float and double.
#include <gtest/gtest.h>

#include <random>

#include "reference.hpp"
#include "steadyfeed/core/bezier.hpp"

namespace {

using steadyfeed::Bezier;
namespace ref = steadyfeed::test;

template <int D, int N, typename S>
struct Case {
  static constexpr int degree = D;
  static constexpr int dim = N;
  using scalar = S;
};

template <typename C>
class BezierTyped : public ::testing::Test {};

using Cases =
    ::testing::Types<Case<1, 2, double>, Case<2, 2, double>, Case<3, 2, double>, Case<4, 2, double>,
                     Case<5, 2, double>, Case<1, 3, double>, Case<2, 3, double>, Case<3, 3, double>,
                     Case<4, 3, double>, Case<5, 3, double>, Case<1, 3, float>, Case<2, 3, float>,
                     Case<3, 2, float>, Case<5, 3, float>>;
TYPED_TEST_SUITE(BezierTyped, Cases);

template <typename Curve>
Curve random_curve(std::mt19937& rng) {
  std::uniform_real_distribution<double> coord(-50.0, 50.0);
  typename Curve::ControlPoints p;
  for (int j = 0; j < p.cols(); ++j)
    for (int i = 0; i < p.rows(); ++i)
      p(i, j) = static_cast<typename Curve::scalar_type>(coord(rng));
  return Curve(p);
}

TYPED_TEST(BezierTyped, PointMatchesBernsteinSum) {
  using S = typename TypeParam::scalar;
  using Curve = Bezier<TypeParam::degree, TypeParam::dim, S>;
  std::mt19937 rng(1);
  const double tol = std::is_same_v<S, float> ? 2e-5 : 1e-13;
  for (int trial = 0; trial < 50; ++trial) {
    const Curve c = random_curve<Curve>(rng);
    const auto poly = ref::to_ref(c.control_points());
    for (double u : {0.0, 0.1, 0.25, 0.5, 0.77, 1.0}) {
      const auto got = c.point(static_cast<S>(u));
      const auto want = ref::bezier_point(poly, u);
      for (int d = 0; d < TypeParam::dim; ++d)
        EXPECT_NEAR(static_cast<double>(got(d)), static_cast<double>(want[d]), tol * 100);
    }
  }
}

TYPED_TEST(BezierTyped, EndpointsAreFirstAndLastControlPoints) {
  using S = typename TypeParam::scalar;
  using Curve = Bezier<TypeParam::degree, TypeParam::dim, S>;
  std::mt19937 rng(2);
  const Curve c = random_curve<Curve>(rng);
  EXPECT_EQ(c.point(S(0)), c.control_point(0));
  EXPECT_EQ(c.point(S(1)), c.control_point(TypeParam::degree));
}

TYPED_TEST(BezierTyped, DerivativesMatchFiniteDifferences) {
  using S = typename TypeParam::scalar;
  using Curve = Bezier<TypeParam::degree, TypeParam::dim, S>;
  using CurveD = Bezier<TypeParam::degree, TypeParam::dim, double>;
  std::mt19937 rng(3);
  const double tol = std::is_same_v<S, float> ? 1e-4 : 1e-7;
  for (int trial = 0; trial < 50; ++trial) {
    const Curve c = random_curve<Curve>(rng);
    // The finite-difference reference is taken in double on the same control points, so that
    // the float instantiation is checked against an accurate value.
    const CurveD cd(c.control_points().template cast<double>());
    const double h = 1e-5;
    for (double u : {0.05, 0.3, 0.5, 0.8, 0.95}) {
      using VectorD = Eigen::Matrix<double, TypeParam::dim, 1>;
      const VectorD d1 = c.derivative(static_cast<S>(u)).template cast<double>();
      const VectorD d2 = c.second_derivative(static_cast<S>(u)).template cast<double>();
      const auto fd1 = ((cd.point(u + h) - cd.point(u - h)) / (2 * h)).eval();
      const auto fd2 = ((cd.derivative(u + h) - cd.derivative(u - h)) / (2 * h)).eval();
      const double scale1 = 1.0 + fd1.norm(), scale2 = 1.0 + fd2.norm();
      EXPECT_LT((d1 - fd1).norm() / scale1, tol) << "u=" << u;
      EXPECT_LT((d2 - fd2).norm() / scale2, tol) << "u=" << u;
      EXPECT_NEAR(static_cast<double>(c.speed(static_cast<S>(u))), fd1.norm(), tol * scale1);
    }
  }
}

TEST(Bezier, LineHasZeroSecondDerivativeAndConstantSpeed) {
  const steadyfeed::Line<3> line(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 6, 3));
  for (double u : {0.0, 0.4, 1.0}) {
    EXPECT_EQ(line.second_derivative(u), Eigen::Vector3d::Zero());
    EXPECT_DOUBLE_EQ(line.speed(u), 5.0);
  }
}

TEST(Bezier, ParabolaBlendDeviationMatchesClosedForm) {
  // MATH 1: the symmetric blend passes (delta/2) sin(theta/2) from the vertex at u = 1/2.
  const double delta = 1.0;
  for (double theta_deg : {10.0, 45.0, 90.0, 150.0, 175.0}) {
    const double theta = theta_deg * M_PI / 180.0;
    const Eigen::Vector3d din(1, 0, 0), dout(std::cos(theta), std::sin(theta), 0);
    const Eigen::Vector3d v(5, 5, 0);
    const steadyfeed::QuadraticBezier<3> b(Eigen::Vector3d(v - delta * din), v,
                                           Eigen::Vector3d(v + delta * dout));
    EXPECT_NEAR((b.point(0.5) - v).norm(), delta / 2 * std::sin(theta / 2), 1e-15);
  }
}

}  // namespace

// Arc length against an independent adaptive quadrature in long double.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "reference.hpp"
#include "steadyfeed/core/arc_length.hpp"

namespace {

using steadyfeed::arc_length;
using steadyfeed::QuadraticBezier;
using steadyfeed::RationalBezier;
namespace ref = steadyfeed::test;

double rel_error(double got, long double want) {
  const long double scale = std::fabs(want) > 0 ? std::fabs(want) : 1;
  return static_cast<double>(std::fabs(got - want) / scale);
}

TEST(ArcLength, LineIsExact) {
  const steadyfeed::Line<3> line(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, 4, 5));
  EXPECT_DOUBLE_EQ(arc_length(line, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(arc_length(line, 0.25), 1.25);
  EXPECT_EQ(arc_length(line, 0.0), 0.0);
}

void expect_quadratic_matches(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& p2, double tol, const char* what) {
  const QuadraticBezier<3> b(p0, p1, p2);
  const auto poly = ref::to_ref(b.control_points());
  for (double u : {0.0, 1e-6, 0.13, 0.5, 0.61, 0.999, 1.0}) {
    const double got = arc_length(b, u);
    ASSERT_TRUE(std::isfinite(got)) << what;
    const long double want = ref::bezier_length(poly, u);
    const long double total = ref::bezier_length(poly, 1);
    // Relative to the segment's total length, so that u = 1e-6 is not held to 1e-12 of itself.
    EXPECT_LE(std::fabs(got - want), tol * (total > 0 ? total : 1)) << what << " u=" << u;
  }
}

TEST(ArcLength, QuadraticRandomAgainstReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-30, 30);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Vector3d p[3];
    for (auto& q : p) q = Eigen::Vector3d(coord(rng), coord(rng), coord(rng));
    expect_quadratic_matches(p[0], p[1], p[2], 1e-12, "random");
  }
}

TEST(ArcLength, QuadraticCornerBlendsAllAngles) {
  for (double deg = 0.5; deg < 180.0; deg += 0.5) {
    const double t = deg * M_PI / 180;
    const Eigen::Vector3d v(3, 4, 5);
    expect_quadratic_matches(v - Eigen::Vector3d(1, 0, 0), v,
                             v + Eigen::Vector3d(std::cos(t), std::sin(t), 0), 1e-12, "corner");
  }
}

// at_grid(n) of `curve` against the long-double reference at every grid point, for grid sizes
// on both sides of the panel thresholds (16 for the 8- and 4-point rules, 32 for the 16-point).
void expect_grid_matches_reference(const QuadraticBezier<3>& curve, const std::string& what) {
  const steadyfeed::QuadraticArcLength<3, double> arc(curve);
  const auto poly = ref::to_ref(curve.control_points());
  const long double total = ref::bezier_length(poly, 1);
  for (const int n : {1, 2, 3, 15, 16, 31, 32, 64}) {
    std::vector<double> grid(static_cast<std::size_t>(n) + 1, -1.0);
    arc.at_grid(n, grid.data());
    EXPECT_EQ(grid.back(), arc(1.0)) << what << ", n " << n;
    for (int j = 0; j <= n; ++j) {
      const long double want = ref::bezier_length(poly, static_cast<long double>(j) / n);
      EXPECT_LE(std::fabs(grid[static_cast<std::size_t>(j)] - want), 1e-14 * total)
          << what << ", n " << n << ", j " << j;
    }
  }
}

// The one-sweep grid of QuadraticArcLength (the feasibility scan's) against the long-double
// reference at every grid point, for corners from nearly straight to nearly reversing (the
// closed form and every quadrature rule).
TEST(ArcLength, QuadraticGridMatchesReferenceAtEveryPoint) {
  const Eigen::Vector3d v(3, 4, 5);
  for (const double deg : {0.5, 5.0, 20.0, 60.0, 120.0, 175.0}) {
    const double t = deg * M_PI / 180;
    expect_grid_matches_reference(
        QuadraticBezier<3>(v - Eigen::Vector3d(1, 0, 0), v,
                           v + 0.7 * Eigen::Vector3d(std::cos(t), std::sin(t), 0)),
        std::to_string(deg) + " degrees");
  }
  // Curves whose speed roots lie just beyond each rule's switch (d^2 = 16 and 1600, in
  // parameter units squared): the panels' worst case, where too small a grid shows.
  for (const double d2 : {15.9, 16.1, 1599.0, 1601.0}) {
    // b'(u) / 2 = a + u b with b = (0, 1, 0) and a = (sqrt(d2), -1/2, 0): least speed at u = 1/2.
    const Eigen::Vector3d a(std::sqrt(d2), -0.5, 0), b(0, 1, 0);
    expect_grid_matches_reference(QuadraticBezier<3>(v, v + a, v + 2 * a + b),
                                  "roots at d^2 " + std::to_string(d2));
  }
}

// short_step() against the long-double reference wherever it answers, on steps from 1/1000 to
// the whole curve at several places, on the corners and the curves at each rule's switch of the
// grid test: it must answer on the tick-sized steps and never be off where it does.
TEST(ArcLength, QuadraticShortStepIsExactWhereItAnswers) {
  const Eigen::Vector3d v(3, 4, 5);
  std::vector<QuadraticBezier<3>> curves;
  for (const double deg : {0.5, 5.0, 20.0, 60.0, 120.0, 175.0}) {
    const double t = deg * M_PI / 180;
    curves.emplace_back(v - Eigen::Vector3d(1, 0, 0), v,
                        v + 0.7 * Eigen::Vector3d(std::cos(t), std::sin(t), 0));
  }
  for (const double d2 : {1.1, 15.9, 16.1, 1599.0, 1601.0}) {
    const Eigen::Vector3d a(std::sqrt(d2), -0.5, 0), b(0, 1, 0);
    curves.emplace_back(v, v + a, v + 2 * a + b);
  }
  int answered = 0;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const steadyfeed::QuadraticArcLength<3, double> arc(curves[c]);
    const auto poly = ref::to_ref(curves[c].control_points());
    const long double total = ref::bezier_length(poly, 1);
    for (const double w : {1e-3, 0.01, 1.0 / 32, 0.05, 1.0 / 16, 0.1, 0.25, 0.5, 1.0}) {
      for (const double u0 : {0.0, 0.3, 0.5 - w / 2, 1.0 - w}) {
        if (u0 < 0) continue;
        double step = -1;
        if (!arc.short_step(u0, u0 + w, step)) {
          EXPECT_EQ(step, -1) << "curve " << c;
          continue;
        }
        ++answered;
        const long double want = ref::bezier_length(poly, static_cast<long double>(u0 + w)) -
                                 ref::bezier_length(poly, static_cast<long double>(u0));
        EXPECT_LE(std::fabs(step - want), 1e-15 * total) << "curve " << c << ", step " << w;
      }
    }
    // A tick-sized step is answered where a quadrature rule is in use: the nearly straight
    // corner and every curve built with its roots a parameter unit or more away.
    double step = 0;
    if (c == 0 || c >= 6) {
      EXPECT_TRUE(arc.short_step(0.4, 0.41, step)) << "curve " << c;
    }
  }
  EXPECT_GT(answered, 50);
}

TEST(ArcLength, QuadraticDegenerateCases) {
  const Eigen::Vector3d a(1, 2, 3), b(4, 6, 3), c(7, 10, 3);
  expect_quadratic_matches(a, b, c, 1e-12, "exactly straight, evenly spaced");
  expect_quadratic_matches(a, Eigen::Vector3d(a + 1e-9 * (b - a)), c, 1e-12, "straight, uneven");
  expect_quadratic_matches(a, Eigen::Vector3d(b + Eigen::Vector3d(0, 0, 1e-7)), c, 1e-12,
                           "nearly straight");
  expect_quadratic_matches(a, a, c, 1e-12, "P0 == P1");
  expect_quadratic_matches(a, c, c, 1e-12, "P1 == P2");
  expect_quadratic_matches(a, b, a, 1e-12, "full reversal P0 == P2");
  const QuadraticBezier<3> point(a, a, a);
  EXPECT_EQ(arc_length(point, 1.0), 0.0);
  EXPECT_EQ(arc_length(point, 0.5), 0.0);
}

TEST(ArcLength, QuadraticFloatIsFinite) {
  const QuadraticBezier<3, float> b(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0),
                                    Eigen::Vector3f(1, 1, 0));
  const double want = static_cast<double>(ref::bezier_length(ref::to_ref(b.control_points()), 1));
  EXPECT_NEAR(arc_length(b, 1.0f), want, 1e-5);
}

TEST(ArcLength, RationalAgainstReference) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> coord(-10, 10), weight(0.3, 3.0);
  for (int trial = 0; trial < 40; ++trial) {
    typename RationalBezier<2>::ControlPoints p;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) p(i, j) = coord(rng);
    const double w = weight(rng);
    const RationalBezier<2> c(p, Eigen::Vector3d(1, w, 1));
    const auto poly = ref::to_ref(p);
    const std::vector<long double> wl{1, w, 1};
    for (double u : {0.3, 1.0}) {
      EXPECT_LT(rel_error(arc_length(c, u), ref::rational_length(poly, wl, u)), 1e-12) << "w=" << w;
    }
  }
}

TEST(ArcLength, CircularBlendLengthIsRadiusTimesAngle) {
  for (double deg : {10.0, 60.0, 90.0, 135.0}) {
    const double t = deg * M_PI / 180, delta = 2.0;
    const Eigen::Vector3d v(0, 0, 0), din(1, 0, 0), dout(std::cos(t), std::sin(t), 0);
    typename RationalBezier<2>::ControlPoints p;
    p << v - delta * din, v, v + delta * dout;
    const RationalBezier<2> arc(p, Eigen::Vector3d(1, std::cos(t / 2), 1));
    const double radius = delta / std::tan(t / 2);
    EXPECT_LT(rel_error(arc_length(arc, 1.0), radius * t), 1e-12) << deg;
  }
}

TEST(ArcLength, RationalExtremeWeightsNeverNaN) {
  typename RationalBezier<2>::ControlPoints p;
  p << Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 1, 0);
  for (double w : {0.0, 1e-12, 1e12}) {
    const RationalBezier<2> c(p, Eigen::Vector3d(1, w, 1));
    const double s = arc_length(c, 1.0);
    EXPECT_TRUE(std::isfinite(s));
    // Between the chord and the control polygon.
    EXPECT_GE(s, std::sqrt(2.0) - 1e-9);
    EXPECT_LE(s, 2.0 + 1e-9);
  }
}

}  // namespace

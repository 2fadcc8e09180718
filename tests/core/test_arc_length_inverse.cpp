// The fitted inverse u(s) of flat blends against an independent long-double quadrature, and
// the rule that sharp blends keep the Newton solve.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "reference.hpp"
#include "steadyfeed/core/arc_length.hpp"
#include "steadyfeed/core/arc_length_inverse.hpp"
#include "steadyfeed/core/arc_length_inverse_fit.hpp"
#include "steadyfeed/core/path.hpp"
#include "stepper_fixtures.hpp"

namespace {

using Eigen::Vector3d;
using steadyfeed::ArcLengthInverse;
using steadyfeed::ArcLengthInverseFitter;
using steadyfeed::QuadraticArcLength;
using steadyfeed::QuadraticBezier;

// A blend turning by `angle` [rad] at `vertex`, legs `in` and `out` [mm] long, in the plane
// spanned by the random unit vectors d0 and n (orthogonal).
QuadraticBezier<3> corner(const Vector3d& vertex, const Vector3d& d0, const Vector3d& n,
                          double angle, double in, double out) {
  const Vector3d d1 = std::cos(angle) * d0 + std::sin(angle) * n;
  return QuadraticBezier<3>(Vector3d(vertex - in * d0), vertex, Vector3d(vertex + out * d1));
}

steadyfeed::test::RefPolygon ref_polygon(const QuadraticBezier<3>& c) {
  steadyfeed::test::RefPolygon p;
  for (int i = 0; i < 3; ++i)
    p.push_back({c.control_point(i).x(), c.control_point(i).y(), c.control_point(i).z()});
  return p;
}

// 1 / |b'(u)| for `curve` at u, the speed computed in long double from the control points.
long double reciprocal_speed(const QuadraticBezier<3>& curve, long double u) {
  long double speed2 = 0;
  for (int d = 0; d < 3; ++d) {
    const long double p0 = curve.control_point(0)[d], p1 = curve.control_point(1)[d],
                      p2 = curve.control_point(2)[d];
    const long double first = 2 * ((1 - u) * (p1 - p0) + u * (p2 - p1));
    speed2 += first * first;
  }
  return 1 / std::sqrt(speed2);
}

ArcLengthInverse<double> fit(const QuadraticBezier<3>& c) {
  const QuadraticArcLength<3> arc(c);
  return ArcLengthInverseFitter<double>::fit(c, arc(1.0), [&](double u) { return arc(u); });
}

struct RandomCorners {
  std::mt19937_64 rng{20261213};
  std::uniform_real_distribution<double> unit{-1, 1};
  Vector3d direction() {
    Vector3d v;
    do v = Vector3d(unit(rng), unit(rng), unit(rng));
    while (v.norm() < 0.1);
    return v.normalized();
  }
  // A random plane: unit d0 and unit n orthogonal to it.
  std::pair<Vector3d, Vector3d> plane() {
    const Vector3d d0 = direction();
    Vector3d n = direction();
    n = (n - n.dot(d0) * d0).normalized();
    return {d0, n};
  }
  // A corner of the given turning angle with legs from `shortest` to `longest` [mm], equal
  // legs (as the path builder makes them) when `symmetric`.
  QuadraticBezier<3> next(double angle_deg, double shortest, double longest,
                          bool symmetric = false) {
    const auto [d0, n] = plane();
    std::uniform_real_distribution<double> leg(shortest, longest);
    const Vector3d vertex = 100 * Vector3d(unit(rng), unit(rng), unit(rng));
    const double in = leg(rng), out = symmetric ? in : leg(rng);
    return corner(vertex, d0, n, angle_deg * M_PI / 180, in, out);
  }
  // A corner at the origin, as the path fits its blends (relative to the vertex): far from the
  // origin the rounding of the coordinates would make equal legs unequal by more than the odd
  // fit accepts. Turns by `angle_deg` from leg `in` to leg `out` [mm].
  QuadraticBezier<3> local(double angle_deg, double in, double out) {
    const auto [d0, n] = plane();
    return corner(Vector3d::Zero(), d0, n, angle_deg * M_PI / 180, in, out);
  }
};

// Every fit that claims validity is right to the claimed tolerance at random arc lengths and
// at both ends, measured by adaptive Simpson in long double on the explicit Bernstein form.
// Corners with equal legs (every parabola the path builder makes) up to 20 degrees all get a
// fit; unequal legs put the speed's zero close outside the blend, so many of those do not.
TEST(ArcLengthInverse, FlatBlendsMatchIndependentQuadrature) {
  RandomCorners corners;
  std::uniform_real_distribution<double> angle(0.2, 25.0), fraction(0, 1);
  int fitted = 0, symmetric = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const double deg = angle(corners.rng);
    const double scale = std::pow(10.0, 3 * fraction(corners.rng) - 2);  // 0.01 to 10 mm
    const bool equal_legs = trial % 2 == 0;
    const QuadraticBezier<3> c = corners.next(deg, scale, 1.5 * scale, equal_legs);
    const ArcLengthInverse<double> inverse = fit(c);
    if (equal_legs && deg <= 20) {
      ++symmetric;
      EXPECT_TRUE(inverse.valid()) << deg << " degrees, legs ~" << scale << " mm";
    }
    if (!inverse.valid()) continue;
    ++fitted;
    const auto ref = ref_polygon(c);
    const long double length = steadyfeed::test::bezier_length(ref, 1.0L);
    // 64 eps, 1.4e-14 mm on a blend up to 1 mm: a speed ripple below 1e-12 at 1 mm/s and 1 ms.
    const double tolerance =
        64 * std::numeric_limits<double>::epsilon() * std::max(static_cast<double>(length), 1.0);
    for (int k = 0; k <= 24; ++k) {
      const double s = k == 0    ? 0.0
                       : k == 24 ? static_cast<double>(length)
                                 : static_cast<double>(length) * fraction(corners.rng);
      const double u = inverse(s);
      ASSERT_GE(u, 0.0);
      ASSERT_LE(u, 1.0);
      const long double s_back = steadyfeed::test::bezier_length(ref, u);
      EXPECT_LE(std::fabs(static_cast<double>(s_back - s)), tolerance)
          << deg << " degrees, s = " << s << " of " << static_cast<double>(length);
    }
  }
  EXPECT_GE(fitted, symmetric);
}

// The fit solves its nodes in 4, 8, 12 or 16 vector lanes, chosen by the number of nodes it
// solves: all of them, or half for equal legs (to rounding of the unit directions). Corners from
// 0.001 to 24 degrees need every term count from 4 to 16, with equal legs (the odd fit) and with
// legs 0.5 and 0.5000005 mm (the general one); each fit must exist, say which kind it is, and meet
// the tolerance against the long-double quadrature, whichever width solved it. Each must also
// have its rate: with_rate()'s du/ds within rate_tolerance = 4e-12 of 1 / |b'(u)| (long-double
// speed), inside too though the fit checks the ends only, since the stepper takes the tangent
// as b' du/ds (a velocity error below 1e-9 mm/s at 200 mm/s).
TEST(ArcLengthInverse, EveryTermCountFitsToTolerance) {
  double worst_rate[2] = {0, 0};
  for (const double out_leg : {0.5, 0.5000005}) {
    const bool equal = out_leg == 0.5;
    RandomCorners corners;
    std::array<int, ArcLengthInverse<double>::max_terms + 1> seen{};
    for (double deg = 0.001; deg <= 24.0; deg *= 1.08) {
      const QuadraticBezier<3> curve = corners.local(deg, 0.5, out_leg);
      const ArcLengthInverse<double> inverse = fit(curve);
      ASSERT_TRUE(inverse.valid()) << deg << " degrees, out leg " << out_leg;
      EXPECT_EQ(inverse.symmetric(), equal) << deg << " degrees";
      EXPECT_TRUE(inverse.has_rate()) << deg << " degrees, out leg " << out_leg;
      ++seen[static_cast<std::size_t>(inverse.terms())];
      const auto ref = ref_polygon(curve);
      const long double length = steadyfeed::test::bezier_length(ref, 1.0L);
      const double tolerance =
          64 * std::numeric_limits<double>::epsilon() * std::max(static_cast<double>(length), 1.0);
      for (const double f : {0.0, 0.013, 0.31, 0.5, 0.77, 0.996, 1.0}) {
        const double s = f * static_cast<double>(length);
        const long double s_back = steadyfeed::test::bezier_length(ref, inverse(s));
        EXPECT_LE(std::fabs(static_cast<double>(s_back - s)), tolerance)
            << deg << " degrees, out leg " << out_leg << " at " << f;
        const auto r = inverse.with_rate(s);
        const double rate_error =
            static_cast<double>(std::fabs(r.du_ds / reciprocal_speed(curve, r.u) - 1.0L));
        worst_rate[equal ? 0 : 1] = std::max(worst_rate[equal ? 0 : 1], rate_error);
        EXPECT_LE(rate_error, ArcLengthInverse<double>::rate_tolerance)
            << deg << " degrees, out leg " << out_leg << " at " << f;
      }
    }
    for (int terms = 4; terms <= ArcLengthInverse<double>::max_terms; ++terms)
      EXPECT_GT(seen[static_cast<std::size_t>(terms)], 0)
          << terms << " terms never needed, out leg " << out_leg;
  }
  std::printf("worst |du/ds |b'| - 1|: odd %.3g, general %.3g\n", worst_rate[0], worst_rate[1]);
}

// The largest |s(u(s)) - s| of `inverse` on `c` at 25 arc lengths, both ends included, against
// the long-double quadrature [mm].
double worst_error(const QuadraticBezier<3>& c, const ArcLengthInverse<double>& inverse) {
  const auto ref = ref_polygon(c);
  const long double length = steadyfeed::test::bezier_length(ref, 1.0L);
  double worst = 0;
  for (int k = 0; k <= 24; ++k) {
    const double s = static_cast<double>(length) * k / 24;
    const long double back = steadyfeed::test::bezier_length(ref, inverse(s));
    worst = std::max(worst, std::fabs(static_cast<double>(back - s)));
  }
  return worst;
}

// A fit whose u meets the tolerance but whose rate misses 4e-12 at an end keeps serving u and
// has no rate: small blends with legs 1 : 1.4, at 15 terms (their u is held to an absolute
// tolerance, so relative to their size it is looser, and the derivative looser still). Their
// rate is measured here to miss at an end, so the check is not merely strict.
TEST(ArcLengthInverse, AFitWhoseRateMissesKeepsItsU) {
  int without_rate = 0;
  for (const double deg : {5.0, 9.0})
    for (const double in : {0.02, 0.03, 0.05}) {
      const double a = deg * M_PI / 180;
      const QuadraticBezier<3> curve(Vector3d(-in, 0, 0), Vector3d::Zero(),
                                     Vector3d(1.4 * in * std::cos(a), 1.4 * in * std::sin(a), 0));
      const ArcLengthInverse<double> inverse = fit(curve);
      ASSERT_TRUE(inverse.valid()) << deg << " degrees, leg " << in;
      EXPECT_FALSE(inverse.symmetric());
      if (inverse.has_rate()) continue;
      ++without_rate;
      EXPECT_LE(worst_error(curve, inverse), 64 * std::numeric_limits<double>::epsilon())
          << deg << " degrees, leg " << in;
      const double length = QuadraticArcLength<3>(curve)(1.0);
      double end_error = 0;
      for (const double s : {0.0, length}) {
        const auto r = inverse.with_rate(s);
        end_error =
            std::max(end_error,
                     static_cast<double>(std::fabs(r.du_ds / reciprocal_speed(curve, r.u) - 1.0L)));
      }
      EXPECT_GT(end_error, ArcLengthInverse<double>::rate_tolerance)
          << deg << " degrees, leg " << in;
    }
  EXPECT_GE(without_rate, 4);
}

// The checks reject a fit that misses, odd or general: a length 1e-9 relative longer than the
// curve's arc(1) moves u at the far end off 1 (the end check), and an arc that reads 1e-9 mm
// long everywhere but at 0 disagrees inside (the middle check).
TEST(ArcLengthInverse, AFitThatMissesIsRejected) {
  RandomCorners corners;
  for (const bool equal : {true, false}) {
    const QuadraticBezier<3> c = corners.local(6.0, 0.5, equal ? 0.5 : 0.6);
    const QuadraticArcLength<3> arc(c);
    const auto exact = [&](double u) { return arc(u); };
    const ArcLengthInverse<double> good = ArcLengthInverseFitter<double>::fit(c, arc(1.0), exact);
    ASSERT_TRUE(good.valid()) << equal;
    ASSERT_EQ(good.symmetric(), equal);
    EXPECT_FALSE(ArcLengthInverseFitter<double>::fit(c, arc(1.0) * (1 + 1e-9), exact).valid())
        << equal;
    const auto offset = [&](double u) { return arc(u) + (u > 0 ? 1e-9 : 0.0); };
    EXPECT_FALSE(ArcLengthInverseFitter<double>::fit(c, arc(1.0), offset).valid()) << equal;
  }
}

// The odd fit is taken exactly when the squared legs agree to 8 eps, and is right to the
// fit's own tolerance, 32 eps, on both sides of that line: legs 0.5 and 0.5 (1 + k eps / 2),
// k = 0 to 12, whose squares differ by about k eps relative, at three angles.
TEST(ArcLengthInverse, TheOddFitFollowsItsThresholdAndMeetsTheTolerance) {
  RandomCorners corners;
  const double eps = std::numeric_limits<double>::epsilon();
  int odd = 0, general = 0;
  for (const double deg : {0.5, 7.0, 19.0})
    for (int k = 0; k <= 12; ++k) {
      const QuadraticBezier<3> c = corners.local(deg, 0.5, 0.5 * (1 + k * eps / 2));
      const double in2 = (c.control_point(1) - c.control_point(0)).squaredNorm();
      const double out2 = (c.control_point(2) - c.control_point(1)).squaredNorm();
      const ArcLengthInverse<double> inverse = fit(c);
      ASSERT_TRUE(inverse.valid()) << deg << " degrees, k = " << k;
      EXPECT_EQ(inverse.symmetric(), std::fabs(in2 - out2) <= 8 * eps * in2)
          << deg << " degrees, k = " << k;
      ++(inverse.symmetric() ? odd : general);
      const double length = QuadraticArcLength<3>(c)(1.0);
      EXPECT_LE(worst_error(c, inverse), 32 * eps * std::max(length, 1.0))
          << deg << " degrees, k = " << k << (inverse.symmetric() ? ", odd" : ", general");
    }
  EXPECT_GE(odd, 6);  // both sides of the line were seen
  EXPECT_GE(general, 6);
}

// Odd fits of the smallest and of float kinds: a straight "blend" (constant speed, 3 terms),
// and a float corner whose legs are exactly equal in float (the 99-20-101 triangle scaled by
// 2^-7), to float's tolerance.
TEST(ArcLengthInverse, OddFitsOfAStraightAndOfAFloatCorner) {
  const QuadraticBezier<3> straight(Vector3d(-0.5, 0, 0), Vector3d::Zero(), Vector3d(0.5, 0, 0));
  const ArcLengthInverse<double> line = fit(straight);
  ASSERT_TRUE(line.valid());
  EXPECT_TRUE(line.symmetric());
  EXPECT_EQ(line.terms(), 3);
  EXPECT_LE(worst_error(straight, line), 4 * std::numeric_limits<double>::epsilon());
  ASSERT_TRUE(line.has_rate());  // |b'| = 1 everywhere, so du/ds = 1
  for (const double s : {0.0, 0.3, 1.0})
    EXPECT_NEAR(line.with_rate(s).du_ds, 1.0, 4 * std::numeric_limits<double>::epsilon()) << s;

  using Vector3f = Eigen::Vector3f;
  const float scale = 1.0f / 128;
  const QuadraticBezier<3, float> cf(Vector3f(-101 * scale, 0, 0), Vector3f::Zero(),
                                     Vector3f(99 * scale, 20 * scale, 0));
  const QuadraticArcLength<3, float> arc(cf);
  const auto inverse =
      ArcLengthInverseFitter<float>::fit(cf, arc(1.0f), [&](float u) { return arc(u); });
  ASSERT_TRUE(inverse.valid());
  EXPECT_TRUE(inverse.symmetric());
  EXPECT_FALSE(inverse.has_rate());  // a float rate is far less accurate than float's 1 / sqrt
  const auto ref = ref_polygon(QuadraticBezier<3>(cf.control_points().cast<double>()));
  const double length = static_cast<double>(steadyfeed::test::bezier_length(ref, 1.0L));
  for (const double f : {0.0, 0.1, 0.35, 0.5, 0.8, 1.0}) {
    const float u = inverse(static_cast<float>(f * length));
    EXPECT_NEAR(static_cast<double>(steadyfeed::test::bezier_length(ref, u)), f * length,
                32 * std::numeric_limits<float>::epsilon() * std::max(length, 1.0))
        << f;
  }
}

// A path keeps only the fits that exist, each blend pointing at its own: on a zigzag whose
// corners alternate between sharp (no fit) and flat of different angles, every flat blend must
// answer parameter_at() from its fit, matching bisection on its own arc length, and the same
// holds after its segments are appended to a path that starts with more fits.
TEST(ArcLengthInverse, MixedPathsIndexTheirOwnFits) {
  std::vector<Vector3d> pts{Vector3d(0, 0, 0)};
  double heading = 0;
  for (int k = 0; k < 24; ++k) {
    const double turn = k % 3 == 0 ? 70.0 : 2.0 + 0.7 * k;  // sharp, then two flat of new angles
    heading += (k % 2 == 0 ? 1 : -1) * turn * M_PI / 180;
    pts.push_back(pts.back() + 3.0 * Vector3d(std::cos(heading), std::sin(heading), 0));
  }
  const steadyfeed::Path mixed = steadyfeed::test::parabola_path(pts, 0.5);
  steadyfeed::Path copy =
      steadyfeed::test::parabola_path(steadyfeed::test::polygon_circle(72, 20), 0.45);  // 71 fits
  const std::size_t offset = copy.size();
  for (const steadyfeed::Segment<double>& seg : mixed.segments()) copy.append(seg);
  int fitted = 0, sharp = 0;
  for (const auto& [path, first] :
       {std::pair<const steadyfeed::Path*, std::size_t>{&mixed, 0}, {&copy, offset}}) {
    for (std::size_t i = first; i < path->size(); ++i) {
      const steadyfeed::Segment<double>& seg = path->segment(i);
      if (seg.kind != steadyfeed::SegmentKind::parabola) continue;
      const bool flat = ArcLengthInverseFitter<double>::terms_needed(seg.local_parabola()) <=
                        ArcLengthInverse<double>::max_terms;
      ASSERT_EQ(path->has_inverse(i), flat) << i;
      ++(flat ? fitted : sharp);
      for (const double f : {0.1, 0.45, 0.9}) {
        const double s = f * seg.length;
        double lo = 0, hi = 1;
        for (int step = 0; step < 200 && hi - lo > 1e-17; ++step) {
          const double mid = (lo + hi) / 2;
          (path->arc_length(i, mid) < s ? lo : hi) = mid;
        }
        // A guess of 0 puts Newton far off; a fit ignores the guess.
        const double u = path->parameter_at(i, s, 0.0);
        EXPECT_LE(std::fabs(u - (lo + hi) / 2) * path->speed(i, u), 1e-13) << i << " at " << f;
      }
    }
  }
  // The inner vertices take turns 1 to 23: 3, 6, ..., 21 sharp, the other 16 at most 18 degrees.
  EXPECT_EQ(sharp, 2 * 7);
  EXPECT_EQ(fitted, 2 * 16);
}

// Corners sharper than about 25 degrees need more than max_terms terms: no fit, and the path
// still answers parameter_at() by Newton to rounding.
TEST(ArcLengthInverse, SharpCornersAreLeftToNewton) {
  RandomCorners corners;
  for (const double deg : {40.0, 60.0, 90.0, 135.0, 170.0}) {
    const QuadraticBezier<3> c = corners.next(deg, 1.0, 1.5);
    EXPECT_GT(ArcLengthInverseFitter<double>::terms_needed(c), ArcLengthInverse<double>::max_terms)
        << deg;
    EXPECT_FALSE(fit(c).valid()) << deg;

    steadyfeed::Path path;
    path.append(steadyfeed::Segment<double>::blend(
        steadyfeed::SegmentKind::parabola, c.control_point(1),
        c.control_point(0) - c.control_point(1), c.control_point(2) - c.control_point(1), 1));
    ASSERT_FALSE(path.has_inverse(0));
    const auto ref = ref_polygon(c);
    for (const double f : {0.1, 0.37, 0.5, 0.81}) {
      const double s = f * path.length();
      const double u = path.parameter_at(0, s, f);
      EXPECT_NEAR(static_cast<double>(steadyfeed::test::bezier_length(ref, u)), s, 1e-13) << deg;
    }
  }
}

// parameter_at() on a blend without a fit is right from any guess, parabola or rational,
// against long-double quadrature of the explicit speed. Started at the middle of a symmetric
// blend, where f'' = 0, the old error bound was zero and a long step went unchecked.
TEST(ArcLengthInverse, NewtonIsRightFromAnyGuess) {
  RandomCorners corners;
  for (const double deg : {40.0, 70.0, 90.0, 135.0, 170.0}) {
    const QuadraticBezier<3> c = corners.next(deg, 1.0, 1.0, true);
    steadyfeed::Path path;
    for (const auto& [kind, weight] : {std::pair{steadyfeed::SegmentKind::parabola, 1.0},
                                       {steadyfeed::SegmentKind::rational, 2.0},
                                       {steadyfeed::SegmentKind::rational, 0.5}})
      path.append(steadyfeed::Segment<double>::blend(
          kind, c.control_point(1), c.control_point(0) - c.control_point(1),
          c.control_point(2) - c.control_point(1), weight));
    for (std::size_t i = 0; i < path.size(); ++i) {
      ASSERT_FALSE(path.has_inverse(i));
      const double length = path.segment(i).length;
      for (const double f : {0.05, 0.3, 0.5, 0.7, 0.95})
        for (const double guess : {0.0, 0.25, 0.5, 0.75, 1.0}) {
          const double u = path.parameter_at(i, f * length, guess);
          const long double s = steadyfeed::test::segment_distance(path.segment(i), 0.0L, u);
          EXPECT_NEAR(static_cast<double>(s), f * length, 1e-13)
              << deg << " degrees, segment " << i << ", guess " << guess;
        }
    }
  }
}

// On the 72-gon every blend (5 degrees) is fitted, and the fit agrees with bisection on the
// library's closed-form arc length to rounding.
TEST(ArcLengthInverse, PathUsesFitsWhereTheyExistAndAgreesWithBisection) {
  const steadyfeed::Path path =
      steadyfeed::test::parabola_path(steadyfeed::test::polygon_circle(72, 20), 0.45);
  int blends = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path.segment(i).kind != steadyfeed::SegmentKind::parabola) continue;
    ++blends;
    ASSERT_TRUE(path.has_inverse(i)) << i;
    const double length = path.segment(i).length;
    for (const double f : {0.0, 1e-9, 0.25, 0.5, 0.999, 1.0}) {
      const double s = f * length;
      double lo = 0, hi = 1;
      for (int step = 0; step < 200 && hi - lo > 0; ++step) {
        const double mid = (lo + hi) / 2;
        if (mid <= lo || mid >= hi) break;
        (path.arc_length(i, mid) < s ? lo : hi) = mid;
      }
      const double u = path.parameter_at(i, s, 0.5);
      EXPECT_LE(std::fabs(u - (lo + hi) / 2) * path.speed(i, u), 1e-13) << i << " at " << f;
    }
  }
  EXPECT_EQ(blends, 71);
}

// The builder's blends have legs equal to rounding, so every one of them takes the odd fit, with
// half the nodes: on the 72-gon, a 2000-point spiral and a zigzag of alternating turns.
TEST(ArcLengthInverse, BuilderBlendsTakeTheOddFit) {
  std::vector<Vector3d> zigzag;
  for (int k = 0; k < 60; ++k)
    zigzag.emplace_back(1.7 * k, (k % 2) * (0.05 + 0.01 * (k % 7)), 0.3 * std::sin(k));
  for (const auto& points :
       {steadyfeed::test::polygon_circle(72, 20), steadyfeed::test::spiral(2000, 0.1), zigzag}) {
    const steadyfeed::Path path = steadyfeed::test::parabola_path(points, 0.45);
    int fitted = 0;
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (!path.has_inverse(i)) continue;
      ++fitted;
      EXPECT_TRUE(fit(path.segment(i).local_parabola()).symmetric()) << i;
    }
    EXPECT_GT(fitted, 40);
  }
}

// A float path fits in float, to float's tolerance.
TEST(ArcLengthInverse, FloatFitsToFloatRounding) {
  RandomCorners corners;
  const QuadraticBezier<3> c = corners.next(4.0, 2.0, 3.0);
  const QuadraticBezier<3, float> cf(c.control_points().cast<float>());
  const QuadraticArcLength<3, float> arc(cf);
  const auto inverse =
      ArcLengthInverseFitter<float>::fit(cf, arc(1.0f), [&](float u) { return arc(u); });
  ASSERT_TRUE(inverse.valid());
  const auto ref = ref_polygon(QuadraticBezier<3>(cf.control_points().cast<double>()));
  const double length = static_cast<double>(steadyfeed::test::bezier_length(ref, 1.0L));
  for (const double f : {0.0, 0.2, 0.5, 0.9, 1.0}) {
    const float u = inverse(static_cast<float>(f * length));
    EXPECT_NEAR(static_cast<double>(steadyfeed::test::bezier_length(ref, u)), f * length,
                64 * std::numeric_limits<float>::epsilon() * std::max(length, 1.0))
        << f;
  }
}

// Nothing to fit: zero or non-finite length, or a curve without extent.
TEST(ArcLengthInverse, DegenerateInputGivesNoFit) {
  const QuadraticBezier<3> point(Vector3d(1, 2, 3), Vector3d(1, 2, 3), Vector3d(1, 2, 3));
  const auto arc = [](double) { return 0.0; };
  EXPECT_FALSE(ArcLengthInverseFitter<double>::fit(point, 0.0, arc).valid());
  EXPECT_FALSE(ArcLengthInverseFitter<double>::fit(point, std::nan(""), arc).valid());
  EXPECT_FALSE(ArcLengthInverseFitter<double>::fit(point, 1.0, arc).valid());
  const ArcLengthInverse<double> none;
  EXPECT_FALSE(none.valid());
  EXPECT_EQ(none.terms(), 0);
}

}  // namespace

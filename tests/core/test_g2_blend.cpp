// The G2 corner blend (g2_blend.hpp, BlendShape::g2): its geometry against explicit Bernstein
// sums of its five control points, its closed forms against dense sampling, its arc length
// against long-double quadrature, and the stepper on it against finite differences of the
// stepped positions.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "reference.hpp"
#include "steadyfeed/core/g2_blend.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace ref = steadyfeed::test;

// A planar corner at the origin turning by theta, legs of length delta [mm].
struct Corner {
  Eigen::Vector3d d_in, d_out;
  double theta, delta;
};
Corner corner(double theta, double delta) {
  return {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(std::cos(theta), std::sin(theta), 0), theta,
          delta};
}

// The five control points as documented, in long double, about the vertex.
ref::RefPolygon control_polygon(const Eigen::Vector3d& e0, const Eigen::Vector3d& e2) {
  const long double a = 0.6L;
  ref::RefPolygon p(5, ref::RefPoint(3, 0));
  for (int d = 0; d < 3; ++d) {
    p[0][d] = e0(d);
    p[1][d] = a * e0(d);
    p[3][d] = a * e2(d);
    p[4][d] = e2(d);
  }
  return p;
}

// Curvature from second-order central differences of explicit Bernstein points [1/mm].
long double fd_curvature(const ref::RefPolygon& p, long double u, long double h = 1e-4L) {
  const auto a = ref::bezier_point(p, u - h), b = ref::bezier_point(p, u),
             c = ref::bezier_point(p, u + h);
  long double d1[3], d2[3];
  for (int k = 0; k < 3; ++k) {
    d1[k] = (c[k] - a[k]) / (2 * h);
    d2[k] = (c[k] - 2 * b[k] + a[k]) / (h * h);
  }
  const long double cx = d1[1] * d2[2] - d1[2] * d2[1], cy = d1[2] * d2[0] - d1[0] * d2[2],
                    cz = d1[0] * d2[1] - d1[1] * d2[0];
  const long double s = std::sqrt(d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]);
  return std::sqrt(cx * cx + cy * cy + cz * cz) / (s * s * s);
}

TEST(G2Blend, JetMatchesBernsteinSumsOfItsControlPoints) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-3, 3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d e0(coord(rng), coord(rng), coord(rng)),
        e2(coord(rng), coord(rng), coord(rng));
    const G2Blend<3, double> blend(e0, e2);
    const auto poly = control_polygon(e0, e2);
    for (int k = 1; k < 20; ++k) {
      const double u = k / 20.0;
      const auto j = blend.jet(u);
      const auto p = ref::bezier_point(poly, u);
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(j.point(d), static_cast<double>(p[d]), 1e-13);
      EXPECT_NEAR(j.first.norm(), static_cast<double>(ref::bezier_speed(poly, u)), 1e-12);
      // Second and third derivatives against differences of the first and second.
      const double h = 1e-5, ul = u - h, ur = u + h;
      const Eigen::Vector3d d2 = (blend.jet(ur).first - blend.jet(ul).first) / (ur - ul);
      const Eigen::Vector3d d3 = (blend.jet(ur).second - blend.jet(ul).second) / (ur - ul);
      EXPECT_LT((d2 - j.second).norm(), 1e-7 * (1 + j.second.norm())) << u;
      EXPECT_LT((d3 - blend.third_derivative(u)).norm(), 1e-7 * (1 + d3.norm())) << u;
    }
    // The ends exactly, and the same curve as the Bezier class's de Casteljau.
    EXPECT_EQ(blend.point(0.0), e0);
    EXPECT_EQ(blend.point(1.0), e2);
    EXPECT_LT((blend.as_bezier().point(0.3) - blend.point(0.3)).norm(), 1e-14);
  }
}

TEST(G2Blend, CurvatureIsZeroAtTheEndsAndPeaksInTheMiddleAsTheClosedFormSays) {
  for (double deg : {1.0, 10.0, 30.0, 60.0, 90.0, 120.0, 150.0, 170.0, 175.0}) {
    const Corner c = corner(deg * M_PI / 180, 1.3);
    const auto poly = control_polygon(-c.delta * c.d_in, c.delta * c.d_out);
    // Ends, from the control points: (n-1)/n |dP0 x dP1| / |dP0|^3 with dP0, dP1 collinear.
    const G2Blend<3, double> blend(-c.delta * c.d_in, c.delta * c.d_out);
    for (double u : {0.0, 1.0}) {
      const auto j = blend.jet(u);
      EXPECT_LT(j.first.cross(j.second).norm(), 1e-12) << deg;
    }
    const double closed = g2_peak_curvature(c.delta, c.theta);
    long double peak = 0, peak_u = 0, prev = 0;
    for (int k = 1; k < 2000; ++k) {
      const long double u = k / 2000.0L, kappa = fd_curvature(poly, u);
      if (kappa > peak) {
        peak = kappa;
        peak_u = u;
      }
      // Continuous: no step between neighbours beyond the slope's share (blends up to 150 deg
      // have peaks wide enough for this grid).
      if (k > 1 && deg <= 150) {
        EXPECT_LT(std::fabs(kappa - prev), 0.02 * closed) << "jump at " << u;
      }
      prev = kappa;
    }
    EXPECT_NEAR(static_cast<double>(peak) / closed, 1.0, 1e-5) << deg;
    EXPECT_NEAR(static_cast<double>(peak_u), 0.5, 1e-9) << deg;
    // Near the ends the curvature falls to zero linearly in u.
    EXPECT_LT(static_cast<double>(fd_curvature(poly, 1e-3L)), 0.02 * closed) << deg;
  }
}

TEST(G2Blend, ToleranceHoldsOnRandomCornersByDenseSampling) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> angle(0.2, 174.0), tol(0.005, 0.5), edge(0.05, 20);
  int exact = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double theta = angle(rng) * M_PI / 180, eps = tol(rng);
    const std::vector<Eigen::Vector3d> pts{
        Eigen::Vector3d(-edge(rng), 0, 0), Eigen::Vector3d(0, 0, 0),
        edge(rng) * Eigen::Vector3d(std::cos(theta), std::sin(theta), 0)};
    PathSettings settings;
    settings.blend = {BlendShape::g2, BlendSizing::tolerance, eps, 1.0};
    const PathSet set = build_paths(pts, settings);
    ASSERT_EQ(set.runs.size(), 1u);
    const Path& path = set.runs[0];
    const CornerReport& r = path.corners().at(0);
    double nearest = 1e300;
    for (std::size_t i = 0; i < path.size(); ++i) {
      const auto& seg = path.segment(i);
      if (seg.kind != SegmentKind::g2) continue;
      for (int k = 0; k <= 4000; ++k) nearest = std::min(nearest, seg.point(k / 4000.0).norm());
    }
    EXPECT_LE(nearest, eps * (1 + 1e-12)) << trial;
    EXPECT_NEAR(nearest, r.deviation, 1e-9 * (1 + r.deviation)) << trial;
    if (!r.capped) {
      EXPECT_NEAR(nearest, eps, 1e-9 * eps) << trial;
      ++exact;
    }
  }
  EXPECT_GT(exact, 50);
}

TEST(G2Blend, BuilderCapsCollinearReversalAndReport) {
  PathSettings settings;
  settings.blend = {BlendShape::g2, BlendSizing::delta, 10.0, 1.0};
  // Short edge (4 mm): capped to half of it.
  const PathSet capped = build_paths({{0, 0, 0}, {30, 0, 0}, {30, 4, 0}, {60, 4, 0}}, settings);
  const auto& corners = capped.runs.at(0).corners();
  ASSERT_EQ(corners.size(), 2u);
  for (const CornerReport& r : corners) {
    EXPECT_TRUE(r.capped);
    EXPECT_DOUBLE_EQ(r.delta, 2.0);
    EXPECT_DOUBLE_EQ(r.delta_requested, 10.0);
    // From the control points: 0.425 delta sin(theta/2) and the middle curvature.
    EXPECT_NEAR(r.deviation, 0.425 * 2.0 * std::sin(M_PI / 4), 1e-12);
    EXPECT_NEAR(r.peak_curvature, 6 * std::sin(M_PI / 4) / (4.84 * 2.0 * 0.5), 1e-12);
  }
  EXPECT_EQ(capped.diagnostics.capped, 2u);
  // Collinear: no blend; reversal: a stop that splits the run.
  const PathSet straight = build_paths({{0, 0, 0}, {10, 0, 0}, {20, 1e-8, 0}}, settings);
  EXPECT_EQ(straight.diagnostics.collinear, 1u);
  for (const auto& seg : straight.runs.at(0).segments()) EXPECT_EQ(seg.kind, SegmentKind::line);
  const PathSet back = build_paths({{0, 0, 0}, {10, 0, 0}, {0, 0.1, 0}}, settings);
  EXPECT_EQ(back.diagnostics.stops, 1u);
  EXPECT_EQ(back.runs.size(), 2u);
}

TEST(G2Blend, ArcLengthAndItsFittedInverseMatchQuadrature) {
  for (double deg : {3.0, 20.0, 90.0, 125.0, 160.0, 175.0}) {
    const Corner c = corner(deg * M_PI / 180, 0.7);
    Path path;
    path.append(Segment<double>::blend(SegmentKind::g2, Eigen::Vector3d(5, 6, 7), -c.delta * c.d_in,
                                       c.delta * c.d_out, 1.0));
    const auto poly = control_polygon(-c.delta * c.d_in, c.delta * c.d_out);
    // Corners up to about 130 degrees answer from the fitted pieces, sharper ones by Newton.
    EXPECT_EQ(path.has_inverse(0), deg <= 130) << deg;
    for (int k = 0; k <= 64; ++k) {
      const double u = k / 64.0;
      const long double s = ref::bezier_length(poly, u);
      EXPECT_NEAR(path.arc_length(0, u), static_cast<double>(s), 1e-13) << deg << " " << u;
      // And back: u from s, whatever the guess.
      EXPECT_NEAR(path.parameter_at(0, static_cast<double>(s), 0.5), u, 1e-12) << deg;
    }
  }
}

TEST(G2Blend, FittedPiecesMatchQuadratureBetweenTheirNodes) {
  // u(s) and du/ds from the fitted pieces at random arc lengths, against the arc length and the
  // speed of the explicit Bernstein curve in long double: s(u(s)) within the fit's tolerance
  // (32 eps max(length, 1 mm) against the Gauss table, itself within 1e-14 relative) and
  // du/ds |b'(u)| within 1e-11 of 1, on every piece, mirrored half included, general (4 a
  // half) and paired (32 or 64) alike: delta 4 mm and 120-130 degrees take paired pieces.
  std::mt19937_64 rng(20);
  for (double deg : {5.0, 45.0, 100.0, 120.0, 130.0})
    for (double delta : {0.05, 0.7, 4.0}) {
      const Corner c = corner(deg * M_PI / 180, delta);
      Path path;
      path.append(Segment<double>::blend(SegmentKind::g2, Eigen::Vector3d(-3, 2, 9),
                                         -c.delta * c.d_in, c.delta * c.d_out, 1.0));
      ASSERT_TRUE(path.has_inverse(0)) << deg << " " << delta;
      const auto poly = control_polygon(-c.delta * c.d_in, c.delta * c.d_out);
      const double length = path.segment(0).length;
      std::uniform_real_distribution<double> along(0.0, length);
      for (int k = 0; k < 64; ++k) {
        const double s = k == 0 ? 0.0 : k == 1 ? length : along(rng);
        const auto r = path.fitted(0, s);
        const long double back = ref::bezier_length(poly, r.u);
        EXPECT_NEAR(static_cast<double>(back), s, 5e-14 * std::max(length, 1.0))
            << deg << " " << delta << " s " << s;
        // A general piece may lack an accurate rate (du_ds = 0: the tick takes 1 / |b'|); a
        // paired one may not.
        if (path.segment(0).g2_pieces > BasicPath<double>::g2_general_pieces) {
          EXPECT_GT(r.du_ds, 0.0) << deg << " " << delta << " s " << s;
        }
        if (r.du_ds == 0) continue;
        const long double rate = r.du_ds * ref::bezier_speed(poly, r.u);
        EXPECT_NEAR(static_cast<double>(rate), 1.0, 1e-11) << deg << " " << delta << " s " << s;
      }
    }
}

// A zigzag of G2 corners sized by tolerance.
Path g2_zigzag(double turn_deg, double tolerance) {
  PathSettings settings;
  settings.blend = {BlendShape::g2, BlendSizing::tolerance, tolerance, 1.0};
  return build_paths(ref::zigzag(8, turn_deg, 6.0), settings).runs.at(0);
}

TEST(G2Blend, ExactStepperRippleAndEndOnG2Paths) {
  const MotionSettings motion{20.0, 500.0, 1e-3};
  for (double turn : {5.0, 45.0, 90.0, 150.0}) {
    const Path path = g2_zigzag(turn, 0.05);
    const auto sps = ref::run_all(path, motion, StepperMode::exact);
    ASSERT_FALSE(sps.empty());
    const TrapezoidProfile<double> profile(path.length(), motion);
    EXPECT_LE(ref::ripple(path, sps, motion, profile), 1e-9) << turn;
    EXPECT_EQ(sps.back().position, path.end_point());
    // No drift: every setpoint's s is the profile's, and its point is the path's at that s.
    for (std::size_t k = 0; k + 1 < sps.size(); k += 97) {
      const long double s = ref::travelled(path, sps.front(), sps[k]);
      EXPECT_NEAR(static_cast<double>(s), profile.at_tick(static_cast<std::int64_t>(k)).s, 1e-9);
    }
  }
}

TEST(G2Blend, TaylorStepperFollowsG2PathsAsWellAsParabolas) {
  // The paper's stepper has no ripple guarantee: on G2 blends it must stay within the paper's
  // 0.1 % level or within 2.5 times its ripple on parabolas of the same tolerance (about 2 at
  // 90 degrees, where the G2 blend's parametric speed varies more), and end exactly.
  const MotionSettings motion{20.0, 500.0, 1e-3};
  for (double turn : {10.0, 90.0}) {
    double ripples[2];
    for (int g2 = 0; g2 < 2; ++g2) {
      PathSettings settings;
      settings.blend = {g2 ? BlendShape::g2 : BlendShape::parabola, BlendSizing::tolerance, 0.05,
                        1.0};
      const Path path = build_paths(ref::zigzag(8, turn, 6.0), settings).runs.at(0);
      const auto sps = ref::run_all(path, motion, StepperMode::taylor);
      ASSERT_FALSE(sps.empty());
      EXPECT_EQ(sps.back().position, path.end_point());
      ripples[g2] = ref::ripple(path, sps, motion, TrapezoidProfile<double>(path.length(), motion));
    }
    EXPECT_LE(ripples[1], std::max(2.5 * ripples[0], 1e-3)) << turn;
  }
}

// Largest third difference of the stepped positions over cruise ticks, / Ts^3 [mm/s^3].
double peak_jerk(const std::vector<Setpoint>& sps, const TrapezoidProfile<double>& profile,
                 double ts) {
  double worst = 0;
  for (std::size_t k = 0; k + 3 < sps.size(); ++k) {
    if (sps[k].t < profile.cruise_begin() || sps[k + 3].t > profile.cruise_end()) continue;
    const Eigen::Vector3d d3 =
        sps[k + 3].position - 3 * sps[k + 2].position + 3 * sps[k + 1].position - sps[k].position;
    worst = std::max(worst, d3.norm() / (ts * ts * ts));
  }
  return worst;
}

TEST(G2Blend, SteppedJerkIsBoundedAndIndependentOfTheServoPeriod) {
  // Finite differences of stepped positions: the parabola's jerk grows as 1/Ts, the G2 blend's
  // stays at v^3 max d kappa/ds.
  PathSettings settings;
  for (BlendShape shape : {BlendShape::parabola, BlendShape::g2}) {
    // Blends (delta 2.35 mm) long against three ticks (0.03 mm): the third differences
    // resolve the G2 blend's jerk.
    settings.blend = {shape, BlendSizing::tolerance, 0.5, 1.0};
    const double theta = 60.0 * M_PI / 180, v = 10.0;
    const Path path = build_paths(ref::zigzag(6, 60.0, 8.0), settings).runs.at(0);
    double jerk[2];
    const double periods[2] = {1e-3, 2.5e-4};
    for (int p = 0; p < 2; ++p) {
      const MotionSettings motion{v, 500.0, periods[p]};
      const TrapezoidProfile<double> profile(path.length(), motion);
      jerk[p] = peak_jerk(ref::run_all(path, motion, StepperMode::exact), profile, periods[p]);
    }
    if (shape == BlendShape::g2) {
      EXPECT_NEAR(jerk[1] / jerk[0], 1.0, 0.1);
      // At the blend's ends the jerk is v^3 d kappa/ds = v^3 3a sin(theta) / (8 (1-a)^3 delta^2)
      // (the curvature slope from the control points), and no point of the blend much more.
      const double delta = path.corners().at(0).delta;
      const double end = v * v * v * 3 * 0.6 * std::sin(theta) / (8 * 0.064 * delta * delta);
      std::printf("G2 jerk %.6g (1 ms) %.6g (0.25 ms), end formula %.6g mm/s^3\n", jerk[0], jerk[1],
                  end);
      EXPECT_GT(jerk[1], 0.95 * end);
      EXPECT_LT(jerk[1], 1.5 * end);
    } else {
      EXPECT_GT(jerk[1] / jerk[0], 3.0);
    }
  }
}

}  // namespace

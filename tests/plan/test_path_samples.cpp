// The samples of a path that the feasibility units bound (path_samples.hpp): order, density,
// refined peaks against an independent dense search, and bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_samples.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

TEST(PathSamples, SamplesAreOrderedAndDenseEnough) {
  const Path path = fx::circle();
  const auto samples = path_samples(path, LinearDelta{});
  for (std::size_t k = 1; k < samples.size(); ++k) {
    ASSERT_GE(samples[k].where.s, samples[k - 1].where.s - 1e-12) << k;
    ASSERT_LE(samples[k].where.s - samples[k - 1].where.s, 0.5 + 1e-12) << k;
  }
  EXPECT_NEAR(samples.front().where.s, 0.0, 1e-15);
  EXPECT_NEAR(samples.back().where.s, path.length(), 1e-9);
}

// Where f peaks on [0, 1], found without the library: the best of n + 1 uniform points, then
// 200 ternary steps between its neighbours. T is the arithmetic (double or long double).
template <typename T, typename F>
T dense_argmax(const F& f, int n) {
  int best = 0;
  for (int j = 1; j <= n; ++j)
    if (f(static_cast<T>(j) / n) > f(static_cast<T>(best) / n)) best = j;
  T lo = std::max(0, best - 1) / static_cast<T>(n);
  T hi = std::min(n, best + 1) / static_cast<T>(n);
  for (int step = 0; step < 200; ++step) {
    const T m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    (f(m1) < f(m2) ? lo : hi) = f(m1) < f(m2) ? m1 : m2;
  }
  return lo;
}

// The scanned peaks of every refined quantity (curvature, |J_i t|, |G_i|) on blends from gentle
// to nearly reversing agree with an independent search: 20 000 uniform samples of the blend, then
// a ternary search of 200 steps around the best, with the tangent and curvature computed here.
// The turning angles span the grid sizes of blend_intervals() (16 up to 64 intervals), at the
// centre and near the edge of a delta's workspace, where the joint terms change fastest.
template <typename K>
void expect_refined_peaks_match_a_dense_search(const K& kin) {
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0, 10, 5), Eigen::Vector3d(70, -55, 5)})
    for (const double degrees : {5.0, 20.0, 90.0, 120.0, 150.0, 160.0, 166.0, 170.0, 174.5}) {
      const double a = degrees * M_PI / 180;
      const std::vector<Eigen::Vector3d> pts = {
          c + Eigen::Vector3d(-30, 0, 0), c,
          c + Eigen::Vector3d(30 * std::cos(a), 30 * std::sin(a), 0)};
      const Path path = fx::parabola_path(pts, 4.0);
      const std::vector<PathSample> samples = path_samples(path, kin);
      for (std::size_t i = 0; i < path.size(); ++i) {
        const Segment<double>& seg = path.segment(i);
        if (seg.kind == SegmentKind::line) continue;
        const auto quantity = [&](double u, int q) {
          const auto jet = seg.jet(u);
          const double speed = jet.first.norm();
          const Eigen::Vector3d t = jet.first / speed;
          const Eigen::Vector3d k = (jet.second - jet.second.dot(t) * t) / (speed * speed);
          Eigen::Vector3d jt, g;
          EXPECT_EQ(kin.tangent_terms(jet.point, t, k, jt, g), KinematicsStatus::ok);
          return q == 0 ? k.norm() : q <= 3 ? std::fabs(jt(q - 1)) : std::fabs(g(q - 4));
        };
        for (int q = 0; q < 7; ++q) {
          const double lo = dense_argmax<double>([&](double u) { return quantity(u, q); }, 20000);
          const double reference = std::max({quantity(lo, q), quantity(0.0, q), quantity(1.0, q)});
          double scanned = 0;
          for (const PathSample& p : samples) {
            if (p.where.segment != i) continue;
            scanned = std::max(scanned, q == 0   ? p.curvature.norm()
                                        : q <= 3 ? std::fabs(p.jt(q - 1))
                                                 : std::fabs(p.g(q - 4)));
          }
          EXPECT_NEAR(scanned, reference, 1e-10 * reference)
              << degrees << " degrees at " << c.transpose() << ", quantity " << q;
        }
      }
    }
}

TEST(PathSamples, RefinedPeaksMatchADenseSearch) {
  expect_refined_peaks_match_a_dense_search(LinearDelta{});
  expect_refined_peaks_match_a_dense_search(Cartesian{});
}

// Curvature of a Bezier curve with control points `p` at u, from its explicit derivative
// polygons in long double: |b' x b''| / |b'|^3.
long double reference_curvature(const fx::RefPolygon& p, long double u) {
  const int n = static_cast<int>(p.size()) - 1;
  fx::RefPolygon d1(n, fx::RefPoint(3)), d2(n - 1, fx::RefPoint(3));
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) d1[k][d] = n * (p[k + 1][d] - p[k][d]);
  for (int k = 0; k + 1 < n; ++k)
    for (int d = 0; d < 3; ++d) d2[k][d] = (n - 1) * (d1[k + 1][d] - d1[k][d]);
  const fx::RefPoint a = fx::bezier_point(d1, u), b = fx::bezier_point(d2, u);
  const fx::RefPoint cross = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                              a[0] * b[1] - a[1] * b[0]};
  return fx::norm(cross) / std::pow(fx::norm(a), 3);
}

// The scan takes a symmetric parabola's or G2 blend's curvature peak from its grid point at
// u = 1/2, without a search: the largest sampled curvature equals an independent dense search
// over the blend (4000 points, then 200 ternary steps), for turning angles up to near the
// reversal threshold; for the parabola also the closed form sin(theta/2) / (delta cos^2(theta/2)).
TEST(PathSamples, CurvaturePeakOfASymmetricBlendIsItsMiddleSample) {
  for (const BlendShape shape : {BlendShape::parabola, BlendShape::g2})
    for (const double degrees : {5.0, 45.0, 90.0, 150.0, 166.0, 174.5}) {
      const double theta = degrees * M_PI / 180;
      PathSettings settings;
      settings.blend = {shape, BlendSizing::delta, 3.0, 1.0};
      const Path path =
          build_paths(
              {{-30, 10, 5}, {0, 10, 5}, {30 * std::cos(theta), 10 + 30 * std::sin(theta), 5}},
              settings)
              .runs.at(0);
      ASSERT_EQ(path.size(), 3u);
      const Segment<double>& seg = path.segment(1);
      const fx::RefPolygon control = shape == BlendShape::g2
                                         ? fx::g2_quartic(seg)
                                         : fx::RefPolygon{{seg.p0.x(), seg.p0.y(), seg.p0.z()},
                                                          {seg.p1.x(), seg.p1.y(), seg.p1.z()},
                                                          {seg.p2.x(), seg.p2.y(), seg.p2.z()}};
      const long double lo = dense_argmax<long double>(
          [&](long double u) { return reference_curvature(control, u); }, 4000);
      const double reference = static_cast<double>(reference_curvature(control, lo));
      double scanned = 0;
      for (const PathSample& p : path_samples(path, LinearDelta{}))
        if (p.where.segment == 1) scanned = std::max(scanned, p.curvature.norm());
      EXPECT_NEAR(scanned, reference, 1e-11 * reference) << degrees << " degrees";
      EXPECT_NEAR(static_cast<double>(lo), 0.5, 1e-6) << degrees << " degrees";
      if (shape == BlendShape::parabola) {
        const double c = std::cos(theta / 2);
        EXPECT_NEAR(scanned, std::sin(theta / 2) / (3.0 * c * c), 1e-11 * reference) << degrees;
      }
    }
}

// A symmetric parabola turning by theta has |b'|^2 / 4 = L^2 (cos^2(theta / 2) + 4 (u - 1/2)^2
// sin^2(theta / 2)) for edges of length L, so its curvature peak's half width in u is
// w = cot(theta / 2) / 2: the grid is the smallest even count of steps of at most w / 4, within
// 16 and ScanSettings::blend_samples.
TEST(PathSamples, GridIntervalsFollowTheWidthOfTheCurvaturePeak) {
  const ScanSettings scan;
  for (const double degrees : {1.8, 45.0, 120.0, 150.0, 160.0, 165.0, 170.0, 175.0}) {
    const double theta = degrees * M_PI / 180;
    const Path path = fx::parabola_path(
        {{-30, 10, 5}, {0, 10, 5}, {30 * std::cos(theta), 10 + 30 * std::sin(theta), 5}}, 2.0);
    const double w = 0.5 / std::tan(theta / 2);
    int expected = static_cast<int>(std::ceil(4 / w));
    expected = std::clamp(expected + expected % 2, 16, scan.blend_samples);
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (path.segment(i).kind != SegmentKind::parabola) continue;
      EXPECT_EQ(detail::blend_intervals(path.segment(i), scan), expected) << degrees;
      std::size_t count = 0;
      for (const PathSample& p : path_samples(path, LinearDelta{}, scan))
        count += p.where.segment == i;
      EXPECT_GE(count, static_cast<std::size_t>(expected) + 1) << degrees;
      EXPECT_LE(count, static_cast<std::size_t>(expected) + 1 + 7) << degrees;
    }
  }
  // Other shapes keep the full grid.
  ScanSettings odd;
  odd.blend_samples = 33;
  Segment<double> rational;
  rational.kind = SegmentKind::rational;
  EXPECT_EQ(detail::blend_intervals(rational, odd), 34);
}

TEST(PathSamples, OutsideTheWorkspaceAndBadSettingsThrow) {
  const LinearDelta delta;
  // 300 mm from the centre is beyond the default arms' reach.
  const Path far = fx::parabola_path({{0, 0, 0}, {300, 0, 0}, {300, 10, 0}}, 1.0);
  try {
    max_constant_speed(far, delta, MachineLimits{}, 0.0);
    ADD_FAILURE() << "an unreachable path was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::workspace);
    EXPECT_NE(std::string(e.what()).find("outside the workspace"), std::string::npos) << e.what();
  }
  const Path path = fx::circle();
  ScanSettings bad;
  bad.line_spacing = 0;
  EXPECT_THROW(path_samples(path, delta, bad), Error);
  bad = ScanSettings{};
  bad.blend_samples = 0;
  EXPECT_THROW(path_samples(path, delta, bad), Error);
  EXPECT_THROW(path_samples(Path{}, delta), Error);
}

}  // namespace

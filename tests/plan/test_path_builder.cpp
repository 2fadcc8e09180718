// Path building: tolerance, tangent continuity, end points, degenerate input and the paper's
// examples. Deviation is measured by dense sampling, independent of the closed-form relation.
#include <gtest/gtest.h>

#include <random>

#include "reference.hpp"
#include "steadyfeed/plan/path_builder.hpp"

namespace {

using namespace steadyfeed;
using Eigen::Vector3d;

// Distance from `v` to segment `seg` by 257 samples and a ternary refinement.
double sampled_distance(const Segment<double>& seg, const Vector3d& v) {
  constexpr int n = 256;
  int best = 0;
  double best_d = 1e300;
  for (int k = 0; k <= n; ++k) {
    const double d = (seg.point(static_cast<double>(k) / n) - v).norm();
    if (d < best_d) best_d = d, best = k;
  }
  double lo = std::max(0, best - 1) / double(n), hi = std::min(n, best + 1) / double(n);
  for (int it = 0; it < 60; ++it) {
    const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
    if ((seg.point(a) - v).norm() < (seg.point(b) - v).norm())
      hi = b;
    else
      lo = a;
  }
  return std::min(best_d, (seg.point((lo + hi) / 2) - v).norm());
}

std::vector<Vector3d> random_polyline(std::mt19937& rng, std::size_t corners) {
  std::uniform_real_distribution<double> angle(1.0, 178.0), edge(0.01, 50.0), unit(-1, 1);
  std::vector<Vector3d> pts{Vector3d(0, 0, 0)};
  Vector3d dir(1, 0, 0);
  pts.push_back(pts.back() + edge(rng) * dir);
  for (std::size_t i = 0; i < corners; ++i) {
    // Rotate dir by the wanted turning angle about a random axis perpendicular to it.
    Vector3d axis = dir.cross(Vector3d(unit(rng), unit(rng), unit(rng))).normalized();
    const double theta = angle(rng) * M_PI / 180;
    dir = (Eigen::AngleAxisd(theta, axis) * dir).normalized();
    pts.push_back(pts.back() + edge(rng) * dir);
  }
  return pts;
}

void check_tolerance_everywhere(BlendSettings blend) {
  std::mt19937 rng(42);
  const auto pts = random_polyline(rng, 10000);
  PathSettings settings;
  settings.blend = blend;
  const PathSet set = build_paths(pts, settings);
  std::size_t checked = 0;
  double worst = 0;
  for (const Path& run : set.runs) {
    for (const auto& seg : run.segments()) {
      if (seg.corner < 0) continue;
      const CornerReport& c = run.corners()[static_cast<std::size_t>(seg.corner)];
      const double d = sampled_distance(seg, pts[c.vertex]);
      worst = std::max(worst, d);
      ASSERT_LE(d, blend.size + 1e-9) << "vertex " << c.vertex;
      // The reported deviation is the measured one.
      ASSERT_NEAR(d, c.deviation, 1e-9) << "vertex " << c.vertex;
      ++checked;
    }
  }
  EXPECT_GT(checked, 9000u);
  EXPECT_GT(worst, 0.5 * blend.size);  // the tolerance is used, not just respected
}

TEST(PathBuilder, ToleranceHoldsParabola) {
  check_tolerance_everywhere({BlendShape::parabola, BlendSizing::tolerance, 0.05, 1.0});
}
TEST(PathBuilder, ToleranceHoldsCircular) {
  check_tolerance_everywhere({BlendShape::circular, BlendSizing::tolerance, 0.05, 1.0});
}
TEST(PathBuilder, ToleranceHoldsRationalHeavy) {
  check_tolerance_everywhere({BlendShape::rational, BlendSizing::tolerance, 0.05, 3.0});
}
TEST(PathBuilder, ToleranceHoldsRationalLight) {
  check_tolerance_everywhere({BlendShape::rational, BlendSizing::tolerance, 0.02, 0.4});
}

TEST(PathBuilder, TangentContinuousAndEndpointsExact) {
  std::mt19937 rng(3);
  const auto pts = random_polyline(rng, 2000);
  for (BlendShape shape : {BlendShape::parabola, BlendShape::circular, BlendShape::rational}) {
    PathSettings settings;
    settings.blend = {shape, BlendSizing::delta, 0.8, 2.5};
    const PathSet set = build_paths(pts, settings);
    ASSERT_FALSE(set.runs.empty());
    EXPECT_EQ(set.runs.front().start_point(), pts.front());
    EXPECT_EQ(set.runs.back().end_point(), pts.back());
    for (const Path& run : set.runs) {
      for (std::size_t i = 0; i + 1 < run.size(); ++i) {
        const auto a = run.segment(i).jet(1.0), b = run.segment(i + 1).jet(0.0);
        EXPECT_EQ(a.point, b.point) << i;  // no gaps
        EXPECT_LT((a.first.normalized() - b.first.normalized()).norm(), 1e-12) << i;
      }
    }
  }
}

TEST(PathBuilder, PaperFourPointExample) {
  const std::vector<Vector3d> pts{{0, 0, 0}, {30, 0, 0}, {30, 20, 0}, {60, 20, 0}};
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, 1.0, 1.0};
  const PathSet set = build_paths(pts, settings);
  ASSERT_EQ(set.runs.size(), 1u);
  const Path& path = set.runs[0];
  ASSERT_EQ(path.size(), 5u);  // line, blend, line, blend, line
  ASSERT_EQ(path.corners().size(), 2u);
  for (const CornerReport& c : path.corners()) {
    EXPECT_NEAR(c.turning_angle, M_PI / 2, 1e-15);
    EXPECT_DOUBLE_EQ(c.delta, 1.0);
    EXPECT_FALSE(c.capped);
    EXPECT_NEAR(c.deviation, 0.5 * std::sin(M_PI / 4), 1e-15);
    // MATH 1: peak curvature tan(theta/2) / (delta cos(theta/2)) = sqrt(2) for 90 degrees.
    EXPECT_NEAR(c.peak_curvature, std::sqrt(2.0), 1e-12);
  }
  // Length: 29 + 18 + 29 = 76 mm of lines plus two blends, each measured by independent quadrature.
  const long double blend =
      test::bezier_length(test::to_ref(path.segment(1).as_parabola().control_points()), 1.0L);
  EXPECT_NEAR(path.length(), static_cast<double>(76.0L + 2 * blend), 1e-12);
}

TEST(PathBuilder, PaperCircleExample) {
  const double radius = 20;
  std::vector<Vector3d> pts;
  for (int k = 0; k <= 72; ++k) {
    const double a = 2 * M_PI * k / 72;
    pts.emplace_back(radius * std::cos(a), radius * std::sin(a), 0);
  }
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, 0.45, 1.0};
  const PathSet set = build_paths(pts, settings);
  ASSERT_EQ(set.runs.size(), 1u);
  EXPECT_EQ(set.diagnostics.blended, 71u);
  EXPECT_EQ(set.diagnostics.capped, 0u);
  const double theta = 2 * M_PI / 72;
  EXPECT_NEAR(set.diagnostics.max_deviation, 0.45 / 2 * std::sin(theta / 2), 1e-15);
}

TEST(PathBuilder, CapIsTheExactRule) {
  // Edges 1 and 0.3: the blend at the middle vertex is capped to 0.15 = 0.3 / 2.
  const std::vector<Vector3d> pts{{0, 0, 0}, {1, 0, 0}, {1, 0.3, 0}};
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, 1.0, 1.0};
  const PathSet set = build_paths(pts, settings);
  const CornerReport& c = set.runs[0].corners()[0];
  EXPECT_TRUE(c.capped);
  EXPECT_DOUBLE_EQ(c.delta, 0.15);
  EXPECT_EQ(set.diagnostics.capped, 1u);
}

TEST(PathBuilder, ToleranceSizingUsesExactRelation) {
  const double theta = M_PI / 3, eps = 0.01;
  const std::vector<Vector3d> pts{
      {-10, 0, 0}, {0, 0, 0}, {10 * std::cos(theta), 10 * std::sin(theta), 0}};
  for (BlendShape shape : {BlendShape::parabola, BlendShape::circular}) {
    PathSettings settings;
    settings.blend = {shape, BlendSizing::tolerance, eps, 1.0};
    const CornerReport c = build_paths(pts, settings).runs[0].corners()[0];
    const double want =
        shape == BlendShape::parabola ? 2 * eps / std::sin(theta / 2) : eps / std::tan(theta / 4);
    EXPECT_NEAR(c.delta, want, 1e-14);
    EXPECT_NEAR(c.deviation, eps, 1e-15);
  }
}

TEST(PathBuilder, PerVertexOverride) {
  const std::vector<Vector3d> pts{{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {20, 10, 0}};
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, 1.0, 1.0};
  settings.overrides.push_back({2, {BlendShape::circular, BlendSizing::delta, 0.25, 1.0}});
  const PathSet set = build_paths(pts, settings);
  const auto& corners = set.runs[0].corners();
  EXPECT_DOUBLE_EQ(corners[0].delta, 1.0);
  EXPECT_DOUBLE_EQ(corners[1].delta, 0.25);
  EXPECT_NEAR(corners[1].weight, std::cos(M_PI / 4), 1e-15);
}

TEST(PathBuilder, DuplicatesAreMergedAndCounted) {
  const std::vector<Vector3d> pts{{0, 0, 0}, {0, 0, 0}, {5, 0, 0}, {5, 0, 1e-12}, {5, 5, 0}};
  PathSettings settings;
  const PathSet set = build_paths(pts, settings);
  EXPECT_EQ(set.diagnostics.merged_points, 2u);
  EXPECT_EQ(set.diagnostics.blended, 1u);
  EXPECT_EQ(set.runs[0].corners()[0].vertex, 2u);  // named by the caller's index
}

TEST(PathBuilder, CollinearVertexGetsNoBlend) {
  const std::vector<Vector3d> pts{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 1e-12, 0}};
  PathSettings settings;
  settings.collinear_angle_deg = 1e-6;
  const PathSet set = build_paths(pts, settings);
  EXPECT_EQ(set.diagnostics.collinear, 2u);
  EXPECT_EQ(set.diagnostics.blended, 0u);
  for (const auto& seg : set.runs[0].segments()) EXPECT_EQ(seg.kind, SegmentKind::line);
  EXPECT_NEAR(set.runs[0].length(), 3.0, 1e-12);
}

TEST(PathBuilder, NearReversalSplitsIntoRunsWithExactStop) {
  const double a = 177 * M_PI / 180;
  const std::vector<Vector3d> pts{
      {0, 0, 0}, {10, 0, 0}, {10 + 10 * std::cos(a), 10 * std::sin(a), 0}};
  PathSettings settings;
  const PathSet set = build_paths(pts, settings);
  ASSERT_EQ(set.runs.size(), 2u);
  EXPECT_EQ(set.diagnostics.stops, 1u);
  EXPECT_EQ(set.runs[0].end_point(), pts[1]);
  EXPECT_EQ(set.runs[1].start_point(), pts[1]);
  EXPECT_EQ(set.runs[0].corners().back().kind, CornerKind::stop);
}

TEST(PathBuilder, BadInputNamesThePoint) {
  PathSettings settings;
  try {
    build_paths({{0, 0, 0}, {1, 0, 0}, {1, std::nan(""), 0}}, settings);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(build_paths({{1, 1, 1}}, settings), Error);
  // Finite but overflowing edge lengths (found by fuzz_path): named, not NaN blends.
  try {
    build_paths({{0, 0, 0}, {1, 0, 0}, {0, -1e300, 0}}, settings);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(build_paths({{0, 0, 0}, {1e175, 1, 0}}, settings), Error);
  EXPECT_THROW(build_paths({{1, 1, 1}, {1, 1, 1}}, settings), Error);
  EXPECT_THROW(build_paths({}, settings), Error);
  PathSettings bad = settings;
  bad.blend.size = -1;
  EXPECT_THROW(build_paths({{0, 0, 0}, {1, 0, 0}}, bad), Error);
  bad = settings;
  bad.blend.shape = BlendShape::rational;
  bad.blend.weight = -0.5;
  EXPECT_THROW(build_paths({{0, 0, 0}, {1, 0, 0}}, bad), Error);
}

TEST(PathBuilder, NeverNaNOnAwkwardInput) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> coord(-1e-6, 1e-6), big(-1e6, 1e6);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vector3d> pts;
    for (int k = 0; k < 20; ++k) {
      const bool tiny = trial % 2 == 0;
      pts.emplace_back(tiny ? coord(rng) : big(rng), tiny ? coord(rng) : big(rng),
                       k % 3 == 0 ? 0.0 : (tiny ? coord(rng) : big(rng)));
      if (k % 5 == 0) pts.push_back(pts.back());  // duplicates
    }
    PathSettings settings;
    settings.blend = {static_cast<BlendShape>(trial % 3), BlendSizing::tolerance, 1e-3, 1e6};
    const PathSet set = build_paths(pts, settings);
    for (const Path& run : set.runs) {
      ASSERT_TRUE(std::isfinite(run.length()));
      for (std::size_t i = 0; i < run.size(); ++i)
        for (double u : {0.0, 0.3, 0.5, 1.0}) {
          const auto j = run.segment(i).jet(u);
          ASSERT_TRUE(j.point.allFinite() && j.first.allFinite() && j.second.allFinite());
          ASSERT_TRUE(std::isfinite(run.arc_length(i, u)));
        }
    }
  }
}

TEST(PathBuilder, LocateInvertsArcLength) {
  std::mt19937 rng(4);
  const auto pts = random_polyline(rng, 300);
  for (BlendShape shape : {BlendShape::parabola, BlendShape::rational}) {
    PathSettings settings;
    settings.blend = {shape, BlendSizing::delta, 2.0, 3.0};
    const PathSet set = build_paths(pts, settings);
    const Path& run = set.runs.front();
    std::uniform_real_distribution<double> s_dist(0, run.length());
    for (int k = 0; k < 2000; ++k) {
      const double s = s_dist(rng);
      const auto loc = run.locate(s);
      const double back = run.segment(loc.segment).start + run.arc_length(loc.segment, loc.u);
      ASSERT_NEAR(back, s, 1e-12 * (1 + s)) << k;
    }
  }
}

}  // namespace

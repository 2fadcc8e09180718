// Feasibility on G2 blends: the fastest constant speed through them against a brute-force scan
// whose tangent and curvature come from central differences of the quartic's explicit
// Bernstein points (not the library's jets), and the pruned speed choice against the full scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "feasibility_fixtures.hpp"
#include "reference.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/binding_samples.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/plan/speed_choice.hpp"
#include "stepper_fixtures.hpp"

namespace {

using namespace steadyfeed;
namespace ref = steadyfeed::test;

using ref::inf;

// MATH section 6 at `samples` points per blend and every 0.05 mm of each line, a = 0:
// min over points and joints of qd_max / |J t|, sqrt(qdd_max / |G|), sqrt(a_max / kappa).
template <typename K>
double brute_force_speed(const Path& path, const K& kin, const MachineLimits& lim, int samples) {
  double v = lim.max_speed;
  const auto bound = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& t,
                         const Eigen::Vector3d& k) {
    Eigen::Vector3d jt, g;
    EXPECT_EQ(kin.tangent_terms(p, t, k, jt, g), KinematicsStatus::ok);
    for (int i = 0; i < 3; ++i) {
      if (jt(i) != 0) v = std::min(v, lim.max_joint_velocity / std::fabs(jt(i)));
      if (g(i) != 0) v = std::min(v, std::sqrt(lim.max_joint_acceleration / std::fabs(g(i))));
    }
    if (k.norm() > 0) v = std::min(v, std::sqrt(lim.max_acceleration / k.norm()));
  };
  for (const auto& seg : path.segments()) {
    if (seg.kind == SegmentKind::line) {
      const int n = std::max(1, static_cast<int>(seg.length / 0.05));
      const Eigen::Vector3d t = (seg.p2 - seg.p0).normalized();
      for (int j = 0; j <= n; ++j)
        bound(seg.p0 + (seg.p2 - seg.p0) * (static_cast<double>(j) / n), t,
              Eigen::Vector3d::Zero());
      continue;
    }
    const auto q = ref::g2_quartic(seg);
    const long double h = 1e-5L;
    for (int j = 0; j <= samples; ++j) {
      const long double u = std::clamp(static_cast<long double>(j) / samples, h, 1 - h);
      const auto a = ref::bezier_point(q, u - h), b = ref::bezier_point(q, u),
                 c = ref::bezier_point(q, u + h);
      Eigen::Vector3d p, d1, d2;
      for (int d = 0; d < 3; ++d) {
        p(d) = static_cast<double>(b[d]);
        d1(d) = static_cast<double>((c[d] - a[d]) / (2 * h));
        d2(d) = static_cast<double>((c[d] - 2 * b[d] + a[d]) / (h * h));
      }
      const Eigen::Vector3d t = d1.normalized();
      bound(p, t, (d2 - d2.dot(t) * t) / d1.squaredNorm());
    }
  }
  return v;
}

Path g2_path(const std::vector<Eigen::Vector3d>& pts, double tolerance) {
  PathSettings settings;
  settings.blend = {BlendShape::g2, BlendSizing::tolerance, tolerance, 1.0};
  return build_paths(pts, settings).runs.at(0);
}

TEST(G2Feasibility, MaxConstantSpeedAgreesWithABruteForceScan) {
  const LinearDelta delta;
  const Cartesian gantry;
  const std::vector<MachineLimits> limits = {{inf, 300, 3000, inf}, {inf, inf, 1000, 500}};
  std::vector<Eigen::Vector3d> four = ref::four_points();
  for (auto& p : four) p.z() += 20;  // inside the default delta's workspace
  for (const MachineLimits& lim : limits) {
    for (double tol : {0.05, 0.3}) {
      const Path path = g2_path(four, tol);
      const double scan_delta = max_constant_speed(path, delta, lim, 0.0).speed;
      const double scan_gantry = max_constant_speed(path, gantry, lim, 0.0).speed;
      EXPECT_NEAR(brute_force_speed(path, delta, lim, 20000) / scan_delta, 1.0, 1e-5) << tol;
      EXPECT_NEAR(brute_force_speed(path, gantry, lim, 20000) / scan_gantry, 1.0, 1e-5) << tol;
    }
  }
}

TEST(G2Feasibility, PeakCurvatureFloorAndPrunedChoiceEqualTheFullScan) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> edge(0.3, 12.0), turn(2.0, 150.0);
  const Cartesian gantry;
  const MachineLimits lim{inf, inf, 1000, 400};
  for (int trial = 0; trial < 12; ++trial) {
    const std::vector<Eigen::Vector3d> pts = ref::random_walk(rng, 40, edge, turn);
    const Path path = g2_path(pts, 0.05);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const auto& seg = path.segment(i);
      if (seg.kind != SegmentKind::g2) continue;
      const double peak = detail::g2_blend_peak_curvature(seg);
      double densest = 0;
      for (int j = 1; j < 4000; ++j) {
        const auto jet = seg.jet(j / 4000.0);
        densest =
            std::max(densest, jet.first.cross(jet.second).norm() / std::pow(jet.first.norm(), 3));
      }
      EXPECT_LE(densest, peak * (1 + 1e-9));
      EXPECT_NEAR(densest, peak, 1e-6 * peak);
    }
    for (const double ramp : {0.0, 300.0}) {
      const MaxSpeedResult full = max_constant_speed(path, gantry, lim, ramp);
      const SpeedChoice c =
          choose_speed(path, gantry, lim, 1e4, ramp, SpeedPolicy::max_feasible, 0.0);
      EXPECT_EQ(c.max.speed, full.speed) << trial;
      EXPECT_EQ(c.max.where.segment, full.where.segment) << trial;
      EXPECT_EQ(c.max.where.u, full.where.u) << trial;
    }
  }
}

}  // namespace
